# Written by scripts/docs_values.py from a full run of configs/studies/alpha_2d.yaml (2026-12-23 21:27 UTC, 50 s with --jobs 1); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/alpha_2d.yaml
run: 2026-12-23 21:27 UTC, 50 s with --jobs 1
counts:
  completed: 11
  stopped: 3
cases:
  active.alpha=0_active.rate_el=0.15:
    active.alpha: '0'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 11.1373
    g: 146.78
    h_over_g: 0.0758771
    yolk_pressure: -64.1886
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=1:
    active.alpha: '1'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 1.775
    closure_tau: 1.15625
    h: 69.6058
    g: 9.75295
    h_over_g: 7.1369
    yolk_pressure: -20.4436
    furrow_closed: 1.0
    apical_tension: 0.0
  active.alpha=2:
    active.alpha: '2'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 1.7
    closure_tau: 1.66875
    h: 57.671
    g: 74.7704
    h_over_g: 0.771308
    yolk_pressure: 41.9412
    furrow_closed: 1.0
    apical_tension: 0.0
  active.alpha=3:
    active.alpha: '3'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 1.85
    closure_tau: 1.76875
    h: 44.7961
    g: 77.2735
    h_over_g: 0.579709
    yolk_pressure: 59.4898
    furrow_closed: 1.0
    apical_tension: 0.0
  active.alpha=4:
    active.alpha: '4'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: 1.88125
    h: 39.3988
    g: 77.3242
    h_over_g: 0.509528
    yolk_pressure: 77.4053
    furrow_closed: 1.0
    apical_tension: 0.0
  active.alpha=5:
    active.alpha: '5'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 35.7131
    g: 78.2079
    h_over_g: 0.456644
    yolk_pressure: 92.2707
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=6:
    active.alpha: '6'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 33.1359
    g: 80.5406
    h_over_g: 0.411419
    yolk_pressure: 102.377
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=7:
    active.alpha: '7'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 31.4904
    g: 84.4983
    h_over_g: 0.372675
    yolk_pressure: 111.019
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=8:
    active.alpha: '8'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 30.1281
    g: 86.2289
    h_over_g: 0.349397
    yolk_pressure: 116.758
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=9:
    active.alpha: '9'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 28.997
    g: 86.885
    h_over_g: 0.333739
    yolk_pressure: 120.741
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=10:
    active.alpha: '10'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 28.0482
    g: 87.3383
    h_over_g: 0.321144
    yolk_pressure: 123.605
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=11:
    active.alpha: '11'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 27.2426
    g: 87.8005
    h_over_g: 0.310278
    yolk_pressure: 125.719
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=12:
    active.alpha: '12'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 26.5503
    g: 88.2899
    h_over_g: 0.300718
    yolk_pressure: 127.311
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=inf:
    active.alpha: inf
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 17.2755
    g: 106.947
    h_over_g: 0.161533
    yolk_pressure: 133.95
    furrow_closed: 0.0
    apical_tension: 0.0
