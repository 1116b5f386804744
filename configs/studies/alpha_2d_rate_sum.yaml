# The 2D alpha sweep with omega_ac + omega_el at a fixed rate (active.rate_sum = 0.75; the
# paper's alpha = 4 rates exactly; alpha = 0 and inf finite). See alpha_3d_rate_sum.yaml.
base: ../cross_section_2d.yaml
set: ["preset=paper", "mesh.size=6", "active.rate_sum=0.75"]
sweep:
  active.alpha: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, inf]
