# The 2D continuum: the cross-section ring of cross_section_2d.yaml converged through the thickness
# (preset converged: Q2, 4 layers, graded 1.5 to 6 um; within 0.25 % of the converged h, g and h/g,
# docs/accuracy.md section 4b), on the exponential wedge (the paper's has no continuum past
# omega_ac = 1) with a smooth 8 um region border (layers need one), and a basal cortex of 0.03 E T:
# without it the layered basal surface creases at tau about 0.86 and the model has no solution past
# it (bench/thickness/README.md). Basal self-contact is on (auto). At tau 1.9: h 28.98 um, g 90.7 um
# (one Q1 layer: h 32.0, g 93.9).
base: cross_section_2d.yaml
preset: converged
geometry:
  border_width: 8
active:
  wedge: exponential
material:
  basal_tension: 960
output:
  dir: results/continuum_2d
