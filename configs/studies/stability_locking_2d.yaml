# Volumetric locking of the one-layer Q1 shell as nu -> 0.5 (issue 8, section 2; see
# docs/stability.md): the 2D ring at mesh size 3 to tau = 1.0 (10 steps) with a 10 um smooth
# region border (needed for more than one layer), nu = 0.3, 0.45, 0.49, 0.499, for Q1 with 1,
# 3 and 8 layers and Q2 with 1, 2 and 4 layers. Locking shows as an error of the one-layer Q1
# against the finest (Q2, four layers) that grows with nu, and that layers through the thickness
# remove only slowly. Each with the volumetric energy on the full rule and on the reduced one
# (material.volumetric: reduced, issue 24), and nu = 0.4999 too: 60 cases, about 5 min in one
# process.
base: ../cross_section_2d.yaml
set: ["preset=paper", "mesh.size=3", "geometry.border_width=10", "load.tau_end=1.0", "load.steps=10", "output.xdmf=false"]
sweep:
  - product:
      mesh.degree: [1]
      mesh.layers: [1, 3, 8]
      material.volumetric: [full, reduced]
      material.nu: [0.3, 0.45, 0.49, 0.499, 0.4999]
  - product:
      mesh.degree: [2]
      mesh.layers: [1, 2, 4]
      material.volumetric: [full, reduced]
      material.nu: [0.3, 0.45, 0.49, 0.499, 0.4999]
