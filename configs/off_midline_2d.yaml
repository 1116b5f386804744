# A mesoderm centred 20 deg off the ventral midline (towards +x) in the cross-section ring of
# cross_section_2d.yaml: geometry.symmetry auto runs it on the full ring, whose flanks close on each
# other by self-contact (auto in 2D). On this ring of revolution the scene is the centred one turned
# node for node, so h, g and the closure tau are the centred ring's (docs/model.md sections 1 and 9).
base: cross_section_2d.yaml
geometry:
  mesoderm_center: 20
output:
  dir: results/off_midline_2d
