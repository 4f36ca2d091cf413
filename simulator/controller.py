"""Hybrid position/torque controller with one pump for all joints, sampled at t_a (eq. 17).

Per joint (every sample k):
  mode = torque     iff contact is detected AND the torque reference is non-zero
                    (M_ref > 0 presses, M_ref < 0 pulls away); otherwise position control on phi_ref.
                    With M_ref < 0 (pull away) the position demand is limited to opening
                    (``pull_away_opens_only``, default on): a pull-away reference forbids pressing, so
                    a released joint whose position reference still lies beyond it (Table I phase 5
                    starts at phi_r[k_RC], ~3 deg past the resting angle with our tracking lag and
                    detection latency; phase 4 holds phi_r[k_RC]) waits instead of re-closing.
  demand e_j        position: (phi_ref - phi) / position_error_scale
                    torque:   (M_ref - M_est) / torque_error_scale     (dimensionless, signed)
  a joint wants fluid in (e > 0) or out (e < 0) when |e_j| exceeds its dead band.
One pump serves everybody, so a group is chosen on line: the pump direction is the sign of the sum of
the demands outside their dead bands; the group is the joints demanding that direction. Joints wanting
the other direction keep their valves shut and wait for a later sample.
Pump: nonlinear PI on the group's largest demand e_g,
  u_P = dir * clip(u_min + K_P e_g + I, 0, 1),  I <- clip(I + K_I e_g t_a, 0, I_max),
the offset u_min overcomes the pump's stall band (the nonlinearity), the integral is reset when the
direction changes or the group is empty (anti-windup), and u_P = 0 with no group.
Optional fuzzy adaptation (``fuzzy_adaptation: true``): K_P is scaled by a three-rule fuzzy blend of the
group demand (small -> 0.5, medium -> 1, large -> 1.5 with triangular memberships on |e_g|), so the pump
is gentle near the target and aggressive far from it. Off by default.
Valves: binary (default): u_V = 1 for the group, 0 otherwise. PWM: u_V = clip(|e_j| / e_full, 0.05, 1)
for the group (the flow is averaged over the PWM period).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import auto

import numpy as np

from .jit import Fields, kernel_of, njit, njit_law
from .params import ControllerParams

POSITION = "position"
TORQUE = "torque"


@dataclass(frozen=True)
class Command:
    u_P: float
    u_V: np.ndarray
    torque_mode: np.ndarray  # bool per joint
    demand: np.ndarray


def fuzzy_gain(e: float) -> float:
    """Blend of three rules on |e| (small/medium/large -> 0.5/1.0/1.5), triangular memberships; one body
    for both paths (``fuzzy_gain_kernel`` is its compiled twin)."""
    small = max(0.0, 1.0 - e / 0.3)
    large = min(1.0, max(0.0, (e - 0.3) / 0.7))
    medium = max(0.0, 1.0 - small - large)
    return (0.5 * small + 1.0 * medium + 1.5 * large) / (small + medium + large)


class Controller:
    def __init__(
        self, params: ControllerParams, valve_mode: str, sample_time_s: float, lo: np.ndarray, hi: np.ndarray
    ) -> None:
        self.p = params
        self.pwm = valve_mode == "pwm"
        self.t_a = sample_time_s
        self.lo = lo
        self.hi = hi
        self.integral = 0.0
        self.direction = 0

    def reset(self) -> None:
        self.integral = 0.0
        self.direction = 0

    def packed(self) -> np.ndarray:
        """The parameters as ``command_kernel`` reads them (fields CP)."""
        p = self.p
        c = np.zeros(N_C)
        c[CP.POS_BAND] = p.position_deadband_rad / p.position_error_scale_rad
        c[CP.TRQ_BAND] = p.torque_deadband_Nm / p.torque_error_scale_Nm
        c[CP.POS_SCALE], c[CP.TRQ_SCALE] = p.position_error_scale_rad, p.torque_error_scale_Nm
        c[CP.U_MIN], c[CP.K_P] = p.pump_min_command, p.pump_proportional_gain
        c[CP.K_I], c[CP.I_MAX] = p.pump_integral_gain_per_s, p.pump_integral_limit
        c[CP.E_FULL] = p.pwm_full_scale_demand
        c[CP.FUZZY], c[CP.PULL_AWAY] = p.fuzzy_adaptation, p.pull_away_opens_only
        c[CP.PWM], c[CP.T_A] = self.pwm, self.t_a
        return c

    def command(
        self, phi: np.ndarray, M_est: np.ndarray, contact: np.ndarray, phi_ref: np.ndarray, M_ref: np.ndarray
    ) -> Command:
        p = self.p
        torque_mode = contact & (M_ref != 0.0)
        e_pos = (phi_ref - phi) / p.position_error_scale_rad
        if p.pull_away_opens_only:
            e_pos = np.where(M_ref < 0.0, np.minimum(e_pos, 0.0), e_pos)
        e_trq = (M_ref - M_est) / p.torque_error_scale_Nm
        demand = np.where(torque_mode, e_trq, e_pos)
        band = np.where(
            torque_mode,
            p.torque_deadband_Nm / p.torque_error_scale_Nm,
            p.position_deadband_rad / p.position_error_scale_rad,
        )
        wants = np.abs(demand) > band
        # a joint on a stop cannot follow a reference beyond it: no point pumping for it
        wants &= ~((phi <= self.lo) & (demand < 0.0) & ~torque_mode)
        wants &= ~((phi >= self.hi) & (demand > 0.0) & ~torque_mode)
        if not wants.any():
            self.reset()
            return Command(0.0, np.zeros(phi.size), torque_mode, demand)
        total = float(demand[wants].sum())
        if total == 0.0:
            total = float(demand[wants][np.argmax(np.abs(demand[wants]))])
        direction = 1 if total > 0.0 else -1
        group = wants & (np.sign(demand) == direction)
        e_g = float(np.abs(demand[group]).max())
        if direction != self.direction:
            self.integral = 0.0
            self.direction = direction
        self.integral = min(
            p.pump_integral_limit, self.integral + p.pump_integral_gain_per_s * e_g * self.t_a
        )
        kp = p.pump_proportional_gain * (fuzzy_gain(e_g) if p.fuzzy_adaptation else 1.0)
        u = min(1.0, p.pump_min_command + kp * e_g + self.integral)
        if self.pwm:
            u_V = np.where(group, np.clip(np.abs(demand) / p.pwm_full_scale_demand, 0.05, 1.0), 0.0)
        else:
            u_V = group.astype(float)
        return Command(direction * u, u_V, torque_mode, demand)


# ---- compiled kernel ----------------------------------------------------------------------------------
class CP(Fields):
    """Entries of the packed controller parameters ``c`` (``Controller.packed``)."""

    POS_BAND = auto()
    TRQ_BAND = auto()
    POS_SCALE = auto()
    TRQ_SCALE = auto()
    U_MIN = auto()
    K_P = auto()
    K_I = auto()
    I_MAX = auto()
    E_FULL = auto()
    FUZZY = auto()
    PULL_AWAY = auto()
    PWM = auto()
    T_A = auto()


N_C = len(CP)


fuzzy_gain_kernel = njit_law(fuzzy_gain)


@kernel_of(Controller.command)
@njit
def command_kernel(
    phi: np.ndarray,
    M_est: np.ndarray,
    contact: np.ndarray,
    phi_ref: np.ndarray,
    M_ref: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    c: np.ndarray,
    state: np.ndarray,
    u_V: np.ndarray,
    torque_mode: np.ndarray,
    demand: np.ndarray,
) -> float:
    """``Controller.command`` compiled: fills u_V, torque_mode and demand and returns u_P; ``state`` is
    [integral, direction], ``c`` the packed parameters."""
    n = phi.size
    wants = np.empty(n, dtype=np.bool_)
    any_want = False
    for j in range(n):
        tm = contact[j] and M_ref[j] != 0.0
        torque_mode[j] = tm
        if tm:
            d = (M_ref[j] - M_est[j]) / c[CP.TRQ_SCALE]
            band = c[CP.TRQ_BAND]
        else:
            d = (phi_ref[j] - phi[j]) / c[CP.POS_SCALE]
            if c[CP.PULL_AWAY] != 0.0 and M_ref[j] < 0.0:
                d = min(d, 0.0)
            band = c[CP.POS_BAND]
        demand[j] = d
        # a joint on a stop cannot follow a reference beyond it: no point pumping for it
        on_stop = (phi[j] <= lo[j] and d < 0.0) or (phi[j] >= hi[j] and d > 0.0)
        wj = abs(d) > band and (tm or not on_stop)
        wants[j] = wj
        any_want = any_want or wj
        u_V[j] = 0.0
    if not any_want:
        state[0] = 0.0
        state[1] = 0.0
        return 0.0
    total = 0.0
    largest = -1.0
    first_largest = 0.0
    for j in range(n):
        if wants[j]:
            total += demand[j]
            if abs(demand[j]) > largest:
                largest = abs(demand[j])
                first_largest = demand[j]
    if total == 0.0:
        total = first_largest
    direction = 1.0 if total > 0.0 else -1.0
    e_g = 0.0
    for j in range(n):
        if wants[j] and np.sign(demand[j]) == direction:
            e_g = max(e_g, abs(demand[j]))
    if direction != state[1]:
        state[0] = 0.0
        state[1] = direction
    state[0] = min(c[CP.I_MAX], state[0] + c[CP.K_I] * e_g * c[CP.T_A])
    kp = c[CP.K_P] * (fuzzy_gain_kernel(e_g) if c[CP.FUZZY] != 0.0 else 1.0)
    u = min(1.0, c[CP.U_MIN] + kp * e_g + state[0])
    for j in range(n):
        if wants[j] and np.sign(demand[j]) == direction:
            u_V[j] = min(max(abs(demand[j]) / c[CP.E_FULL], 0.05), 1.0) if c[CP.PWM] != 0.0 else 1.0
    return direction * u
