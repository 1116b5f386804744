# Figure 7c-d: the reference scene without the yolk (no volume constraint).
geometry:
  dimension: 3
  symmetry: half
active:
  alpha: 4
  rate_ac: 0.6
  ectoderm: true
yolk:
  enabled: false
  method: lagrange
  volume_fraction: 0.0
vitelline:
  enabled: true
  surface: bspline
  method: nullspace
load:
  tau_end: 1.9
  steps: 19
output:
  dir: results/alpha4_no_yolk
