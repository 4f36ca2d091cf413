"""The feedback "phase 3 not reached" tells the truth off the six points, and the physical verdict sits
beside the phase logic: grasps that hold their object send no failure, a grasp whose object is
squeezed out of the fingertips does, and fingertips grazing an object do not count as holding it."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from petrigrasp.grasp.runner import make_plan, run
from petrigrasp.grasp.scenario import load_scenario

SCEN = Path(__file__).resolve().parents[2] / "scenarios"


@pytest.fixture(scope="module")
def scenario_1():
    return load_scenario(SCEN / "scenario-1.yaml")


def test_the_plan_starts_its_torque_ramp_at_the_hold_level(scenario_1) -> None:
    plan = make_plan(scenario_1)
    m_hold = scenario_1.coordination.params_dict["M_hold"]
    for j in range(len(plan.joints)):
        k_pc = int(plan.k_PC[j])  # eq. 1 (row k_pc is sample k_PC + 1; row k_pc - 1 still has M_r = 0)
        assert plan.M_r_Nm[k_pc - 1, j] == 0.0
        assert plan.M_r_Nm[k_pc, j] >= m_hold - 1e-12


# Off the six points a ramp from 0 unloads a finger waiting at M_hold below the detection's off-threshold:
# "dropped" would fire for grasps that go on to hold and release their object (x = -0.4 cm, r = 1.5 cm),
# and at x = -0.6 cm, r = 1.8 cm the unloaded finger would slide off.
@pytest.mark.parametrize(("x_cm", "radius_cm"), [(-0.4, 1.5), (-0.6, 1.8)])
def test_grasps_that_hold_their_object_send_no_failure(scenario_1, x_cm: float, radius_cm: float) -> None:
    m = run(scenario_1.with_object(x_cm=x_cm, radius_cm=radius_cm), True).metrics
    assert m.complete
    assert m.grasped
    assert 2 in m.phases
    assert not m.phase3_not_reached
    assert not m.false_alarm


def test_the_cause_a_ramp_restarting_from_zero_raises_the_false_alarm(scenario_1) -> None:
    timing = dict(scenario_1.plan_timing)
    timing["contact_preload_Nm"] = 0.0
    s = replace(scenario_1, plan_timing=tuple(sorted(timing.items()))).with_object(x_cm=-0.4)
    r = run(s, True)
    assert r.metrics.complete
    assert r.metrics.grasped
    assert r.metrics.false_alarm
    assert "dropped[forefinger]" in (r.metrics.feedback or "")


def test_an_object_squeezed_out_of_the_fingertips_is_reported(scenario_1) -> None:
    """At y = 7.3 cm the fingertips close on the object's near half: pressing pushes it outward until
    they only graze it. The net reaches phase 3, the grip is really lost, "dropped" reports it, and the
    verdict agrees (the phases alone end as [1 3 5]: the fingers open and disengage after the loss)."""
    r = run(scenario_1.with_object(y_cm=7.3), True)
    m = r.metrics
    assert m.phase3_not_reached
    assert "dropped" in (m.feedback or "")
    assert not m.grasped
    assert m.held_s < 0.5
    assert not m.false_alarm
    k = next(e for e in r.trace.events if e.kind == "phase3_not_reached").k
    force = np.array([rec.plant.contact_force_N for rec in r.trace.records]).sum(axis=1)
    y = np.array([rec.plant.object_xy_m[1] for rec in r.trace.records])
    assert force[:k].max() > 0.6
    assert force[k - 1] < 0.05  # the grip had been real, and it was gone
    assert y[k - 1] - y[0] > 0.003  # the object had been pushed out by more than 3 mm


@pytest.mark.parametrize("coordination", [True, False])
def test_grazing_fingertips_do_not_hold(scenario_1, coordination: bool) -> None:
    """At y = 7.7 cm the fingertips touch the object with 2-4 mNm for about 2 s, undetected."""
    r = run(scenario_1.with_object(y_cm=7.7), coordination)
    touching = np.array([rec.plant.contact_true for rec in r.trace.records]).all(axis=1)
    assert touching.sum() * r.trace.t_a_s > 1.5  # they do touch, both at once, for a long time ...
    assert r.metrics.phases == (1,)
    assert r.metrics.held_s == 0.0
    assert not r.metrics.grasped  # ... not holding
