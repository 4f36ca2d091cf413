"""Model-based contact detection: fires within a stated number of samples of the true contact, never in
free motion."""

from __future__ import annotations

import numpy as np
import pytest

from simulator import ObjectSpec, load_gripper
from simulator.detection import DETECTION_LATENCY_SAMPLES

pytestmark = pytest.mark.usefixtures("kernel")  # both plant implementations (conftest)


def _first(mask: np.ndarray) -> int | None:
    hits = np.flatnonzero(mask)
    return int(hits[0]) if hits.size else None


def _close_onto_object(speed_deg_s: float, valve_mode: str = "binary"):
    """The thumb closes on a ramp from free space onto the object (the forefinger stays open)."""
    g = load_gripper("two-finger", obj=ObjectSpec.from_cm(1.5, 0.0, 4.75), valve_mode=valve_mode)
    g.reset()
    t_a = g.sample_time_s
    samples = [g.step(np.radians([min(speed_deg_s * k * t_a, 30.0), 0.0]), np.zeros(2)) for k in range(200)]
    c = np.array([s.contact[0] for s in samples])
    ct = np.array([s.contact_true[0] for s in samples])
    torque = np.array([s.torque_Nm[0] for s in samples])
    return g, c, ct, torque


@pytest.mark.parametrize("speed_deg_s", [40.0, 80.0, 120.0])  # the plan's closing speed and faster
@pytest.mark.parametrize("valve_mode", ["binary", "pwm"])
def test_free_space_then_contact_within_stated_latency(speed_deg_s: float, valve_mode: str) -> None:
    _, c, ct, _ = _close_onto_object(speed_deg_s, valve_mode)
    k_true, k_det = _first(ct), _first(c)
    assert k_true is not None
    assert k_det is not None
    assert k_true <= k_det <= k_true + DETECTION_LATENCY_SAMPLES
    assert not c[:k_true].any()


@pytest.mark.parametrize("speed_deg_s", [10.0, 20.0])
def test_slow_approach_is_detected_once_the_torque_is_measurable(speed_deg_s: float) -> None:
    """A slow finger touches gently: detection is a torque threshold, so the bound is counted from the
    first sample whose true contact torque exceeds the on-threshold (plus the debounce)."""
    g, c, ct, torque = _close_onto_object(speed_deg_s)
    k_true, k_det = _first(ct), _first(c)
    k_torque = _first(torque > g.params.detection.on_threshold_Nm)
    assert k_true is not None
    assert k_det is not None
    assert k_torque is not None
    assert k_true <= k_det <= k_torque + g.params.detection.debounce_samples + 1
    assert not c[:k_true].any()


def test_never_fires_in_free_motion_under_the_plan(plan) -> None:
    g = load_gripper("two-finger")  # no object
    tr = g.run(plan.phi_r_rad, plan.M_r_Nm)
    assert not tr.contact.any()
    moving = tr.phi_rad > 0.0  # on the open stop the residual is the stop's reaction (negative)
    assert np.abs(tr.torque_est_Nm[moving]).max() < 0.5 * g.params.detection.on_threshold_Nm


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_never_fires_in_free_motion_with_aggressive_references(seed: int) -> None:
    """Random steps over the whole range (but short of the closed stop, where detection is blind)."""
    rng = np.random.default_rng(seed)
    g = load_gripper("two-finger", valve_mode="pwm" if seed == 2 else "binary")
    g.reset()
    ref = np.zeros(2)
    for k in range(300):
        if k % 40 == 0:
            ref = np.radians(rng.uniform(0.0, 85.0, size=2))
        s = g.step(ref, np.zeros(2))
        assert not s.contact.any(), f"false contact at k={k}"


def test_ideal_sensing_reports_the_truth() -> None:
    g = load_gripper("two-finger", obj=ObjectSpec.from_cm(2.25, 0.0, 4.75), contact_sensing="ideal")
    g.reset()
    for k in range(80):
        s = g.step(np.radians([min(40 * k * 0.01, 25.0)] * 2), np.zeros(2))
        assert np.array_equal(s.contact, s.contact_true)
        assert np.array_equal(s.torque_est_Nm, s.torque_Nm)
    assert s.contact.all()
