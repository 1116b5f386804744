# Does the mesh along the body resolve an axial extent? The reference scene at the default preset
# with the apical constriction over 20-80 % of the egg length (its C1 edges 20 um wide, centred at
# 100 and 400 um from the posterior pole; elongation and ectodermal pushing everywhere, so the
# quarter body still holds): uniform trunks of 16, 8 and 4 um (mesh.size_axial_edge 16: no
# grading along the body), and the default's 16 um graded to 8 um over the edges. The furrow's
# depth at sections across the posterior edge (docs/accuracy.md, section 6). About 1 minute.
#   .venv/bin/python -m vfurrow_fenicsx study configs/studies/accuracy_3d_axial_extent.yaml
base: ../alpha4.yaml
ranks: 2
set:
  - activation.constriction.axial_from=0.2
  - activation.constriction.axial_to=0.8
  - output.yolk_sections=[90, 100, 110, 120, 130, 150, 180, 250]
sweep:
  - product:
      mesh.size_axial: [16, 8, 4]
      mesh.size_axial_edge: [16]
  # graded along the body: 8 um over the edges, growing to size_axial (the default)
  - cases:
      - {mesh.size_axial: 16, mesh.size_axial_edge: 8}
