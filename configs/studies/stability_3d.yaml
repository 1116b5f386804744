# The stability matrix of issue 8, section 2, on the 3D reference scene (alpha4.yaml: half
# body, exact yolk, the B-spline membrane with the null-space method, ectodermal pushing,
# tau to 1.9 in 19 steps) at mesh size 20 (2887 dofs, ~9 s a case) for speed: alpha, tau
# beyond 1.9 with both wedges, E, nu, the yolk and membrane penalty factors, the whole tau
# range in one load step, the coarsest usable mesh, the mesher's floor and a fine mesh (size
# 6, ~110 s), f = -0.1 and +0.1. docs/stability.md has the table. About 4 minutes:
#   .venv/bin/python bench/stability.py --only 3d      (the study with --jobs 2)
base: ../alpha4.yaml
set: ["preset=paper", "mesh.size=20"]               # every step in solution.xdmf: a failed case keeps all its fields
sweep:
  - cases:
      - {}                                            # the reference at mesh size 20
      - {active.alpha: 0, active.rate_el: 0.15}
  - product:
      active.alpha: [12, 20, inf]
  - zip:
      active.wedge: [paper, exponential]
      load.tau_end: [3.5, 3.5]
      load.steps: [35, 35]
  - product:
      material.E: [1, 1000000]
  - product:
      material.nu: [0, 0.45, 0.49, 0.499]
  - product:
      yolk.method: [penalty]
      yolk.penalty: [1.0e-2, 1, 100, 1.0e+4, 1.0e+6, 1.0e+8]
  - product:
      vitelline.method: [penalty]
      vitelline.penalty: [1.0e-2, 1, 100, 1.0e+4, 1.0e+6, 1.0e+8]
  - cases:
      - {load.steps: 1}
  - product:
      mesh.size: [45, 60, 6]                          # 45: the coarsest usable; 60: too coarse; 6: fine
  - product:
      yolk.volume_fraction: [-0.1, 0.1]
