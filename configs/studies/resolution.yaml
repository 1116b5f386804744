# The reference scene (alpha4.yaml) under refinement: mesh size 12 (the default), 8 and 6 um
# with Q1 elements, and size 12 with Q2. Each case runs on 2 ranks (`ranks: 2`; without
# --jobs they run one after another, each under mpirun -n 2). The Q2 case takes about
# 12 minutes on 2 ranks of the 2-core development VM; size 6 Q1 about 3 minutes.
base: ../alpha4.yaml
set: [preset=paper]
ranks: 2
sweep:
  - product:
      mesh.size: [12, 8, 6]
  - cases:
      - {mesh.size: 12, mesh.degree: 2}
