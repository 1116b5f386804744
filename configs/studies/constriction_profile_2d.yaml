# What a graded constriction does (activation fields): the 2D reference with its apical
# constriction a sigmoid of the distance from the ventral midline, in cells of 6.5 um (the
# mesoderm's half-width is 40 deg, about 63 um or 9.7 cells at the apical radius), steepness 0.5
# per cell, half widths 3 to 12 cells (12: about uniform over the mesoderm, as without a field).
# Elongation and ectodermal pushing stay uniform. report draws each case's section and tabulates
# h, g, h/g and the closure.
base: ../cross_section_2d.yaml
set: [preset=paper, mesh.size=6, activation.constriction.profile=sigmoid, activation.constriction.unit=cells,
      activation.constriction.cell_width=6.5, activation.constriction.steepness=0.5]
sweep:
  activation.constriction.half_width: [3, 4, 5, 6, 8, 12]
