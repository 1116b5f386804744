# Written by scripts/docs_values.py from a full run of configs/studies/force_closure_map_2d.yaml (2026-12-24 00:07 UTC); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/force_closure_map_2d.yaml
run: 2026-12-24 00:07 UTC
counts:
  stopped: 5
  failed: 2
  completed: 2
cases:
  forces.apical_tension.magnitude=60000_forces.lateral_stress.magnitude=0:
    forces.apical_tension.magnitude: '60000'
    forces.lateral_stress.magnitude: '0'
    status: stopped
    limit: a crease of the basal surface (it passes through itself)
    tau: 0.7
    closure_tau: null
    h: 23.0764
    g: 90.3326
    h_over_g: 0.255461
    yolk_pressure: 177.449
    furrow_closed: 0.0
    apical_tension: 42000.0
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.magnitude=59088_forces.lateral_stress.magnitude=1042:
    forces.apical_tension.magnitude: '59088'
    forces.lateral_stress.magnitude: '1042'
    status: stopped
    limit: a crease of the basal surface (it passes through itself)
    tau: 0.6
    closure_tau: null
    h: 34.9055
    g: 97.4644
    h_over_g: 0.358136
    yolk_pressure: 146.06
    furrow_closed: 0.0
    apical_tension: 35452.8
    basal_tension: 0.0
    lateral_stress: 625.2
  forces.apical_tension.magnitude=56382_forces.lateral_stress.magnitude=2052:
    forces.apical_tension.magnitude: '56382'
    forces.lateral_stress.magnitude: '2052'
    status: stopped
    limit: a crease of the basal surface (it passes through itself)
    tau: 0.55
    closure_tau: null
    h: 37.6842
    g: 105.38
    h_over_g: 0.357604
    yolk_pressure: 123.813
    furrow_closed: 0.0
    apical_tension: 31010.1
    basal_tension: 0.0
    lateral_stress: 1128.6
  forces.apical_tension.magnitude=51962_forces.lateral_stress.magnitude=3000:
    forces.apical_tension.magnitude: '51962'
    forces.lateral_stress.magnitude: '3000'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.575
    closure_tau: null
    h: 38.8915
    g: 111.043
    h_over_g: 0.350239
    yolk_pressure: 107.039
    furrow_closed: 0.0
    apical_tension: 29878.2
    basal_tension: 0.0
    lateral_stress: 1725.0
  forces.apical_tension.magnitude=45963_forces.lateral_stress.magnitude=3857:
    forces.apical_tension.magnitude: '45963'
    forces.lateral_stress.magnitude: '3857'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.61875
    closure_tau: null
    h: 33.9705
    g: 124.395
    h_over_g: 0.273085
    yolk_pressure: 68.1078
    furrow_closed: 0.0
    apical_tension: 28439.6
    basal_tension: 0.0
    lateral_stress: 2386.52
  forces.apical_tension.magnitude=38567_forces.lateral_stress.magnitude=4596:
    forces.apical_tension.magnitude: '38567'
    forces.lateral_stress.magnitude: '4596'
    status: failed
    limit: null
    tau: 0.701562
    closure_tau: null
    h: 17.9731
    g: 146.398
    h_over_g: 0.122769
    yolk_pressure: 19.5255
    furrow_closed: 0.0
    apical_tension: 27057.2
    basal_tension: 0.0
    lateral_stress: 3224.38
  forces.apical_tension.magnitude=30000_forces.lateral_stress.magnitude=5196:
    forces.apical_tension.magnitude: '30000'
    forces.lateral_stress.magnitude: '5196'
    status: failed
    limit: null
    tau: 0.80625
    closure_tau: null
    h: 9.0794
    g: 162.139
    h_over_g: 0.0559976
    yolk_pressure: 7.32338
    furrow_closed: 0.0
    apical_tension: 24187.5
    basal_tension: 0.0
    lateral_stress: 4189.27
  forces.apical_tension.magnitude=15529_forces.lateral_stress.magnitude=5796:
    forces.apical_tension.magnitude: '15529'
    forces.lateral_stress.magnitude: '5796'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 50.176
    g: 135.534
    h_over_g: 0.370211
    yolk_pressure: 12.8836
    furrow_closed: 0.0
    apical_tension: 15529.0
    basal_tension: 0.0
    lateral_stress: 5796.0
  forces.apical_tension.magnitude=0_forces.lateral_stress.magnitude=6000:
    forces.apical_tension.magnitude: '0'
    forces.lateral_stress.magnitude: '6000'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 62.2948
    g: 135.708
    h_over_g: 0.459035
    yolk_pressure: 5.14578
    furrow_closed: 0.0
    apical_tension: 0.0
    basal_tension: 0.0
    lateral_stress: 6000.0
