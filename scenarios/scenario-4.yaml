# Table II, scenario 4: object smaller than planned: both fingers touch late
include: common.yaml
paper_scenario: 4
description: "object smaller than planned: both fingers touch late"
object:
  radius_cm: 1.125
  x_cm: 0.0
  y_cm: 4.75
