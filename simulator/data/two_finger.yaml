# Planar two-finger configuration of the elastic fluid-driven hand (paper section III, n_f = 2).
# Units are in the key names. Every value states its basis:
#   KNOWN    a fact of this hand family (water, up to 6 bar, joints bend 90 degrees, extension by
#            elastic return) or of the paper (Table II world frame WKS, thumb -x / forefinger +x);
#   ESTIMATE an engineering estimate; no published value exists. See simulator/README.md for the reasoning.
name: two-finger planar hand (thumb + forefinger, one joint each)
sample_time_s: 0.01                       # ESTIMATE: t_a of eq. 17; valve switching at 100 Hz

pump:                                     # eq. 14, V_P(u_P, p_VB)
  max_flow_m3_per_s: 2.0e-6               # ESTIMATE: miniature gear pump, 120 ml/min free flow
  max_pressure_Pa: 6.0e5                  # KNOWN: system pressure up to 6 bar (stall pressure)
  min_pressure_Pa: -0.8e5                 # ESTIMATE: suction limit of water (~0.2 bar absolute)

valve_block:                              # eq. 16, p_VB = f(V_VB)
  compliance_m3_per_Pa: 1.0e-12           # ESTIMATE: block + flexible hoses, 0.1 ml per bar
  nominal_volume_m3: 2.0e-6               # ESTIMATE: 2 ml of water at 0 bar gauge

valves:                                   # eq. 15, one valve per joint
  mode: binary                            # binary on/off (paper default) or pwm (averaged duty)
  flow_coefficient_m3_per_s_per_sqrt_Pa: 6.0e-9   # ESTIMATE: 1.9 ml/s at 1 bar, 0.5 mm orifice
  laminar_pressure_Pa: 2.0e4              # ESTIMATE: below ~0.2 bar the flow is laminar (linear)

joint_defaults:                           # eqs. 13 and 16, per joint; a joint may override any key
  inertia_kg_m2: 5.0e-5                   # ESTIMATE: 30 g finger of 6.5 cm about its base (m L^2 / 3)
  damping_Nm_s_per_rad: 0.005             # ESTIMATE: elastomer bellows + bearing; damping ratio ~0.4
  return_preload_Nm: 0.01                 # KNOWN principle (elastic return), ESTIMATE value: holds finger open
  return_stiffness_Nm_per_rad: 0.08       # ESTIMATE: a free 90 degree bend needs ~2.7 bar
  min_angle_deg: 0.0                      # KNOWN: open stop
  max_angle_deg: 90.0                     # KNOWN: joints bend 90 degrees
  actuator_displacement_m3_per_rad: 5.0e-7   # ESTIMATE: dV/dphi, 0.8 ml per 90 deg; 0.3 Nm at 6 bar
  actuator_dead_volume_m3: 3.0e-7         # ESTIMATE: fluid volume of the chamber at phi = 0, p = 0
  actuator_compliance_m3_per_Pa: 4.0e-13  # ESTIMATE: wall stretch of the flexible chamber, 0.04 ml/bar

fingers:                                  # planar serial chains; palm at y = 0 (KNOWN frame of Table II)
  - name: thumb
    base_xy_m: [-0.035, 0.0]              # ESTIMATE: thumb on the negative x side (KNOWN side)
    closing_direction: 1                  # +1: closing rotates the finger from +y toward +x
    half_width_m: 0.005                   # ESTIMATE: finger 1 cm thick (capsule radius)
    joints:
      - name: thumb
        link_length_m: 0.065              # ESTIMATE: whole finger as one link; 6.5 cm
  - name: forefinger
    base_xy_m: [0.035, 0.0]               # ESTIMATE: forefinger on the positive x side (KNOWN side)
    closing_direction: -1
    half_width_m: 0.005
    joints:
      - name: forefinger
        link_length_m: 0.065

contact:                                  # finger-object contact (the object's k_F is the normal stiffness)
  normal_damping_N_s_per_m: 2.0           # ESTIMATE: damping ratio ~0.5 of the finger-contact mode
  mu_static: 0.6                          # ESTIMATE: elastomer finger pad on plastic
  mu_dynamic: 0.4                         # ESTIMATE
  stick_velocity_m_per_s: 0.001           # ESTIMATE: a slipping contact sticks again below 1 mm/s
  tangential_stiffness_N_per_m: 500.0     # ESTIMATE: shear compliance of pad and object, in series with
                                          # the Coulomb slider (not presliding): Mindlin k_t/k_n =
                                          # 2(1-nu)/(2-nu), 330-410 N/m for k_F 500 (contact_object.py)
  tangential_damping_N_s_per_m: 1.0       # ESTIMATE

support:                                  # the surface the cylinder stands on (gravity normal to the plane);
                                          # a Coulomb contact in its rigid limit (simulator/contact_object.py)
  enabled: true
  mu_static: 0.5                          # ESTIMATE
  mu_dynamic: 0.35                        # ESTIMATE

palm:
  enabled: true
  y_m: 0.0                                # KNOWN: palm at y = 0 of WKS

world:
  gravity_normal_m_per_s2: 9.81           # KNOWN: presses the object on the support
  gravity_in_plane_m_per_s2: [0.0, 0.0]   # 0 for a horizontal support (the paper's scenarios)

controller:                               # eq. 17 and the hybrid position/torque scheme
  position_deadband_deg: 0.5              # ESTIMATE: valve stays shut inside this angle error
  torque_deadband_Nm: 0.003               # ESTIMATE
  position_error_scale_deg: 10.0          # ESTIMATE: angle error that counts as unit demand
  torque_error_scale_Nm: 0.05             # ESTIMATE: torque error that counts as unit demand
  pump_min_command: 0.15                  # ESTIMATE: smallest pulse width that turns the pump
  pump_proportional_gain: 1.0             # ESTIMATE: u_P per unit demand
  pump_integral_gain_per_s: 2.0           # ESTIMATE
  pump_integral_limit: 0.5                # ESTIMATE: anti-windup bound of the integral part
  pwm_full_scale_demand: 1.0              # ESTIMATE: demand at which a PWM valve is fully open
  fuzzy_adaptation: false                 # optional fuzzy gain adaptation (paper); off by default
  pull_away_opens_only: true             # with M_ref < 0 (pull away) the position loop may open the joint, never close it

detection:                                # model-based contact detection (ref. [23] of the paper)
  on_threshold_Nm: 0.008                  # ESTIMATE: residual that counts as contact
  off_threshold_Nm: 0.004                 # ESTIMATE: hysteresis, contact released below this
  debounce_samples: 2                     # ESTIMATE: consecutive samples needed to switch
  limit_margin_deg: 1.0                   # residual ignored this close to the closed stop

integration:
  method: rk4                             # fixed-step RK4 restarted each sample, or scipy (solve_ivp)
  max_step_s: 0.005                       # upper bound; a stiffness estimate may shorten it
  stability_safety: 2.0                   # h * lambda_max; RK4 is stable to ~2.8

plan:                                     # default timing of plan_grasp (all overridable)
  start_s: 0.2                            # fingers start closing
  close_speed_deg_per_s: 40.0             # ramp of phi_r
  over_close_deg: 8.0                     # past the planned contact angle (> ~4.7 deg late travel)
  torque_ramp_s: 0.5                      # M_r from 0 to the grasp torque after planned contact
  grasp_torque_Nm: 0.05                   # M_r plateau
  hold_s: 1.5                             # plateau length
  release_torque_Nm: -0.01                # M_r during release (pull away)
  release_ramp_s: 0.1                     # M_r from plateau to release torque
  open_speed_deg_per_s: 40.0              # phi_r opening ramp (k_PDE is its first sample)
  contact_preload_Nm: 0.0                 # M_r steps to this at k_PC, then ramps to grasp_torque_Nm;
                                          # 0: from zero; the scenarios start it at M_hold (scenarios/common.yaml)
