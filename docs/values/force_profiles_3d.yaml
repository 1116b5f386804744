# Written by scripts/docs_values.py from a full run of configs/studies/force_profiles_3d.yaml (2026-12-24 01:05 UTC); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/force_profiles_3d.yaml
run: 2026-12-24 01:05 UTC
counts:
  completed: 3
  stopped: 3
cases:
  forces.apical_tension.magnitude=15000:
    forces.apical_tension.profile: ''
    forces.apical_tension.half_width: ''
    forces.apical_tension.width: ''
    forces.apical_tension.magnitude: '15000'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 12.319
    g: 120.095
    h_over_g: 0.102577
    yolk_pressure: 81.6445
    furrow_closed: 0.0
    apical_tension: 15000.0
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.profile=sigmoid_forces.apical_tension.half_width=45_forces.apical_tension.stee:
    forces.apical_tension.profile: sigmoid
    forces.apical_tension.half_width: '45'
    forces.apical_tension.width: ''
    forces.apical_tension.magnitude: '21124'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 14.5724
    g: 108.865
    h_over_g: 0.133857
    yolk_pressure: 85.8605
    furrow_closed: 0.0
    apical_tension: 21124.0
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.profile=sigmoid_forces.apical_tension.half_width=30_forces.apical_tension.stee:
    forces.apical_tension.profile: sigmoid
    forces.apical_tension.half_width: '30'
    forces.apical_tension.width: ''
    forces.apical_tension.magnitude: '31044'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.814063
    closure_tau: null
    h: 13.5316
    g: 100.28
    h_over_g: 0.134938
    yolk_pressure: 73.3291
    furrow_closed: 0.0
    apical_tension: 25271.8
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.profile=gaussian_forces.apical_tension.width=45_forces.apical_tension.magnitud:
    forces.apical_tension.profile: gaussian
    forces.apical_tension.half_width: ''
    forces.apical_tension.width: '45'
    forces.apical_tension.magnitude: '19956'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 13.9993
    g: 115.248
    h_over_g: 0.121471
    yolk_pressure: 84.9065
    furrow_closed: 0.0
    apical_tension: 19956.0
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.profile=gaussian_forces.apical_tension.width=30_forces.apical_tension.magnitud:
    forces.apical_tension.profile: gaussian
    forces.apical_tension.half_width: ''
    forces.apical_tension.width: '30'
    forces.apical_tension.magnitude: '26008'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.957812
    closure_tau: null
    h: 14.4525
    g: 109.231
    h_over_g: 0.132312
    yolk_pressure: 82.7027
    furrow_closed: 0.0
    apical_tension: 24910.8
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.profile=gaussian_forces.apical_tension.width=20_forces.apical_tension.magnitud:
    forces.apical_tension.profile: gaussian
    forces.apical_tension.half_width: ''
    forces.apical_tension.width: '20'
    forces.apical_tension.magnitude: '37663'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.714063
    closure_tau: null
    h: 12.5915
    g: 100.012
    h_over_g: 0.1259
    yolk_pressure: 66.6773
    furrow_closed: 0.0
    apical_tension: 26893.7
    basal_tension: 0.0
    lateral_stress: 0.0
