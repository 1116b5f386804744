# A mesoderm centred 20 deg off the ventral midline (towards +x) in the 3D embryo of alpha4.yaml:
# geometry.symmetry auto runs it on the full body, whose flanks close on each other by apical
# self-contact (asked for by name in 3D: it carries the coarse body, mesh.size 20, to its node
# fold, mesh.size 7 to tau 1.877 and 10 to 1.9, and stalls on the default graded mesh at tau 1.46: docs/model.md
# section 9). On this body of revolution the scene is the
# centred one turned node for node, so h, g and the closure tau are the centred full body's.
base: alpha4.yaml
geometry:
  mesoderm_center: 20
mesh:
  size: 20
active:
  alpha: 1
  wedge: exponential
self_contact:
  surfaces: apical
output:
  dir: results/off_midline_3d
