# Figure 7e-f: the reference scene without ectodermal pushing (omega_el = 0 in the ectoderm).
geometry:
  dimension: 3
  symmetry: half
active:
  alpha: 4
  rate_ac: 0.6
  ectoderm: false
yolk:
  enabled: true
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
  dir: results/alpha4_no_ectoderm
