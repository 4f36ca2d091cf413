# Table II, scenario 5: smaller, shifted toward the thumb: the thumb touches first
include: common.yaml
paper_scenario: 5
description: "smaller, shifted toward the thumb: the thumb touches first"
object:
  radius_cm: 1.275
  x_cm: -0.25
  y_cm: 4.75
