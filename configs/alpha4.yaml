# The paper's reference scene (figures 5 and 7): alpha = 4, 3D (the quarter body, which geometry.symmetry: auto
# picks: the half body's answer at half the cost), yolk and vitelline membrane on, ectodermal pushing on,
# tau to 1.9. The discretisation (mesh sizes, load steps, contact method) is left to the defaults, or to
# `preset:` (docs/accuracy.md).
geometry:
  dimension: 3
active:
  alpha: 4
  ectoderm: true
yolk:
  enabled: true
  method: lagrange
  volume_fraction: 0.0
vitelline:
  enabled: true
  surface: bspline
load:
  tau_end: 1.9
output:
  dir: results/alpha4
