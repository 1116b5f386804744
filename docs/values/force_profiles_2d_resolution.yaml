# Written by scripts/docs_values.py from a full run of configs/studies/force_profiles_2d_resolution.yaml (2026-12-23 21:52 UTC); not by hand:
# run the study again (make results / make results-3d). tests/test_docs_values.py reruns the
# 2D studies' test cases and compares them with these values.
study: configs/studies/force_profiles_2d_resolution.yaml
run: 2026-12-23 21:52 UTC
counts:
  stopped: 3
  failed: 3
cases:
  forces.apical_tension.width=30_forces.apical_tension.magnitude=208067_mesh.size_circumferential=1.5:
    forces.apical_tension.width: '30'
    mesh.size_circumferential: '1.5'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.233594
    closure_tau: null
    h: 20.9569
    g: 93.6615
    h_over_g: 0.223751
    yolk_pressure: 140.726
    furrow_closed: 0.0
    apical_tension: 48603.2
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.width=30_forces.apical_tension.magnitude=208067_mesh.size_circumferential=0.75:
    forces.apical_tension.width: '30'
    mesh.size_circumferential: '0.75'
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
  forces.apical_tension.width=30_forces.apical_tension.magnitude=208067_mesh.size_circumferential=0.37:
    forces.apical_tension.width: '30'
    mesh.size_circumferential: '0.375'
    status: failed
    limit: null
    tau: 0.233594
    closure_tau: null
    h: 20.9653
    g: 93.6542
    h_over_g: 0.223859
    yolk_pressure: 140.747
    furrow_closed: 0.0
    apical_tension: 48603.2
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.width=20_forces.apical_tension.magnitude=301302_mesh.size_circumferential=1.5:
    forces.apical_tension.width: '20'
    mesh.size_circumferential: '1.5'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.140625
    closure_tau: null
    h: 15.9262
    g: 90.9382
    h_over_g: 0.175132
    yolk_pressure: 98.698
    furrow_closed: 0.0
    apical_tension: 42370.6
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.width=20_forces.apical_tension.magnitude=301302_mesh.size_circumferential=0.75:
    forces.apical_tension.width: '20'
    mesh.size_circumferential: '0.75'
    status: stopped
    limit: a node fold (det F <= 0 at an element node)
    tau: 0.141797
    closure_tau: null
    h: 16.0247
    g: 90.8128
    h_over_g: 0.176458
    yolk_pressure: 99.393
    furrow_closed: 0.0
    apical_tension: 42723.7
    basal_tension: 0.0
    lateral_stress: 0.0
  forces.apical_tension.width=20_forces.apical_tension.magnitude=301302_mesh.size_circumferential=0.37:
    forces.apical_tension.width: '20'
    mesh.size_circumferential: '0.375'
    status: failed
    limit: null
    tau: 0.141797
    closure_tau: null
    h: 16.0266
    g: 90.8118
    h_over_g: 0.176482
    yolk_pressure: 99.3963
    furrow_closed: 0.0
    apical_tension: 42723.7
    basal_tension: 0.0
    lateral_stress: 0.0
