# The closure map of the continuum with a basal cortex (issue 22, part 5): the rays of
# closure_map_2d_layers.yaml (converged through the thickness: Q2, 4 layers, 3 um round the body,
# 8 um border, the exponential wedge) with a basal surface tension of 0.03 E T
# (material.basal_tension = 960 Pa um), the least measured tension that removes the basal crease,
# where the layers then converge to 0.25 % in h at tau 1.9 (bench/thickness/README.md, remedies);
# basal self-contact on (auto: mesh.layers > 1). closure_map_2d_cortex_one_layer.yaml is the same
# mechanics on one Q1 layer: the two maps side by side say what is the element's and what the
# mechanics'.
base: ../cross_section_2d.yaml
set: [preset=paper, mesh.size=6, active.rate_norm=1, load.tau_end=2.5, load.steps=25, load.stop_at_closure=true,
      mesh.size_circumferential=3, mesh.degree=2, mesh.layers=4, geometry.border_width=8, active.wedge=exponential,
      material.basal_tension=960]
sweep:
  active.alpha: [0, 0.0874887, 0.176327, 0.267949, 0.36397, 0.466308, 0.57735, 0.63707, 0.700208, 0.767327, 0.8391, 0.916331, 1, 1.09131, 1.19175, 1.30323, 1.42815, 1.56969, 1.73205, 1.92098, 2.14451, 2.41421, 2.74748, 3.17159, 3.73205, 4.51071, 5.67128, 7.59575, 11.4301, inf]
