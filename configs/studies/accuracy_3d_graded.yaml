# The graded mesh (mesh.size_dorsal) on the 3D reference scene (alpha4.yaml), against the
# uniform mesh of the same fine size: the fine size round the body over the furrow
# (mesh.size_circumferential) times the size it grows to dorsally (null: uniform), with the
# default preset's free savings (size_axial 16, 5 load steps, the penalty membrane) and the
# paper's wedge. Measured against the converged reference of accuracy_3d_circumferential
# (docs/accuracy.md, section 6). About 10 minutes with --jobs 2.
#   .venv/bin/python bench/accuracy.py --only 3d_graded
base: ../alpha4.yaml
set: [preset=paper, mesh.size_axial=16, load.steps=5, vitelline.method=penalty]
sweep:
  - product:
      mesh.size_circumferential: [6, 4, 3, 2.25]
      mesh.size_dorsal: [null, 8, 12, 16]
  # how far the fine zone must reach beyond the mesoderm (mesh.fine_margin, 40 um by default)
  - cases:
      - {mesh.size_circumferential: 4, mesh.size_dorsal: 16, mesh.fine_margin: 0}
      - {mesh.size_circumferential: 4, mesh.size_dorsal: 16, mesh.fine_margin: 80}
  # the axial size on a graded mesh (the default preset's candidates)
  - cases:
      - {mesh.size_circumferential: 4, mesh.size_dorsal: 8, mesh.size_axial: 24}
      - {mesh.size_circumferential: 3, mesh.size_dorsal: 8, mesh.size_axial: 24}
      - {mesh.size_circumferential: 2.25, mesh.size_dorsal: 8, mesh.size_axial: 24}
  # graded candidates for the fast preset (5 steps, the penalty membrane) and for the accurate
  # one (the exact contact and 19 steps it keeps)
  - cases:
      - {mesh.size_circumferential: 4, mesh.size_dorsal: 16, mesh.size_axial: 24}
      - {mesh.size_circumferential: 4, mesh.size_dorsal: 12, mesh.size_axial: 24}
      - {mesh.size_circumferential: 6, mesh.size_dorsal: 12, mesh.size_axial: 24}
      - {mesh.size_circumferential: 1.5, mesh.size_dorsal: 6, mesh.size_axial: 12, load.steps: 19, vitelline.method: nullspace}
      - {mesh.size_circumferential: 1.5, mesh.size_dorsal: 4, mesh.size_axial: 12, load.steps: 19, vitelline.method: nullspace}
