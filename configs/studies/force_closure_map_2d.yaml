# The closure map in the plane of apical tension and lateral stress (issue 24, part 3), 2D: the
# force-driven reference force_2d.yaml with a uniform apical tension T and a uniform lateral
# (apico-basal) stress s in the mesoderm, both ramped from 0 at tau 0 to their magnitudes at
# tau 1 (forces' rate 1) in 20 steps: each case is a ray of the (T, s) plane from the origin to
# (T, s), the ray's direction the ratio T / s, stopping at closure (load.stop_at_closure) or the
# model's limit. Nine directions from pure tension (60000 Pa um, T/(E t) 1.9) to pure lateral
# stress (6000 Pa, s/E 6), on the quarter circle of those half-axes. `report` draws the map
# (post/report/closure_map.py: the forces' plane) and tabulates each ray's end. About 2 min in one
# process. docs/results.md section 12.3.
base: ../force_2d.yaml
set: [load.stop_at_closure=true, load.steps=20, "output.xdmf=false"]
sweep:
  cases:
    - {forces.apical_tension.magnitude: 60000, forces.lateral_stress.magnitude: 0}
    - {forces.apical_tension.magnitude: 59088, forces.lateral_stress.magnitude: 1042}
    - {forces.apical_tension.magnitude: 56382, forces.lateral_stress.magnitude: 2052}
    - {forces.apical_tension.magnitude: 51962, forces.lateral_stress.magnitude: 3000}
    - {forces.apical_tension.magnitude: 45963, forces.lateral_stress.magnitude: 3857}
    - {forces.apical_tension.magnitude: 38567, forces.lateral_stress.magnitude: 4596}
    - {forces.apical_tension.magnitude: 30000, forces.lateral_stress.magnitude: 5196}
    - {forces.apical_tension.magnitude: 15529, forces.lateral_stress.magnitude: 5796}
    - {forces.apical_tension.magnitude: 0, forces.lateral_stress.magnitude: 6000}
