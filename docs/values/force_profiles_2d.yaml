# Written by scripts/docs_values.py from a full run of configs/studies/force_profiles_2d.yaml (2026-12-23 21:47 UTC); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/force_profiles_2d.yaml
run: 2026-12-23 21:47 UTC
counts:
  completed: 6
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
    h: 11.0377
    g: 113.576
    h_over_g: 0.0971838
    yolk_pressure: 81.1003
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
    h: 13.4302
    g: 102.863
    h_over_g: 0.130564
    yolk_pressure: 88.3735
    furrow_closed: 0.0
    apical_tension: 21124.0
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.profile=sigmoid_forces.apical_tension.half_width=30_forces.apical_tension.stee:
    forces.apical_tension.profile: sigmoid
    forces.apical_tension.half_width: '30'
    forces.apical_tension.width: ''
    forces.apical_tension.magnitude: '31044'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 14.3787
    g: 93.3888
    h_over_g: 0.153966
    yolk_pressure: 89.3378
    furrow_closed: 0.0
    apical_tension: 31044.0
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
    h: 12.7382
    g: 108.663
    h_over_g: 0.117226
    yolk_pressure: 85.9993
    furrow_closed: 0.0
    apical_tension: 19956.0
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.profile=gaussian_forces.apical_tension.width=30_forces.apical_tension.magnitud:
    forces.apical_tension.profile: gaussian
    forces.apical_tension.half_width: ''
    forces.apical_tension.width: '30'
    forces.apical_tension.magnitude: '26008'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 13.7668
    g: 102.781
    h_over_g: 0.133943
    yolk_pressure: 87.8349
    furrow_closed: 0.0
    apical_tension: 26008.0
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.profile=gaussian_forces.apical_tension.width=20_forces.apical_tension.magnitud:
    forces.apical_tension.profile: gaussian
    forces.apical_tension.half_width: ''
    forces.apical_tension.width: '20'
    forces.apical_tension.magnitude: '37663'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 14.7005
    g: 92.234
    h_over_g: 0.159383
    yolk_pressure: 89.7858
    furrow_closed: 0.0
    apical_tension: 37663.0
    basal_tension: 0.0
    lateral_stress: 0.0
