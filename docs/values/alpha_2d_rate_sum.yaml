# Written by scripts/docs_values.py from a full run of configs/studies/alpha_2d_rate_sum.yaml (2026-12-23 21:27 UTC, 47 s with --jobs 1); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/alpha_2d_rate_sum.yaml
run: 2026-12-23 21:27 UTC, 47 s with --jobs 1
counts:
  failed: 1
  completed: 12
  stopped: 1
cases:
  active.alpha=0:
    active.alpha: '0'
    status: failed
    limit: null
    tau: 0.736133
    closure_tau: null
    h: 22.335
    g: 122.856
    h_over_g: 0.181799
    yolk_pressure: -26.0585
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=1:
    active.alpha: '1'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: 1.84375
    h: 60.804
    g: 32.0959
    h_over_g: 1.89445
    yolk_pressure: 28.7006
    furrow_closed: 1.0
    apical_tension: 0.0
  active.alpha=2:
    active.alpha: '2'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 53.7802
    g: 74.9591
    h_over_g: 0.71746
    yolk_pressure: 47.6523
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=3:
    active.alpha: '3'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: 1.88125
    h: 44.1436
    g: 77.324
    h_over_g: 0.570892
    yolk_pressure: 61.9328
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
    closure_tau: 1.89375
    h: 36.8338
    g: 78.3206
    h_over_g: 0.470295
    yolk_pressure: 91.1349
    furrow_closed: 1.0
    apical_tension: 0.0
  active.alpha=6:
    active.alpha: '6'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: 1.89375
    h: 35.0173
    g: 77.0981
    h_over_g: 0.454192
    yolk_pressure: 101.052
    furrow_closed: 1.0
    apical_tension: 0.0
  active.alpha=7:
    active.alpha: '7'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 33.5957
    g: 76.5248
    h_over_g: 0.439017
    yolk_pressure: 108.737
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=8:
    active.alpha: '8'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 32.5246
    g: 76.2908
    h_over_g: 0.426323
    yolk_pressure: 115.163
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=9:
    active.alpha: '9'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 31.8431
    g: 77.601
    h_over_g: 0.410343
    yolk_pressure: 121.509
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=10:
    active.alpha: '10'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 31.2791
    g: 78.6224
    h_over_g: 0.397839
    yolk_pressure: 126.745
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=11:
    active.alpha: '11'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 30.8059
    g: 79.4294
    h_over_g: 0.38784
    yolk_pressure: 131.144
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=12:
    active.alpha: '12'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 30.404
    g: 80.0758
    h_over_g: 0.37969
    yolk_pressure: 134.894
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=inf:
    active.alpha: inf
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 1.79375
    closure_tau: null
    h: 23.8824
    g: 88.8785
    h_over_g: 0.268709
    yolk_pressure: 175.046
    furrow_closed: 0.0
    apical_tension: 0.0
