# The least uniform apical tension that closes the 2D furrow (issue 24, parts 3 and 4): the
# force-driven reference force_2d.yaml (a uniform apical tension in the mesoderm, ramped from 0
# to its magnitude over tau 0 to 1, every active strain 0) at magnitudes T of 10000 to 160000 Pa um
# (T / (E t) = 0.31 to 5.0), alone (active.rate_el 0) and beside the paper's apico-basal
# elongation and ectodermal pushing without its constriction (alpha 0, rate_el 0.285: the paper's
# omega_el of tau 1.9 reached at tau 1, as the tension is). A case that closes stops there
# (load.stop_at_closure; closure_tau located to +-0.01), so the tension at closure is
# T x closure_tau. report tabulates status, h, g and the closure.
base: ../force_2d.yaml
set: [load.stop_at_closure=true]
sweep:
  product:
    active.rate_el: [0, 0.285]
    forces.apical_tension.magnitude: [10000, 20000, 30000, 40000, 60000, 80000, 120000, 160000]
