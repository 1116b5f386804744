# Written by scripts/docs_values.py from a full run of configs/studies/force_basal_relaxation_2d.yaml (2026-12-23 21:48 UTC); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/force_basal_relaxation_2d.yaml
run: 2026-12-23 21:48 UTC
counts:
  completed: 7
  stopped: 2
cases:
  base:
    material.basal_tension: ''
    forces.basal_tension.magnitude: ''
    active.rate_el: ''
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
  material.basal_tension=960:
    material.basal_tension: '960'
    forces.basal_tension.magnitude: ''
    active.rate_el: ''
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 16.7706
    g: 105.741
    h_over_g: 0.158601
    yolk_pressure: 138.653
    furrow_closed: 0.0
    apical_tension: 30000.0
    basal_tension: 960.0
    lateral_stress: 0.0
  material.basal_tension=960_forces.basal_tension.magnitude=-960:
    material.basal_tension: '960'
    forces.basal_tension.magnitude: '-960'
    active.rate_el: ''
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 17.7221
    g: 104.054
    h_over_g: 0.170316
    yolk_pressure: 146.082
    furrow_closed: 0.0
    apical_tension: 30000.0
    basal_tension: 0.0
    lateral_stress: 0.0
  material.basal_tension=10000:
    material.basal_tension: '10000'
    forces.basal_tension.magnitude: ''
    active.rate_el: ''
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 9.101
    g: 128.306
    h_over_g: 0.0709319
    yolk_pressure: 235.451
    furrow_closed: 0.0
    apical_tension: 30000.0
    basal_tension: 10000.0
    lateral_stress: 0.0
  material.basal_tension=10000_forces.basal_tension.magnitude=-5000:
    material.basal_tension: '10000'
    forces.basal_tension.magnitude: '-5000'
    active.rate_el: ''
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 11.1459
    g: 121.643
    h_over_g: 0.0916283
    yolk_pressure: 243.71
    furrow_closed: 0.0
    apical_tension: 30000.0
    basal_tension: 5000.0
    lateral_stress: 0.0
  material.basal_tension=10000_forces.basal_tension.magnitude=-10000:
    material.basal_tension: '10000'
    forces.basal_tension.magnitude: '-10000'
    active.rate_el: ''
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.821875
    closure_tau: null
    h: 11.0066
    g: 122.759
    h_over_g: 0.0896608
    yolk_pressure: 238.129
    furrow_closed: 0.0
    apical_tension: 24656.2
    basal_tension: 1781.25
    lateral_stress: 0.0
  active.rate_el=0.285_activation.elongation.profile=table_activation.elongation.table=-0-0-1-0:
    material.basal_tension: ''
    forces.basal_tension.magnitude: ''
    active.rate_el: '0.285'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 47.0961
    g: 63.9372
    h_over_g: 0.736599
    yolk_pressure: 97.5296
    furrow_closed: 0.0
    apical_tension: 30000.0
    basal_tension: 0.0
    lateral_stress: 0.0
  active.rate_el=0.285_activation.elongation.profile=table_activation.elongation.table=-0-0-1-0-_mater:
    material.basal_tension: '10000'
    forces.basal_tension.magnitude: '-10000'
    active.rate_el: '0.285'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.824609
    closure_tau: null
    h: 21.7205
    g: 126.55
    h_over_g: 0.171636
    yolk_pressure: 143.486
    furrow_closed: 0.0
    apical_tension: 24738.3
    basal_tension: 1753.91
    lateral_stress: 0.0
  active.rate_el=0.285:
    material.basal_tension: ''
    forces.basal_tension.magnitude: ''
    active.rate_el: '0.285'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 27.3519
    g: 89.5897
    h_over_g: 0.305301
    yolk_pressure: 60.2079
    furrow_closed: 0.0
    apical_tension: 30000.0
    basal_tension: 0.0
    lateral_stress: 0.0
