# The 2D alpha sweep of alpha_2d.yaml (fixed rate_ac 0.6; alpha = 0 with rate_el 0.15) at the
# default preset rather than the paper's discretisation: graded 0.75 um over the furrow to 3 um
# dorsally, 5 load steps, the penalty membrane (h/g within 0.01 % of the converged answer at
# alpha = 4, docs/accuracy.md). Whether the closed window of docs/results.md, section 2, is the
# size-6 ring's or the model's.
#   .venv/bin/python -m vfurrow_fenicsx study configs/studies/alpha_2d_default.yaml
base: ../cross_section_2d.yaml
set: [preset=default]
sweep:
  - cases:
      - {active.alpha: 0, active.rate_el: 0.15}
  - product:
      active.alpha: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, inf]
