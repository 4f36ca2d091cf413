"""Formatting of simulation results: ``simulate`` and ``compare`` as text, Markdown and JSON (the paper's
Tables III and IV beside ours, differences marked), the trace CSV and the sweep CSV. No simulation
happens here; everything reads ``RunResult`` / row dictionaries (``grasp.paper.annotate`` adds the
paper's values).
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from petrigrasp.grasp.metrics import series
from petrigrasp.io.output import write_atomic


# -- simulate ----------------------------------------------------------------------------------------
def phases_text(p: Sequence[int]) -> str:
    return "[" + " ".join(str(x) for x in p) + "]"


def feedback_text(row: dict[str, Any]) -> str:
    """The feedback to the superior level in words (``grasp.metrics.FEEDBACK_KINDS``)."""
    from petrigrasp.grasp.metrics import FEEDBACK_KINDS

    return FEEDBACK_KINDS.get(row.get("feedback_kind") or "phase3_not_reached", "phase 3 not reached")


def verdict_text(row: dict[str, Any]) -> str:
    """The physical verdict in words: 'grasped', or what kept the run from counting as a grasp."""
    if row["grasped"]:
        return "grasped"
    o = row["outcome"]
    why = []
    if row["held_s"] < o["min_hold_s"]:
        why.append(f"held {row['held_s']:.2f} s < {o['min_hold_s']:g} s")
    if not row["released"]:
        why.append("not released")
    if row["moved_cm"] > o["max_move_cm"]:
        why.append(f"moved {row['moved_cm']:.2f} cm > {o['max_move_cm']:g} cm")
    lift = row.get("lift")
    if lift is not None and not lift["held"] and lift["slip_mm"] is not None:
        why.append(f"lift probe: slid {lift['slip_mm']:.1f} mm > {o['lift_max_slip_mm']:g} mm")
    return "not grasped (" + ", ".join(why) + ")"


def lift_lines(row: dict[str, Any]) -> list[str]:
    lift = row.get("lift")
    if lift is None:
        return []
    if lift["slip_mm"] is None:
        return ["  lift probe          not run (nothing held)"]
    return [
        f"  lift probe          {'held' if lift['held'] else 'NOT held'}: from t = {lift['t_s']:.2f} s, "
        f"support removed, gravity along {lift['direction']}: the object moved {lift['slip_mm']:.2f} mm"
    ]


def validity_lines(row: dict[str, Any]) -> list[str]:
    """The run's validity: within what the model represents, or why not (grasp.validity)."""
    if "valid" not in row:
        return []
    lim = row["validity"]
    frac, lim_frac = row["max_penetration_fraction"], lim["max_penetration_fraction"]
    head = (
        f"  validity            {'valid' if row['valid'] else 'INVALID'} (deepest penetration "
        f"{frac:.2f} of the radius, limit {lim_frac:g}; "
        f"torque beyond the actuators at most {lim['max_saturation_s']:g} s)"
    )
    lines = [head]
    if not row["valid"]:
        lines += [f"    {why}" for why in row["invalid_reason"].split("; ")]
    return lines


def outcome_rule(o: dict[str, Any]) -> str:
    lift = (
        f", and held {o['lift_s']:g} s with the support removed and gravity along +y within "
        f"{o['lift_max_slip_mm']:g} mm"
        if o.get("lift_probe")
        else ""
    )
    return (
        f"all fingers touching with >= {o['min_force_N']:g} N summed and mu_s x that >= "
        f"{o['load_margin']:g} m g for >= {o['min_hold_s']:g} s, released at the end, object moved <= "
        f"{o['max_move_cm']:g} cm{lift}"
    )


def render_simulate(row: dict[str, Any], fmt: str = "text") -> str:
    if fmt == "json":
        return json.dumps(row, indent=2)
    lines = [
        f"scenario {row['scenario']} ({'with' if row['coordination'] else 'without'} coordination; "
        f"net '{row['net']}', rules '{row['rules']}')",
        f"  phases reached      {phases_text(row['phases'])}",
        f"  minimal aim [1 3 5] {'reached' if row['complete'] else 'NOT reached'}",
    ]
    if row["phase3_not_reached"]:
        alarm = "; FALSE ALARM: the object was grasped" if row["false_alarm"] else ""
        lines.append(f"  feedback            {feedback_text(row)} ({row['feedback']}){alarm}")
    lines += [
        f"  n_uP (eq. 22)       {row['n_uP']}",
        f"  n_uV (eq. 21)       {row['n_uV']:g}",
        f"  dx / dy             {row['dx_cm']:.3f} / {row['dy_cm']:.3f} cm (net; slid on the support "
        f"{row['slip_x_cm']:.3f} / {row['slip_y_cm']:.3f} cm)",
        f"  Q_e (eq. 20)        {row['Q_e']:.3f}  (angles {row['Q_phi']:.3f}, "
        f"torques {row['Q_M']:.3f}; K_R = {row['K_R_rad_per_Nm']:g} rad/Nm)",
        f"  per time            valves open {row['valve_open_s']:.3f} s (n_uV t_a), pump "
        f"{row['pump_reversals_per_s']:.3f} changes/s (n_uP / simulated s), Q_e RMS "
        f"{row['Q_e_rms']:.5f} (per joint and sample)",
        f"  physical verdict    {verdict_text(row)}",
        f"  held / moved        all fingers holding together {row['held_s']:.2f} s; "
        f"{'released' if row['released'] else 'still touching'} at the end; object moved "
        f"{row['moved_cm']:.3f} cm",
        *lift_lines(row),
        f"  verdict rule        {outcome_rule(row['outcome'])}",
        *validity_lines(row),
        f"  simulated           {row['simulated_s']:.2f} s ({row['samples']} samples of {row['t_a_s']:g} s)",
        f"  duration_s          {row['duration_s']:.3f} (wall clock)",
    ]
    p = row.get("paper")
    if p:
        table = "III" if row["coordination"] else "IV"
        lines.append(
            f"  paper (Table {table}) phases {phases_text(p['phases'])}, n_uP {p['n_uP']}, "
            f"n_uV {p['n_uV']}, dx/dy {p['dx_cm']}/{p['dy_cm']} cm, Q_e {p['Q_e']}"
        )
    return "\n".join(lines)


# -- compare -----------------------------------------------------------------------------------------
_COLUMNS = (
    "scenario",
    "variant",
    "LC",
    "phases",
    "aim",
    "n_uP",
    "n_uV",
    "dx cm",
    "dy cm",
    "Q_e",
    "grasped",
    "held s",
    "moved cm",
    "valid",
)


def _cells(r: dict[str, Any]) -> list[str]:
    p = r.get("paper") or {}
    d = set(r.get("differs", ()))

    def pair(ours: str, paper: Any, key: str) -> str:
        mark = ("*" if key in ("phases", "complete") else "!") if key in d else ""
        return f"{ours}{mark} ({paper})" if p else ours

    def num(key: str, spec: str) -> str:
        return pair(format(r[key], spec), p.get(key), key)

    aim = "yes" if r["complete"] else "no"
    return [
        str(r["scenario"]),
        str(r.get("variant", "")),
        "on" if r["coordination"] else "off",
        pair(phases_text(r["phases"]), phases_text(p["phases"]) if p else "", "phases"),
        pair(aim, ("yes" if p.get("complete") else "no") if p else "", "complete"),
        num("n_uP", "d"),
        num("n_uV", "g"),
        num("dx_cm", ".3f"),
        num("dy_cm", ".3f"),
        num("Q_e", ".2f"),
        "yes" if r["grasped"] else "no",
        f"{r['held_s']:.2f}",
        f"{r['moved_cm']:.3f}",
        ("yes" if r["valid"] else "no") if "valid" in r else "",
    ]


LEGEND = (
    "ours (paper). '*': phases or minimal aim differ from the paper; '!': the change that "
    "coordination brings to this criterion goes the other way than in the paper (or is below 0.5 % on "
    "one side only). 'grasped': our physical verdict from the simulation's true contact forces, "
    "beside the phase logic; 'held s': the longest time all fingers held the object together; "
    "'moved cm': the largest distance of the object's centre from its start; 'valid': the run stays "
    "within what the model represents (docs/scenarios.md, 'Validity'). "
    "Why ours differs where it does: docs/scenarios.md ('Where ours differs, and why')."
)


def render_compare(rows: list[dict[str, Any]], fmt: str = "text") -> str:
    """The rows in the order they ran (per scenario: every variant, then the baseline)."""
    if fmt == "json":
        return json.dumps({"rows": rows}, indent=2)
    k_r = sorted({r["K_R_rad_per_Nm"] for r in rows})
    head = (
        f"Tables III (LC on) and IV (LC off): ours beside the paper's; Q_e with K_R = "
        f"{', '.join(f'{x:g}' for x in k_r)} rad/Nm"
    )
    table = [list(_COLUMNS)] + [_cells(r) for r in rows]
    feedback = [
        f"{r['scenario']} ({r.get('variant', 'LC on' if r['coordination'] else 'LC off')}): "
        f"{feedback_text(r)} -> reported to the superior level"
        + (" (FALSE ALARM: the object was grasped)" if r["false_alarm"] else "")
        for r in rows
        if r["phase3_not_reached"]
    ]
    rules = sorted({outcome_rule(r["outcome"]) for r in rows})
    invalid = [
        f"scenario {r.get('paper_scenario') or r['scenario']} "
        f"(LC {'on' if r['coordination'] else 'off'}): INVALID: {r['invalid_reason']}"
        for r in rows
        if r.get("valid") is False
    ]
    feedback = [f"grasped = {x}" for x in rules] + feedback + invalid
    if fmt == "markdown":
        out = [f"**{head}**", "", "| " + " | ".join(table[0]) + " |", "|" + "---|" * len(table[0])]
        out += ["| " + " | ".join(c.replace("*", r"\*") for c in row) + " |" for row in table[1:]]
        out += ["", LEGEND]
        out += [f"- {f}" for f in feedback]
        return "\n".join(out)
    widths = [max(len(row[i]) for row in table) for i in range(len(table[0]))]
    out = [head, ""]
    for n, row in enumerate(table):
        out.append("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip())
        if n == 0:
            out.append("  ".join("-" * w for w in widths))
    out += ["", LEGEND, *feedback]
    return "\n".join(out)


# -- the trace CSV -----------------------------------------------------------------------------------
def write_trace_csv(result: Any, path: str | Path) -> Path:
    """``trace_csv`` written to ``path``."""
    write_atomic(path, trace_csv(result))
    return Path(path)


def trace_csv(result: Any) -> str:
    """One row per sample k: time, per joint the references, modified references, angle, torque, the
    estimate, contact (detected and true), phase, valve and the physics of its actuator and link (the
    chamber pressure p_A, the link's normal force F_n and friction force F_t on the object, its
    contact's friction state: none, stick or slip); the pump command, the valve-block pressure p_VB, the
    object position and the support's friction force and state. The physics columns are the plant
    sample y[k]'s, as the angles; the pump and valve the commands held from k (as the metrics count)."""
    tr = result.trace
    s = series(tr, result.coordination)
    joints = tr.joints
    part = list(tr.participating)
    y = [r.plant for r in tr.records]

    def stack(name: str, dtype: Any = float) -> np.ndarray:
        return np.array([np.asarray(getattr(p, name)) for p in y], dtype=dtype)

    p_A, p_VB = stack("pressure_Pa") / 1e5, stack("pressure_vb_Pa") / 1e5
    F_n, F_t, slip = stack("contact_force_N"), stack("friction_force_N"), stack("slipping", bool)
    F_sup, sup_slip = stack("support_force_N"), stack("support_slipping", bool)
    head = ["k", "t_s"]
    per = (
        "phi_r_deg",
        "M_r_Nm",
        "phi_s_deg",
        "M_s_Nm",
        "phi_deg",
        "M_Nm",
        "M_est_Nm",
        "contact",
        "contact_true",
        "phase",
        "valve",
        "p_A_bar",
        "F_n_N",
        "F_t_N",
        "friction",
    )
    for j in joints:
        head += [f"{j}.{c}" for c in per]
    head += ["pump", "p_VB_bar", "object_x_cm", "object_y_cm", "support_Fx_N", "support_Fy_N", "support"]
    buf = io.StringIO(newline="")
    w = csv.writer(buf)
    w.writerow(head)
    for i in range(len(tr)):
        row: list[Any] = [int(tr.k[i]), f"{s.t_s[i]:.6g}"]
        for c, j in enumerate(joints):
            phase = int(s.phases[i, part.index(j)]) if j in part else ""
            state = "none" if F_n[i, c] <= 0.0 else "slip" if slip[i, c] else "stick"
            row += [
                f"{math.degrees(s.phi_r[i, c]):.6g}",
                f"{s.M_r[i, c]:.6g}",
                f"{math.degrees(s.phi_s[i, c]):.6g}",
                f"{s.M_s[i, c]:.6g}",
                f"{math.degrees(s.phi[i, c]):.6g}",
                f"{s.M[i, c]:.6g}",
                f"{s.M_est[i, c]:.6g}",
                int(s.contact[i, c]),
                int(s.contact_true[i, c]),
                phase,
                f"{s.valve[i, c]:.6g}",
                f"{p_A[i, c]:.9g}",
                f"{F_n[i, c]:.9g}",
                f"{F_t[i, c]:.9g}",
                state,
            ]
        x, yc = s.object_xy_m[i] * 100
        row += [
            f"{s.pump[i]:.6g}",
            f"{p_VB[i]:.9g}",
            f"{x:.6g}",
            f"{yc:.6g}",
            f"{F_sup[i, 0]:.9g}",
            f"{F_sup[i, 1]:.9g}",
            "slip" if sup_slip[i] else "stick",
        ]
        w.writerow(row)
    return buf.getvalue()


# -- the sweep CSV -----------------------------------------------------------------------------------
SWEEP_COLUMNS = (
    "scenario",
    "variant",
    "net",
    "rules",
    "coordination",
    "phases",
    "complete",
    "phase3_not_reached",
    "feedback_kind",
    "false_alarm",
    "grasped",
    "held_s",
    "released",
    "moved_cm",
    "n_uP",
    "n_uV",
    "dx_cm",
    "dy_cm",
    "slip_x_cm",
    "slip_y_cm",
    "Q_e",
    "Q_e_rms",
    "valve_open_s",
    "pump_reversals_per_s",
    "valid",
    "invalid_reason",
    "saturated",
    "lift_held",
    "lift_slip_mm",
    "error",
)


def write_sweep_csv(rows: Sequence[dict[str, Any]], keys: Sequence[str], path: str | Path) -> Path:
    """``sweep_csv`` written to ``path``."""
    write_atomic(path, sweep_csv(rows, keys))
    return Path(path)


def sweep_csv(rows: Sequence[dict[str, Any]], keys: Sequence[str]) -> str:
    """One row per run: the varied keys, then ``SWEEP_COLUMNS`` (``variant`` is "baseline" for the
    uncoordinated run)."""
    buf = io.StringIO(newline="")
    w = csv.writer(buf)
    w.writerow([*keys, *SWEEP_COLUMNS])
    for r in rows:
        vals = []
        lift = r.get("lift") or {}
        for c in SWEEP_COLUMNS:
            v = lift.get(c[5:]) if c.startswith("lift_") else r.get(c)
            if c == "coordination":
                v = "on" if v else "off"
            elif c == "phases" and v is not None:
                v = " ".join(str(x) for x in v)
            elif c == "saturated" and v is not None:  # joint:shortfall_Nm:duration_s, ';' between joints
                v = ";".join(f"{x['joint']}:{x['shortfall_Nm']:.6g}:{x['duration_s']:.6g}" for x in v)
            elif isinstance(v, float):
                v = f"{v:.6g}"
            vals.append("" if v is None else v)
        w.writerow([*(f"{r['vary'][k]:g}" for k in keys), *vals])
    return buf.getvalue()
