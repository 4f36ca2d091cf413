"""Formatting of simulation results: ``simulate`` and ``compare`` as text, Markdown and JSON (the paper's
Tables III and IV beside ours, differences marked), the trace CSV, the Fig.-3-like plot of a run and the
sweep's robustness map. No simulation happens here; everything reads ``RunResult`` / row dictionaries.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from petrigrasp.metrics import MINIMAL_AIM, series

# The paper's Tables III (with the low-level coordination, LC) and IV (without):
# scenario -> (phases, n_uP, n_uV, dx cm, dy cm, Q_e)
PAPER_TABLE_III: dict[int, tuple[tuple[int, ...], int, int, float, float, float]] = {
    1: ((1, 3, 5), 13, 32, 0.0, 0.7, 7.49),
    2: ((1,), 13, 40, 0.0, 0.0, 1.76),
    3: ((1, 3, 5), 12, 28, 0.0, 0.48, 10.80),
    4: ((1, 3, 5), 10, 40, 0.0, 0.63, 9.04),
    5: ((1, 2, 3, 5), 13, 40, 0.06, 0.74, 9.10),
    6: ((1, 2, 3, 5), 6, 26, 0.03, 0.6, 11.18),
}
PAPER_TABLE_IV: dict[int, tuple[tuple[int, ...], int, int, float, float, float]] = {
    1: ((1, 3, 5), 11, 40, 0.0, 0.71, 8.61),
    2: ((1,), 13, 40, 0.0, 0.0, 10.31),
    3: ((1, 3, 5), 12, 40, 0.0, 0.80, 11.89),
    4: ((1, 3, 5), 12, 48, 0.0, 0.58, 9.78),
    5: ((1, 3), 16, 48, 0.06, 0.67, 11.13),
    6: ((1, 3), 8, 28, 0.04, 0.87, 11.40),
}
METRICS = ("n_uP", "n_uV", "dx_cm", "dy_cm", "Q_e")
EQUAL_TOLERANCE = 0.005  # relative: changes smaller than 0.5 % count as "unchanged" when comparing directions


def paper_row(scenario: int | None, coordination: bool) -> dict[str, Any] | None:
    if scenario is None:
        return None
    table = PAPER_TABLE_III if coordination else PAPER_TABLE_IV
    if scenario not in table:
        return None
    phases, nup, nuv, dx, dy, q = table[scenario]
    return {"phases": list(phases), "complete": set(MINIMAL_AIM) <= set(phases), "n_uP": nup, "n_uV": nuv,
            "dx_cm": dx, "dy_cm": dy, "Q_e": q}


def _direction(with_lc: float, without: float) -> int:
    scale = max(abs(with_lc), abs(without), 1e-12)
    if abs(with_lc - without) <= EQUAL_TOLERANCE * scale:
        return 0
    return 1 if with_lc > without else -1


def annotate(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Add the paper's values and the differences to simulate rows (in place; returns them).

    ``differs`` lists what is qualitatively different from the paper: ``phases`` (another set of phases),
    ``complete`` (minimal aim), and for a metric the direction of the change coordination brings
    (``Q_e`` when ours rises with LC and the paper's falls, or one of them is unchanged)."""
    by_key = {(r["scenario"], r["coordination"]): r for r in rows}
    for r in rows:
        p = paper_row(r.get("paper_scenario"), r["coordination"])
        r["paper"] = p
        differs: list[str] = []
        if p is not None:
            if list(r["phases"]) != p["phases"]:
                differs.append("phases")
            if r["complete"] != p["complete"]:
                differs.append("complete")
            other = by_key.get((r["scenario"], not r["coordination"]))
            p_other = paper_row(r.get("paper_scenario"), not r["coordination"])
            if other is not None and p_other is not None:
                lc, no = (r, other) if r["coordination"] else (other, r)
                plc, pno = (p, p_other) if r["coordination"] else (p_other, p)
                for m in METRICS:
                    if _direction(lc[m], no[m]) != _direction(plc[m], pno[m]):
                        differs.append(m)
        r["differs"] = differs
    return rows


# -- simulate ----------------------------------------------------------------------------------------
def _phases(p: Sequence[int]) -> str:
    return "[" + " ".join(str(x) for x in p) + "]"


def render_simulate(row: dict[str, Any], fmt: str = "text") -> str:
    if fmt == "json":
        return json.dumps(row, indent=2)
    lines = [f"scenario {row['scenario']} ({'with' if row['coordination'] else 'without'} coordination; "
             f"net '{row['net']}', rules '{row['rules']}')",
             f"  phases reached      {_phases(row['phases'])}",
             f"  minimal aim [1 3 5] {'reached' if row['complete'] else 'NOT reached'}"]
    if row["phase3_not_reached"]:
        lines.append(f"  feedback            phase 3 not reached ({row['feedback']})")
    lines += [f"  n_uP (eq. 22)       {row['n_uP']}",
              f"  n_uV (eq. 21)       {row['n_uV']:g}",
              f"  dx / dy             {row['dx_cm']:.3f} / {row['dy_cm']:.3f} cm",
              f"  Q_e (eq. 20)        {row['Q_e']:.3f}  (angles {row['Q_phi']:.3f}, "
              f"torques {row['Q_M']:.3f}; K_R = {row['K_R_rad_per_Nm']:g} rad/Nm)",
              f"  physical outcome    all fingers on the object for {row['held_s']:.2f} s; "
              f"{'released' if row['released'] else 'still touching'} at the end",
              f"  simulated           {row['simulated_s']:.2f} s ({row['samples']} samples of "
              f"{row['t_a_s']:g} s)",
              f"  duration_s          {row['duration_s']:.3f} (wall clock)"]
    p = row.get("paper")
    if p:
        table = "III" if row["coordination"] else "IV"
        lines.append(f"  paper (Table {table}) phases {_phases(p['phases'])}, n_uP {p['n_uP']}, "
                     f"n_uV {p['n_uV']}, dx/dy {p['dx_cm']}/{p['dy_cm']} cm, Q_e {p['Q_e']}")
    return "\n".join(lines)


# -- compare -----------------------------------------------------------------------------------------
_COLUMNS = ("scenario", "LC", "phases", "aim", "n_uP", "n_uV", "dx cm", "dy cm", "Q_e", "held s")


def _cells(r: dict[str, Any]) -> list[str]:
    p = r.get("paper") or {}
    d = set(r.get("differs", ()))

    def pair(ours: str, paper: Any, key: str) -> str:
        mark = ("*" if key in ("phases", "complete") else "!") if key in d else ""
        return f"{ours}{mark} ({paper})" if p else ours

    def num(key: str, spec: str) -> str:
        return pair(format(r[key], spec), p.get(key), key)

    aim = "yes" if r["complete"] else "no"
    return [str(r.get("paper_scenario") or r["scenario"]), "on" if r["coordination"] else "off",
            pair(_phases(r["phases"]), _phases(p["phases"]) if p else "", "phases"),
            pair(aim, ("yes" if p.get("complete") else "no") if p else "", "complete"),
            num("n_uP", "d"), num("n_uV", "g"), num("dx_cm", ".3f"), num("dy_cm", ".3f"), num("Q_e", ".2f"),
            f"{r['held_s']:.2f}"]


LEGEND = ("ours (paper). '*': phases or minimal aim differ from the paper; '!': the change that "
          "coordination brings to this criterion goes the other way than in the paper (or is below 0.5 % on "
          "one side only). "
          "'held s': time all fingers touched the object together (true contact), our physical outcome. "
          "Why ours differs where it does: docs/scenarios.md ('Where ours differs, and why').")


def render_compare(rows: list[dict[str, Any]], fmt: str = "text") -> str:
    rows = sorted(rows, key=lambda r: (r.get("paper_scenario") or 99, r["scenario"], not r["coordination"]))
    if fmt == "json":
        return json.dumps({"rows": rows}, indent=2)
    k_r = sorted({r["K_R_rad_per_Nm"] for r in rows})
    head = (f"Tables III (LC on) and IV (LC off): ours beside the paper's; Q_e with K_R = "
            f"{', '.join(f'{x:g}' for x in k_r)} rad/Nm")
    table = [list(_COLUMNS)] + [_cells(r) for r in rows]
    feedback = [f"scenario {r.get('paper_scenario') or r['scenario']} "
                f"(LC {'on' if r['coordination'] else 'off'}): phase 3 not reached -> reported to the "
                "superior level"
                for r in rows if r["phase3_not_reached"]]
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
    """One row per sample k: time, per joint the references, modified references, angle, torque, the
    estimate, contact (detected and true), phase and valve; the pump command; the object position."""
    tr = result.trace
    s = series(tr, result.coordination)
    joints = tr.joints
    part = list(tr.participating)
    head = ["k", "t_s"]
    per = ("phi_r_deg", "M_r_Nm", "phi_s_deg", "M_s_Nm", "phi_deg", "M_Nm", "M_est_Nm", "contact",
           "contact_true", "phase", "valve")
    for j in joints:
        head += [f"{j}.{c}" for c in per]
    head += ["pump", "object_x_cm", "object_y_cm"]
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(head)
        for i in range(len(tr)):
            row: list[Any] = [int(tr.k[i]), f"{s.t_s[i]:.6g}"]
            for c, j in enumerate(joints):
                phase = int(s.phases[i, part.index(j)]) if j in part else ""
                row += [f"{math.degrees(s.phi_r[i, c]):.6g}", f"{s.M_r[i, c]:.6g}",
                        f"{math.degrees(s.phi_s[i, c]):.6g}", f"{s.M_s[i, c]:.6g}",
                        f"{math.degrees(s.phi[i, c]):.6g}", f"{s.M[i, c]:.6g}", f"{s.M_est[i, c]:.6g}",
                        int(s.contact[i, c]), int(s.contact_true[i, c]), phase, f"{s.valve[i, c]:.6g}"]
            x, y = s.object_xy_m[i] * 100
            row += [f"{s.pump[i]:.6g}", f"{x:.6g}", f"{y:.6g}"]
            w.writerow(row)
    return path


# -- plots -------------------------------------------------------------------------------------------
def _pyplot() -> Any:
    try:
        import matplotlib
    except ImportError:
        from petrigrasp.errors import InputError

        raise InputError("plots need matplotlib (pip install 'petrigrasp[plot]')") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_run(result: Any, path: str | Path) -> Path:
    """Fig.-3-like: per joint the planned, modified and actual angle and torque, contact detected vs
    true with the phase, the valve; the pump command below."""
    plt = _pyplot()
    tr = result.trace
    s = series(tr, result.coordination)
    joints = tr.joints
    part = list(tr.participating)
    n = len(joints)
    fig, axes = plt.subplots(5, n, sharex=True, figsize=(5.2 * n, 10), squeeze=False)
    t = s.t_s
    for c, j in enumerate(joints):
        a, b, d, v, p = axes[:, c]
        a.plot(t, np.degrees(s.phi_r[:, c]), "-.", color="0.45", label=r"$\varphi_r$ planned")
        a.plot(t, np.degrees(s.phi_s[:, c]), "-", color="C0", label=r"$\varphi_s$ modified")
        a.plot(t, np.degrees(s.phi[:, c]), "-", color="C1", lw=1, label=r"$\varphi$ actual")
        a.set_ylabel("angle [deg]")
        a.set_title(j)
        b.plot(t, s.M_r[:, c] * 1e3, "-.", color="0.45", label="$M_r$ planned")
        b.plot(t, s.M_s[:, c] * 1e3, "-", color="C3", label="$M_s$ modified")
        b.plot(t, s.M[:, c] * 1e3, "-", color="C1", lw=1, label="$M$ actual")
        b.plot(t, s.M_est[:, c] * 1e3, ":", color="C2", lw=1, label=r"$\hat M_z$ estimate")
        b.set_ylabel("torque [mNm]")
        d.step(t, s.contact_true[:, c].astype(int) * 0.9, where="post", color="0.5", label="contact (true)")
        d.step(t, s.contact[:, c].astype(int), where="post", color="k", label="C detected")
        if j in part:
            d.step(t, s.phases[:, part.index(j)] / 5.0, where="post", color="C2", alpha=0.8,
                   label="phase / 5")
        d.set_ylabel("contact / phase")
        d.set_ylim(-0.1, 1.15)
        v.step(t, s.valve[:, c], where="post", color="C4", label="$u_V$")
        v.set_ylabel("valve")
        p.step(t, s.pump, where="post", color="C5", label="$u_P$")
        p.set_ylabel("pump")
        p.set_xlabel("t [s]")
        for ax in (a, b, d, v, p):
            ax.grid(alpha=0.3)
            ax.legend(loc="upper right", fontsize=7)
    m = result.metrics
    fig.suptitle(f"{result.scenario.name}, coordination {'on' if result.coordination else 'off'}: phases "
                 f"{_phases(m.phases)}, Q_e {m.Q_e:.2f}, n_uP {m.n_uP}, n_uV {m.n_uV:g}, "
                 f"dx/dy {m.dx_cm:.3f}/{m.dy_cm:.3f} cm")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_robustness(rows: Iterable[dict[str, Any]], keys: Sequence[str], path: str | Path) -> Path:
    """The sweep's map: minimal aim reached over the first two varied keys (the fraction over any further
    keys), with and without coordination side by side."""
    plt = _pyplot()
    rows = list(rows)
    kx = keys[0]
    ky = keys[1] if len(keys) > 1 else None
    xs = sorted({r["vary"][kx] for r in rows})
    ys = sorted({r["vary"][ky] for r in rows}) if ky else [0.0]
    modes = [m for m in (True, False) if any(r["coordination"] is m for r in rows)]
    fig, axes = plt.subplots(1, len(modes), figsize=(5.5 * len(modes), 4.6), squeeze=False)
    im = None
    for ax, mode in zip(axes[0], modes, strict=True):
        grid = np.full((len(ys), len(xs)), np.nan)
        count = np.zeros_like(grid)
        for r in rows:
            if r["coordination"] is not mode or r.get("error"):
                continue
            i = ys.index(r["vary"][ky]) if ky else 0
            jx = xs.index(r["vary"][kx])
            grid[i, jx] = (0.0 if np.isnan(grid[i, jx]) else grid[i, jx]) + float(r["complete"])
            count[i, jx] += 1
        with np.errstate(invalid="ignore"):
            frac = grid / count
        dx = (xs[1] - xs[0]) / 2 if len(xs) > 1 else 0.5
        dy = (ys[1] - ys[0]) / 2 if len(ys) > 1 else 0.5
        im = ax.imshow(frac, origin="lower", aspect="auto", cmap="RdYlGn", vmin=0, vmax=1,
                       extent=(xs[0] - dx, xs[-1] + dx, ys[0] - dy, ys[-1] + dy))
        ax.set_xlabel(kx)
        ax.set_ylabel(ky or "")
        ax.set_title(f"coordination {'on' if mode else 'off'}: minimal aim [1 3 5] reached")
    if im is not None:
        fig.colorbar(im, ax=axes[0].tolist(), label="fraction reached")
    path = Path(path)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
