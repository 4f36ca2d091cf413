"""Eqs. 18-22 against small traces computed by hand."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from petrigrasp.grasp.metrics import (
    Outcome,
    distance_cm,
    evaluate,
    excursion_cm,
    longest_run,
    n_uP,
    n_uV,
    net_displacement_cm,
    q_e,
)
from petrigrasp.grasp.trace import RunTrace, SampleRecord


def test_n_uP_counts_direction_changes() -> None:
    # eq. 22: |sign(u[k+1]) - sign(u[k])|: 0 -> + (1), + -> + (0), + -> - (2), - -> 0 (1), 0 -> - (1)
    assert n_uP([0.0, 0.3, 0.6, -0.2, 0.0, -0.5]) == 1 + 0 + 2 + 1 + 1
    assert n_uP([0.0, 0.0, 0.0]) == 0
    assert n_uP([0.4]) == 0
    assert n_uP([]) == 0
    assert n_uP([1.0, -1.0, 1.0, -1.0]) == 6


def test_n_uV_sums_valve_positions() -> None:
    valves = [[0, 1], [1, 1], [1, 0], [0, 0]]  # eq. 21: 1 + 2 + 1 + 0
    assert n_uV(valves) == 4.0
    assert n_uV([[0.25, 0.5]]) == 0.75  # PWM: the summed duty


def test_q_e_of_a_two_sample_trace() -> None:
    # two samples, one joint: dphi = (0.1, -0.2) rad, dM = (0.01, 0.0) Nm * K_R = 10 -> (0.1, 0)
    phi_ref = np.array([[0.3], [0.2]])
    phi = np.array([[0.2], [0.4]])
    M_ref = np.array([[0.02], [0.05]])
    M = np.array([[0.01], [0.05]])
    q, q_phi, q_M = q_e(phi_ref, phi, M_ref, M, 10.0)
    assert q == pytest.approx(math.sqrt(0.01 + 0.04 + 0.01))
    assert q_phi == pytest.approx(math.sqrt(0.05))
    assert q_M == pytest.approx(0.1)


def test_net_displacement_is_where_the_object_ended() -> None:
    # out 2 mm along x and back to 0.5 mm; 1 mm down along y and left there
    xy = np.array([[0.0, 0.05], [0.002, 0.049], [0.0005, 0.049]])
    assert net_displacement_cm(xy) == pytest.approx((0.05, 0.1))
    assert excursion_cm(xy) == pytest.approx((0.2, 0.1))


def test_excursion_and_runs() -> None:
    xy = np.array([[0.0, 0.05], [0.001, 0.049], [-0.0005, 0.052]])
    assert excursion_cm(xy) == pytest.approx((0.1, 0.2))
    assert longest_run(np.array([1, 1, 0, 1, 1, 1, 0], dtype=bool)) == 3


@dataclass(frozen=True)
class _S:  # the plant sample attributes the metrics read
    phi_rad: tuple[float, ...]
    torque_Nm: tuple[float, ...]
    torque_est_Nm: tuple[float, ...]
    contact: tuple[bool, ...]
    contact_true: tuple[bool, ...]
    valve: tuple[float, ...]
    pump: float
    object_xy_m: tuple[float, float]
    contact_force_N: tuple[float, ...] = (0.0,)


def _trace(phases: list[int], events: tuple = ()) -> RunTrace:
    # one joint, k = 1, 2; plant y[1] (reset), y[2]; the final sample holds u[2]
    ys = [
        _S((0.0,), (0.0,), (0.0,), (False,), (False,), (0.0,), 0.0, (0.0, 0.05)),
        _S((0.1,), (0.02,), (0.02,), (True,), (True,), (1.0,), 0.5, (0.0, 0.051), (1.0,)),
    ]
    final = _S((0.15,), (0.03,), (0.03,), (True,), (True,), (1.0,), -0.4, (0.001, 0.052), (1.0,))
    recs = tuple(
        SampleRecord(
            k=k,
            t_s=0.01 * (k - 1),
            contact=(ys[k - 1].contact[0],),
            signals=(),
            phases=(phases[k - 1],),
            phase_places=("x",),
            fired=(),
            marking=(),
            phi_s=(0.2 * k,),
            M_s=(0.01 * k,),
            defined=(),
            plant=ys[k - 1],
        )
        for k in (1, 2)
    )
    return RunTrace(
        ("j",),
        ("j",),
        ("j",),
        (),
        (),
        recs,
        events,
        {},
        np.array([[0.2], [0.3]]),
        np.array([[0.0], [0.05]]),
        0.01,
        final,
    )


def test_evaluate_aligns_references_measurements_and_commands() -> None:
    tr = _trace([1, 3])
    lc = evaluate(tr, True, 10.0)
    # with LC: dphi = (0.2 - 0, 0.4 - 0.1), dM = 10 * (0.01 - 0, 0.02 - 0.02)
    assert lc.Q_e == pytest.approx(math.sqrt(0.04 + 0.09 + 0.01 + 0.0))
    # without: the plan phi_r = (0.2, 0.3), M_r = (0, 0.05): dphi = (0.2, 0.2), dM = (0, 0.3)
    no = evaluate(tr, False, 10.0)
    assert no.Q_e == pytest.approx(math.sqrt(0.04 + 0.04 + 0.0 + 0.09))
    # u[1] = the command in y[2] (valve 1, pump +0.5), u[2] in the final sample (valve 1, pump -0.4)
    assert lc.n_uV == 2.0
    assert lc.n_uP == 2
    assert lc.dx_cm == pytest.approx(0.1)
    assert lc.dy_cm == pytest.approx(0.2)
    assert lc.phases == (1, 3)
    assert not lc.complete
    assert not lc.phase3_not_reached
    assert lc.held_s == pytest.approx(0.01)
    assert not lc.released
    assert not lc.grasped


def _forces_trace(
    forces: list[tuple[float, float, float]], final_touch: bool, xy: list[tuple[float, float]], failed: bool
) -> RunTrace:
    """Three joints (thumb; a two-link finger f1, f2), one sample per force row, t_a = 0.1 s."""
    from petrigrasp.grasp.trace import PHASE3_NOT_REACHED, Event

    z = (0.0, 0.0, 0.0)
    ys = [
        _S(z, z, z, (True,) * 3, tuple(f > 0 for f in fs), z, 0.0, p, fs)
        for fs, p in zip(forces, xy, strict=True)
    ]
    final = _S(z, z, z, (final_touch,) * 3, (final_touch,) * 3, z, 0.0, xy[-1], z)
    recs = tuple(
        SampleRecord(
            k=k,
            t_s=0.1 * (k - 1),
            contact=(True,) * 3,
            signals=(),
            phases=(3, 3, 3),
            phase_places=("g",) * 3,
            fired=(),
            marking=(),
            phi_s=z,
            M_s=z,
            defined=(),
            plant=ys[k - 1],
        )
        for k in range(1, len(ys) + 1)
    )
    events = (Event(2, PHASE3_NOT_REACHED, "dropped"),) if failed else ()
    joints = ("thumb", "f1", "f2")
    return RunTrace(
        joints,
        joints,
        joints,
        (),
        (),
        recs,
        events,
        {},
        np.zeros((len(ys), 3)),
        np.zeros((len(ys), 3)),
        0.1,
        final,
    )


def test_the_physical_verdict_of_hand_made_forces() -> None:
    fingers = {"thumb": ("thumb",), "finger": ("f1", "f2")}
    still = [(0.0, 0.05)] * 6
    # summed forces per sample: 0, 0.9, 0.9 (f2 alone carries the finger), 0.5 (below 0.8), 1.0, 1.0
    forces = [
        (0.0, 0.0, 0.0),
        (0.45, 0.45, 0.0),
        (0.45, 0.0, 0.45),
        (0.25, 0.25, 0.0),
        (0.5, 0.2, 0.3),
        (0.5, 0.5, 0.0),
    ]
    m = evaluate(_forces_trace(forces, False, still, False), True, 10.0, Outcome(0.8, 0.2, 1.0), fingers)
    assert m.held_s == pytest.approx(0.2)
    assert m.grasped
    assert m.released
    assert m.moved_cm == 0.0
    # the two links taken as two fingers: one of them touches nothing in samples 2, 3 and 6
    m = evaluate(_forces_trace(forces, False, still, False), True, 10.0, Outcome(0.8, 0.2, 1.0))
    assert m.held_s == pytest.approx(0.1)
    assert not m.grasped  # sample 5 only
    m = evaluate(_forces_trace(forces, False, still, False), True, 10.0, Outcome(0.8, 0.3, 1.0), fingers)
    assert not m.grasped  # 0.2 s < 0.3 s
    assert not evaluate(
        _forces_trace(forces, True, still, False), True, 10.0, Outcome(0.8, 0.2, 1.0), fingers
    ).grasped  # not released
    moved = [(0.0, 0.05)] * 5 + [(0.006, 0.058)]  # 1.0 cm from the start
    m = evaluate(_forces_trace(forces, False, moved, False), True, 10.0, Outcome(0.8, 0.2, 0.99), fingers)
    assert m.moved_cm == pytest.approx(1.0)
    assert not m.grasped


def test_false_alarm_is_a_failure_reported_for_a_grasped_object() -> None:
    fingers = {"thumb": ("thumb",), "finger": ("f1", "f2")}
    held = [(0.5, 0.5, 0.0)] * 4
    m = evaluate(
        _forces_trace(held, False, [(0.0, 0.05)] * 4, True), True, 10.0, Outcome(0.8, 0.2, 1.0), fingers
    )
    assert m.phase3_not_reached
    assert m.grasped
    assert m.false_alarm
    lost = [(0.5, 0.5, 0.0), (0.0, 0.3, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)]
    m = evaluate(
        _forces_trace(lost, False, [(0.0, 0.05)] * 4, True), True, 10.0, Outcome(0.8, 0.2, 1.0), fingers
    )
    assert m.phase3_not_reached
    assert not m.grasped
    assert not m.false_alarm  # the feedback is true


def test_distance_is_euclidean() -> None:
    assert distance_cm(np.array([[0.0, 0.0], [0.003, 0.004], [0.001, 0.0]])) == pytest.approx(0.5)
