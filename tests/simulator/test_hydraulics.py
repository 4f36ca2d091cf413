"""Fluid bookkeeping, the pump characteristic and the hydraulic static equilibrium, against hand
calculations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from simulator import load_gripper, load_params
from simulator.valves import valve_flow

pytestmark = pytest.mark.usefixtures("kernel")  # both plant implementations (conftest)


def test_fluid_bookkeeping_over_a_grasp(plan, planned) -> None:
    """Pumped volume == change of actuator + valve-block volume (eq. 14), every sample of a closed-loop
    grasp."""
    g = load_gripper("two-finger", obj=planned)
    g.reset()
    a0, vb0, p0 = g.fluid_volumes()
    assert p0 == 0.0
    worst = most = 0.0
    for k in range(plan.k_max - 1):
        g.step(plan.phi_r_rad[k], plan.M_r_Nm[k])
        a, vb, pumped = g.fluid_volumes()
        worst = max(worst, abs((a - a0) + (vb - vb0) - pumped))
        most = max(most, pumped)
    assert worst < 1e-18  # m^3; the volumes are ~1e-6 m^3, so this is round-off (1e-12 relative)
    assert most > 1e-7  # the grasp did move fluid (~0.1 ml per finger)


def test_pump_charges_closed_block_to_stall_pressure() -> None:
    """Valves shut, u_P = u: C_VB dp/dt = u Q_max (1 - p / p_max)  =>  p(t) = p_max (1 - exp(-t / T)),
    T = C_VB p_max / (u Q_max). The pumped volume is C_VB p (nothing leaves the block)."""
    p = load_params("two-finger")
    u = 0.6
    T = p.valve_block.compliance_m3_per_Pa * p.pump.max_pressure_Pa / (u * p.pump.max_flow_m3_per_s)
    g = load_gripper(p)
    g.reset()
    for _ in range(150):
        s = g.step_open_loop(u, np.zeros(2))
        expect = p.pump.max_pressure_Pa * (1.0 - math.exp(-s.t_s / T))
        assert abs(s.pressure_vb_Pa - expect) < 1e-6 * p.pump.max_pressure_Pa
        assert abs(s.volume_pumped_m3 - p.valve_block.compliance_m3_per_Pa * s.pressure_vb_Pa) < 1e-18
    # the stall pressure is never exceeded, even after a long time
    for _ in range(300):
        s = g.step_open_loop(1.0, np.zeros(2))
    assert s.pressure_vb_Pa <= p.pump.max_pressure_Pa
    assert s.pressure_vb_Pa > 0.999 * p.pump.max_pressure_Pa


def test_suction_stops_at_min_pressure() -> None:
    p = load_params("two-finger")
    g = load_gripper(p)
    g.reset()
    for _ in range(400):
        s = g.step_open_loop(-1.0, np.zeros(2))
    assert p.pump.min_pressure_Pa <= s.pressure_vb_Pa < 0.999 * p.pump.min_pressure_Pa


def test_static_equilibrium_pressure_against_elastic_return() -> None:
    """A shut actuator holding extra fluid dV settles where p D = M_0 + k_el phi with p = (dV - D phi) / C:
    phi* = (dV D / C - M_0) / (D^2 / C + k_el)."""
    p = load_params("two-finger")
    j = p.joint
    D, C = j.actuator_displacement_m3_per_rad[0], j.actuator_compliance_m3_per_Pa[0]
    M0, k = j.return_preload_Nm[0], j.return_stiffness_Nm_per_rad[0]
    dV = 1.0e-7
    phi_star = (dV * D / C - M0) / (D * D / C + k)
    p_star = (dV - D * phi_star) / C
    assert 0.1 < phi_star < 0.3  # the hand calculation lies well inside the joint range
    g = load_gripper(p)
    g.reset()
    x = g.state
    x[4] += dV  # V_A of the thumb (state layout phi[2], omega[2], V_A[2], ...)
    g.set_state(x)
    for _ in range(150):
        s = g.step_open_loop(0.0, np.zeros(2))
    assert abs(s.phi_rad[0] - phi_star) < 1e-6
    assert abs(s.pressure_Pa[0] - p_star) < 1e-3 * p_star
    assert s.phi_rad[1] == 0.0
    assert s.pressure_Pa[1] == 0.0  # the other finger stays on its stop


def test_open_valve_equalises_block_and_actuator() -> None:
    """Pressurised block, finger free: opening the valve ends at p_A = p_VB with the finger at the
    pressure's equilibrium angle, and no fluid is created or lost."""
    p = load_params("two-finger")
    g = load_gripper(p)
    g.reset()
    for _ in range(40):
        g.step_open_loop(1.0, np.zeros(2))
    before = sum(g.fluid_volumes()[:2])
    for _ in range(200):
        s = g.step_open_loop(0.0, np.array([1.0, 0.0]))
    assert abs(s.pressure_Pa[0] - s.pressure_vb_Pa) < 1.0  # Pa
    j = p.joint
    phi_eq = (
        s.pressure_Pa[0] * j.actuator_displacement_m3_per_rad[0] - j.return_preload_Nm[0]
    ) / j.return_stiffness_Nm_per_rad[0]
    assert abs(s.phi_rad[0] - phi_eq) < 1e-4
    assert abs(sum(g.fluid_volumes()[:2]) - before) < 1e-18


def test_valve_law_is_smooth_odd_and_dissipative() -> None:
    K = np.array([6e-9])
    dpl2 = np.array([2e4**2])
    dp = np.linspace(-6e5, 6e5, 2001)
    q = np.array([valve_flow(K, np.array([d]), dpl2)[0] for d in dp])
    assert np.all(q * dp >= 0.0)  # flow goes down the pressure difference: only dissipates
    assert np.all(np.diff(q) > 0.0)  # monotone
    assert np.allclose(q, -q[::-1])  # odd
    # turbulent far from zero: Q -> K sqrt(dp); laminar at zero: slope K / sqrt(dp_lam)
    assert abs(q[-1] / (K[0] * math.sqrt(6e5)) - 1.0) < 1e-3
    h = 1.0
    slope = (valve_flow(K, np.array([h]), dpl2)[0] - valve_flow(K, np.array([-h]), dpl2)[0]) / (2 * h)
    assert abs(slope / (K[0] / math.sqrt(2e4)) - 1.0) < 1e-6
