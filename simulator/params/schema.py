"""The gripper's parameters as frozen objects, SI units, per-joint quantities as read-only arrays in
joint order (so the model vectorises)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

DATA_DIR = Path(__file__).resolve().parent.parent / "data"  # simulator/data
BUNDLED = {"two-finger": DATA_DIR / "two_finger.yaml", "five-finger": DATA_DIR / "five_finger.yaml"}


def readonly(a: Any) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True)
class PumpParams:
    max_flow_m3_per_s: float
    max_pressure_Pa: float
    min_pressure_Pa: float


@dataclass(frozen=True)
class ValveBlockParams:
    compliance_m3_per_Pa: float
    nominal_volume_m3: float


@dataclass(frozen=True)
class ValveParams:
    mode: str  # "binary" | "pwm"
    flow_coefficient_m3_per_s_per_sqrt_Pa: np.ndarray  # per joint
    laminar_pressure_Pa: np.ndarray  # per joint


@dataclass(frozen=True)
class JointArrays:
    """Per-joint mechanics (eq. 13) and actuator (eq. 16) parameters, SI units, joint order."""

    inertia_kg_m2: np.ndarray
    damping_Nm_s_per_rad: np.ndarray
    return_preload_Nm: np.ndarray
    return_stiffness_Nm_per_rad: np.ndarray
    min_angle_rad: np.ndarray
    max_angle_rad: np.ndarray
    actuator_displacement_m3_per_rad: np.ndarray
    actuator_dead_volume_m3: np.ndarray
    actuator_compliance_m3_per_Pa: np.ndarray
    link_length_m: np.ndarray
    half_width_m: np.ndarray
    closing_direction: np.ndarray  # +1 or -1 per joint (its finger's)
    base_x_m: np.ndarray  # base of the joint's finger
    base_y_m: np.ndarray
    finger_index: np.ndarray


@dataclass(frozen=True)
class FingerParams:
    name: str
    base_xy_m: tuple[float, float]
    closing_direction: int
    half_width_m: float
    joint_indices: tuple[int, ...]


@dataclass(frozen=True)
class ContactParams:
    normal_damping_N_s_per_m: float
    mu_static: float
    mu_dynamic: float
    stick_velocity_m_per_s: float
    tangential_stiffness_N_per_m: float
    tangential_damping_N_s_per_m: float


@dataclass(frozen=True)
class SupportParams:
    enabled: bool
    mu_static: float
    mu_dynamic: float


@dataclass(frozen=True)
class PalmParams:
    enabled: bool
    y_m: float


@dataclass(frozen=True)
class WorldParams:
    gravity_normal_m_per_s2: float
    gravity_in_plane_m_per_s2: tuple[float, float]


@dataclass(frozen=True)
class ControllerParams:
    position_deadband_rad: float
    torque_deadband_Nm: float
    position_error_scale_rad: float
    torque_error_scale_Nm: float
    pump_min_command: float
    pump_proportional_gain: float
    pump_integral_gain_per_s: float
    pump_integral_limit: float
    pwm_full_scale_demand: float
    fuzzy_adaptation: bool
    pull_away_opens_only: bool = True


@dataclass(frozen=True)
class DetectionParams:
    on_threshold_Nm: float
    off_threshold_Nm: float
    debounce_samples: int
    limit_margin_rad: float
    per_finger: bool = False  # every joint reports its finger's contact (any of its joints detects)


@dataclass(frozen=True)
class IntegrationParams:
    method: str  # "rk4" | "scipy"
    max_step_s: float
    stability_safety: float


@dataclass(frozen=True)
class PlanParams:
    start_s: float
    close_speed_rad_per_s: float
    over_close_rad: float
    torque_ramp_s: float
    grasp_torque_Nm: float
    hold_s: float
    release_torque_Nm: float
    release_ramp_s: float
    open_speed_rad_per_s: float
    contact_preload_Nm: float = 0.0


@dataclass(frozen=True)
class GripperParams:
    name: str
    source: str
    sample_time_s: float
    joints: tuple[str, ...]
    fingers: tuple[FingerParams, ...]
    pump: PumpParams
    valve_block: ValveBlockParams
    valves: ValveParams
    joint: JointArrays
    chain: np.ndarray  # chain[l, j] = 1 iff joint j is link l's own joint or upstream of it
    contact: ContactParams
    support: SupportParams
    palm: PalmParams
    world: WorldParams
    controller: ControllerParams
    detection: DetectionParams
    integration: IntegrationParams
    plan: PlanParams

    @property
    def n_joints(self) -> int:
        return len(self.joints)

    @property
    def single_link_fingers(self) -> bool:
        """True when every finger has one joint: the chain is the identity and kinematics simplify."""
        return all(len(f.joint_indices) == 1 for f in self.fingers)
