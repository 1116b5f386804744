# The mechanics of closure_map_2d_cortex.yaml (the exponential wedge, an 8 um border, a basal
# cortex of 0.03 E T) on one Q1 layer at 1.5 um round the body, the element of closure_map_2d.yaml:
# what one layer makes of the same continuum (one Q1 layer is 10.6 % deep in h at the reference
# ray's tau 1.9, docs/accuracy.md section 4b).
base: ../cross_section_2d.yaml
set: [preset=paper, mesh.size=6, active.rate_norm=1, load.tau_end=2.5, load.steps=25, load.stop_at_closure=true,
      mesh.size_circumferential=1.5, geometry.border_width=8, active.wedge=exponential, material.basal_tension=960]
sweep:
  active.alpha: [0, 0.0874887, 0.176327, 0.267949, 0.36397, 0.466308, 0.57735, 0.63707, 0.700208, 0.767327, 0.8391, 0.916331, 1, 1.09131, 1.19175, 1.30323, 1.42815, 1.56969, 1.73205, 1.92098, 2.14451, 2.41421, 2.74748, 3.17159, 3.73205, 4.51071, 5.67128, 7.59575, 11.4301, inf]
