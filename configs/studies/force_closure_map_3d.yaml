# The closure map in the plane of apical tension and lateral stress in 3D (issue 24, part 3): the
# force-driven 3D reference force_3d.yaml (the quarter body at the default preset) with a uniform
# apical tension T and lateral stress s in the mesoderm, both ramped from 0 at tau 0 to their
# magnitudes at tau 1 in 20 steps; five rays from pure tension (40000 Pa um) to pure lateral
# stress (6000 Pa) on the quarter ellipse of those half-axes, stopping at closure or the model's
# limit. About 15 min in one process on the shared 2 cores. docs/results.md section 12.3.
base: ../force_3d.yaml
set: [load.stop_at_closure=true, load.steps=20, "output.xdmf=false"]
sweep:
  cases:
    - {forces.apical_tension.magnitude: 40000, forces.lateral_stress.magnitude: 0}
    - {forces.apical_tension.magnitude: 34641, forces.lateral_stress.magnitude: 3000}
    - {forces.apical_tension.magnitude: 25712, forces.lateral_stress.magnitude: 4596}
    - {forces.apical_tension.magnitude: 13681, forces.lateral_stress.magnitude: 5638}
    - {forces.apical_tension.magnitude: 0, forces.lateral_stress.magnitude: 6000}
