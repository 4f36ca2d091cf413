"""What a designer reads after ``compare`` or ``sweep``: per variant (the baseline among them) the check
verdict, how many runs reached the minimal aim, were physically grasped, raised a false alarm, missed an
alarm or passed through phase 4; the medians and interquartile ranges of the effort (eqs. 21, 22), Q_e
(eq. 20) and the object's movement; and paired counts against every other variant on the same points.

Definitions (docs/scenarios.md, "Variant summary"):
- a **missed alarm** is a run whose object was lost or never held (held for less than the verdict's
  ``min_hold_s``, or lost when the lift probe took the support away) and whose net gave no "phase 3 not
  reached" feedback: the superior level is not told of a failure that happened (an object held but not
  released at the end, or moved too far, is not grasped but no such failure);
- a run the simulator flags as outside what it can model (``valid`` false) is counted apart
  (``invalid``); every other count, the medians and the pairs are over the valid runs without an error;
- medians and IQRs are the 25th, 50th and 75th percentiles with linear interpolation;
- ``vs[OTHER]`` pairs the runs of two variants at the same point (or scenario): ``aim_only`` counts the
  points where this variant reaches the minimal aim and OTHER does not, ``other_aim_only`` the reverse;
  ``better``/``worse``/``equal`` compare the object's movement on the points where both reach the aim
  (lower is better; equal within ``EQUAL_WITHIN``), and ``by`` does the same for every metric.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Hashable, Sequence
from typing import Any

import numpy as np

from petrigrasp.grasp.variants import VariantCheck, shown_path

# eqs. 20-22 as the paper sums them, and their forms per time that compare across t_a
METRICS = ("n_uP", "n_uV", "Q_e", "moved_cm", "valve_open_s", "Q_e_rms", "pump_reversals_per_s")
# Differences below these are not told apart: 0.01 mm of movement is below what the sampled object
# position resolves, 0.001 of Q_e below its printed precision; the counts are integers (and the per-time
# forms are counts scaled by one constant of the scenario).
EQUAL_WITHIN = {
    "n_uP": 0.0,
    "n_uV": 0.0,
    "Q_e": 1e-3,
    "moved_cm": 1e-3,
    "valve_open_s": 1e-9,
    "Q_e_rms": 1e-5,
    "pump_reversals_per_s": 1e-9,
}
VS_METRIC = "moved_cm"  # what better / worse / equal of ``vs`` compare: the movement the paper reports


def sweep_point(row: dict[str, Any]) -> Hashable:
    """The point a sweep row belongs to: the scenario and the varied values."""
    return (row.get("scenario"), json.dumps(row.get("vary", {}), sort_keys=True))


def lost_or_never_held(row: dict[str, Any]) -> bool:
    """The run's object was held for less than ``outcome.min_hold_s``, or lost under the lift probe."""
    never = float(row.get("held_s", 0.0)) < float((row.get("outcome") or {}).get("min_hold_s", 0.0))
    lost = (row.get("lift") or {}).get("held") is False
    return not row["grasped"] and (never or lost)


def _stats(values: Sequence[float]) -> tuple[float | None, float | None]:
    if not values:
        return None, None
    a = np.asarray(values, dtype=float)
    q1, med, q3 = np.percentile(a, [25, 50, 75])
    return round(float(med), 6), round(float(q3 - q1), 6)


def _compare(mine: dict[Hashable, dict[str, Any]], other: dict[Hashable, dict[str, Any]]) -> dict[str, Any]:
    common = [p for p in mine if p in other]
    both = [p for p in common if mine[p]["complete"] and other[p]["complete"]]
    by: dict[str, dict[str, int]] = {}
    for m in METRICS:
        counts = {"better": 0, "worse": 0, "equal": 0}
        for p in both:
            d = float(mine[p][m]) - float(other[p][m])
            counts["equal" if abs(d) <= EQUAL_WITHIN[m] else "better" if d < 0 else "worse"] += 1
        by[m] = counts
    return {
        "points": len(common),
        "both_aim": len(both),
        **by[VS_METRIC],
        "aim_only": sum(1 for p in common if mine[p]["complete"] and not other[p]["complete"]),
        "other_aim_only": sum(1 for p in common if other[p]["complete"] and not mine[p]["complete"]),
        "by": by,
    }


def summarize(
    rows: Sequence[dict[str, Any]],
    checks: Sequence[VariantCheck] = (),
    skipped: Sequence[VariantCheck] = (),
    point: Callable[[dict[str, Any]], Hashable] = sweep_point,
) -> dict[str, Any]:
    """The summary (``{"variants": [...]}``, docs/scenarios.md) of ``rows``; ``checks`` are the variants
    that ran, ``skipped`` those whose net failed its checks and did not run."""
    names: list[str] = []
    for r in rows:
        if r["variant"] not in names:
            names.append(r["variant"])
    info = {c.spec.name: c for c in (*checks, *skipped)}
    by_variant = {n: [r for r in rows if r["variant"] == n] for n in names}
    ok_rows = {
        n: [r for r in rs if not r.get("error") and r.get("valid", True)] for n, rs in by_variant.items()
    }
    points = {n: {point(r): r for r in rs} for n, rs in ok_rows.items()}
    out = []
    for n in names:
        rs, good = by_variant[n], ok_rows[n]
        first = rs[0]
        c = info.get(n)
        entry: dict[str, Any] = {
            "name": n,
            "net": first.get("net"),
            "net_file": first.get("net_file"),
            "rules": first.get("rules"),
            "coordination": first.get("coordination"),
            "check": ("pass" if c.passed else "fail (run with --force)")
            if c is not None
            else ("observer" if not first.get("coordination") else "pass"),
            "params": dict(c.params) if c is not None else None,
            "runs": len(rs),
            "errors": sum(1 for r in rs if r.get("error")),
            "invalid": sum(1 for r in rs if not r.get("error") and not r.get("valid", True)),
            "aim": sum(1 for r in good if r["complete"]),
            "grasped": sum(1 for r in good if r["grasped"]),
            "false_alarms": sum(1 for r in good if r["false_alarm"]),
            "missed_alarms": sum(1 for r in good if lost_or_never_held(r) and not r["phase3_not_reached"]),
            "through_phase4": sum(1 for r in good if 4 in r["phases"]),
        }
        stats = {m: _stats([float(r[m]) for r in good]) for m in METRICS}
        entry["median"] = {m: s[0] for m, s in stats.items()}
        entry["iqr"] = {m: s[1] for m, s in stats.items()}
        entry["vs"] = {o: _compare(points[n], points[o]) for o in names if o != n}
        out.append(entry)
    for c in skipped:
        out.append(
            {
                "name": c.spec.name,
                "net": c.net,
                "net_file": shown_path(c.spec.net),
                "rules": c.rules,
                "coordination": True,
                "check": "fail (skipped)",
                "params": dict(c.params),
                "runs": 0,
                "errors": 0,
                "invalid": 0,
                "aim": 0,
                "grasped": 0,
                "false_alarms": 0,
                "missed_alarms": 0,
                "through_phase4": 0,
                "median": dict.fromkeys(METRICS),
                "iqr": dict.fromkeys(METRICS),
                "vs": {},
            }
        )
    return {"variants": out}
