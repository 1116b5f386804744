# Heer et al. 2017 in 3D (issue 24, part 3): force_profiles_2d.yaml's six apical tension
# fields (a uniform 15000 Pa um, and sigmoid and gaussian profiles round the body with the same
# total force over the mesoderm's apical arc: the magnitudes of `scripts/equal_force.py 15000`,
# the trunk's radius being the 2D ring's) on the force-driven 3D reference force_3d.yaml (the
# quarter body at the default preset, the tension ramped from 0 over tau 0 to 1 in 10 steps).
# About 12 min in one process on the shared 2 cores. docs/results.md section 12.1.
base: ../force_3d.yaml
set: [load.stop_at_closure=true, "output.xdmf=false"]
sweep:
  cases:
    - {forces.apical_tension.magnitude: 15000}
    - {forces.apical_tension.profile: sigmoid, forces.apical_tension.half_width: 45,
       forces.apical_tension.steepness: 0.15, forces.apical_tension.magnitude: 21124}
    - {forces.apical_tension.profile: sigmoid, forces.apical_tension.half_width: 30,
       forces.apical_tension.steepness: 0.15, forces.apical_tension.magnitude: 31044}
    - {forces.apical_tension.profile: gaussian, forces.apical_tension.width: 45, forces.apical_tension.magnitude: 19956}
    - {forces.apical_tension.profile: gaussian, forces.apical_tension.width: 30, forces.apical_tension.magnitude: 26008}
    - {forces.apical_tension.profile: gaussian, forces.apical_tension.width: 20, forces.apical_tension.magnitude: 37663}
