# A ray of the (omega_ac, omega_el) plane per case: active.rate_norm = 1 makes tau the distance
# along the ray, at the angle atan(alpha) from the omega_el axis (alpha = 0: elongation only,
# alpha = inf: constriction only), 30 rays, 5 deg apart and 2.5 deg apart between 30 and 85 deg.
# The paper's alpha = 4 point, (1.14, 0.285) at tau 1.9, is at distance 1.175; each ray runs to
# 2.5 (twice that) or until the flanks close (load.stop_at_closure; closure_tau located to
# +-0.01), the run's validity ends (the det Fa limit) or the run fails. report draws the map.
# The discretisation: a ring of 1.5 um round the body (at 0.75 um the contact active set cycles at
# tau 0 on the constriction-only rays: bench/README.md), the null-space
# membrane (the penalty membrane does not hold far out in the plane) and 0.1 in tau per step.
# Model: the paper's forms as written, the linear ectodermal shortening J_el(-omega) (continuum frame).
# det F is checked at every element node (load.check_node_det_F, the default): a ray whose cells'
# corners fold before its flanks meet ends "folded" on the map; the folding step is bisected like
# the closing one, so which comes first is decided to load.closure_tolerance (docs/model.md, 10).
base: ../cross_section_2d.yaml
set: [preset=paper, mesh.size=6, active.rate_norm=1, load.tau_end=2.5, load.steps=25, load.stop_at_closure=true,
      mesh.size_circumferential=1.5, active.shortening=paper]
sweep:
  active.alpha: [0, 0.0874887, 0.176327, 0.267949, 0.36397, 0.466308, 0.57735, 0.63707, 0.700208, 0.767327, 0.8391, 0.916331, 1, 1.09131, 1.19175, 1.30323, 1.42815, 1.56969, 1.73205, 1.92098, 2.14451, 2.41421, 2.74748, 3.17159, 3.73205, 4.51071, 5.67128, 7.59575, 11.4301, inf]
