# The closure map of the paper's forms as written, in 3D: as closure_map_3d.yaml (the same rays,
# discretisation and checks) with the paper's linear ectodermal shortening J_el(-omega)
# (active.shortening: paper; its limit is omega_el = 1). Its 2D counterpart is
# closure_map_2d_paper.yaml; the parent-domain wedge changes the 2D map by at most 0.013 in tau
# and is left out here.
# det F is checked at every element node (load.check_node_det_F, the default): a ray whose cells'
# corners fold before its flanks meet ends "folded" on the map; the folding step is bisected like
# the closing one, so which comes first is decided to load.closure_tolerance (docs/model.md, 10).
base: ../alpha4.yaml
set: [preset=default, mesh.size_circumferential=4, mesh.size_axial=16, mesh.size_dorsal=null,
      vitelline.method=penalty, active.rate_norm=1, load.tau_end=2.5, load.steps=7, load.stop_at_closure=true, load.max_cuts=4,
      geometry.symmetry=quarter, active.shortening=paper]
sweep:
  active.alpha: [0, 0.0874887, 0.176327, 0.267949, 0.36397, 0.466308, 0.57735, 0.63707, 0.700208, 0.767327, 0.8391, 0.916331, 1, 1.09131, 1.19175, 1.30323, 1.42815, 1.56969, 1.73205, 1.92098, 2.14451, 2.41421, 2.74748, 3.17159, 3.73205, 4.51071, 5.67128, 7.59575, 11.4301, inf]
