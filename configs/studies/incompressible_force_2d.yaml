# Cells that keep their volume, driven by forces (issue 24, part 2): the force-driven 2D
# reference (force_2d.yaml: no active strain, an apical tension of 30000 Pa um on the mesoderm,
# tau to 1), where det F = det Fe, so that nu -> 1/2 is a tissue whose cells keep their volume
# (Polyakov et al. 2014). One Q1 layer (the default) and one Q2 layer, the volumetric energy on
# the full rule and on the reduced one (material.volumetric). 20 cases, about a minute in one
# process. See docs/stability.md, section 3 (locking).
base: ../force_2d.yaml
set: ["output.xdmf=false"]
sweep:
  mesh.degree: [1, 2]
  material.volumetric: [full, reduced]
  material.nu: [0.3, 0.45, 0.49, 0.499, 0.4999]
