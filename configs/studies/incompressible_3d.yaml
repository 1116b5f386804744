# Cells that keep their volume in 3D (issue 24, part 2): the strain-driven reference (alpha4.yaml,
# tau to 1.9) and the force-driven one (force_3d.yaml's apical tension of 20000 Pa um on the
# mesoderm, no active strain, tau to 1 in 10 steps) on the quarter body with one Q2 layer of size
# 20 (coarse enough for one core, fine enough through the thickness not to need several Q1
# layers), nu 0.45 to 0.499 (the force-driven also at 0.3: is its early node fold the volume's or one Q2
# layer's?), the volumetric energy on the reduced rule and on the full one. 14 cases, about 35
# min in one process. See docs/stability.md, section 3 (locking).
base: ../alpha4.yaml
set: ["output.xdmf=false", "mesh.size=20", "mesh.degree=2"]
# the reduced rule first, the strain-driven then the force-driven scene; then the full rule
sweep:
  - product:
      material.volumetric: [reduced]
      material.nu: [0.45, 0.49, 0.499]
  - product:
      active.alpha: [0]
      active.rate_el: [0]
      forces.apical_tension.magnitude: [20000]
      forces.apical_tension.region: [mesoderm]
      load.tau_end: [1.0]
      load.steps: [10]
      material.volumetric: [reduced]
      material.nu: [0.3, 0.45, 0.49, 0.499]
  - product:
      material.volumetric: [full]
      material.nu: [0.45, 0.49, 0.499]
  - product:
      active.alpha: [0]
      active.rate_el: [0]
      forces.apical_tension.magnitude: [20000]
      forces.apical_tension.region: [mesoderm]
      load.tau_end: [1.0]
      load.steps: [10]
      material.volumetric: [full]
      material.nu: [0.3, 0.45, 0.49, 0.499]
