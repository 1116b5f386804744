# Through the thickness in 3D, on the exponential wedge (the paper's wedge has no continuum
# limit at its reference end point, see accuracy_2d_thickness.yaml): the reference scene
# (alpha4.yaml) at size 12 with a smooth 8 um border, Q1 with 1 to 4 layers and Q2 with one.
# About 8 minutes with --jobs 2.
#   .venv/bin/python bench/accuracy.py --only 3d_thickness
base: ../alpha4.yaml
set: ["preset=paper", "active.wedge=exponential", "geometry.border_width=8"]
sweep:
  - product:
      mesh.degree: [1]
      mesh.layers: [1, 2, 3, 4]
  - cases:
      - {mesh.degree: 2, mesh.layers: 1, mesh.size: 16}
      - {mesh.degree: 1, mesh.layers: 1, mesh.size: 16}
