# A fit of the 2D reference (cross_section_2d.yaml: the plane-strain ring, the default preset, the
# exact yolk, the vitelline circle): the apical constriction's rate and alpha that give a furrow
# 34 um deep and 85 um wide at tau 1.9 (a hypothetical measured cross-section, not the paper's).
# `python -m vfurrow_fenicsx fit configs/fits/alpha_2d.yaml` -> results/alpha_2d_fit/fit.json
# (docs/guide/fitting.md).
name: alpha_2d_fit
base: ../cross_section_2d.yaml
set: [output.xdmf=false]
parameters:
  active.alpha: [1.0, 12.0]      # starts at the scene's 4
  active.rate_ac: [0.2, 1.2]     # starts at the scene's 0.6
target:
  - {tau: 1.9, h: 34.0, g: 85.0}
