# A mesoderm centred 20 deg off the ventral midline (towards +x) in the 3D embryo of alpha4.yaml:
# geometry.symmetry auto runs it on the full body, whose flanks close on each other by apical
# self-contact (self_contact.surfaces auto gives it a full body). On a uniform mesh of size 10 it
# closes at tau 1.2619 (the half body: 1.2619) and completes to tau 1.9 (h 74.45 um, g 0.29 um) in
# about 4 minutes on one rank; mesh.size 20 stops at its node fold (1.776) in about a minute; 7 (7
# along the body, or 16) fails near 1.88. Without mesh.size, on the default preset's mesh for a full
# 3D body (3 um over the furrow, 29,533 dofs) it closes at 1.2561 and reaches tau 1.894 in 13
# minutes (docs/model.md section 9). On this body of revolution the scene is the centred one turned
# node for node, so h, g and the closure tau are the centred full body's (where Newton takes the
# same branch: on size 20 the turned body's round-off takes the tilted one at tau 1.14,
# docs/model.md section 9).
base: alpha4.yaml
geometry:
  mesoderm_center: 20
mesh:
  size: 10
active:
  alpha: 1
  wedge: exponential
output:
  dir: results/off_midline_3d
