# The 3D reference scene (alpha4.yaml) refined around the body only: the furrow varies fast in
# the ventral angle and slowly along the axis (accuracy_3d: size_circumferential 4.5 with
# size_axial 12 gives the h, g and h/g of size 4.5 everywhere to 0.1 % at 46 % of the dofs), so
# the finest reference of the one-layer Q1 element is cheapest this way. About 30 minutes.
#   .venv/bin/python bench/accuracy.py --only 3d_circumferential
base: ../alpha4.yaml
set: ["preset=paper", "mesh.size_axial=12"]
sweep:
  - product:
      mesh.size_circumferential: [2.25, 3, 4.5, 6, 8, 12]
