# The closed-alpha window of the 3D reference scene (half body, membrane, exact yolk, one
# Q1 layer, size 12) over the parameters the paper does not fix, one at a time around the
# reference (issue 7, section 3; ranges and reasons in docs/results.md): the activation
# rate (rate_sum 0.75, the paper's alpha = 4 rates, and 0.85, 0.95), then at rate_sum 0.85
# the mesoderm half-angle (30, 50 deg) and the thickness (28, 36 um), and two Q1 layers with
# a 10 um smooth border. Alpha 1 to 8, 10, 12 and inf. 80 cases, --jobs 2: about 40 minutes
# on the 2-core VM.
base: ../alpha4.yaml
set: ["preset=paper", "output.every=19"]
sweep:
  - product:
      active.rate_sum: [0.75, 0.85, 0.95]
      active.alpha: [1, 2, 3, 4, 5, 6, 7, 8, 10, 12]
  - product:
      active.rate_sum: [0.85]
      geometry.mesoderm_half_angle: [30, 50]
      active.alpha: [1, 2, 3, 4, 5, 6, 7, 8, 10, 12]
  - product:
      active.rate_sum: [0.85]
      geometry.thickness: [28, 36]
      active.alpha: [1, 2, 3, 4, 5, 6, 7, 8, 10, 12]
  - product:
      active.rate_sum: [0.85]
      mesh.layers: [2]
      geometry.border_width: [10]
      active.alpha: [1, 2, 3, 4, 5, 6, 7, 8, 10, 12]
