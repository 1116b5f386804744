# The three presets on the 2D cross-section (cross_section_2d.yaml), one rank a case
# (docs/accuracy.md, section 4).
#   .venv/bin/python -m vfurrow_fenicsx study configs/studies/presets_2d.yaml
base: ../cross_section_2d.yaml
sweep:
  - product:
      preset: [fast, default, accurate]
