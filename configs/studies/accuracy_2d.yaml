# The speed/accuracy trade of issue 8, section 1, on the 2D cross-section ring
# (cross_section_2d.yaml: half ring, exact yolk area, vitelline circle, alpha 4, tau to 1.9 in
# 19 steps). Cheap enough to refine far: in-surface size to 0.375 um (Q1; Q2 to 0.75), Q2, and up to four layers
# with a smooth border. About 3 minutes with --jobs 2.
#   .venv/bin/python bench/accuracy.py --only 2d
base: ../cross_section_2d.yaml
set: [preset=paper, mesh.size=6]
sweep:
  - product:
      mesh.degree: [1, 2]
      mesh.size: [12, 6, 3, 1.5, 0.75]
  - cases:
      - {mesh.degree: 1, mesh.size: 0.5}
      - {mesh.degree: 1, mesh.size: 0.375}
  - product:
      geometry.border_width: [8]
      mesh.degree: [1, 2]
      mesh.layers: [1, 2, 4]
      mesh.size: [3, 1.5]
  - cases:
      - {mesh.quadrature_degree: 1}
      - {mesh.quadrature_degree: 4}
      - {mesh.degree: 2, mesh.quadrature_degree: 3}
  - product:
      load.steps: [10, 38]
  - product:
      yolk.method: [penalty]
      yolk.penalty: [100, 1000, 10000]
  - cases:
      - {vitelline.method: penalty}
      - {vitelline.surface: faceted}
      - {geometry.symmetry: full}
      - {yolk.enabled: false}
      - {vitelline.enabled: false}
      - {vitelline.closure: false}
