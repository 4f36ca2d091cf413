# Table II, scenario 1: object as planned
include: common.yaml
paper_scenario: 1
description: "object as planned"
object:
  radius_cm: 1.5
  x_cm: 0.0
  y_cm: 4.75
