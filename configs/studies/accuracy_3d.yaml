# The speed/accuracy trade of issue 8, section 1, on the 3D reference scene (alpha4.yaml:
# half body, exact yolk, B-spline membrane with the null-space method, closure, tau to 1.9 in
# 19 steps). One rank per case; bench/accuracy.py runs it with --jobs 2 (two cases side by
# side) and reads the errors against the finest levels (docs/accuracy.md). The expensive
# cases come first so that they overlap the cheap ones. About 45 minutes on the 2-core VM.
#   .venv/bin/python bench/accuracy.py --only 3d
base: ../alpha4.yaml
set: [preset=paper]
sweep:
  # element degree and in-surface size: the two refinement families
  - cases:
      - {mesh.degree: 2, mesh.size: 12}
      - {mesh.degree: 1, mesh.size: 4.5}
      - {mesh.degree: 2, mesh.size: 16}
      - {mesh.degree: 1, mesh.size: 6}
      - {mesh.degree: 1, mesh.size: 8}
      - {mesh.degree: 2, mesh.size: 24}
      - {mesh.degree: 1, mesh.size: 12}
      - {mesh.degree: 1, mesh.size: 16}
      - {mesh.degree: 1, mesh.size: 24}
  # separate circumferential and axial sizes (Q1)
  - cases:
      - {mesh.size_circumferential: 4.5, mesh.size_axial: 12}
      - {mesh.size_circumferential: 6, mesh.size_axial: 12}
      - {mesh.size_circumferential: 12, mesh.size_axial: 6}
      - {mesh.size_circumferential: 6, mesh.size_axial: 16}
  # through the thickness: layers need a smooth border (8 um; the one-layer case is its control)
  - product:
      geometry.border_width: [8]
      mesh.layers: [1, 2, 3]
  - cases:
      - {geometry.border_width: 8, mesh.degree: 2, mesh.size: 24, mesh.layers: 1}
      - {geometry.border_width: 8, mesh.degree: 2, mesh.size: 24, mesh.layers: 2}
  # quadrature: reduced (1: one point per direction) and richer (4) for Q1; reduced (3) for Q2
  - cases:
      - {mesh.quadrature_degree: 1}
      - {mesh.quadrature_degree: 4}
      - {mesh.degree: 2, mesh.size: 24, mesh.quadrature_degree: 3}
  # load steps
  - product:
      load.steps: [10, 38]
  # yolk: the penalty at three factors against the exact multiplier
  - product:
      yolk.method: [penalty]
      yolk.penalty: [100, 1000, 10000]
  # membrane: penalty enforcement; faceted surface
  - cases:
      - {vitelline.method: penalty}
      - {vitelline.surface: faceted}
  # body: full and quarter against the half
  - product:
      geometry.symmetry: [full, quarter]
  # components: what each costs and changes
  - cases:
      - {yolk.enabled: false}
      - {vitelline.enabled: false}
      - {vitelline.closure: false}
