# Does the mesh along the body resolve an axial extent? The reference scene at the default preset
# with the apical constriction over 20-80 % of the egg length (its C1 edges 20 um wide, at 100-120
# and 380-400 um from the posterior pole; elongation and ectodermal pushing everywhere, so the
# quarter body still holds), at three axial sizes. The furrow's depth at sections across the
# posterior edge says how far 16 um (the default) is from 8 and 4 um there (docs/accuracy.md,
# section 6). About 3 minutes.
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
