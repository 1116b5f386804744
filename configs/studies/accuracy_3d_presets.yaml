# Candidates for the presets (docs/accuracy.md): the knobs that bought time for nothing in
# accuracy_3d (fewer load steps, the penalty membrane, a coarse axial size) combined with
# circumferential sizes from 12 to 3 um, on the 3D reference scene (alpha4.yaml). About 25
# minutes on one rank.
#   .venv/bin/python bench/accuracy.py --only 3d_presets
base: ../alpha4.yaml
set: [preset=paper]
sweep:
  - zip:
      mesh.size_circumferential: [12, 12, 8, 8, 6, 6, 4.5, 3]
      mesh.size_axial: [24, 24, 24, 24, 24, 16, 16, 16]
      load.steps: [5, 10, 5, 10, 10, 10, 10, 10]
      vitelline.method: [penalty, penalty, penalty, penalty, penalty, penalty, penalty, penalty]
  - cases:
      - {mesh.size_circumferential: 3, mesh.size_axial: 12, load.steps: 10}
  - zip:
      mesh.size_circumferential: [4, 3.5, 3]
      mesh.size_axial: [24, 24, 24]
      load.steps: [5, 5, 5]
      vitelline.method: [penalty, penalty, penalty]
