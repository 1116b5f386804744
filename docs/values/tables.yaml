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
  force_profiles_2d:
    file: configs/studies/force_profiles_2d.yaml
    make: 2d
    keys: [forces.apical_tension.profile, forces.apical_tension.half_width, forces.apical_tension.width, forces.apical_tension.magnitude]
    test: [forces.apical_tension.magnitude=15000, forces.apical_tension.profile=gaussian_forces.apical_tension.width=20_forces.apical_tension.magnitud]
  force_profiles_3d:
    file: configs/studies/force_profiles_3d.yaml
    make: 3d
    jobs: 2
    keys: [forces.apical_tension.profile, forces.apical_tension.half_width, forces.apical_tension.width, forces.apical_tension.magnitude]
  force_profiles_2d_ramp:
    file: configs/studies/force_profiles_2d_ramp.yaml
    make: 2d
    keys: [forces.apical_tension.profile, forces.apical_tension.half_width, forces.apical_tension.width, forces.apical_tension.magnitude]
    test: [forces.apical_tension.profile=gaussian_forces.apical_tension.width=20_forces.apical_tension.magnitud]
  force_basal_relaxation_2d:
    file: configs/studies/force_basal_relaxation_2d.yaml
    make: 2d
    keys: [material.basal_tension, forces.basal_tension.magnitude, active.rate_el]
    test: [material.basal_tension=10000_forces.basal_tension.magnitude=-5000,
           active.rate_el=0.285_activation.elongation.profile=table_activation.elongation.table=-0-0-1-0]
  force_basal_relaxation_3d:
    file: configs/studies/force_basal_relaxation_3d.yaml
    make: 3d
    jobs: 2
    keys: [material.basal_tension, forces.basal_tension.magnitude, active.rate_el]
  force_lateral_map_2d:
    file: configs/studies/force_lateral_map_2d.yaml
    make: 2d
    keys: [forces.apical_tension.magnitude, forces.lateral_stress.magnitude]
    test: [forces.apical_tension.magnitude=30000_forces.lateral_stress.magnitude=1500]
  force_closure_map_2d:
    file: configs/studies/force_closure_map_2d.yaml
    make: 2d
    keys: [forces.apical_tension.magnitude, forces.lateral_stress.magnitude]
    test: [forces.apical_tension.magnitude=51962_forces.lateral_stress.magnitude=3000]
  force_profiles_2d_resolution:
    file: configs/studies/force_profiles_2d_resolution.yaml
    make: 2d
    keys: [forces.apical_tension.width, mesh.size_circumferential]
    test: [forces.apical_tension.width=20_forces.apical_tension.magnitude=301302_mesh.size_circumferential=1.5]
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
  force_closure_map_3d:
    file: configs/studies/force_closure_map_3d.yaml
    make: 3d
    keys: [forces.apical_tension.magnitude, forces.lateral_stress.magnitude]
  constraints:
    file: configs/studies/constraints.yaml
    make: 3d
    jobs: 2
    keys: []

# The columns of summary.csv kept for each case, and the test's tolerances (absolute) for those it
# compares: the closure is located to load.closure_tolerance (0.01 in tau), so is a fold's step.
columns: [tau, closure_tau, h, g, h_over_g, yolk_pressure, furrow_closed, apical_tension, basal_tension, lateral_stress]
tolerances:
  tau: 0.01
  closure_tau: 0.01
  apical_tension: 500
  basal_tension: 500
  lateral_stress: 50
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
  basal_tension: basal tension reached (Pa um)
  lateral_stress: lateral stress reached (Pa)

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
  force_profiles_2d:
    doc: docs/results.md
    make: "`make results`"
    columns:
      - {head: profile, value: label}
      - {head: midline tension T0 (Pa um), column: forces.apical_tension.magnitude}
      - {head: status, column: status}
      - {head: tau reached, column: tau, format: .3f}
      - {head: midline tension reached (Pa um), column: apical_tension, format: .0f}
      - {head: h (um), column: h, format: .1f}
      - {head: g (um), column: g, format: .1f}
      - {head: h/g, column: h_over_g, format: .3f}
      - {head: closure tau, column: closure_tau, format: .3f}
    rows:
      - {label: "uniform", study: force_profiles_2d, case: forces.apical_tension.magnitude=15000}
      - {label: "sigmoid, half width 45 um", study: force_profiles_2d, case: forces.apical_tension.profile=sigmoid_forces.apical_tension.half_width=45_forces.apical_tension.stee}
      - {label: "sigmoid, half width 30 um", study: force_profiles_2d, case: forces.apical_tension.profile=sigmoid_forces.apical_tension.half_width=30_forces.apical_tension.stee}
      - {label: "gaussian, width 45 um", study: force_profiles_2d, case: forces.apical_tension.profile=gaussian_forces.apical_tension.width=45_forces.apical_tension.magnitud}
      - {label: "gaussian, width 30 um", study: force_profiles_2d, case: forces.apical_tension.profile=gaussian_forces.apical_tension.width=30_forces.apical_tension.magnitud}
      - {label: "gaussian, width 20 um", study: force_profiles_2d, case: forces.apical_tension.profile=gaussian_forces.apical_tension.width=20_forces.apical_tension.magnitud}
  force_profiles_3d:
    doc: docs/results.md
    make: "`make results-3d`"
    columns:
      - {head: profile, value: label}
      - {head: midline tension T0 (Pa um), column: forces.apical_tension.magnitude}
      - {head: status, column: status}
      - {head: tau reached, column: tau, format: .3f}
      - {head: midline tension reached (Pa um), column: apical_tension, format: .0f}
      - {head: h (um), column: h, format: .1f}
      - {head: g (um), column: g, format: .1f}
      - {head: h/g, column: h_over_g, format: .3f}
      - {head: closure tau, column: closure_tau, format: .3f}
    rows:
      - {label: "uniform", study: force_profiles_3d, case: forces.apical_tension.magnitude=15000}
      - {label: "sigmoid, half width 45 um", study: force_profiles_3d, case: forces.apical_tension.profile=sigmoid_forces.apical_tension.half_width=45_forces.apical_tension.stee}
      - {label: "sigmoid, half width 30 um", study: force_profiles_3d, case: forces.apical_tension.profile=sigmoid_forces.apical_tension.half_width=30_forces.apical_tension.stee}
      - {label: "gaussian, width 45 um", study: force_profiles_3d, case: forces.apical_tension.profile=gaussian_forces.apical_tension.width=45_forces.apical_tension.magnitud}
      - {label: "gaussian, width 30 um", study: force_profiles_3d, case: forces.apical_tension.profile=gaussian_forces.apical_tension.width=30_forces.apical_tension.magnitud}
      - {label: "gaussian, width 20 um", study: force_profiles_3d, case: forces.apical_tension.profile=gaussian_forces.apical_tension.width=20_forces.apical_tension.magnitud}
  force_profiles_2d_ramp:
    doc: docs/results.md
    make: "`make results`"
    columns:
      - {head: profile, value: label}
      - {head: midline tension T0 (Pa um), column: forces.apical_tension.magnitude}
      - {head: status, column: status}
      - {head: tau reached, column: tau, format: .3f}
      - {head: midline tension reached (Pa um), column: apical_tension, format: .0f}
      - {head: h (um), column: h, format: .1f}
      - {head: g (um), column: g, format: .1f}
      - {head: h/g, column: h_over_g, format: .3f}
      - {head: closure tau, column: closure_tau, format: .3f}
    rows:
      - {label: "uniform", study: force_profiles_2d_ramp, case: forces.apical_tension.magnitude=120000}
      - {label: "sigmoid, half width 45 um", study: force_profiles_2d_ramp, case: forces.apical_tension.profile=sigmoid_forces.apical_tension.half_width=45_forces.apical_tension.stee}
      - {label: "sigmoid, half width 30 um", study: force_profiles_2d_ramp, case: forces.apical_tension.profile=sigmoid_forces.apical_tension.half_width=30_forces.apical_tension.stee}
      - {label: "gaussian, width 45 um", study: force_profiles_2d_ramp, case: forces.apical_tension.profile=gaussian_forces.apical_tension.width=45_forces.apical_tension.magnitud}
      - {label: "gaussian, width 30 um", study: force_profiles_2d_ramp, case: forces.apical_tension.profile=gaussian_forces.apical_tension.width=30_forces.apical_tension.magnitud}
      - {label: "gaussian, width 20 um", study: force_profiles_2d_ramp, case: forces.apical_tension.profile=gaussian_forces.apical_tension.width=20_forces.apical_tension.magnitud}
  force_basal_relaxation_2d:
    doc: docs/results.md
    make: "`make results`"
    columns:
      - {head: case, value: label}
      - {head: status, column: status}
      - {head: tau reached, column: tau, format: .3f}
      - {head: mesoderm's basal tension reached (Pa um), column: basal_tension, format: .0f}
      - {head: h (um), column: h, format: .1f}
      - {head: g (um), column: g, format: .1f}
      - {head: h/g, column: h_over_g, format: .3f}
      - {head: closure tau, column: closure_tau, format: .3f}
    rows:
      - {label: "passive ectoderm, no cortex (force_2d)", study: force_basal_relaxation_2d, case: base}
      - {label: "cortex 960", study: force_basal_relaxation_2d, case: material.basal_tension=960}
      - {label: "cortex 960, mesoderm relaxed by 960", study: force_basal_relaxation_2d, case: material.basal_tension=960_forces.basal_tension.magnitude=-960}
      - {label: "cortex 10000", study: force_basal_relaxation_2d, case: material.basal_tension=10000}
      - {label: "cortex 10000, mesoderm relaxed by 5000", study: force_basal_relaxation_2d, case: material.basal_tension=10000_forces.basal_tension.magnitude=-5000}
      - {label: "cortex 10000, mesoderm relaxed by 10000", study: force_basal_relaxation_2d, case: material.basal_tension=10000_forces.basal_tension.magnitude=-10000}
      - {label: "the paper's ectodermal shortening (rate_el 0.285), no elongation", study: force_basal_relaxation_2d, case: active.rate_el=0.285_activation.elongation.profile=table_activation.elongation.table=-0-0-1-0}
      - {label: "the same, with cortex 10000 relaxed by 10000", study: force_basal_relaxation_2d, case: active.rate_el=0.285_activation.elongation.profile=table_activation.elongation.table=-0-0-1-0-_mater}
      - {label: "the paper's shortening and elongation (rate_el 0.285)", study: force_basal_relaxation_2d, case: active.rate_el=0.285}
  force_basal_relaxation_3d:
    doc: docs/results.md
    make: "`make results-3d`"
    columns:
      - {head: case, value: label}
      - {head: status, column: status}
      - {head: tau reached, column: tau, format: .3f}
      - {head: mesoderm's basal tension reached (Pa um), column: basal_tension, format: .0f}
      - {head: h (um), column: h, format: .1f}
      - {head: g (um), column: g, format: .1f}
      - {head: h/g, column: h_over_g, format: .3f}
      - {head: closure tau, column: closure_tau, format: .3f}
    rows:
      - {label: "passive ectoderm, no cortex (force_3d)", study: force_basal_relaxation_3d, case: base}
      - {label: "cortex 960", study: force_basal_relaxation_3d, case: material.basal_tension=960}
      - {label: "cortex 960, mesoderm relaxed by 960", study: force_basal_relaxation_3d, case: material.basal_tension=960_forces.basal_tension.magnitude=-960}
      - {label: "cortex 10000", study: force_basal_relaxation_3d, case: material.basal_tension=10000}
      - {label: "cortex 10000, mesoderm relaxed by 5000", study: force_basal_relaxation_3d, case: material.basal_tension=10000_forces.basal_tension.magnitude=-5000}
      - {label: "cortex 10000, mesoderm relaxed by 10000", study: force_basal_relaxation_3d, case: material.basal_tension=10000_forces.basal_tension.magnitude=-10000}
      - {label: "the paper's ectodermal shortening (rate_el 0.285), no elongation", study: force_basal_relaxation_3d, case: active.rate_el=0.285_activation.elongation.profile=table_activation.elongation.table=-0-0-1-0}
      - {label: "the same, with cortex 10000 relaxed by 10000", study: force_basal_relaxation_3d, case: active.rate_el=0.285_activation.elongation.profile=table_activation.elongation.table=-0-0-1-0-_mater}
      - {label: "the paper's shortening and elongation (rate_el 0.285)", study: force_basal_relaxation_3d, case: active.rate_el=0.285}
  force_lateral_map_2d:
    doc: docs/results.md
    make: "`make results`"
    columns:
      - {head: "apical tension T (Pa um), lateral stress s (Pa)", value: label}
      - {head: status, column: status}
      - {head: tau reached, column: tau, format: .3f}
      - {head: tension reached (Pa um), column: apical_tension, format: .0f}
      - {head: lateral stress reached (Pa), column: lateral_stress, format: .0f}
      - {head: h (um), column: h, format: .1f}
      - {head: g (um), column: g, format: .1f}
      - {head: h/g, column: h_over_g, format: .3f}
      - {head: closure tau, column: closure_tau, format: .3f}
    rows:
      - {label: "15000, 0", study: force_lateral_map_2d, case: forces.apical_tension.magnitude=15000_forces.lateral_stress.magnitude=0}
      - {label: "15000, 1500", study: force_lateral_map_2d, case: forces.apical_tension.magnitude=15000_forces.lateral_stress.magnitude=1500}
      - {label: "15000, 3000", study: force_lateral_map_2d, case: forces.apical_tension.magnitude=15000_forces.lateral_stress.magnitude=3000}
      - {label: "30000, 0", study: force_lateral_map_2d, case: forces.apical_tension.magnitude=30000_forces.lateral_stress.magnitude=0}
      - {label: "30000, 1500", study: force_lateral_map_2d, case: forces.apical_tension.magnitude=30000_forces.lateral_stress.magnitude=1500}
      - {label: "30000, 3000", study: force_lateral_map_2d, case: forces.apical_tension.magnitude=30000_forces.lateral_stress.magnitude=3000}
      - {label: "45000, 0", study: force_lateral_map_2d, case: forces.apical_tension.magnitude=45000_forces.lateral_stress.magnitude=0}
      - {label: "45000, 1500", study: force_lateral_map_2d, case: forces.apical_tension.magnitude=45000_forces.lateral_stress.magnitude=1500}
      - {label: "45000, 3000", study: force_lateral_map_2d, case: forces.apical_tension.magnitude=45000_forces.lateral_stress.magnitude=3000}
  force_closure_map_2d:
    doc: docs/results.md
    make: "`make results`"
    columns:
      - {head: "ray: T (Pa um), s (Pa) at tau 1", value: label}
      - {head: status, column: status}
      - {head: tau reached, column: tau, format: .3f}
      - {head: tension reached (Pa um), column: apical_tension, format: .0f}
      - {head: lateral stress reached (Pa), column: lateral_stress, format: .0f}
      - {head: h (um), column: h, format: .1f}
      - {head: g (um), column: g, format: .1f}
      - {head: h/g, column: h_over_g, format: .3f}
      - {head: closure tau, column: closure_tau, format: .3f}
    rows:
      - {label: "60000, 0", study: force_closure_map_2d, case: forces.apical_tension.magnitude=60000_forces.lateral_stress.magnitude=0}
      - {label: "59088, 1042", study: force_closure_map_2d, case: forces.apical_tension.magnitude=59088_forces.lateral_stress.magnitude=1042}
      - {label: "56382, 2052", study: force_closure_map_2d, case: forces.apical_tension.magnitude=56382_forces.lateral_stress.magnitude=2052}
      - {label: "51962, 3000", study: force_closure_map_2d, case: forces.apical_tension.magnitude=51962_forces.lateral_stress.magnitude=3000}
      - {label: "45963, 3857", study: force_closure_map_2d, case: forces.apical_tension.magnitude=45963_forces.lateral_stress.magnitude=3857}
      - {label: "38567, 4596", study: force_closure_map_2d, case: forces.apical_tension.magnitude=38567_forces.lateral_stress.magnitude=4596}
      - {label: "30000, 5196", study: force_closure_map_2d, case: forces.apical_tension.magnitude=30000_forces.lateral_stress.magnitude=5196}
      - {label: "15529, 5796", study: force_closure_map_2d, case: forces.apical_tension.magnitude=15529_forces.lateral_stress.magnitude=5796}
      - {label: "0, 6000", study: force_closure_map_2d, case: forces.apical_tension.magnitude=0_forces.lateral_stress.magnitude=6000}
  force_closure_map_3d:
    doc: docs/results.md
    make: "`make results-3d`"
    columns:
      - {head: "ray: T (Pa um), s (Pa) at tau 1", value: label}
      - {head: status, column: status}
      - {head: tau reached, column: tau, format: .3f}
      - {head: tension reached (Pa um), column: apical_tension, format: .0f}
      - {head: lateral stress reached (Pa), column: lateral_stress, format: .0f}
      - {head: h (um), column: h, format: .1f}
      - {head: g (um), column: g, format: .1f}
      - {head: h/g, column: h_over_g, format: .3f}
      - {head: closure tau, column: closure_tau, format: .3f}
    rows:
      - {label: "40000, 0", study: force_closure_map_3d, case: forces.apical_tension.magnitude=40000_forces.lateral_stress.magnitude=0}
      - {label: "34641, 3000", study: force_closure_map_3d, case: forces.apical_tension.magnitude=34641_forces.lateral_stress.magnitude=3000}
      - {label: "25712, 4596", study: force_closure_map_3d, case: forces.apical_tension.magnitude=25712_forces.lateral_stress.magnitude=4596}
      - {label: "13681, 5638", study: force_closure_map_3d, case: forces.apical_tension.magnitude=13681_forces.lateral_stress.magnitude=5638}
      - {label: "0, 6000", study: force_closure_map_3d, case: forces.apical_tension.magnitude=0_forces.lateral_stress.magnitude=6000}
  force_profiles_2d_resolution:
    doc: docs/results.md
    make: "`make results`"
    columns:
      - {head: "profile, edge length round the mesoderm", value: label}
      - {head: status, column: status}
      - {head: tau reached, column: tau, format: .4f}
      - {head: h (um), column: h, format: .2f}
      - {head: g (um), column: g, format: .2f}
      - {head: h/g, column: h_over_g, format: .3f}
    rows:
      - {label: "gaussian 30 um, 1.5 um", study: force_profiles_2d_resolution, case: forces.apical_tension.width=30_forces.apical_tension.magnitude=208067_mesh.size_circumferential=1.5}
      - {label: "gaussian 30 um, 0.75 um", study: force_profiles_2d_resolution, case: forces.apical_tension.width=30_forces.apical_tension.magnitude=208067_mesh.size_circumferential=0.75}
      - {label: "gaussian 30 um, 0.375 um", study: force_profiles_2d_resolution, case: forces.apical_tension.width=30_forces.apical_tension.magnitude=208067_mesh.size_circumferential=0.37}
      - {label: "gaussian 20 um, 1.5 um", study: force_profiles_2d_resolution, case: forces.apical_tension.width=20_forces.apical_tension.magnitude=301302_mesh.size_circumferential=1.5}
      - {label: "gaussian 20 um, 0.75 um", study: force_profiles_2d_resolution, case: forces.apical_tension.width=20_forces.apical_tension.magnitude=301302_mesh.size_circumferential=0.75}
      - {label: "gaussian 20 um, 0.375 um", study: force_profiles_2d_resolution, case: forces.apical_tension.width=20_forces.apical_tension.magnitude=301302_mesh.size_circumferential=0.37}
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
  force_profiles_2d.png: {make: 2d, studies: [force_profiles_2d], file: sections.png}
  force_profiles_2d_ramp.png: {make: 2d, studies: [force_profiles_2d_ramp], file: sections.png}
  force_basal_relaxation_2d.png: {make: 2d, studies: [force_basal_relaxation_2d], file: sections.png}
  force_lateral_map_2d.png: {make: 2d, studies: [force_lateral_map_2d], file: sections.png}
  force_closure_map_2d.png: {make: 2d, studies: [force_closure_map_2d], file: closure_map.png}
  force_closure_map_3d.png: {make: 3d, studies: [force_closure_map_3d], file: closure_map.png}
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
