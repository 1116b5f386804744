# Whether the midline fold that stops the graded apical tensions of force_profiles_2d_ramp.yaml is
# the mesh's: its gaussian cases of width 20 and 30 um (the magnitudes of four times the uniform
# 30000 Pa um's total force, ramped over tau 0 to 1 in 20 steps) on the default preset's ring
# with the edge length round the mesoderm halved and doubled (mesh.size_circumferential 1.5,
# 0.75 as shipped, 0.375 as the accurate preset). The tau reached is where each folds.
base: ../force_2d.yaml
set: [load.stop_at_closure=true, load.steps=20, forces.apical_tension.profile=gaussian]
sweep:
  cases:
    - {forces.apical_tension.width: 30, forces.apical_tension.magnitude: 208067, mesh.size_circumferential: 1.5}
    - {forces.apical_tension.width: 30, forces.apical_tension.magnitude: 208067, mesh.size_circumferential: 0.75}
    - {forces.apical_tension.width: 30, forces.apical_tension.magnitude: 208067, mesh.size_circumferential: 0.375}
    - {forces.apical_tension.width: 20, forces.apical_tension.magnitude: 301302, mesh.size_circumferential: 1.5}
    - {forces.apical_tension.width: 20, forces.apical_tension.magnitude: 301302, mesh.size_circumferential: 0.75}
    - {forces.apical_tension.width: 20, forces.apical_tension.magnitude: 301302, mesh.size_circumferential: 0.375}
