# The control without mesoderm: the reference scene (alpha4.yaml) with mesoderm_half_angle 0, so
# the whole trunk is ectoderm (ectodermal pushing only, no apical constriction anywhere). The
# membrane holds the widening ectoderm: the free ventral region sags, then buckles inward.
geometry:
  dimension: 3
  mesoderm_half_angle: 0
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
  dir: results/no_mesoderm
