# The material on the reference scene (alpha4.yaml): Young's modulus over five orders of
# magnitude (1 Pa to 100 kPa) times Poisson's ratio 0, 0.3 (the default) and 0.45; 18 cases.
# The paper finds the shape independent of E (section 3.3); here the energy is divided by E,
# so h, g and h/g must agree across E to solver tolerance and only stresses, reactions and the
# yolk pressure scale with E. nu changes the shape.
base: ../alpha4.yaml
set: [preset=paper]
sweep:
  material.E: [1, 10, 100, 1000, 10000, 100000]
  material.nu: [0, 0.3, 0.45]
