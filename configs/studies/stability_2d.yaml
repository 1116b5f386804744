# The stability matrix of issue 8, section 2, on the 2D model (cross_section_2d.yaml: the
# plane-strain half ring, mesh size 6, exact yolk, the vitelline circle, tau to 1.9 in 19
# steps). Every class at its extremes, one key (or one pair) at a time: alpha, tau beyond 1.9
# with both wedges, E, nu, the yolk and membrane penalty factors, the whole tau range in one
# load step, coarse and fine meshes, the yolk volume fraction f = -0.1 and +0.1. Each case
# either completes or stops with a one-line reason (exit status 1, converged steps kept);
# docs/stability.md has the table and what each class does. About 30 s in one process:
#   .venv/bin/python bench/stability.py --only 2d
base: ../cross_section_2d.yaml
set: [preset=paper, mesh.size=6]
sweep:
  - cases:
      - {}                                            # the reference 2D scene
      - {active.alpha: 0, active.rate_el: 0.15}       # elongation only (the reference's rate_el)
  - product:
      active.alpha: [12, 20, inf]
  # tau beyond 1.9, step 0.1 as the reference: the paper wedge's det Fa limit (tau 2.89 with
  # one Q1 layer) against the exponential wedge, which has none
  - zip:
      active.wedge: [paper, paper, exponential, exponential, exponential, exponential]
      load.tau_end: [2.5, 3.5, 2.5, 3.5, 5.0, 8.0]
      load.steps: [25, 35, 25, 35, 50, 80]
  - product:
      material.E: [1, 100, 10000, 1000000]
  - product:
      material.nu: [0, 0.45, 0.49, 0.499]
  - product:
      yolk.method: [penalty]
      yolk.penalty: [1.0e-2, 1, 100, 1.0e+4, 1.0e+6, 1.0e+8]
  - product:
      vitelline.method: [penalty]
      vitelline.penalty: [1.0e-2, 1, 100, 1.0e+4, 1.0e+6, 1.0e+8]
  - cases:
      - {load.steps: 1}                               # tau 0 -> 1.9 in one load step
  - product:
      mesh.size: [20, 30, 60, 2, 1]                   # 60: the mesher's floor (4 cells in the half ring)
  - product:
      yolk.volume_fraction: [-0.1, 0.1]
