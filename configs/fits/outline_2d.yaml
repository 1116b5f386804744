# A fit of the 2D reference (cross_section_2d.yaml) to a measured cross-section: the apical
# constriction's rate and alpha whose apical section at tau 1.5 passes through the points of
# outline_2d.csv (x, y in um, the section's plane: the ventral midline at x = 0, ventral down).
# Those points are synthetic: the ventral half of the apical section of alpha 5, rate_ac 0.55 at
# tau 1.5, every third point, rounded to 0.1 um as a measurement might be. The fit starts at the
# scene's alpha 4, rate_ac 0.6.
# `python -m vfurrow_fenicsx fit configs/fits/outline_2d.yaml` -> results/outline_2d_fit/fit.json and
# fit_outline.png, the fitted section beside the points (docs/guide/fitting.md).
name: outline_2d_fit
base: ../cross_section_2d.yaml
set: [output.xdmf=false]
parameters:
  active.alpha: [1.0, 12.0]
  active.rate_ac: [0.2, 1.2]
target:
  - {tau: 1.5, outline: outline_2d.csv}
