# The force-driven 2D reference (issue 24): the cross-section ring of cross_section_2d.yaml (exact
# yolk area, the vitelline circle, the default preset) driven by a contractile apical tension in
# the mesoderm instead of the imposed cell shape changes: active.alpha 0 with rate_el 0 leaves
# every active strain at 0 (Fa = I), and forces.apical_tension ramps from 0 to its magnitude over
# tau 0 to 1 (rate 1), so tau is the fraction of the tension reached. 30000 Pa um is T / (E t) =
# 0.94 (E = 1000 Pa, t = 32 um): the shape depends on that ratio only. The mesoderm's apices
# constrict into a wedge, h 18.4 um and g 101.1 um at tau 1, not closed (docs/results.md, section 11).
base: cross_section_2d.yaml
active:
  alpha: 0
  rate_el: 0
forces:
  apical_tension:
    magnitude: 30000
    region: mesoderm
load:
  tau_end: 1.0
  steps: 10
output:
  dir: results/force_2d
