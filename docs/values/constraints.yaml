# Written by scripts/docs_values.py from a full run of configs/studies/constraints.yaml (2026-12-23 21:31 UTC, 69 s with --jobs 2); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/constraints.yaml
run: 2026-12-23 21:31 UTC, 69 s with --jobs 2
counts:
  completed: 6
cases:
  base:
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
  vitelline.enabled=false:
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 31.7472
    g: 100.634
    h_over_g: 0.315471
    yolk_pressure: 11.3815
    furrow_closed: 0.0
    apical_tension: 0.0
  yolk.enabled=false:
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 71.0509
    g: 137.609
    h_over_g: 0.516326
    yolk_pressure: null
    furrow_closed: 0.0
    apical_tension: 0.0
  active.ectoderm=false:
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 14.4551
    g: 104.687
    h_over_g: 0.13808
    yolk_pressure: 132.311
    furrow_closed: 0.0
    apical_tension: 0.0
  yolk.volume_fraction=-0.025:
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 42.8712
    g: 91.4755
    h_over_g: 0.468664
    yolk_pressure: 54.5114
    furrow_closed: 0.0
    apical_tension: 0.0
  yolk.volume_fraction=0.025:
    status: completed
    limit: null
    tau: 1.9
    closure_tau: null
    h: 36.4597
    g: 71.4031
    h_over_g: 0.510618
    yolk_pressure: 74.7553
    furrow_closed: 0.0
    apical_tension: 0.0
