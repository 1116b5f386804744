# The documented values of docs/results.md: which study makes each table and figure, how close a
# fresh run must come, and where each table sits. Written by hand; scripts/docs_values.py reads it
# (its docstring says how), docs/values/<study>.yaml hold the values it wrote from each study's
# last full run, and tests/test_docs_values.py reruns the 2D studies' test cases against them.

# make: which target runs the study (`make results`: 2d, minutes; `make results-3d`: 3d, on request).
# test: the cases (labels: a case id without its hash) the test reruns; "all", or none for a 3D study.
# keys: the swept keys kept with each case (the tables find cases by them).
studies:
  constriction_profile_2d:
    file: configs/studies/constriction_profile_2d.yaml
    make: 2d
    keys: [activation.constriction.half_width]
    test: all
  alpha_2d:
    file: configs/studies/alpha_2d.yaml
    make: 2d
    keys: [active.alpha]
    test: [active.alpha=1, active.alpha=4, active.alpha=inf]
  alpha_2d_rate_sum:
    file: configs/studies/alpha_2d_rate_sum.yaml
    make: 2d
    keys: [active.alpha]
    test: [active.alpha=0, active.alpha=5, active.alpha=inf]
  force_closure_2d:
    file: configs/studies/force_closure_2d.yaml
    make: 2d
    keys: [active.rate_el, forces.apical_tension.magnitude]
    test: [active.rate_el=0_forces.apical_tension.magnitude=30000, active.rate_el=0_forces.apical_tension.magnitude=80000,
           active.rate_el=0.285_forces.apical_tension.magnitude=40000]
  alpha_3d:
    file: configs/studies/alpha_3d.yaml
    make: 3d
    jobs: 2
    keys: [active.alpha]
  alpha_3d_rate_sum:
    file: configs/studies/alpha_3d_rate_sum.yaml
    make: 3d
    jobs: 2
    keys: [active.alpha]
  constraints:
    file: configs/studies/constraints.yaml
    make: 3d
    jobs: 2
    keys: []

# The columns of summary.csv kept for each case, and the test's tolerances (absolute) for those it
# compares: the closure is located to load.closure_tolerance (0.01 in tau), so is a fold's step.
columns: [tau, closure_tau, h, g, h_over_g, yolk_pressure, furrow_closed, apical_tension]
tolerances:
  tau: 0.01
  closure_tau: 0.01
  apical_tension: 500
  h: 0.1
  g: 0.2
  h_over_g: 0.002
  yolk_pressure: 0.5
heads:
  tau: tau
  closure_tau: closure tau
  h: h (um)
  g: g (um)
  h_over_g: h/g
  yolk_pressure: yolk pressure (Pa)
  apical_tension: tension reached (Pa um)

tables:
  constriction_profile_2d:
    doc: docs/results.md
    make: "`make results`"
    columns:
      - {head: half width (cells), value: label}
      - {head: status, column: status}
      - {head: tau reached, column: tau, format: .3f}
      - {head: h (um), column: h, format: .1f}
      - {head: g (um), column: g, format: .1f}
      - {head: h/g, column: h_over_g, format: .3f}
      - {head: closure tau, column: closure_tau, format: .3f}
    rows:
      - {label: "3", study: constriction_profile_2d, case: activation.constriction.half_width=3}
      - {label: "4", study: constriction_profile_2d, case: activation.constriction.half_width=4}
      - {label: "5", study: constriction_profile_2d, case: activation.constriction.half_width=5}
      - {label: "6", study: constriction_profile_2d, case: activation.constriction.half_width=6}
      - {label: "8", study: constriction_profile_2d, case: activation.constriction.half_width=8}
      - {label: "12", study: constriction_profile_2d, case: activation.constriction.half_width=12}
      - {label: "uniform (no field; alpha_2d at alpha 4)", study: alpha_2d, case: active.alpha=4}
  force_closure_2d:
    doc: docs/results.md
    make: "`make results`"
    columns:
      - {head: "apical tension T (Pa um)", value: label}
      - {head: status, column: status}
      - {head: tau reached, column: tau, format: .3f}
      - {head: tension reached (Pa um), column: apical_tension, format: .0f}
      - {head: h (um), column: h, format: .1f}
      - {head: g (um), column: g, format: .1f}
      - {head: h/g, column: h_over_g, format: .3f}
      - {head: closure tau, column: closure_tau, format: .3f}
    rows:
      - {label: "10000", study: force_closure_2d, case: active.rate_el=0_forces.apical_tension.magnitude=10000}
      - {label: "20000", study: force_closure_2d, case: active.rate_el=0_forces.apical_tension.magnitude=20000}
      - {label: "30000", study: force_closure_2d, case: active.rate_el=0_forces.apical_tension.magnitude=30000}
      - {label: "40000", study: force_closure_2d, case: active.rate_el=0_forces.apical_tension.magnitude=40000}
      - {label: "60000", study: force_closure_2d, case: active.rate_el=0_forces.apical_tension.magnitude=60000}
      - {label: "80000", study: force_closure_2d, case: active.rate_el=0_forces.apical_tension.magnitude=80000}
      - {label: "120000", study: force_closure_2d, case: active.rate_el=0_forces.apical_tension.magnitude=120000}
      - {label: "160000", study: force_closure_2d, case: active.rate_el=0_forces.apical_tension.magnitude=160000}
  force_closure_2d_elongation:
    doc: docs/results.md
    make: "`make results`"
    columns:
      - {head: "apical tension T (Pa um)", value: label}
      - {head: status, column: status}
      - {head: tau reached, column: tau, format: .3f}
      - {head: tension reached (Pa um), column: apical_tension, format: .0f}
      - {head: h (um), column: h, format: .1f}
      - {head: g (um), column: g, format: .1f}
      - {head: h/g, column: h_over_g, format: .3f}
      - {head: closure tau, column: closure_tau, format: .3f}
    rows:
      - {label: "10000", study: force_closure_2d, case: active.rate_el=0.285_forces.apical_tension.magnitude=10000}
      - {label: "20000", study: force_closure_2d, case: active.rate_el=0.285_forces.apical_tension.magnitude=20000}
      - {label: "30000", study: force_closure_2d, case: active.rate_el=0.285_forces.apical_tension.magnitude=30000}
      - {label: "40000", study: force_closure_2d, case: active.rate_el=0.285_forces.apical_tension.magnitude=40000}
      - {label: "60000", study: force_closure_2d, case: active.rate_el=0.285_forces.apical_tension.magnitude=60000}
      - {label: "80000", study: force_closure_2d, case: active.rate_el=0.285_forces.apical_tension.magnitude=80000}
      - {label: "120000", study: force_closure_2d, case: active.rate_el=0.285_forces.apical_tension.magnitude=120000}
      - {label: "160000", study: force_closure_2d, case: active.rate_el=0.285_forces.apical_tension.magnitude=160000}
  alpha_window:
    doc: docs/results.md
    make: "`make results-3d` (its 2D rows: `make results`)"
    layout: series
    head: alpha
    key: active.alpha
    cases: [0, 1, 2, 3, 4, 5, 6, 8, 12, inf]
    note: "Closure tau: located by bisection to 0.01 in tau (`-`: the flanks did not meet); * the run
      stopped at the model's limit (a node fold) before tau 1.9, † it failed (Newton), the value
      at its last converged step."
    rows:
      - {label: "3D, rate_ac: closure tau", study: alpha_3d, column: closure_tau, format: .2f}
      - {label: "3D, rate_ac: h (um)", study: alpha_3d, column: h, format: .1f}
      - {label: "3D, rate_ac: g (um)", study: alpha_3d, column: g, format: .1f}
      - {label: "3D, rate_sum: closure tau", study: alpha_3d_rate_sum, column: closure_tau, format: .2f}
      - {label: "3D, rate_sum: h (um)", study: alpha_3d_rate_sum, column: h, format: .1f}
      - {label: "3D, rate_sum: g (um)", study: alpha_3d_rate_sum, column: g, format: .1f}
      - {label: "2D, rate_ac: closure tau", study: alpha_2d, column: closure_tau, format: .2f}
      - {label: "2D, rate_ac: h/g", study: alpha_2d, column: h_over_g, format: .3f}
      - {label: "2D, rate_sum: closure tau", study: alpha_2d_rate_sum, column: closure_tau, format: .2f}
      - {label: "2D, rate_sum: h/g", study: alpha_2d_rate_sum, column: h_over_g, format: .3f}
  constraints:
    doc: docs/results.md
    make: "`make results-3d`"
    columns:
      - {head: scene, value: label}
      - {head: status, column: status}
      - {head: tau reached, column: tau, format: .3f}
      - {head: h (um), column: h, format: .1f}
      - {head: g (um), column: g, format: .1f}
      - {head: h/g, column: h_over_g, format: .3f}
      - {head: yolk pressure (Pa), column: yolk_pressure, format: .1f}
      - {head: closure tau, column: closure_tau, format: .3f}
    rows:
      - {label: reference, study: constraints, case: base}
      - {label: no vitelline membrane, study: constraints, case: vitelline.enabled=false}
      - {label: no yolk, study: constraints, case: yolk.enabled=false}
      - {label: no ectodermal pushing, study: constraints, case: active.ectoderm=false}
      - {label: f = -0.025, study: constraints, case: yolk.volume_fraction=-0.025}
      - {label: f = +0.025, study: constraints, case: yolk.volume_fraction=0.025}

# docs/figures/<name>: the report of which studies (results/studies/<study>), which of its files.
figures:
  constriction_profile_2d.png: {make: 2d, studies: [constriction_profile_2d], file: sections.png}
  force_closure_2d.png: {make: 2d, studies: [force_closure_2d], file: sections.png}
  window_alpha_fixed_rate_ac.png: {make: 3d, studies: [alpha_3d, alpha_2d], file: window.png}
  window_alpha_rate_sum.png: {make: 3d, studies: [alpha_3d_rate_sum, alpha_2d_rate_sum], file: window.png}
  alpha_fixed_rate_ac.png: {make: 3d, studies: [alpha_3d, alpha_2d], file: alpha.png}
  alpha_rate_sum.png: {make: 3d, studies: [alpha_3d_rate_sum, alpha_2d_rate_sum], file: alpha.png}
  sections_alpha_rate_sum.png: {make: 3d, studies: [alpha_3d_rate_sum, alpha_2d_rate_sum], file: sections.png}
  sections_alpha_fixed_rate_ac.png: {make: 3d, studies: [alpha_3d, alpha_2d], file: sections.png}
  section_2d_3d.png: {make: 3d, studies: [alpha_3d, alpha_2d], file: section_2d_3d.png}
  sections_constraints.png: {make: 3d, studies: [constraints], file: sections.png}
  yolk_sections.png: {make: 3d, studies: [constraints], file: yolk_sections.png}
  stress_yolk_fraction.png: {make: 3d, studies: [constraints], file: stress.png}
