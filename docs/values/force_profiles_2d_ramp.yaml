# Written by scripts/docs_values.py from a full run of configs/studies/force_profiles_2d_ramp.yaml (2026-12-24 03:01 UTC); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/force_profiles_2d_ramp.yaml
run: 2026-12-24 03:01 UTC
counts:
  stopped: 3
  failed: 3
cases:
  forces.apical_tension.magnitude=120000:
    forces.apical_tension.profile: ''
    forces.apical_tension.half_width: ''
    forces.apical_tension.width: ''
    forces.apical_tension.magnitude: '120000'
    status: stopped
    limit: a crease of the basal surface (it passes through itself)
    tau: 0.35
    closure_tau: null
    h: 23.0764
    g: 90.3326
    h_over_g: 0.255461
    yolk_pressure: 177.449
    furrow_closed: 0.0
    apical_tension: 42000.0
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.profile=sigmoid_forces.apical_tension.half_width=45_forces.apical_tension.stee:
    forces.apical_tension.profile: sigmoid
    forces.apical_tension.half_width: '45'
    forces.apical_tension.width: ''
    forces.apical_tension.magnitude: '168995'
    status: failed
    limit: null
    tau: 0.3
    closure_tau: null
    h: 23.9899
    g: 85.9262
    h_over_g: 0.279192
    yolk_pressure: 169.818
    furrow_closed: 0.0
    apical_tension: 50698.5
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.profile=sigmoid_forces.apical_tension.half_width=30_forces.apical_tension.stee:
    forces.apical_tension.profile: sigmoid
    forces.apical_tension.half_width: '30'
    forces.apical_tension.width: ''
    forces.apical_tension.magnitude: '248356'
    status: failed
    limit: null
    tau: 0.180469
    closure_tau: null
    h: 18.3678
    g: 88.1738
    h_over_g: 0.208314
    yolk_pressure: 119.379
    furrow_closed: 0.0
    apical_tension: 44820.5
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.profile=gaussian_forces.apical_tension.width=45_forces.apical_tension.magnitud:
    forces.apical_tension.profile: gaussian
    forces.apical_tension.half_width: ''
    forces.apical_tension.width: '45'
    forces.apical_tension.magnitude: '159652'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.325
    closure_tau: null
    h: 24.1232
    g: 88.845
    h_over_g: 0.27152
    yolk_pressure: 173.453
    furrow_closed: 0.0
    apical_tension: 51886.9
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.profile=gaussian_forces.apical_tension.width=30_forces.apical_tension.magnitud:
    forces.apical_tension.profile: gaussian
    forces.apical_tension.half_width: ''
    forces.apical_tension.width: '30'
    forces.apical_tension.magnitude: '208067'
    status: failed
    limit: null
    tau: 0.233594
    closure_tau: null
    h: 20.9633
    g: 93.6458
    h_over_g: 0.223857
    yolk_pressure: 140.742
    furrow_closed: 0.0
    apical_tension: 48603.2
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.profile=gaussian_forces.apical_tension.width=20_forces.apical_tension.magnitud:
    forces.apical_tension.profile: gaussian
    forces.apical_tension.half_width: ''
    forces.apical_tension.width: '20'
    forces.apical_tension.magnitude: '301302'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.140625
    closure_tau: null
    h: 15.9326
    g: 90.9242
    h_over_g: 0.17523
    yolk_pressure: 98.7165
    furrow_closed: 0.0
    apical_tension: 42370.6
    basal_tension: 0.0
    lateral_stress: 0.0
