# Through the thickness, where the continuum problem exists: the paper's wedge 1 + omega_ac xi
# turns negative at the apical surface once omega_ac > 1 (tau 1.67), so its reference end point
# (omega_ac = 1.14 at tau 1.9) has no continuum limit and refining through the thickness
# stops at the det Fa check (docs/model.md). The exponential wedge is positive everywhere:
# on it, the 2D ring (cross_section_2d.yaml, size 1.5, smooth 8 um border) with Q1 and Q2
# and 1 to 8 layers shows what one layer of each element misses. About 2 minutes.
#   .venv/bin/python bench/accuracy.py --only 2d_thickness
base: ../cross_section_2d.yaml
set: ["preset=paper", "active.wedge=exponential", "geometry.border_width=8", "mesh.size=1.5"]
sweep:
  - product:
      mesh.degree: [1]
      mesh.layers: [1, 2, 4, 8]
  - product:
      mesh.degree: [2]
      mesh.layers: [1, 2, 4]
  - cases:
      - {geometry.border_width: 0, mesh.degree: 1, mesh.layers: 1}
      - {geometry.border_width: 0, mesh.degree: 2, mesh.layers: 1}
