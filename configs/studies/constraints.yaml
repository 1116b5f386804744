# The paper's constraint scenes (figure 7, section 3.2) as one study on the reference scene
# (alpha4.yaml): the reference itself, without the vitelline membrane, without the yolk,
# without ectodermal pushing, and the yolk volume lowered and raised by 2.5 % (f = -0.025,
# +0.025). The same scenes exist one by one as configs/alpha4_*.yaml.
base: ../alpha4.yaml
set: [preset=paper]
sweep:
  cases:
    - {}
    - {vitelline.enabled: false}
    - {yolk.enabled: false}
    - {active.ectoderm: false}
    - {yolk.volume_fraction: -0.025}
    - {yolk.volume_fraction: 0.025}
