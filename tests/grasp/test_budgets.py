"""Simulation budgets checked before a run from its parameters, and during it (runner.check_budget,
loop._within_budget); exit code 3, the message naming the keys."""

from __future__ import annotations

import math

import pytest

from petrigrasp.errors import BudgetExceeded
from petrigrasp.grasp.loop import _within_budget
from petrigrasp.grasp.runner import check_budget, run
from petrigrasp.grasp.scenario import load_scenario
from tests.paths import SCENARIOS

SCENARIO = SCENARIOS / "scenario-1.yaml"


def test_a_stiff_light_object_is_refused_before_the_run_naming_its_keys() -> None:
    sc = load_scenario(SCENARIO)
    stiff = sc.with_object(mass_kg=1e-6, k_F_N_per_m=1e7)
    cost = check_budget(stiff, None)
    assert sc.sample_time_s is not None
    # RK4 is stable to h * lambda ~ 2.8 and the contact mode is lambda = sqrt(k / m): at least this many steps
    assert cost.steps_per_sample >= sc.sample_time_s * math.sqrt(1e7 / 1e-6) / 2.8
    assert cost.steps_per_sample > 100 * check_budget(sc, None).steps_per_sample
    with pytest.raises(BudgetExceeded, match=r"object\.k_F_N_per_m over object\.mass_kg") as info:
        check_budget(stiff, 1.0)
    assert info.value.exit_code == 3
    assert "--time-budget" in (info.value.hint or "")


def test_the_bundled_scenario_is_within_the_default_budget() -> None:
    cost = check_budget(load_scenario(SCENARIO), 120.0)
    assert cost.least_s < 1.0


def test_a_run_is_refused_before_it_starts() -> None:
    with pytest.raises(BudgetExceeded, match=r"samples .*gripper\.sample_time_s"):
        run(load_scenario(SCENARIO), True, time_budget_s=1e-3)


def test_the_loop_stops_a_run_past_its_budget_or_predicted_far_beyond_it() -> None:
    _within_budget(1.0, 32, 100, 10.0)  # on pace for 3 s
    with pytest.raises(BudgetExceeded, match="about 31 s for all"):
        _within_budget(1.0, 32, 1000, 10.0)  # on pace for 31 s, more than twice the budget
    _within_budget(1.0, 16, 1000, 10.0)  # too early to predict from
    with pytest.raises(BudgetExceeded):
        _within_budget(11.0, 16, 1000, 10.0)
