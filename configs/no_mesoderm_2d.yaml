# Control without mesoderm in 2D: the plane-strain half ring of cross_section_2d.yaml with
# mesoderm_half_angle 0, the whole ring ectoderm; it stays a circle, no furrow forms.
geometry:
  dimension: 2
  mesoderm_half_angle: 0
active:
  alpha: 4
yolk:
  enabled: true
  method: lagrange
vitelline:
  enabled: false
load:
  tau_end: 1.9
output:
  dir: results/no_mesoderm_2d
