# Heer et al. 2017 (issue 24, part 3): a uniform against a graded apical tension in the mesoderm
# at the same total apical force. The force-driven reference force_2d.yaml (every active strain 0,
# sharp region borders, the tension ramped from 0 to its magnitude over tau 0 to 1 in 10 steps)
# with a uniform tension of 15000 Pa um (T/(E t) 0.47: every profile's limit lies beyond it,
# force_profiles_2d_ramp.yaml), then sigmoid (half width 45 and 30 um, steepness 0.15 / um) and gaussian
# (width 45, 30 and 20 um) profiles whose magnitude T0 (the tension on the midline) gives the
# same integral of tension over the mesoderm's apical length (2 x 62.83 um) as the uniform one:
# T0 = 15000 L / int_0^L f ds, printed by `scripts/equal_force.py 15000` (docs/results.md 12.1).
base: ../force_2d.yaml
set: [load.stop_at_closure=true]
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
