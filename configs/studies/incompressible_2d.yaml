# Cells that keep their volume (issue 24, part 2): the 2D reference scene (cross_section_2d.yaml,
# the default preset, tau to 1.9) as nu -> 1/2, one Q1 layer (the default) and one Q2 layer,
# with the volumetric energy on the full rule (it locks) and on the reduced one
# (material.volumetric: reduced, the mixed element with its pressure condensed out), with the
# paper's wedge and the exponential one. 40 cases, a few minutes in one process. See
# docs/stability.md, section 3 (locking).
base: ../cross_section_2d.yaml
set: ["output.xdmf=false"]
sweep:
  active.wedge: [paper, exponential]
  mesh.degree: [1, 2]
  material.volumetric: [full, reduced]
  material.nu: [0.3, 0.45, 0.49, 0.499, 0.4999]
