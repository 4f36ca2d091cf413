"""The evaluation criteria of Tables III and IV (paper eqs. 18-22) from a run's trace.

Sample alignment (k = 1..k_max, as the paper counts): at sample k the coordinator read the plant sample
y[k] (angles phi, joint torques M, contact) and issued the references w[k]; the controller computed
u[k] = (u_P, u_V) from them and held it for one t_a. So

- eqs. 18, 19: dphi[k] = phi_w[k] - phi[k], dM[k] = (M_w[k] - M[k]) K_R with w = (phi_s, M_s) when the
  coordination is active, else the planned (phi_r, M_r); M is the true joint (contact) torque of the
  simulation, the control variable y of Fig. 4;
- eq. 20: Q_e = sqrt(sum over joints and k of dphi^2 + dM^2), angles in rad, K_R in rad/Nm;
- eq. 21: n_uV = sum over joints and k of u_V[k] (binary valves: the number of open valve-samples; PWM:
  the summed duty);
- eq. 22: n_uP = sum_{k=1}^{k_max-1} |sign(u_P[k+1]) - sign(u_P[k])|: a pump start or stop counts 1, a
  reversal 2;
- normalised forms that do not grow with the number of samples, so runs at different t_a compare:
  ``valve_open_s`` = n_uV t_a (the summed time valves stood open, s), ``Q_e_rms`` = sqrt(sum over
  joints and k of dphi^2 + dM^2 / (samples x joints)) = Q_e / sqrt(samples x joints) (the per-sample,
  per-joint RMS of eq. 20's deviations, same units), ``pump_reversals_per_s`` = n_uP / (samples t_a)
  (eq. 22's direction changes per simulated second);
- dx, dy: the net displacement of the object centre from its initial position to the end of the run,
  per axis, in cm (the "undesired movement of the object during the grasp": where the grasp left it);
  beside them slip_x, slip_y: the distance the object slid on its support along each axis (path
  length), which an object that is pushed one way and back shows although its net displacement is
  small;

Phases reached and the paper's feedback come from the net (coordinating or observing); "complete" is the
paper's minimal aim, phases 1, 3 and 5 reached. Beside the phase logic, the physical verdict from the
simulation's true contact forces (``Outcome`` holds its stated thresholds): the object counts as
**grasped** when every participating finger touched it, their normal forces summed to at least
``min_force_N`` and their friction mu_s sum F_n to at least ``load_margin`` times the object's own
weight m g, for at least ``min_hold_s`` without a break; no finger touched it at the end (released);
its centre never moved more than ``max_move_cm`` from where it stood; and (``lift_probe``, default on)
the lift probe held: a branch of the run from the middle of the hold, with the support taken away and
gravity turned into the hand's plane, away from the palm, moves the object less than
``lift_max_slip_mm`` in ``lift_s`` (``runner.lift_probe``). Fingertips grazing the object with a few
mNm are not holding it. A **false alarm** is the feedback "phase 3 not reached" from a run whose
object was grasped: the superior level is told of a failure that did not happen. (The phases alone
cannot tell: a grasp whose object is squeezed out of the fingertips after phase 3 still ends in phase 5,
phases [1 3 5], and its feedback is true.)

This module reads the trace's plant samples through attributes only; it never imports the simulator.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from petrigrasp.grasp.trace import RunTrace
from petrigrasp.grasp.values import ArrayValue

MINIMAL_AIM = (1, 3, 5)
# What the feedback tells the superior level: phase 3 (all joints together) was never reached, or it was
# and a contact was lost in it before the release (the object dropped or squeezed out after the grasp).
FEEDBACK_KINDS = {
    "phase3_not_reached": "phase 3 not reached",
    "contact_lost": "contact lost in phase 3 before the release",
}


@dataclass(frozen=True)
class Outcome:
    """The thresholds of the physical verdict (a scenario's ``outcome`` section; docs/scenarios.md)."""

    min_force_N: float = 0.8  # all fingers touching, their normal forces summing to at least this ...
    min_hold_s: float = 1.0  # ... for at least this long
    max_move_cm: float = 1.0  # the object's centre stays within this distance of its start
    load_margin: float = 1.0  # ... and their friction mu_s sum F_n at least this many times m g
    lift_probe: bool = True  # "grasped" also needs the lift probe (the support removed) to hold
    lift_s: float = 0.5  # how long the probe lasts
    lift_max_slip_mm: float = 3.0  # how far the object may move in the hand during it


@dataclass(frozen=True)
class Metrics:
    phases: tuple[int, ...]
    complete: bool  # the minimal aim: phases 1, 3 and 5 reached
    phase3_not_reached: bool  # the paper's feedback to the superior level
    feedback: str | None
    feedback_kind: str | None  # FEEDBACK_KINDS: the grasp never completed, or the object was lost after it
    n_uP: int  # eq. 22
    n_uV: float  # eq. 21
    dx_cm: float  # |net displacement| along x
    dy_cm: float
    slip_x_cm: float  # the distance slid on the support along x (path length)
    slip_y_cm: float
    Q_e: float  # eq. 20
    Q_phi: float  # the angle part of Q_e: sqrt(sum dphi^2)
    Q_M: float  # the torque part: sqrt(sum dM^2), weighted by K_R
    Q_e_rms: float  # Q_e / sqrt(samples x joints): the RMS deviation per joint and sample
    valve_open_s: float  # n_uV t_a: the summed valve-open time, s
    pump_reversals_per_s: float  # n_uP / (samples t_a)
    K_R_rad_per_Nm: float
    samples: int
    held_s: float  # longest time all participating fingers touched with >= min_force_N summed
    released: bool  # no finger touches the object at the end
    moved_cm: float  # the largest distance of the object's centre from its start
    grasped: bool  # the physical verdict: held >= min_hold_s, released, moved <= max_move_cm (and the lift)
    false_alarm: bool  # "phase 3 not reached" reported although the object was grasped
    hold_window: tuple[int, int] | None = None  # (first row, rows) of the longest hold; None: none
    lift: Lift | None = None  # the lift probe's result (None: not run)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["phases"] = list(self.phases)
        return d

    def with_lift(self, lift: Lift) -> Metrics:
        """The verdict with the lift probe's result: grasped only if the probe held too."""
        grasped = self.grasped and lift.held
        return replace(self, lift=lift, grasped=grasped, false_alarm=self.phase3_not_reached and grasped)


@dataclass(frozen=True)
class Lift:
    """The lift probe: the support removed and gravity turned into the hand's plane, from the middle of
    the hold (``runner.lift_probe``)."""

    held: bool  # the object stayed within lift_max_slip_mm of where it was held
    slip_mm: float | None  # the largest distance it moved from there (None: nothing was held to lift)
    direction: str  # the in-plane direction of gravity during the probe
    t_s: float | None = None  # the snapshot the probe branched from

    def to_dict(self) -> dict[str, Any]:
        return {
            "held": self.held,
            "slip_mm": None if self.slip_mm is None else round(self.slip_mm, 6),
            "direction": self.direction,
            "t_s": self.t_s,
        }


# -- the equations, on plain arrays ------------------------------------------------------------------
def n_uP(pump: Sequence[float] | np.ndarray) -> int:
    """Eq. 22: the summed changes of the pump direction, |sign(u_P[k+1]) - sign(u_P[k])|."""
    s = np.sign(np.asarray(pump, dtype=float))
    return int(np.abs(np.diff(s)).sum()) if s.size > 1 else 0


def n_uV(valves: Sequence[Sequence[float]] | np.ndarray) -> float:
    """Eq. 21: the sum of all valve positions over joints and samples."""
    return float(np.asarray(valves, dtype=float).sum())


def q_e(
    phi_ref: np.ndarray, phi: np.ndarray, M_ref: np.ndarray, M: np.ndarray, K_R: float
) -> tuple[float, float, float]:
    """Eqs. 18-20 on (samples x joints) arrays: (Q_e, angle part, weighted torque part)."""
    dphi = np.asarray(phi_ref, dtype=float) - np.asarray(phi, dtype=float)
    dM = (np.asarray(M_ref, dtype=float) - np.asarray(M, dtype=float)) * float(K_R)
    s_phi = float(np.sum(dphi * dphi))
    s_M = float(np.sum(dM * dM))
    return float(np.sqrt(s_phi + s_M)), float(np.sqrt(s_phi)), float(np.sqrt(s_M))


def excursion_cm(xy_m: np.ndarray) -> tuple[float, float]:
    """The largest |x - x0| and |y - y0| of a (samples x 2) position series in metres, in cm."""
    xy = np.asarray(xy_m, dtype=float).reshape(-1, 2)
    if xy.shape[0] == 0:
        return 0.0, 0.0
    d = np.abs(xy - xy[0]).max(axis=0) * 100.0
    return float(d[0]), float(d[1])


def net_displacement_cm(xy_m: np.ndarray) -> tuple[float, float]:
    """|x_end - x0| and |y_end - y0| of a (samples x 2) position series in metres, in cm."""
    xy = np.asarray(xy_m, dtype=float).reshape(-1, 2)
    if xy.shape[0] == 0:
        return 0.0, 0.0
    d = np.abs(xy[-1] - xy[0]) * 100.0
    return float(d[0]), float(d[1])


def distance_cm(xy_m: np.ndarray) -> float:
    """The largest distance of a (samples x 2) position series in metres from its first row, in cm."""
    xy = np.asarray(xy_m, dtype=float).reshape(-1, 2)
    return float(np.hypot(*(xy - xy[0]).T).max() * 100.0) if xy.shape[0] else 0.0


def longest_run(mask: np.ndarray) -> int:
    """The longest run of consecutive True values."""
    return longest_stretch(mask)[1]


def longest_stretch(mask: np.ndarray) -> tuple[int, int]:
    """(first index, length) of the longest run of consecutive True values (the first of equal ones)."""
    best = (0, 0)
    cur = 0
    for i, v in enumerate(np.asarray(mask, dtype=bool).tolist()):
        cur = cur + 1 if v else 0
        if cur > best[1]:
            best = (i - cur + 1, cur)
    return best


# -- from a run's trace ------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Series(ArrayValue):
    """The arrays the metrics read, aligned on k = 1..k_max (samples x joints of the plan)."""

    t_s: np.ndarray
    phi_w: np.ndarray  # the reference of eq. 18 (phi_s with coordination, else phi_r)
    M_w: np.ndarray
    phi_r: np.ndarray
    M_r: np.ndarray
    phi_s: np.ndarray
    M_s: np.ndarray
    phi: np.ndarray  # measured y[k]
    M: np.ndarray  # true joint torque
    M_est: np.ndarray
    contact: np.ndarray  # detected, all plan joints
    contact_true: np.ndarray
    force: np.ndarray  # true normal force of each joint's link on the object
    pump: np.ndarray  # u_P[k], held after sample k
    valve: np.ndarray  # u_V[k]
    object_xy_m: np.ndarray  # y[k], plus the final state as the last row (k_max + 1 rows)
    phases: np.ndarray  # participating joints
    part_cols: np.ndarray  # plan columns of the participating joints


def series(trace: RunTrace, coordination: bool) -> Series:
    """Stack the trace's plant samples; needs the plant samples (``closed_loop`` records them)."""
    recs = trace.records
    if not recs:
        raise ValueError("the trace is empty")
    if trace.final_plant is None or any(r.plant is None for r in recs):
        raise ValueError("the trace has no plant samples (run it with closed_loop)")
    y = [r.plant for r in recs]
    after = [*y[1:], trace.final_plant]  # the sample following k holds the command u[k]

    def stack(samples: Sequence[Any], name: str, dtype: Any = float) -> np.ndarray:
        return np.array([np.asarray(getattr(s, name)) for s in samples], dtype=dtype)

    n = len(recs)
    phi_r = np.asarray(trace.phi_r[:n], dtype=float)
    M_r = np.asarray(trace.M_r[:n], dtype=float)
    phi_s, M_s = np.asarray(trace.phi_s), np.asarray(trace.M_s)
    cols = np.array([trace.joints.index(p) for p in trace.participating], dtype=np.int64)
    return Series(
        t_s=np.asarray(trace.t_s),
        phi_w=phi_s if coordination else phi_r,
        M_w=M_s if coordination else M_r,
        phi_r=phi_r,
        M_r=M_r,
        phi_s=phi_s,
        M_s=M_s,
        phi=stack(y, "phi_rad"),
        M=stack(y, "torque_Nm"),
        M_est=stack(y, "torque_est_Nm"),
        contact=stack(y, "contact", bool),
        contact_true=stack(y, "contact_true", bool),
        force=stack(y, "contact_force_N"),
        pump=stack(after, "pump"),
        valve=stack(after, "valve"),
        object_xy_m=stack([*y, trace.final_plant], "object_xy_m"),
        phases=np.asarray(trace.phases),
        part_cols=cols,
    )


def finger_forces(
    trace: RunTrace, force: np.ndarray, fingers: Mapping[str, Sequence[str]] | None
) -> np.ndarray:
    """(samples x participating fingers): the normal force each finger with a participating joint
    presses on the object, summed over all its links. ``fingers`` maps finger -> joints (None: every
    joint is a finger of its own)."""
    groups = [tuple(js) for js in fingers.values()] if fingers else [(j,) for j in trace.joints]
    part = set(trace.participating)
    cols = [[trace.joints.index(j) for j in js] for js in groups if part & set(js)]
    return np.stack([force[:, c].sum(axis=1) for c in cols], axis=1)


def feedback_kind_of(trace: RunTrace, k: int) -> str:
    """``contact_lost`` when every participating joint was in phase 3 together at a sample up to ``k``
    (the sample of the feedback), else ``phase3_not_reached``."""
    grasped_at = next((r.k for r in trace.records if r.phases and all(p == 3 for p in r.phases)), None)
    return "contact_lost" if grasped_at is not None and grasped_at <= k else "phase3_not_reached"


def evaluate(
    trace: RunTrace,
    coordination: bool,
    K_R_rad_per_Nm: float,
    outcome: Outcome = Outcome(),
    fingers: Mapping[str, Sequence[str]] | None = None,
    load: tuple[float, float] | None = None,
) -> Metrics:
    """Tables III/IV's criteria and the physical verdict for one run (see the module doc); ``load`` is
    the object's (weight m g in N, finger friction mu_s), for the hold's load criterion."""
    s = series(trace, coordination)
    q, q_phi, q_M = q_e(s.phi_w, s.phi, s.M_w, s.M, K_R_rad_per_Nm)
    n_p, n_v = n_uP(s.pump), n_uV(s.valve)
    simulated_s = len(trace) * trace.t_a_s
    dx, dy = net_displacement_cm(s.object_xy_m)
    slip = np.asarray(getattr(trace.final_plant, "support_slip_m", (0.0, 0.0)), dtype=float) * 100.0
    phases = trace.phases_reached()
    event = next((e for e in trace.events if e.kind == "phase3_not_reached"), None)
    feedback = event.message if event is not None else None
    feedback_kind = None if event is None else feedback_kind_of(trace, event.k)
    F = finger_forces(trace, s.force, fingers)
    pressing = (F > 0.0).all(axis=1) & (F.sum(axis=1) >= outcome.min_force_N)
    if load is not None:  # friction can carry the object's weight, with the stated margin
        weight_N, mu_s = load
        pressing &= mu_s * F.sum(axis=1) >= outcome.load_margin * weight_N
    start, held = longest_stretch(pressing)
    held_s = held * trace.t_a_s
    released = not bool(np.asarray(trace.final_plant.contact_true, dtype=bool).any())
    moved = distance_cm(s.object_xy_m)
    complete = set(MINIMAL_AIM) <= set(phases)
    grasped = (
        held >= math.ceil(outcome.min_hold_s / trace.t_a_s - 1e-9)
        and released
        and moved <= outcome.max_move_cm
    )
    return Metrics(
        phases=phases,
        complete=complete,
        phase3_not_reached=trace.failed,
        feedback=feedback,
        feedback_kind=feedback_kind,
        n_uP=n_p,
        n_uV=n_v,
        dx_cm=dx,
        dy_cm=dy,
        slip_x_cm=float(slip[0]),
        slip_y_cm=float(slip[1]),
        Q_e=q,
        Q_phi=q_phi,
        Q_M=q_M,
        Q_e_rms=q / math.sqrt(max(s.phi.size, 1)),
        valve_open_s=n_v * trace.t_a_s,
        pump_reversals_per_s=n_p / simulated_s if simulated_s > 0 else 0.0,
        K_R_rad_per_Nm=float(K_R_rad_per_Nm),
        samples=len(trace),
        held_s=held_s,
        released=released,
        moved_cm=moved,
        grasped=grasped,
        false_alarm=trace.failed and grasped,
        hold_window=(start, held) if held else None,
    )
