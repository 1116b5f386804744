# Cells that keep their volume, driven by forces, in 3D through three Q1 layers (issue 24, part 2):
# incompressible_3d.yaml's force-driven scene (force_3d.yaml: no active strain, an apical tension of
# 20000 Pa um on the mesoderm, tau to 1 in 10 steps; the quarter body at mesh size 20) with one Q2
# layer folds a node at tau 0.21 at every nu, 0.3 included: is that the element's? Here with three
# Q1 layers (and so an 8 um smooth border, which layers need), nu 0.3 to 0.499, the reduced rule
# against the full one. 6 cases, about a minute in one process. See docs/stability.md, section 3.
base: ../force_3d.yaml
set: ["output.xdmf=false", "mesh.size=20", "mesh.layers=3", "load.tau_end=1.0",
      "load.steps=10", "geometry.border_width=8"]
sweep:
  material.volumetric: [reduced, full]
  material.nu: [0.3, 0.49, 0.499]
