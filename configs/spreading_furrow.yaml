# A furrow that starts mid-trunk and spreads towards the poles, with a graded constriction:
# the apical constriction is a sigmoid of the distance from the ventral midline (half width 6
# cells of 6.5 um, steepness 0.5 per cell, as peer models of the myosin profile use), over 6-85 %
# of the egg length, starting at 45 % and spreading at one egg length per unit tau (20-70 % active
# by tau 0.25, the whole extent by tau 0.4). Elongation and ectodermal pushing stay uniform.
# z-asymmetric: geometry.symmetry: auto picks the half body (z = 0 is no mirror plane here).
base: alpha4.yaml
activation:
  constriction:
    profile: sigmoid
    unit: cells
    cell_width: 6.5
    half_width: 6
    steepness: 0.5
    axial_from: 0.06
    axial_to: 0.85
    onset_position: 0.45
    onset_speed: 1.0
output:
  # the furrow's depth along the body (h_<s>, depth_along_body.png) over the whole trunk
  yolk_sections: [100, 150, 200, 250, 300, 350, 400]
