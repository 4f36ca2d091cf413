"""The five-finger hand: the coordination net instantiated over its 15 joints and checked before the run,
the plan for 15 joints, the shipped scenarios (a short run here; the whole comparison is slow)."""

from __future__ import annotations

from pathlib import Path

import pytest

from petrigrasp.grasp.checks import checked
from petrigrasp.grasp.runner import run, run_both
from petrigrasp.grasp.scenario import load_net_ref, load_scenario
from simulator import load_params

SCEN = Path(__file__).resolve().parents[2] / "scenarios"
FIVE = sorted(SCEN.glob("five-finger-*.yaml"))


def test_the_five_finger_scenarios_instantiate_the_nets_over_the_hand() -> None:
    joints = load_params("five-finger").joints
    assert len(FIVE) >= 3
    assert len(joints) == 15
    planned = 0
    for path in FIVE:
        s = load_scenario(path)
        assert s.gripper == "five-finger"
        assert s.coordination is not None
        assert s.coordination.joints == joints  # over: gripper
        assert s.baseline.joints == ("thumb_1", "forefinger_1", "middle_1", "ring_1", "little_1")
        planned += (s.object.radius_cm, s.object.x_cm, s.object.y_cm) == (
            s.planned_object.radius_cm,
            s.planned_object.x_cm,
            s.planned_object.y_cm,
        )
    assert planned == 1  # the planned object and perturbed ones


def test_a_short_coordinated_five_finger_run() -> None:
    """The 15-joint net passes its checks (the run refuses it otherwise), every finger touches and waits
    for the others, all 15 joints enter phase 3 together; about 1.1 s of the grasp."""
    s = load_scenario(SCEN / "five-finger-1.yaml")
    assert s.coordination is not None
    net, rules = load_net_ref(s.coordination)
    assert len(net.joints) == 15
    assert checked(net, rules).exit_code == 0
    r = run(s, True, k_max=110)
    assert r.metrics.phases == (1, 2, 3)
    assert not r.metrics.phase3_not_reached
    k_rc = r.trace.markers["k_RC"]
    assert isinstance(k_rc, tuple)
    for finger, js in r.fingers.items():  # a joint reports its finger's contact: one k_RC per finger
        assert len({k_rc[r.trace.net_joints.index(j)] for j in js}) == 1, finger
    k_sp3 = r.trace.markers["k_SP3"]
    assert isinstance(k_sp3, int)
    assert None not in k_rc
    assert k_sp3 == max(k for k in k_rc if k is not None)
    assert all(p == 3 for p in r.trace.records[k_sp3 - 1].phases)
    import matplotlib.pyplot as plt

    from petrigrasp.report.plots import figure_run

    fig = figure_run(r)
    try:
        assert sum(1 for ax in fig.axes if ax.lines) == 15 * 5 + 1  # a row per finger, a column per joint
        assert [ax.get_title() for ax in fig.axes if ax.get_title()][:4] == [
            "thumb_1",
            "thumb_2",
            "thumb_3",
            "forefinger_1",
        ]
        # grouped by finger: each block of rows is headed by its finger's name, above that finger's joints
        fig.canvas.draw()
        heads = [
            (t.get_text(), t.get_window_extent().y0)
            for ax in fig.axes
            for t in ax.texts
            if t.get_text() in r.fingers
        ]
        assert [h for h, _ in heads] == list(r.fingers)
        for (finger, y), nxt in zip(heads, [*heads[1:], (None, -1.0)], strict=True):
            tops = [ax.get_window_extent().y1 for ax in fig.axes if ax.get_title() in r.fingers[finger]]
            assert len(tops) == 3, finger
            assert all(nxt[1] < top < y for top in tops), finger
    finally:
        plt.close(fig)


@pytest.mark.slow
def test_compare_the_five_finger_scenarios() -> None:
    """What docs/scenarios.md reports: with coordination every grasp reaches [1 2 3 (4) 5] and holds its
    object; without, the first finger squeezes alone and the observer counts the grasp incomplete."""
    for path in FIVE:
        on, off = run_both(load_scenario(path))
        assert on.metrics.complete, path.name
        assert on.metrics.grasped, path.name
        assert not on.metrics.phase3_not_reached, path.name
        assert not off.metrics.complete, path.name
        assert off.metrics.phases == (1, 3), path.name
