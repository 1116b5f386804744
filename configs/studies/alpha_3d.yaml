# The paper's alpha sweep in 3D (figures 6 and 9): the reference scene (alpha4.yaml: half body,
# exact yolk, membrane, ectodermal pushing, tau to 1.9) at alpha = 0, 1, ..., 12 and inf.
# alpha = omega_ac / omega_el with rate_ac = 0.6 throughout; alpha = 0 has no apical
# constriction, so its elongation rate cannot be derived from alpha and is given explicitly:
# rate_el = 0.15, the reference's (0.6 / 4). alpha = inf has no elongation (rate_el = 0).
# 14 cases: `python -m vfurrow_fenicsx study configs/studies/alpha_3d.yaml --jobs 2`.
base: ../alpha4.yaml
set: [preset=paper]
sweep:
  - cases:
      - {active.alpha: 0, active.rate_el: 0.15}
  - product:
      active.alpha: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, inf]
