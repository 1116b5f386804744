# The closed-alpha window of the 2D model (membrane, exact yolk, one Q1 layer, size 6) over
# the parameters the paper does not fix (issue 7, section 3; ranges and reasons in
# docs/results.md): the mesoderm half-angle (30 to 50 deg), the wall thickness (28 to 36
# um), the activation rate (rate_sum, the schedule of alpha_2d_rate_sum.yaml, 0.65 to 0.85,
# i.e. omega_ac at alpha = 4, tau = 1.9 from 0.99 to 1.29 against the paper's 1.14), then
# the element (Q2, and three Q1 layers with a 10 um smooth border) at the central values.
# 3 x 3 x 3 x 13 + 2 x 13 = 377 cases, about 3 minutes in one process (no --jobs: 2D cases
# are shorter than a process start-up).
base: ../cross_section_2d.yaml
set: ["preset=paper", "mesh.size=6", "output.xdmf=false"]
sweep:
  - product:
      geometry.mesoderm_half_angle: [30, 40, 50]
      geometry.thickness: [28, 32, 36]
      active.rate_sum: [0.65, 0.75, 0.85]
      active.alpha: [0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 16, inf]
  - product:
      active.rate_sum: [0.75]
      mesh.degree: [2]
      active.alpha: [0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 16, inf]
  - product:
      active.rate_sum: [0.75]
      mesh.layers: [3]
      geometry.border_width: [10]
      active.alpha: [0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 16, inf]
