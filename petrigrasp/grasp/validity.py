"""Whether a run stays within what the simulation can model (a scenario's ``validity`` section).

A run is **invalid** when its physics leaves the model's reach, whatever its verdict: a finger or the
palm penetrating the object deeper than ``max_penetration_fraction`` of its radius (the penalty contact
is a small-deformation law), opposed fingers intersecting each other or a finger's axis passing through
the palm (neither contact is modelled), the object leaving the reach of a finger that could reach it at
the start (squeezed out through the fingers), or a joint's torque reference above what its actuator can
deliver at the pump's stall pressure (p_max D - M_0 - k_el phi) for longer than ``max_saturation_s``
(``saturated``: the joint, the median shortfall M_w - M over the longest such stretch, and its
duration).

The geometry and the actuators' capacity come from the simulator (``simulator.run_geometry``,
``simulator.torque_capacity_Nm``) through the runner; this module only compares them with the limits.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from petrigrasp.grasp.metrics import Series

BELOW_PALM_TOLERANCE_M = 1e-6  # a link's axis at 90 deg lies on the palm line: round-off is not a crossing


@dataclass(frozen=True)
class ValidityLimits:
    """The limits of a valid run (docs/scenarios.md, "Validity")."""

    max_penetration_fraction: float = 0.3  # of the object's radius, by a finger link or the palm
    max_saturation_s: float = 0.1  # a torque reference above the actuator's capacity at most this long


@dataclass(frozen=True)
class Saturation:
    joint: str
    shortfall_Nm: float  # the median of M_w - M over the longest stretch above the capacity
    duration_s: float  # the longest such stretch

    def to_dict(self) -> dict[str, Any]:
        return {
            "joint": self.joint,
            "shortfall_Nm": round(self.shortfall_Nm, 6),
            "duration_s": round(self.duration_s, 6),
        }


@dataclass(frozen=True)
class Validity:
    valid: bool
    reasons: tuple[str, ...]
    saturated: tuple[Saturation, ...]
    max_penetration_fraction: float  # observed: the deepest overlap over the radius

    @property
    def invalid_reason(self) -> str | None:
        return "; ".join(self.reasons) if self.reasons else None


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, length) of every run of True."""
    out, start = [], None
    for i, v in enumerate([*np.asarray(mask, dtype=bool).tolist(), False]):
        if v and start is None:
            start = i
        elif not v and start is not None:
            out.append((start, i - start))
            start = None
    return out


def assess(
    s: Series,
    geometry: Any,
    capacity_Nm: np.ndarray,
    radius_m: float,
    joints: Sequence[str],
    t_a_s: float,
    limits: ValidityLimits = ValidityLimits(),
) -> Validity:
    """The validity of a run from its series, its geometry (``simulator.RunGeometry`` over the same
    samples) and each joint's torque capacity [k, joint]."""
    reasons: list[str] = []
    pen = np.asarray(geometry.penetration_m)
    palm = np.asarray(geometry.palm_penetration_m)
    deepest = float(max(pen.max(initial=0.0), palm.max(initial=0.0)))
    frac = deepest / radius_m
    if frac > limits.max_penetration_fraction:
        if pen.size and pen.max() >= palm.max(initial=0.0):
            k, lk = (int(i) for i in np.unravel_index(int(np.argmax(pen)), pen.shape))
            who = f"the {joints[lk]} link"
        else:
            k, who = int(np.argmax(palm)), "the palm"
        reasons.append(
            f"{who} penetrates the object {deepest * 1e3:.1f} mm, {frac:.2f} of its radius "
            f"(limit {limits.max_penetration_fraction:g}) at t = {s.t_s[k]:.2f} s"
        )
    clear = np.asarray(geometry.finger_clearance_m)
    if clear.size and clear.min() < 0.0:
        k = int(np.argmin(clear))
        reasons.append(
            f"opposed fingers intersect ({-clear[k] * 1e3:.1f} mm at t = {s.t_s[k]:.2f} s; "
            "finger-finger contact is not modelled)"
        )
    below = np.asarray(geometry.below_palm_m)
    if below.size and below.max() > BELOW_PALM_TOLERANCE_M:
        k = int(np.argmax(below))
        reasons.append(
            f"a finger passes through the palm ({below[k] * 1e3:.1f} mm at t = {s.t_s[k]:.2f} s; "
            "finger-palm contact is not modelled)"
        )
    excess = np.asarray(geometry.reach_excess_m)
    for f, name in enumerate(geometry.finger_names):
        if excess[0, f] <= 0.0 and excess[:, f].max() > 0.0:
            k = int(np.argmax(excess[:, f] > 0.0))
            reasons.append(
                f"the object leaves the {name}'s reach at t = {s.t_s[k]:.2f} s (squeezed out of the hand)"
            )
    saturated = []
    for c in s.part_cols.tolist():
        over = (s.M_w[:, c] > capacity_Nm[:, c]) & (s.M_w[:, c] > 0.0)
        runs = _runs(over)
        if not runs:
            continue
        start, length = max(runs, key=lambda r: r[1])
        duration = length * t_a_s
        if duration > limits.max_saturation_s + 1e-12:
            stretch = slice(start, start + length)
            shortfall = float(np.median(s.M_w[stretch, c] - s.M[stretch, c]))
            saturated.append(Saturation(joints[c], shortfall, duration))
            reasons.append(
                f"the {joints[c]} torque reference exceeds its actuator's capacity at the pump's "
                f"stall pressure for {duration:.2f} s (from t = {s.t_s[start]:.2f} s, median "
                f"shortfall {shortfall:.3f} Nm; limit {limits.max_saturation_s:g} s)"
            )
    return Validity(not reasons, tuple(reasons), tuple(saturated), frac)
