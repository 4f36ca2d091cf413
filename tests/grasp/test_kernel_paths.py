"""The compiled plant and the numpy reference agree on whole scenarios: all six of Table II, with and
without coordination, and the five-finger hand (15 joints, per-finger contact detection, the balanced
grasp torques) for the first 250 samples, through contact, the wait and phase 3. The metrics are equal
(phases, n_uP, n_uV, dx, dy, Q_e as reported, the physical verdict) and the trajectories agree to 1e-9
of each quantity's range (observed: about 1e-14); the discrete sequences (contact, mode, valves, phases)
are identical."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from petrigrasp.grasp.runner import run
from petrigrasp.grasp.scenario import load_scenario
from simulator import jit, load_params

SCEN = Path(__file__).resolve().parents[2] / "scenarios"
KEYS = (
    "phases",
    "complete",
    "n_uP",
    "n_uV",
    "dx_cm",
    "dy_cm",
    "Q_e",
    "Q_phi",
    "Q_M",
    "held_s",
    "released",
    "grasped",
    "false_alarm",
    "moved_cm",
)
REL = 1e-9
needs_numba = pytest.mark.skipif(not jit.load(), reason="numba does not import")


def _run(monkeypatch, scenario, coordination: bool, kernel: str, k_max: int | None = None):
    monkeypatch.setenv(jit.ENV, kernel)
    return run(scenario, coordination, k_max)


def _agree(monkeypatch, scenario, coordination: bool, k_max: int | None = None) -> tuple:
    a = _run(monkeypatch, scenario, coordination, "compiled", k_max)
    b = _run(monkeypatch, scenario, coordination, "numpy", k_max)
    da, db = a.to_dict(), b.to_dict()
    assert {k: da[k] for k in KEYS} == {k: db[k] for k in KEYS}, (scenario.name, coordination)
    assert da["valid"] == db["valid"]
    assert da["invalid_reason"] == db["invalid_reason"]
    la, lb = da["lift"], db["lift"]  # the lift probe: a branch on the same kernel, the world repacked
    assert (la is None) == (lb is None)
    if la is not None:
        assert la["held"] == lb["held"]
        assert la["t_s"] == lb["t_s"]
        assert (la["slip_mm"] is None) == (lb["slip_mm"] is None)
        if la["slip_mm"] is not None:
            assert la["slip_mm"] == pytest.approx(lb["slip_mm"], rel=1e-6, abs=1e-9)
    assert a.trace.phases.tolist() == b.trace.phases.tolist()
    for name in ("contact", "mode", "valve", "contact_true"):
        assert np.array_equal(a.trace.plant_series(name), b.trace.plant_series(name)), name
    for name in (
        "phi_rad",
        "torque_Nm",
        "torque_est_Nm",
        "contact_force_N",
        "pressure_Pa",
        "object_xy_m",
        "pump",
        "friction_force_N",
        "support_force_N",
    ):
        va, vb = a.trace.plant_series(name), b.trace.plant_series(name)
        scale = float(np.ptp(vb)) or 1.0
        assert float(np.max(np.abs(va - vb))) <= REL * scale, (scenario.name, coordination, name)
    return a, b


@needs_numba
@pytest.mark.parametrize("n", range(1, 7))
def test_both_paths_agree_on_a_whole_scenario(monkeypatch, n: int) -> None:
    scenario = load_scenario(SCEN / f"scenario-{n}.yaml")
    for coordination in (True, False):
        a, _ = _agree(monkeypatch, scenario, coordination)
        if n != 2:  # scenario 2's object is beyond the thumb's reach
            assert float(np.max(a.trace.plant_series("contact_force_N"))) > 0.1  # the comparison pressed


@needs_numba
def test_both_paths_agree_on_the_five_finger_hand(monkeypatch) -> None:
    scenario = load_scenario(SCEN / "five-finger-1.yaml")
    a, _ = _agree(monkeypatch, scenario, True, k_max=250)
    assert a.metrics.phases[:3] == (1, 2, 3)
    assert len(a.fingers) == 5
    assert len(a.trace.joints) == 15
    contact = a.trace.plant_series("contact")
    on = load_params("five-finger").detection.on_threshold_Nm
    own = a.trace.plant_series("torque_est_Nm").max(axis=0) > on
    for js in a.fingers.values():  # the comparison went through per-finger reports: every finger touched,
        cols = [a.trace.joints.index(j) for j in js]  # its joints reporting together, its distal joint
        assert contact[:, cols].any()
        assert (contact[:, cols] == contact[:, cols[:1]]).all()
        assert own[cols[0]]
        assert not own[cols[-1]]  # without a residual of its own above the threshold


def test_the_commands_tell_the_simulator_how_many_runs_follow(monkeypatch) -> None:
    """``run`` one (auto: numpy for a two-finger grasp), ``compare`` two per scenario (auto: compiled),
    each with the plan's length as the samples per run."""
    from petrigrasp.cli.compare import compare
    from petrigrasp.grasp import runner

    monkeypatch.delenv(jit.ENV, raising=False)
    seen: list[tuple[int, int, str]] = []
    make = runner.make_gripper

    def spy(scenario, samples: int, runs: int = 1):
        g = make(scenario, samples, runs)
        seen.append((samples, runs, g.kernel))
        return g

    monkeypatch.setattr(runner, "make_gripper", spy)
    one = load_scenario(SCEN / "scenario-1.yaml")
    run(one, True, k_max=50)
    assert seen == [(50, 1, "numpy")]
    seen.clear()
    rows = compare([SCEN / "scenario-1.yaml", SCEN / "scenario-2.yaml"])
    k_max = runner.make_plan(one).k_max
    assert len(rows) == 4
    assert [s[:2] for s in seen] == [(k_max, 4)] * 4
    assert {s[2] for s in seen} == ({"compiled"} if jit.load() else {"numpy"})


def test_a_sweep_tells_each_worker_its_share_of_the_runs(monkeypatch) -> None:
    from petrigrasp.grasp import executors
    from petrigrasp.grasp.sweep import parse_vary, sweep

    given: list[int] = []

    def no_runs(fn, tasks, *, jobs=None, scheduler=None, **_):
        given.append(tasks[0][3])
        assert {t[3] for t in tasks} == {given[-1]}
        return iter(())

    monkeypatch.setattr(executors, "run_tasks", no_runs)
    varies = [parse_vary("object.x_cm=-0.2:0.2:5")]
    for jobs, scheduler in ((1, None), (2, None), (4, None), (None, "tcp://127.0.0.1:8786")):
        assert sweep(SCEN / "scenario-1.yaml", varies, (True, False), jobs=jobs, scheduler=scheduler) == []
    assert given == [10, 5, 3, 10]  # 10 runs: all in-process; 5 and 3 per local worker; a cluster's all
