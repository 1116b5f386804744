# A closure map in the plane of apical tension and lateral stress (issue 24, part 3), 2D, as a
# plain 3 x 3 grid: the force-driven reference force_2d.yaml with a uniform apical tension T of
# 15000, 30000 or 45000 Pa um (T/(E t) 0.47, 0.94, 1.41) and a uniform lateral (apico-basal)
# stress s of 0, 1500 or 3000 Pa (s/E 0, 1.5, 3) in the mesoderm, both ramped from 0 over tau 0
# to 1 in 10 steps, stopping at closure (load.stop_at_closure) or the model's limit. The closure
# map machinery (closure_map_*.yaml, post/report/closure_map.py) draws rays of the
# (omega_ac, omega_el) plane through active.alpha and does not take these keys; a state here does
# not depend on the path to it (an energy), so each case is also a ray from 0 to its corner.
base: ../force_2d.yaml
set: [load.stop_at_closure=true]
sweep:
  product:
    forces.apical_tension.magnitude: [15000, 30000, 45000]
    forces.lateral_stress.magnitude: [0, 1500, 3000]
