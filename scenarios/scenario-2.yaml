# Table II, scenario 2: object outside the workspace: no contact
include: common.yaml
paper_scenario: 2
description: "object outside the workspace: no contact"
object:
  radius_cm: 1.5
  x_cm: -0.75
  y_cm: 9.0
