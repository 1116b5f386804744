# Polyakov et al. 2014 (issue 24, part 3): a passive ectoderm with basal relaxation in the
# mesoderm against the paper's active ectodermal shortening, at the same apical drive: the
# force-driven reference force_2d.yaml (a uniform apical tension of 30000 Pa um in the mesoderm,
# T/(E t) 0.94, ramped over tau 0 to 1 in 10 steps), then
# - a passive basal cortex round the whole ring (material.basal_tension gamma, 960 or 10000 Pa um:
#   0.03 and 0.31 E t) and its relaxation in the mesoderm (forces.basal_tension, a negative change
#   ramped as the apical tension is: the mesoderm's basal tension falls to gamma/2 or 0 at tau 1);
# - the paper's ectodermal pushing alone (active.rate_el 0.285, the omega_el of its tau 1.9 at
#   tau 1, with the mesoderm's elongation switched off by a zero elongation factor), with and
#   without the cortex and its full relaxation, and with the mesoderm's elongation too (rate_el
#   0.285 as in force_closure_2d.yaml).
# The ectoderm is passive in every case without rate_el. report tabulates h, g, h/g.
base: ../force_2d.yaml
set: [load.stop_at_closure=true]
sweep:
  cases:
    - {}
    - {material.basal_tension: 960}
    - {material.basal_tension: 960, forces.basal_tension.magnitude: -960}
    - {material.basal_tension: 10000}
    - {material.basal_tension: 10000, forces.basal_tension.magnitude: -5000}
    - {material.basal_tension: 10000, forces.basal_tension.magnitude: -10000}
    - {active.rate_el: 0.285, activation.elongation.profile: table, activation.elongation.table: [[0, 0], [1, 0]]}
    - {active.rate_el: 0.285, activation.elongation.profile: table, activation.elongation.table: [[0, 0], [1, 0]],
       material.basal_tension: 10000, forces.basal_tension.magnitude: -10000}
    - {active.rate_el: 0.285}
