# Polyakov et al. 2014 in 3D (issue 24, part 3): force_basal_relaxation_2d.yaml's nine cases on
# the force-driven 3D reference force_3d.yaml (the quarter body at the default preset, a uniform
# apical tension of 20000 Pa um in the mesoderm ramped over tau 0 to 1 in 10 steps): a passive
# basal cortex (960 or 10000 Pa um) and its relaxation in the mesoderm, against the paper's
# ectodermal shortening (active.rate_el 0.285) without and with the mesoderm's elongation. About
# 12 min with --jobs 2 on the shared 2 cores. docs/results.md section 12.2.
base: ../force_3d.yaml
set: [load.stop_at_closure=true, "output.xdmf=false"]
sweep:
  cases:
    - {}
    - {material.basal_tension: 960}
    - {material.basal_tension: 960, forces.basal_tension.magnitude: -960}
    - {material.basal_tension: 10000}
    - {material.basal_tension: 10000, forces.basal_tension.magnitude: -5000}
    - {material.basal_tension: 10000, forces.basal_tension.magnitude: -10000}
    - {active.rate_el: 0.285, activation.elongation.profile: table, activation.elongation.table: [[0, 0], [1, 0]]}
    - {active.rate_el: 0.285, activation.elongation.profile: table, activation.elongation.table: [[0, 0], [1, 0]],
       material.basal_tension: 10000, forces.basal_tension.magnitude: -10000}
    - {active.rate_el: 0.285}
