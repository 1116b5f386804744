# A few seconds: a coarse 2D half ring with the exact yolk, for checking an installation.
geometry:
  dimension: 2
mesh:
  size: 15
load:
  tau_end: 0.6
  steps: 3
output:
  dir: results/smoke
