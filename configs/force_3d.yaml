# The force-driven 3D reference (issue 24): alpha4.yaml's embryo (the quarter body, yolk and
# vitelline membrane, the default preset) driven by the apical tension of force_2d.yaml in the
# mesoderm instead of the imposed cell shape changes (every active strain 0), ramped from 0 to
# 20000 Pa um (T / (E t) = 0.63) over tau 0 to 1.
base: alpha4.yaml
active:
  alpha: 0
  rate_el: 0
forces:
  apical_tension:
    magnitude: 20000
    region: mesoderm
load:
  tau_end: 1.0
  steps: 10
output:
  dir: results/force_3d
