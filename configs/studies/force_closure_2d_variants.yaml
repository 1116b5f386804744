# What moves the crease that stops force_closure_2d.yaml (docs/results.md, section 11): its
# force-driven scene with the apical tension ramped to 120000 Pa um over tau 0 to 1 in 20 steps,
# so each case's tension reached (the observables' apical_tension at its last step) says where it
# stopped; the reference, then one change each: basal self-contact, a smooth region border, a
# basal cortex, a less compressible epithelium, a lateral stress beside the tension.
base: ../force_2d.yaml
set: [forces.apical_tension.magnitude=120000, load.steps=20, load.stop_at_closure=true]
sweep:
  cases:
    - {}
    - {self_contact.surfaces: basal}
    - {geometry.border_width: 6.5}
    - {geometry.border_width: 13}
    - {material.basal_tension: 960}
    - {material.basal_tension: 10000}
    - {material.nu: 0.45}
    - {forces.lateral_stress.magnitude: 2000}
    - {forces.lateral_stress.magnitude: 20000}
