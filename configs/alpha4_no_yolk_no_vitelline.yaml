# The paper's figure 7c-d hypothesis without the membrane: alpha = 4, 3D, no yolk
# (no volume constraint), vitelline membrane off, tau to 1.9.
geometry:
  dimension: 3
  symmetry: half
active:
  alpha: 4
  rate_ac: 0.6
yolk:
  enabled: false
vitelline:
  enabled: false
load:
  tau_end: 1.9
  steps: 19
output:
  dir: results/alpha4_no_yolk_no_vitelline
