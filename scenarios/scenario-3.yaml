# Table II, scenario 3: object bigger than planned: both fingers touch early
include: common.yaml
paper_scenario: 3
description: "object bigger than planned: both fingers touch early"
object:
  radius_cm: 2.25
  x_cm: 0.0
  y_cm: 4.75
