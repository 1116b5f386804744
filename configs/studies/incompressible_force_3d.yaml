# Cells that keep their volume, driven by forces, in 3D (issue 24, part 2): the force-driven 3D
# reference (force_3d.yaml: no active strain, an apical tension of 20000 Pa um on the mesoderm,
# tau to 1; the quarter body at the default preset, one Q1 layer), with the volumetric energy
# on the full rule and on the reduced one (material.volumetric), nu 0.3 to 0.499. 8 cases,
# about 20 min in one process on the shared 2 cores. See docs/stability.md, section 3 (locking).
base: ../force_3d.yaml
set: ["output.xdmf=false"]
sweep:
  material.volumetric: [full, reduced]
  material.nu: [0.3, 0.45, 0.49, 0.499]
