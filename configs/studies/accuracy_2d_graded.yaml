# The graded mesh (mesh.size_dorsal) on the 2D cross-section (cross_section_2d.yaml), against
# the uniform ring of the same fine size: the fine size over the furrow times the size it grows
# to dorsally (null: uniform), with 5 load steps and the penalty membrane (the default preset's; at
# 0.375 um they fail at the first step, which is why the accurate preset keeps 19 steps and the
# exact contact). Measured against the
# converged reference of accuracy_2d (docs/accuracy.md, section 6). About 1 minute.
#   .venv/bin/python bench/accuracy.py --only 2d_graded
base: ../cross_section_2d.yaml
set: [preset=paper, mesh.size=6, load.steps=5, vitelline.method=penalty]
sweep:
  - product:
      mesh.size_circumferential: [3, 1.5, 0.75]
      mesh.size_dorsal: [null, 3, 6, 12]
  # graded candidates for the accurate preset (the exact contact and the 19 steps it keeps);
  # the fast one's are in the product above
  - cases:
      - {mesh.size_circumferential: 0.375, mesh.size_dorsal: 1.5, load.steps: 19, vitelline.method: nullspace}
      - {mesh.size_circumferential: 0.375, mesh.size_dorsal: 3, load.steps: 19, vitelline.method: nullspace}
