"""Extreme inputs stay finite; the same inputs give the same trajectory bit for bit; non-finite values
raise SimulationError naming the quantity."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from simulator import ObjectSpec, SimulationError, load_gripper

pytestmark = pytest.mark.usefixtures("kernel")  # both plant implementations (conftest)


def _finite(s) -> bool:
    return all(
        np.isfinite(np.asarray(getattr(s, f.name), dtype=float)).all()
        for f in dataclasses.fields(s)
        if f.name != "mode"
    )


def test_extreme_open_loop_inputs_stay_finite() -> None:
    g = load_gripper("two-finger", obj=ObjectSpec.from_cm(2.25, 0.0, 4.75))
    g.reset()
    for u in (1.0, -1.0, 1.0):
        for _ in range(200):
            s = g.step_open_loop(u, np.ones(2))  # pump saturated, all valves open
            assert _finite(s)
    assert s.pressure_Pa.max() <= 6.0e5 + 1.0


def test_extreme_closed_loop_references_stay_finite() -> None:
    g = load_gripper("two-finger", obj=ObjectSpec.from_cm(1.5, 0.0, 4.75), valve_mode="pwm")
    g.reset()
    for k in range(300):
        ref = np.array([1e3, -1e3]) if k % 100 < 50 else np.array([-1e3, 1e3])
        s = g.step(ref, np.array([50.0, -50.0]))
        assert _finite(s)


def test_object_out_of_reach(plan, table_ii) -> None:
    r, x, y = table_ii[2]
    g = load_gripper("two-finger", obj=ObjectSpec.from_cm(r, x, y))
    tr = g.run(plan.phi_r_rad, plan.M_r_Nm)
    assert not tr.contact_true.any()
    assert not tr.contact.any()
    assert np.array_equal(tr.object_xy_m[-1], tr.object_xy_m[0])
    assert np.isfinite(tr.phi_rad).all()


def test_deterministic_bit_for_bit(plan, table_ii) -> None:
    obj = ObjectSpec.from_cm(*table_ii[5])
    a = load_gripper("two-finger", obj=obj).run(plan.phi_r_rad, plan.M_r_Nm)
    g = load_gripper("two-finger", obj=obj)
    b = g.run(plan.phi_r_rad, plan.M_r_Nm)
    c = g.run(plan.phi_r_rad, plan.M_r_Nm)  # run() resets: the same gripper again
    for f in dataclasses.fields(a):
        va, vb, vc = getattr(a, f.name), getattr(b, f.name), getattr(c, f.name)
        assert np.array_equal(va, vb), f.name
        assert np.array_equal(vb, vc), f.name


def test_nan_reference_names_the_joint() -> None:
    g = load_gripper("two-finger")
    g.reset()
    with pytest.raises(SimulationError, match=r"torque_ref_Nm\[forefinger\] is nan at t = 0 s"):
        g.step(np.zeros(2), np.array([0.0, np.nan]))
    with pytest.raises(SimulationError, match=r"phi_ref_rad: expected 2 values"):
        g.step(np.zeros(3), np.zeros(2))


def test_nan_state_names_the_variable() -> None:
    g = load_gripper("two-finger", obj=ObjectSpec.from_cm(1.5, 0.0, 4.75))
    g.reset()
    x = g.state
    x[5] = np.inf  # V_A of the forefinger
    with pytest.raises(SimulationError, match=r"state V_A_m3\[forefinger\] is inf"):
        g.set_state(x)


def test_blow_up_during_integration_names_state_and_time() -> None:
    g = load_gripper("two-finger")
    g.reset()
    for _ in range(3):
        g.step(np.zeros(2), np.zeros(2))
    x = g.state
    x[g.state_names.index("object_vx_m_per_s")] = 1e200  # finite, but it runs away
    g.set_state(x)
    with pytest.raises(SimulationError, match=r"t = 0\.04 s: state object_vx_m_per_s = 1e\+200 ran away"):
        g.step(np.zeros(2), np.zeros(2))


@pytest.mark.parametrize(("valve_mode", "fuzzy"), [("binary", True), ("pwm", False), ("pwm", True)])
def test_controller_variants_complete_the_planned_grasp(
    plan, planned, params_dict, valve_mode, fuzzy
) -> None:
    params_dict["controller"]["fuzzy_adaptation"] = fuzzy
    g = load_gripper(params_dict, obj=planned, valve_mode=valve_mode)
    tr = g.run(plan.phi_r_rad, plan.M_r_Nm)
    hold = slice(int(plan.k_PDE[0]) - 50, int(plan.k_PDE[0]))  # the last 0.5 s of the hold
    assert np.all(tr.mode[hold] == "torque")
    assert np.all(np.abs(tr.torque_Nm[hold] - plan.timing.grasp_torque_Nm) < 0.01)
    assert not tr.contact[-1].any()
    assert np.all(tr.phi_rad[-1] < np.radians(1.0))  # released and open
