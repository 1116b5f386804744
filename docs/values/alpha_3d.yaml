# Written by scripts/docs_values.py from a full run of configs/studies/alpha_3d.yaml (2026-12-23 21:31 UTC, 203 s with --jobs 2); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/alpha_3d.yaml
run: 2026-12-23 21:31 UTC, 203 s with --jobs 2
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
    h: 10.2697
    g: 145.645
    h_over_g: 0.0705117
    yolk_pressure: -68.1521
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=1:
    active.alpha: '1'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 1.6875
    closure_tau: 1.21875
    h: 80.2853
    g: 29.9901
    h_over_g: 2.67706
    yolk_pressure: 24.8343
    furrow_closed: 1.0
    apical_tension: 0.0
  active.alpha=2:
    active.alpha: '2'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 1.7375
    closure_tau: 1.71875
    h: 53.9909
    g: 81.4498
    h_over_g: 0.662874
    yolk_pressure: 27.4043
    furrow_closed: 1.0
    apical_tension: 0.0
  active.alpha=3:
    active.alpha: '3'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 1.87461
    closure_tau: 1.81875
    h: 44.575
    g: 81.3254
    h_over_g: 0.548107
    yolk_pressure: 46.948
    furrow_closed: 1.0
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
    h: 36.2065
    g: 79.6054
    h_over_g: 0.454825
    yolk_pressure: 75.6727
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=6:
    active.alpha: '6'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 33.7337
    g: 81.6907
    h_over_g: 0.412944
    yolk_pressure: 84.547
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=7:
    active.alpha: '7'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 32.598
    g: 86.1094
    h_over_g: 0.378565
    yolk_pressure: 92.3187
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=8:
    active.alpha: '8'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 31.6392
    g: 89.5515
    h_over_g: 0.353307
    yolk_pressure: 97.9272
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=9:
    active.alpha: '9'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 30.8268
    g: 92.3084
    h_over_g: 0.333954
    yolk_pressure: 102.075
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=10:
    active.alpha: '10'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 30.1302
    g: 94.566
    h_over_g: 0.318616
    yolk_pressure: 105.222
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=11:
    active.alpha: '11'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 29.5248
    g: 96.4481
    h_over_g: 0.306121
    yolk_pressure: 107.667
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=12:
    active.alpha: '12'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 28.9915
    g: 98.0401
    h_over_g: 0.295711
    yolk_pressure: 109.606
    furrow_closed: 0.0
    apical_tension: 0.0
  active.alpha=inf:
    active.alpha: inf
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 20.0424
    g: 111.695
    h_over_g: 0.179438
    yolk_pressure: 117.973
    furrow_closed: 0.0
    apical_tension: 0.0
