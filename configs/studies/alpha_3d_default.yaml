# The 3D alpha sweep of alpha_3d.yaml (fixed rate_ac 0.6; alpha = 0 with rate_el 0.15) at the
# default preset rather than the paper's discretisation: graded 2.25 um over the furrow to 8 um
# dorsally, 16 um along the body, 5 load steps, the penalty membrane (h/g within about 0.1 % of
# the converged one-layer answer at alpha = 4, docs/accuracy.md). Whether the closed window of
# docs/results.md, section 2, is the paper's resolution's or the model's.
#   .venv/bin/python -m vfurrow_fenicsx study configs/studies/alpha_3d_default.yaml --jobs 2
base: ../alpha4.yaml
set: [preset=default]
sweep:
  - cases:
      - {active.alpha: 0, active.rate_el: 0.15}
  - product:
      active.alpha: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, inf]
