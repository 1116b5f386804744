# The 2D model: a plane-strain ring of the embryo's cross-section (diameter 180 um),
# same regions and active strains, exact yolk area, alpha = 4, tau to 1.9.
geometry:
  dimension: 2
  symmetry: half
mesh:
  size: 6
active:
  alpha: 4
  rate_ac: 0.6
yolk:
  enabled: true
  method: lagrange
vitelline:
  enabled: false
load:
  tau_end: 1.9
  steps: 19
output:
  dir: results/cross_section_2d
