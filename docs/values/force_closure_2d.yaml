# Written by scripts/docs_values.py from a full run of configs/studies/force_closure_2d.yaml (2026-12-23 21:27 UTC, 49 s with --jobs 1); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/force_closure_2d.yaml
run: 2026-12-23 21:27 UTC, 49 s with --jobs 1
counts:
  completed: 8
  stopped: 8
cases:
  active.rate_el=0_forces.apical_tension.magnitude=10000:
    active.rate_el: '0'
    forces.apical_tension.magnitude: '10000'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 7.46833
    g: 117.795
    h_over_g: 0.0634009
    yolk_pressure: 56.1564
    furrow_closed: 0.0
    apical_tension: 10000.0
  active.rate_el=0_forces.apical_tension.magnitude=20000:
    active.rate_el: '0'
    forces.apical_tension.magnitude: '20000'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 13.9721
    g: 109.355
    h_over_g: 0.127768
    yolk_pressure: 102.3
    furrow_closed: 0.0
    apical_tension: 20000.0
  active.rate_el=0_forces.apical_tension.magnitude=30000:
    active.rate_el: '0'
    forces.apical_tension.magnitude: '30000'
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
  active.rate_el=0_forces.apical_tension.magnitude=40000:
    active.rate_el: '0'
    forces.apical_tension.magnitude: '40000'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 22.2905
    g: 92.2912
    h_over_g: 0.241523
    yolk_pressure: 170.494
    furrow_closed: 0.0
    apical_tension: 40000.0
  active.rate_el=0_forces.apical_tension.magnitude=60000:
    active.rate_el: '0'
    forces.apical_tension.magnitude: '60000'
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
  active.rate_el=0_forces.apical_tension.magnitude=80000:
    active.rate_el: '0'
    forces.apical_tension.magnitude: '80000'
    status: stopped
    limit: a crease of the basal surface (it passes through itself)
    tau: 0.5
    closure_tau: null
    h: 22.2905
    g: 92.2912
    h_over_g: 0.241523
    yolk_pressure: 170.494
    furrow_closed: 0.0
    apical_tension: 40000.0
  active.rate_el=0_forces.apical_tension.magnitude=120000:
    active.rate_el: '0'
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
  active.rate_el=0_forces.apical_tension.magnitude=160000:
    active.rate_el: '0'
    forces.apical_tension.magnitude: '160000'
    status: stopped
    limit: a crease of the basal surface (it passes through itself)
    tau: 0.25
    closure_tau: null
    h: 22.2905
    g: 92.2912
    h_over_g: 0.241523
    yolk_pressure: 170.494
    furrow_closed: 0.0
    apical_tension: 40000.0
  active.rate_el=0.285_forces.apical_tension.magnitude=10000:
    active.rate_el: '0.285'
    forces.apical_tension.magnitude: '10000'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 19.052
    g: 118.643
    h_over_g: 0.160582
    yolk_pressure: -11.7764
    furrow_closed: 0.0
    apical_tension: 10000.0
  active.rate_el=0.285_forces.apical_tension.magnitude=20000:
    active.rate_el: '0.285'
    forces.apical_tension.magnitude: '20000'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 23.4971
    g: 103.365
    h_over_g: 0.227322
    yolk_pressure: 25.6333
    furrow_closed: 0.0
    apical_tension: 20000.0
  active.rate_el=0.285_forces.apical_tension.magnitude=30000:
    active.rate_el: '0.285'
    forces.apical_tension.magnitude: '30000'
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
  active.rate_el=0.285_forces.apical_tension.magnitude=40000:
    active.rate_el: '0.285'
    forces.apical_tension.magnitude: '40000'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 31.8918
    g: 74.5513
    h_over_g: 0.427783
    yolk_pressure: 96.3269
    furrow_closed: 0.0
    apical_tension: 40000.0
  active.rate_el=0.285_forces.apical_tension.magnitude=60000:
    active.rate_el: '0.285'
    forces.apical_tension.magnitude: '60000'
    status: stopped
    limit: a crease of the basal surface (it passes through itself)
    tau: 0.65
    closure_tau: null
    h: 27.8285
    g: 80.7335
    h_over_g: 0.344696
    yolk_pressure: 116.535
    furrow_closed: 0.0
    apical_tension: 39000.0
  active.rate_el=0.285_forces.apical_tension.magnitude=80000:
    active.rate_el: '0.285'
    forces.apical_tension.magnitude: '80000'
    status: stopped
    limit: a crease of the basal surface (it passes through itself)
    tau: 0.5
    closure_tau: null
    h: 26.8849
    g: 81.7747
    h_over_g: 0.328768
    yolk_pressure: 131.272
    furrow_closed: 0.0
    apical_tension: 40000.0
  active.rate_el=0.285_forces.apical_tension.magnitude=120000:
    active.rate_el: '0.285'
    forces.apical_tension.magnitude: '120000'
    status: stopped
    limit: a crease of the basal surface (it passes through itself)
    tau: 0.3
    closure_tau: null
    h: 23.3829
    g: 90.3913
    h_over_g: 0.258686
    yolk_pressure: 130.982
    furrow_closed: 0.0
    apical_tension: 36000.0
  active.rate_el=0.285_forces.apical_tension.magnitude=160000:
    active.rate_el: '0.285'
    forces.apical_tension.magnitude: '160000'
    status: stopped
    limit: a crease of the basal surface (it passes through itself)
    tau: 0.25
    closure_tau: null
    h: 24.5834
    g: 86.7663
    h_over_g: 0.283329
    yolk_pressure: 149.952
    furrow_closed: 0.0
    apical_tension: 40000.0
