"""Flexible fluidic actuators and the valve block: pressures from volumes (eq. 16), torques by virtual work.

A chamber's geometric volume grows linearly with its joint angle, V_g = V_0 + D phi (D = dV/dphi, the
displacement). The fluid volume V_A beyond V_g stretches the chamber wall, compliance C_A, so
p_A = (V_A - V_0 - D phi) / C_A (eq. 16; water itself is far stiffer than the elastomer and is neglected).
The stored energy is (V_A - V_g)^2 / (2 C_A); its derivative with respect to phi is -p_A D, so the
actuator torque is exactly p_A * D (virtual work) and the hydraulic-mechanical coupling is lossless.
Extension is by an elastic return element (a preloaded spring): M_el = M_0 + k_el phi.
"""

from __future__ import annotations

import numpy as np

from .jit import njit_law


def actuator_pressure(
    V_A: np.ndarray,
    phi: np.ndarray,
    dead_volume: np.ndarray,
    displacement: np.ndarray,
    compliance: np.ndarray,
) -> np.ndarray:
    """p_A = f_p(V_A, phi), Pa gauge (eq. 16), as measured; elementwise (``actuator_pressure_kernel`` is
    its compiled twin, on floats)."""
    return (V_A - dead_volume - displacement * phi) / compliance


def valve_block_pressure(V_VB: float, nominal_volume: float, compliance: float) -> float:
    """p_VB = f_p,VB(V_VB), Pa gauge (eq. 16): hoses and block as one linear compliance, as measured."""
    return (V_VB - nominal_volume) / compliance


def chamber_pressure(
    V_A: np.ndarray,
    phi: np.ndarray,
    displacement: np.ndarray,
    inv_compliance: np.ndarray,
    dead_pressure: np.ndarray,
) -> np.ndarray:
    """p_A (eq. 16) as the right-hand side evaluates it, (V_A - D phi) / C_A - V_0 / C_A with 1 / C_A and
    V_0 / C_A precomputed (within rounding of ``actuator_pressure``); elementwise."""
    return (V_A - displacement * phi) * inv_compliance - dead_pressure


def block_pressure(V_VB: float, nominal_volume: float, inv_compliance: float) -> float:
    """p_VB (eq. 16) as the right-hand side evaluates it, with 1 / C_VB precomputed (within rounding of
    ``valve_block_pressure``)."""
    return (V_VB - nominal_volume) * inv_compliance


# the compiled twins (one body each, both paths)
actuator_pressure_kernel = njit_law(actuator_pressure)
valve_block_pressure_kernel = njit_law(valve_block_pressure)
chamber_pressure_kernel = njit_law(chamber_pressure)
block_pressure_kernel = njit_law(block_pressure)
