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
  timing:
    # The torque ramp starts at the hold level, M_r[k_PC] = M_hold (eq. 1 unchanged: k_PC is the first
    # sample with M_r > 0 for any preload). Table I's phase 3 restarts the plan at M_r[k_PC]: from 0 it
    # would unload a finger waiting at M_hold below the detection's off-threshold (4 mNm), the contact
    # estimate would drop although the finger still touches, and the net would report "phase 3 not
    # reached" for a grasp that goes on to succeed (52 of 92 successful grasps of the sweep in
    # docs/scenarios.md; a finger unloaded that far can also slide off for two samples). A planned
    # contact torque below what the detection can see is not a contact the plan can ask for.
    contact_preload_Nm: 0.01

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
    # make the criterion vacuous (docs/design.md, "Reading of the paper"; docs/scenarios.md)
    M_hold: 0.01
    M_tol: 0.0

metrics:
  K_R_rad_per_Nm: 10.0              # eq. 19: 0.1 Nm of torque deviation weighs like 1 rad

outcome:                            # the physical verdict beside the phase logic (docs/scenarios.md)
  # every finger touching, the normal forces summing to the force at which the fingers' friction carries
  # the 50 g object's weight: m g / mu_s = 0.05 kg x 9.81 m/s^2 / 0.6 = 0.82 N (fingertips grazing the
  # object with 2-4 mNm press about 0.13 N each; the planned grasp's plateau about 0.9 N each)
  min_force_N: 0.8
  min_hold_s: 1.0                   # half the planned grasp (0.5 s torque ramp + 1.5 s hold)
  max_move_cm: 1.0                  # the paper's successful grasps move the object up to 0.87 cm (Tables III/IV)
  load_margin: 1.0                  # and mu_s x the summed normal force carries the object's own m g (x 1)
  lift_probe: true                  # grasped also needs the lift probe: support removed, gravity along +y
  lift_s: 0.5                       # the probe's length
  lift_max_slip_mm: 3.0             # above the contacts' elastic give at capacity (mu_s F_n / k_t ~ 1-2 mm)

validity:                           # what the model represents (docs/scenarios.md, "Validity")
  max_penetration_fraction: 0.3     # a penalty contact beyond 0.3 radii is no longer a small deformation
  max_saturation_s: 0.1             # a torque reference beyond the actuators' stall capacity for longer
