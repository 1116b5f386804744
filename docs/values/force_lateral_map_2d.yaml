# Written by scripts/docs_values.py from a full run of configs/studies/force_lateral_map_2d.yaml (2026-12-23 21:49 UTC); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/force_lateral_map_2d.yaml
run: 2026-12-23 21:49 UTC
counts:
  completed: 5
  stopped: 4
cases:
  forces.apical_tension.magnitude=15000_forces.lateral_stress.magnitude=0:
    forces.apical_tension.magnitude: '15000'
    forces.lateral_stress.magnitude: '0'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 11.0377
    g: 113.576
    h_over_g: 0.0971838
    yolk_pressure: 81.1003
    furrow_closed: 0.0
    apical_tension: 15000.0
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.magnitude=15000_forces.lateral_stress.magnitude=1500:
    forces.apical_tension.magnitude: '15000'
    forces.lateral_stress.magnitude: '1500'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 19.6316
    g: 144.939
    h_over_g: 0.135447
    yolk_pressure: 3.27511
    furrow_closed: 0.0
    apical_tension: 15000.0
    basal_tension: 0.0
    lateral_stress: 1500.0
  forces.apical_tension.magnitude=15000_forces.lateral_stress.magnitude=3000:
    forces.apical_tension.magnitude: '15000'
    forces.lateral_stress.magnitude: '3000'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 3.01408
    g: 169.061
    h_over_g: 0.0178284
    yolk_pressure: -13.3384
    furrow_closed: 0.0
    apical_tension: 15000.0
    basal_tension: 0.0
    lateral_stress: 3000.0
  forces.apical_tension.magnitude=30000_forces.lateral_stress.magnitude=0:
    forces.apical_tension.magnitude: '30000'
    forces.lateral_stress.magnitude: '0'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 18.4487
    g: 101.12
    h_over_g: 0.182445
    yolk_pressure: 137.35
    furrow_closed: 0.0
    apical_tension: 30000.0
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.magnitude=30000_forces.lateral_stress.magnitude=1500:
    forces.apical_tension.magnitude: '30000'
    forces.lateral_stress.magnitude: '1500'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 38.5818
    g: 109.223
    h_over_g: 0.353239
    yolk_pressure: 112.577
    furrow_closed: 0.0
    apical_tension: 30000.0
    basal_tension: 0.0
    lateral_stress: 1500.0
  forces.apical_tension.magnitude=30000_forces.lateral_stress.magnitude=3000:
    forces.apical_tension.magnitude: '30000'
    forces.lateral_stress.magnitude: '3000'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.96875
    closure_tau: null
    h: 30.1581
    g: 131.302
    h_over_g: 0.229685
    yolk_pressure: 47.6376
    furrow_closed: 0.0
    apical_tension: 29062.5
    basal_tension: 0.0
    lateral_stress: 2906.25
  forces.apical_tension.magnitude=45000_forces.lateral_stress.magnitude=0:
    forces.apical_tension.magnitude: '45000'
    forces.lateral_stress.magnitude: '0'
    status: stopped
    limit: a crease of the basal surface (it passes through itself)
    tau: 0.9
    closure_tau: null
    h: 22.4853
    g: 91.8106
    h_over_g: 0.24491
    yolk_pressure: 172.217
    furrow_closed: 0.0
    apical_tension: 40500.0
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.magnitude=45000_forces.lateral_stress.magnitude=1500:
    forces.apical_tension.magnitude: '45000'
    forces.lateral_stress.magnitude: '1500'
    status: stopped
    limit: a crease of the basal surface (it passes through itself)
    tau: 0.7
    closure_tau: null
    h: 37.4727
    g: 104.186
    h_over_g: 0.35967
    yolk_pressure: 126.917
    furrow_closed: 0.0
    apical_tension: 31500.0
    basal_tension: 0.0
    lateral_stress: 1050.0
  forces.apical_tension.magnitude=45000_forces.lateral_stress.magnitude=3000:
    forces.apical_tension.magnitude: '45000'
    forces.lateral_stress.magnitude: '3000'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.64375
    closure_tau: null
    h: 37.2319
    g: 116.002
    h_over_g: 0.32096
    yolk_pressure: 93.6737
    furrow_closed: 0.0
    apical_tension: 28968.8
    basal_tension: 0.0
    lateral_stress: 1931.25
