# The mechanics of closure_map_3d_cortex.yaml (the exponential wedge, an 8 um border, a basal
# cortex of 0.03 E T) on closure_map_3d.yaml's element: one Q1 layer, 4 um round the body and
# 16 um along it, uniform, the penalty membrane, 7 steps to tau 2.5, the quarter body, at most 4
# cuts. What one layer makes of the same 3D continuum, as closure_map_2d_cortex_one_layer.yaml
# does in 2D (one Q1 layer is 10.4-10.8 % deep in h against the 3D continuum reference at tau 1.9,
# bench/README.md section 13c). A ray costs seconds to a few minutes.
base: ../alpha4.yaml
set: [preset=default, mesh.size_circumferential=4, mesh.size_axial=16, mesh.size_dorsal=null,
      vitelline.method=penalty, geometry.border_width=8, active.wedge=exponential, material.basal_tension=960,
      active.rate_norm=1, load.tau_end=2.5, load.steps=7, load.stop_at_closure=true, load.max_cuts=4,
      geometry.symmetry=quarter]
sweep:
  active.alpha: [0, 0.0874887, 0.176327, 0.267949, 0.36397, 0.466308, 0.57735, 0.63707, 0.700208, 0.767327, 0.8391, 0.916331, 1, 1.09131, 1.19175, 1.30323, 1.42815, 1.56969, 1.73205, 1.92098, 2.14451, 2.41421, 2.74748, 3.17159, 3.73205, 4.51071, 5.67128, 7.59575, 11.4301, inf]
