# Written by scripts/docs_values.py from a full run of configs/studies/force_basal_relaxation_3d.yaml (2026-12-24 01:09 UTC); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/force_basal_relaxation_3d.yaml
run: 2026-12-24 01:09 UTC
counts:
  completed: 6
  stopped: 3
cases:
  base:
    material.basal_tension: ''
    forces.basal_tension.magnitude: ''
    active.rate_el: ''
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 15.6213
    g: 115.513
    h_over_g: 0.135234
    yolk_pressure: 99.2999
    furrow_closed: 0.0
    apical_tension: 20000.0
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
    h: 13.492
    g: 117.248
    h_over_g: 0.115072
    yolk_pressure: 110.63
    furrow_closed: 0.0
    apical_tension: 20000.0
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
    h: 14.3969
    g: 115.766
    h_over_g: 0.124363
    yolk_pressure: 113.854
    furrow_closed: 0.0
    apical_tension: 20000.0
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
    h: 2.46571
    g: 64.4498
    h_over_g: 0.0382579
    yolk_pressure: 317.436
    furrow_closed: 0.0
    apical_tension: 20000.0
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
    h: 3.31552
    g: 63.3291
    h_over_g: 0.0523538
    yolk_pressure: 301.759
    furrow_closed: 0.0
    apical_tension: 20000.0
    basal_tension: 5000.0
    lateral_stress: 0.0
  material.basal_tension=10000_forces.basal_tension.magnitude=-10000:
    material.basal_tension: '10000'
    forces.basal_tension.magnitude: '-10000'
    active.rate_el: ''
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.924219
    closure_tau: null
    h: 3.46587
    g: 66.7192
    h_over_g: 0.0519471
    yolk_pressure: 282.246
    furrow_closed: 0.0
    apical_tension: 18484.4
    basal_tension: 757.812
    lateral_stress: 0.0
  active.rate_el=0.285_activation.elongation.profile=table_activation.elongation.table=-0-0-1-0:
    material.basal_tension: ''
    forces.basal_tension.magnitude: ''
    active.rate_el: '0.285'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.975
    closure_tau: null
    h: 42.8686
    g: 89.4375
    h_over_g: 0.479313
    yolk_pressure: 55.9615
    furrow_closed: 0.0
    apical_tension: 19500.0
    basal_tension: 0.0
    lateral_stress: 0.0
  active.rate_el=0.285_activation.elongation.profile=table_activation.elongation.table=-0-0-1-0-_mater:
    material.basal_tension: '10000'
    forces.basal_tension.magnitude: '-10000'
    active.rate_el: '0.285'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.975
    closure_tau: null
    h: 10.6457
    g: 98.64
    h_over_g: 0.107925
    yolk_pressure: 178.541
    furrow_closed: 0.0
    apical_tension: 19500.0
    basal_tension: 250.0
    lateral_stress: 0.0
  active.rate_el=0.285:
    material.basal_tension: ''
    forces.basal_tension.magnitude: ''
    active.rate_el: '0.285'
    status: completed
    limit: null
    tau: 1.0
    closure_tau: null
    h: 24.9362
    g: 106.745
    h_over_g: 0.233606
    yolk_pressure: 17.3435
    furrow_closed: 0.0
    apical_tension: 20000.0
    basal_tension: 0.0
    lateral_stress: 0.0
