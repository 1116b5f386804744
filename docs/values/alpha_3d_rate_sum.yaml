# Written by scripts/docs_values.py from a full run of configs/studies/alpha_3d_rate_sum.yaml (2026-12-23 21:31 UTC, 171 s with --jobs 2); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/alpha_3d_rate_sum.yaml
run: 2026-12-23 21:31 UTC, 171 s with --jobs 2
counts:
  stopped: 2
  completed: 12
cases:
  active.alpha=0:
    active.alpha: '0'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.74375
    closure_tau: null
    h: 46.6638
    g: 110.285
    h_over_g: 0.423118
    yolk_pressure: -4.11428
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=1:
    active.alpha: '1'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 63.7802
    g: 55.2821
    h_over_g: 1.15372
    yolk_pressure: 35.1294
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=2:
    active.alpha: '2'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 49.6546
    g: 76.0965
    h_over_g: 0.652521
    yolk_pressure: 28.2426
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=3:
    active.alpha: '3'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 43.8894
    g: 86.9263
    h_over_g: 0.504903
    yolk_pressure: 48.8439
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=4:
    active.alpha: '4'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 40.1259
    g: 82.5824
    h_over_g: 0.485889
    yolk_pressure: 64.7516
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=5:
    active.alpha: '5'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 37.4807
    g: 78.7309
    h_over_g: 0.47606
    yolk_pressure: 76.718
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=6:
    active.alpha: '6'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 35.5681
    g: 77.5609
    h_over_g: 0.458583
    yolk_pressure: 86.0819
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=7:
    active.alpha: '7'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 34.1491
    g: 77.3469
    h_over_g: 0.441506
    yolk_pressure: 93.6237
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=8:
    active.alpha: '8'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 33.0775
    g: 77.4989
    h_over_g: 0.426813
    yolk_pressure: 99.8885
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=9:
    active.alpha: '9'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 32.4045
    g: 78.2592
    h_over_g: 0.414066
    yolk_pressure: 105.522
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=10:
    active.alpha: '10'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 31.9469
    g: 79.264
    h_over_g: 0.403044
    yolk_pressure: 110.382
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=11:
    active.alpha: '11'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 31.558
    g: 80.1048
    h_over_g: 0.393959
    yolk_pressure: 114.491
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=12:
    active.alpha: '12'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 31.2243
    g: 80.8191
    h_over_g: 0.386348
    yolk_pressure: 118.006
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=inf:
    active.alpha: inf
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 1.8875
    closure_tau: null
    h: 26.9145
    g: 90.7879
    h_over_g: 0.296455
    yolk_pressure: 161.902
    furrow_closed: 0.0
    apical_tension: 0.0
