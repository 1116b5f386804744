# The three presets on the 3D reference scene, 2 ranks a case (docs/accuracy.md, section 4):
# what each costs here and how far its h, g and h/g are from the converged reference.
#   .venv/bin/python -m vfurrow_fenicsx study configs/studies/presets_3d.yaml
base: ../alpha4.yaml
ranks: 2
sweep:
  - product:
      preset: [fast, default, accurate]
