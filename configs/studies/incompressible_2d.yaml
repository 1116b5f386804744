# Cells that keep their volume (issue 24, part 2): the 2D continuum scene (continuum_2d.yaml:
# the converged preset, Q2 with 4 layers, the exponential wedge, a basal cortex; tau to 1.9) as
# nu -> 1/2, with the volumetric energy on the full rule and on the reduced one
# (material.volumetric: reduced, the mixed element with its pressure condensed out). 10 cases,
# about 10 min in one process. See docs/stability.md, section 3 (locking).
base: ../continuum_2d.yaml
set: ["output.xdmf=false"]
sweep:
  material.volumetric: [full, reduced]
  material.nu: [0.3, 0.45, 0.49, 0.499, 0.4999]
