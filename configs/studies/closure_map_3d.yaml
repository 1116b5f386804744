# A ray of the (omega_ac, omega_el) plane per case: active.rate_norm = 1 makes tau the distance
# along the ray, at the angle atan(alpha) from the omega_el axis (alpha = 0: elongation only,
# alpha = inf: constriction only), 30 rays, 5 deg apart and 2.5 deg apart between 30 and 85 deg.
# The paper's alpha = 4 point, (1.14, 0.285) at tau 1.9, is at distance 1.175; each ray runs to
# 2.5 (twice that) or until the flanks close (load.stop_at_closure; closure_tau located to
# +-0.01), the run's validity ends (the det Fa limit) or the run fails. report draws the map.
# The discretisation: the default preset's of 2026-12-17 (4 um round the body, 16 um along it, uniform,
# the penalty membrane, spelt out so that the map does not move with the preset:
# h/g within about 0.5 % of the converged one-layer answer at the reference point, docs/accuracy.md),
# its step of about 0.36 in tau (7 steps to 2.5), the quarter body (the half body's answer at half
# the cost), and at most 4 successive cuts (a ray that cannot go on ends there, to 0.02 in tau,
# rather than after 12). The penalty membrane holds on every ray (the largest penetration 0.009 um,
# against the 0.1 um it may reach); against the null-space membrane at 4.5/24 um and 20 steps the
# closure taus differ by -0.4 to +2.7 % (bench/README.md, section 10).
# Model: today's continuum one-layer Q1 element (the paper's wedge, the inverse shortening).
# With --jobs 2 (each case a process of one rank): bench/README.md, section 10.
# det F is checked at every element node (load.check_node_det_F, the default): a ray whose cells'
# corners fold before its flanks meet ends "folded" on the map; the folding step is bisected like
# the closing one, so which comes first is decided to load.closure_tolerance (docs/model.md, 10).
base: ../alpha4.yaml
set: [preset=default, mesh.size_circumferential=4, mesh.size_axial=16, mesh.size_dorsal=null,
      vitelline.method=penalty, active.rate_norm=1, load.tau_end=2.5, load.steps=7, load.stop_at_closure=true, load.max_cuts=4,
      geometry.symmetry=quarter]
sweep:
  active.alpha: [0, 0.0874887, 0.176327, 0.267949, 0.36397, 0.466308, 0.57735, 0.63707, 0.700208, 0.767327, 0.8391, 0.916331, 1, 1.09131, 1.19175, 1.30323, 1.42815, 1.56969, 1.73205, 1.92098, 2.14451, 2.41421, 2.74748, 3.17159, 3.73205, 4.51071, 5.67128, 7.59575, 11.4301, inf]
