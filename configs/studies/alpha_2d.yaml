# The paper's alpha sweep in 2D (figure 9): the plane-strain half ring (cross_section_2d.yaml:
# exact yolk, the vitelline circle, tau to 1.9) at the paper's discretisation (preset paper, mesh
# size 6) at alpha = 0, 1, ..., 12 and inf.
# alpha = omega_ac / omega_el with rate_ac = 0.6 throughout; alpha = 0 has no apical
# constriction, so its elongation rate cannot be derived from alpha and is given explicitly:
# rate_el = 0.15, the reference's (0.6 / 4). alpha = inf has no elongation (rate_el = 0).
# 14 cases: `python -m vfurrow_fenicsx study configs/studies/alpha_2d.yaml` (in one process: a 2D case
# takes about a second, less than a process of its own would take to start).
base: ../cross_section_2d.yaml
set: [preset=paper, mesh.size=6]
sweep:
  - cases:
      - {active.alpha: 0, active.rate_el: 0.15}
  - product:
      active.alpha: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, inf]
