# Section 3.2: the reference scene with the yolk volume raised by 2.5 percent (f = +0.025).
geometry:
  dimension: 3
  symmetry: half
active:
  alpha: 4
  rate_ac: 0.6
  ectoderm: true
yolk:
  enabled: true
  method: lagrange
  volume_fraction: 0.025
vitelline:
  enabled: true
  surface: bspline
  method: nullspace
load:
  tau_end: 1.9
  steps: 19
output:
  dir: results/alpha4_yolk_plus
