"""The verdict against the load: the hold criterion from the object's weight and friction, and the lift
probe (support removed, gravity in the hand's plane away from the palm) against the capacity computed
here by statics from the contact forces, the finger angles and mu_s (simulator/data/two_finger.yaml)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from petrigrasp.grasp.runner import RunResult, run
from petrigrasp.grasp.scenario import Scenario, load_scenario
from tests.paths import SCENARIOS

MU_S, G = 0.6, 9.81


@pytest.fixture(scope="module")
def scenario_1() -> Scenario:
    return load_scenario(SCENARIOS / "scenario-1.yaml")


def _capacity_kg(r: RunResult) -> float:
    """The largest mass the snapshot's grip carries along +y (statics of the two one-link fingers): each
    link, inclined by phi from the vertical, presses along its normal, which points a little toward the
    palm (-y) by phi; friction along the link carries at most mu_s F_n. So the +y load the grip holds is
    sum F_n (mu_s cos phi + sin phi)."""
    lift = r.metrics.lift
    assert lift is not None
    assert lift.t_s is not None
    snap = next(rec.plant for rec in r.trace.records if abs(rec.plant.t_s - lift.t_s) < 1e-9)
    Fn, phi = np.asarray(snap.contact_force_N), np.asarray(snap.phi_rad)
    return float(np.sum(Fn * (MU_S * np.cos(phi) + np.sin(phi)))) / G


def test_the_lift_probe_fails_above_the_grip_capacity(scenario_1: Scenario) -> None:
    # the probe alone decides here: the hold criterion's load margin is set out of the way
    sc = replace(scenario_1, outcome=replace(scenario_1.outcome, load_margin=0.01))
    light = run(sc, True)
    m_max = _capacity_kg(light)
    assert 0.1 < m_max < 0.2  # about 3x the 50 g object
    assert light.metrics.lift is not None
    assert light.metrics.lift.held
    assert light.metrics.grasped
    for factor, holds in ((0.85, True), (1.15, False)):
        r = run(sc.with_object(mass_kg=round(factor * m_max, 4)), True)
        assert _capacity_kg(r) == pytest.approx(m_max, rel=0.02)  # the grip does not depend on the mass
        lift = r.metrics.lift
        assert lift is not None
        assert lift.held is holds, (factor, lift)
        assert lift.slip_mm is not None
        assert r.metrics.grasped is holds
        if holds:
            assert lift.slip_mm < r.scenario.outcome.lift_max_slip_mm
        else:
            assert lift.slip_mm > 10.0  # it slides out of the hand, not a little farther
    d = light.to_dict()
    assert d["lift"]["held"] is True
    assert d["lift"]["direction"] == "+y"
    assert d["lift"]["slip_mm"] > 0.0


def test_the_hold_criterion_weighs_the_object(scenario_1: Scenario) -> None:
    """At 0.2 kg mu_s sum F_n (0.6 x ~1.7 N) is about half of m g (1.96 N): no sample counts as held."""
    r = run(scenario_1.with_object(mass_kg=0.2), True)
    F = np.array([rec.plant.contact_force_N for rec in r.trace.records]).sum(axis=1)
    assert MU_S * F.max() < 0.2 * G  # by hand: friction cannot carry the weight at any sample
    assert F.max() > scenario_1.outcome.min_force_N  # though the fixed force threshold alone is met
    assert r.metrics.held_s == 0.0
    assert not r.metrics.grasped
    assert r.metrics.lift is not None
    assert not r.metrics.lift.held
    assert r.metrics.lift.slip_mm is None
    assert math.isclose(r.to_dict()["outcome"]["load_margin"], 1.0)
