# The 3D alpha sweep with the other reading of the paper's schedule: omega_ac + omega_el
# grows at a fixed rate (active.rate_sum = 0.75, which gives the paper's alpha = 4 rates
# 0.6 and 0.15 exactly) and alpha splits it. Unlike a fixed rate_ac, this keeps both ends
# of the paper's sweep finite: alpha = 0 (elongation only, rate_el 0.75) and alpha = inf
# (constriction only, rate_ac 0.75). 14 cases, --jobs 2. See docs/results.md, section 3.
base: ../alpha4.yaml
set: ["preset=paper", "active.rate_sum=0.75"]
sweep:
  active.alpha: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, inf]
