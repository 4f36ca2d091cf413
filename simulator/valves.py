"""Valves between the valve block and the actuators: smoothed orifice law (eq. 15)."""

from __future__ import annotations

import numpy as np

from .jit import njit_law


def valve_flow(conductance: np.ndarray, dp: np.ndarray, laminar_pressure_sq: np.ndarray) -> np.ndarray:
    """Flow into each actuator, m^3/s (eq. 15: V_A = f_V(p_A - p_VB, u_V)); ``dp = p_VB - p_A``.

    ``conductance`` is u_V * K_v (u_V = 0/1, or the PWM duty: the flow is averaged over the PWM period,
    which is much shorter than t_a). Turbulent orifice Q = K_v sign(dp) sqrt|dp| for |dp| >> dp_lam,
    linear (laminar) Q = K_v dp / sqrt(dp_lam) near zero: Q = K_v dp / (dp^2 + dp_lam^2)^(1/4). It is
    odd and monotone, so Q * dp >= 0: a valve only ever dissipates energy (needed for passivity), and it is
    smooth at dp = 0, where the square-root law would have an infinite slope. Elementwise: the one body
    of both paths (``valve_flow_kernel`` is its compiled twin, on floats).
    """
    return conductance * dp / np.sqrt(np.sqrt(dp * dp + laminar_pressure_sq))


valve_flow_kernel = njit_law(valve_flow)  # one valve at a time, the same body on floats
