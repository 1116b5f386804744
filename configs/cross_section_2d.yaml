# The 2D model: a plane-strain ring of the embryo's cross-section (diameter 180 um),
# same regions and active strains, exact yolk area, the vitelline circle (as the 3D
# reference has its membrane, so that the paper's figure 8 compares like with like),
# alpha = 4, tau to 1.9. The discretisation is the default preset's (docs/accuracy.md); the studies of
# docs/results.md ran it at the paper's, `preset: paper` with `mesh.size: 6`.
geometry:
  dimension: 2
active:
  alpha: 4
yolk:
  enabled: true
  method: lagrange
vitelline:
  enabled: true
load:
  tau_end: 1.9
output:
  dir: results/cross_section_2d
