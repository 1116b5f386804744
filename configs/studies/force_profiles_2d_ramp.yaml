# Heer et al. 2017 (issue 24, part 3), as far as each profile goes: the cases of
# force_profiles_2d.yaml ramped to four times its total apical force (a uniform 120000 Pa um,
# T/(E t) 3.75; the graded magnitudes from `scripts/equal_force.py 120000`) over tau 0 to 1 in 20
# steps, stopping at closure (load.stop_at_closure) or at the model's limit (a crease, a fold).
# The mean tension over the mesoderm's apical length reached is 120000 x the tau reached: where
# each profile closes, creases or folds, at the same total force.
base: ../force_2d.yaml
set: [load.stop_at_closure=true, load.steps=20]
sweep:
  cases:
    - {forces.apical_tension.magnitude: 120000}
    - {forces.apical_tension.profile: sigmoid, forces.apical_tension.half_width: 45,
       forces.apical_tension.steepness: 0.15, forces.apical_tension.magnitude: 168995}
    - {forces.apical_tension.profile: sigmoid, forces.apical_tension.half_width: 30,
       forces.apical_tension.steepness: 0.15, forces.apical_tension.magnitude: 248356}
    - {forces.apical_tension.profile: gaussian, forces.apical_tension.width: 45, forces.apical_tension.magnitude: 159652}
    - {forces.apical_tension.profile: gaussian, forces.apical_tension.width: 30, forces.apical_tension.magnitude: 208067}
    - {forces.apical_tension.profile: gaussian, forces.apical_tension.width: 20, forces.apical_tension.magnitude: 301302}
