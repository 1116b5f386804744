# Written by scripts/docs_values.py from a full run of configs/studies/force_closure_map_3d.yaml (2026-12-24 00:23 UTC); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/force_closure_map_3d.yaml
run: 2026-12-24 00:23 UTC
counts:
  stopped: 2
  failed: 2
  completed: 1
cases:
  forces.apical_tension.magnitude=40000_forces.lateral_stress.magnitude=0:
    forces.apical_tension.magnitude: '40000'
    forces.lateral_stress.magnitude: '0'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.55
    closure_tau: null
    h: 16.6865
    g: 113.756
    h_over_g: 0.146687
    yolk_pressure: 105.766
    furrow_closed: 0.0
    apical_tension: 22000.0
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.magnitude=34641_forces.lateral_stress.magnitude=3000:
    forces.apical_tension.magnitude: '34641'
    forces.lateral_stress.magnitude: '3000'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.725
    closure_tau: null
    h: 27.5658
    g: 131.464
    h_over_g: 0.209684
    yolk_pressure: 47.919
    furrow_closed: 0.0
    apical_tension: 25114.7
    basal_tension: 0.0
    lateral_stress: 2175.0
  forces.apical_tension.magnitude=25712_forces.lateral_stress.magnitude=4596:
    forces.apical_tension.magnitude: '25712'
    forces.lateral_stress.magnitude: '4596'
    status: failed
    limit: null
    tau: 0.345313
    closure_tau: null
    h: 21.1425
    g: 154.743
    h_over_g: 0.13663
    yolk_pressure: -30.8023
    furrow_closed: 0.0
    apical_tension: 8878.67
    basal_tension: 0.0
    lateral_stress: 1587.06
  forces.apical_tension.magnitude=13681_forces.lateral_stress.magnitude=5638:
    forces.apical_tension.magnitude: '13681'
    forces.lateral_stress.magnitude: '5638'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 76.5062
    g: 162.715
    h_over_g: 0.470186
    yolk_pressure: 5.04595
    furrow_closed: 0.0
    apical_tension: 13681.0
    basal_tension: 0.0
    lateral_stress: 5638.0
  forces.apical_tension.magnitude=0_forces.lateral_stress.magnitude=6000:
    forces.apical_tension.magnitude: '0'
    forces.lateral_stress.magnitude: '6000'
    status: failed
    limit: null
    tau: 0.891797
    closure_tau: null
    h: 81.8054
    g: 167.579
    h_over_g: 0.48816
    yolk_pressure: 17.3313
    furrow_closed: 0.0
    apical_tension: 0.0
    basal_tension: 0.0
    lateral_stress: 5350.78
