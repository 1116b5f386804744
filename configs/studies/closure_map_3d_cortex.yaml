# The closure map of the 3D continuum with a basal cortex (issue 22, part 5): the rays of
# closure_map_3d.yaml (active.rate_norm = 1: tau is the distance along the ray at the angle
# atan(alpha) from the omega_el axis; the same 30 alphas; to tau 2.5, twice the paper's point's
# 1.175, or until the flanks close, load.stop_at_closure) on the continuum of bench/README.md
# section 13c: preset converged (Q2, 4 layers, 4.5 to 16 um round the body, 16 um along it, the
# penalty membrane; within 0.21 % of 13c's reference in h, g and h/g at tau 1.9), with the
# mechanics of that reference and of closure_map_2d_cortex.yaml: the exponential wedge (the
# paper's wedge has no continuum limit past omega_ac = 1), an 8 um border (layers need one) and a
# basal surface tension of 0.03 E T (material.basal_tension = 960 Pa um: without it the layered
# basal surface creases and the run stops). load.steps = 7 keeps the one-layer map's step of
# about 0.36 in tau (the preset's 5 steps to 1.9 are 0.38); at most 4 successive cuts, as there;
# the quarter body, as there (the half body's answer at half the cost).
# A ray costs 15-40 min on one rank here (79,300 dofs): run rays one at a time with
# `study --case K` (bench/README.md, section 10b, says which rays were run).
# closure_map_3d_cortex_one_layer.yaml is the same mechanics on closure_map_3d.yaml's element.
base: ../alpha4.yaml
set: [preset=converged, geometry.border_width=8, active.wedge=exponential, material.basal_tension=960,
      active.rate_norm=1, load.tau_end=2.5, load.steps=7, load.stop_at_closure=true, load.max_cuts=4,
      geometry.symmetry=quarter]
sweep:
  active.alpha: [0, 0.0874887, 0.176327, 0.267949, 0.36397, 0.466308, 0.57735, 0.63707, 0.700208, 0.767327, 0.8391, 0.916331, 1, 1.09131, 1.19175, 1.30323, 1.42815, 1.56969, 1.73205, 1.92098, 2.14451, 2.41421, 2.74748, 3.17159, 3.73205, 4.51071, 5.67128, 7.59575, 11.4301, inf]
