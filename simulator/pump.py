"""Pump of the hydraulic system: delivered flow as a function of u_P and p_VB (eq. 14)."""

from __future__ import annotations

from .jit import njit_law
from .params import PumpParams


def pump_flow(u_P: float, p_VB: float, pump: PumpParams) -> float:
    """Volume flow into the valve block, m^3/s (eq. 14: V_P(u_P, p_VB)): ``pump_delivery`` of the pump's
    parameters."""
    return pump_delivery(u_P, p_VB, pump.max_flow_m3_per_s, pump.max_pressure_Pa, pump.min_pressure_Pa)


def pump_delivery(
    u_P: float, p_VB: float, max_flow: float, max_pressure: float, min_pressure: float
) -> float:
    """Volume flow into the valve block, m^3/s (eq. 14), the pump's parameters unpacked; the one body of
    both paths (``pump_flow_kernel`` is its compiled twin).

    u_P in [-1, 1] is the pulse width with its sign the direction. Positive: a linear pressure-flow
    characteristic that stalls at ``max_pressure`` (6 bar for this hand family), so the pump can never
    push the block above it. Negative: suction, limited by ``min_pressure`` (water degasses/cavitates
    below about 0.2 bar absolute). The pump does not run backwards under pressure: with u_P = 0 no flow.
    """
    if u_P > 0.0:
        head = 1.0 - p_VB / max_pressure
    elif u_P < 0.0:
        head = 1.0 - p_VB / min_pressure if min_pressure < 0.0 else (1.0 if p_VB > 0.0 else 0.0)
    else:
        return 0.0
    head = 0.0 if head < 0.0 else (1.0 if head > 1.0 else head)
    return u_P * max_flow * head


pump_flow_kernel = njit_law(pump_delivery)
