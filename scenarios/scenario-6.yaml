# Table II, scenario 6: bigger, shifted toward the forefinger: the forefinger touches first
include: common.yaml
paper_scenario: 6
description: "bigger, shifted toward the forefinger: the forefinger touches first"
object:
  radius_cm: 2.25
  x_cm: 0.25
  y_cm: 4.75
