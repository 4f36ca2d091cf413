# Shared parts of the six scenarios of the paper's Table II (section III). A scenario file includes this
# one and gives its real object; everything else is common: ONE parameter set for all six.
gripper:
  parameters: two-finger            # simulator/data/two_finger.yaml (bundled): thumb -x, forefinger +x
  contact_sensing: model            # model-based contact detection (paper ref. [23])
  sample_time_s: 0.01               # t_a of eq. 17

plan:
  object:                           # the planned object: scenario 1 of Table II
    radius_cm: 1.5
    x_cm: 0.0
    y_cm: 4.75
  duration_s: 3.73                  # 0.5 s after the planned opening ends (k_max = 374)

coordination:                       # the paper's net (Fig. 2) and Table I
  net: ../nets/grasp.pn
  rules: table_I
  params:
    # M_hold (eq. 7) must keep a waiting finger on the object without shoving it: above the detection's
    # on-threshold (8 mNm) and below the torque at which a lone finger breaks the object loose on its
    # support (mu_s m g x lever = 0.5 x 0.05 kg x 9.81 m/s^2 x ~5 cm = 12 mNm). The net file's 0.02 Nm
    # lies above that: the waiting finger would push the object until the other finger arrives.
    M_hold: 0.01

baseline:                           # without coordination: references unmodified, phases observed
  net: ../nets/uncoordinated.pn
  rules: pass_through
  params:
    # the observer counts the grasp as coordinated only if no finger pressed alone harder than a waiting
    # finger would (M_hold, the same constant as above) before the last finger touched; M_tol = 0: a lone
    # finger cannot exceed ~12 mNm on a free object anyway (it slides), so any tolerance above ~2 mNm would
    # make the criterion vacuous (DESIGN section 7, "Reading of Table IV"; docs/scenarios.md)
    M_hold: 0.01
    M_tol: 0.0

metrics:
  K_R_rad_per_Nm: 10.0              # eq. 19: 0.1 Nm of torque deviation weighs like 1 rad
