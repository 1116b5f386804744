# Written by scripts/docs_values.py from a full run of configs/studies/constriction_profile_2d.yaml (2026-12-23 21:27 UTC, 22 s with --jobs 1); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/constriction_profile_2d.yaml
run: 2026-12-23 21:27 UTC, 22 s with --jobs 1
counts:
  stopped: 5
  completed: 1
cases:
  activation.constriction.half_width=3:
    activation.constriction.half_width: '3'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 1.8625
    closure_tau: null
    h: 28.9636
    g: 105.626
    h_over_g: 0.274208
    yolk_pressure: 11.3587
    furrow_closed: 0.0
    apical_tension: 0.0
  activation.constriction.half_width=4:
    activation.constriction.half_width: '4'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 1.84844
    closure_tau: null
    h: 30.6744
    g: 102.039
    h_over_g: 0.300615
    yolk_pressure: 22.8411
    furrow_closed: 0.0
    apical_tension: 0.0
  activation.constriction.half_width=5:
    activation.constriction.half_width: '5'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 1.8375
    closure_tau: null
    h: 32.4599
    g: 98.7561
    h_over_g: 0.328688
    yolk_pressure: 34.8151
    furrow_closed: 0.0
    apical_tension: 0.0
  activation.constriction.half_width=6:
    activation.constriction.half_width: '6'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 1.825
    closure_tau: null
    h: 34.0206
    g: 95.4271
    h_over_g: 0.356509
    yolk_pressure: 45.8848
    furrow_closed: 0.0
    apical_tension: 0.0
  activation.constriction.half_width=8:
    activation.constriction.half_width: '8'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 1.84375
    closure_tau: null
    h: 36.8958
    g: 84.3954
    h_over_g: 0.437177
    yolk_pressure: 61.7296
    furrow_closed: 0.0
    apical_tension: 0.0
  activation.constriction.half_width=12:
    activation.constriction.half_width: '12'
    status: completed
    limit: null
    tau: 1.9
    closure_tau: 1.88125
    h: 39.4117
    g: 79.9572
    h_over_g: 0.492911
    yolk_pressure: 75.6722
    furrow_closed: 1.0
    apical_tension: 0.0
