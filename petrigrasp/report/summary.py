"""The variant summary (``grasp.summary.summarize``) as text, Markdown and JSON."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from petrigrasp.io.output import write_atomic

_COLUMNS = (
    "variant",
    "net",
    "check",
    "runs",
    "invalid",
    "aim",
    "grasped",
    "false alarms",
    "missed alarms",
    "phase 4",
    "moved cm",
    "Q_e",
    "n_uV",
    "n_uP",
    "valve open s",
    "Q_e rms",
    "pump rev/s",
)
_SPEC = {
    "moved_cm": ".3f",
    "Q_e": ".2f",
    "n_uV": ".0f",
    "n_uP": ".0f",
    "valve_open_s": ".2f",
    "Q_e_rms": ".4f",
    "pump_reversals_per_s": ".2f",
}


def _med(v: dict[str, Any], m: str) -> str:
    med, iqr = v["median"][m], v["iqr"][m]
    if med is None:
        return "-"
    return f"{format(med, _SPEC[m])} ({format(iqr, _SPEC[m])})"


def _net(v: dict[str, Any]) -> str:
    f = v.get("net_file")
    name = Path(f).name if f else ""
    return f"{v['net']} ({name}:{v['rules']})" if name else str(v["net"])


def _table(summary: dict[str, Any]) -> list[list[str]]:
    out = [list(_COLUMNS)]
    for v in summary["variants"]:
        runs = f"{v['runs']}" + (f" ({v['errors']} failed)" if v["errors"] else "")
        out.append(
            [
                v["name"],
                _net(v),
                v["check"],
                runs,
                str(v.get("invalid", 0)),
                str(v["aim"]),
                str(v["grasped"]),
                str(v["false_alarms"]),
                str(v["missed_alarms"]),
                str(v["through_phase4"]),
                *(
                    _med(v, m)
                    for m in (
                        "moved_cm",
                        "Q_e",
                        "n_uV",
                        "n_uP",
                        "valve_open_s",
                        "Q_e_rms",
                        "pump_reversals_per_s",
                    )
                ),
            ]
        )
    return out


def paired_lines(summary: dict[str, Any]) -> list[str]:
    """One sentence per ordered pair of variants, each pair once."""
    lines = []
    done: set[frozenset[str]] = set()
    for v in summary["variants"]:
        for other, c in v["vs"].items():
            pair = frozenset((v["name"], other))
            if pair in done or not c["points"]:
                continue
            done.add(pair)
            lines.append(
                f"{v['name']} vs {other} ({c['points']} points): reaches the aim at {c['aim_only']} where "
                f"{other} does not, {other} at {c['other_aim_only']} where {v['name']} does not; where both "
                f"reach it ({c['both_aim']}), {v['name']} moves the object less at {c['better']}, more at "
                f"{c['worse']}, equally at {c['equal']}; lower Q_e at {c['by']['Q_e']['better']} "
                f"(higher {c['by']['Q_e']['worse']}), fewer valve samples n_uV at "
                f"{c['by']['n_uV']['better']} (more {c['by']['n_uV']['worse']})"
            )
    return lines


LEGEND = (
    "invalid: runs outside what the simulator can model, counted apart; over the others: aim: runs "
    "reaching the minimal aim [1 3 5]; grasped: the physical verdict; false alarms: 'phase 3 not "
    "reached' although grasped; missed alarms: the object lost or never held and no feedback; "
    "phase 4: runs through phase 4; moved cm, Q_e (eq. 20), n_uV (eq. 21), n_uP (eq. 22) and their "
    "forms per time (valve open s = n_uV t_a, Q_e rms per sample and joint, pump reversals per s): "
    "median (interquartile range)."
)


def render_summary(summary: dict[str, Any], fmt: str = "text") -> str:
    if fmt == "json":
        return json.dumps(summary, indent=2)
    table = _table(summary)
    pairs = paired_lines(summary)
    if fmt == "markdown":
        out = ["| " + " | ".join(table[0]) + " |", "|" + "---|" * len(table[0])]
        out += ["| " + " | ".join(row) + " |" for row in table[1:]]
        out += ["", LEGEND, ""]
        out += [f"- {p}" for p in pairs]
        return "\n".join(out)
    widths = [max(len(row[i]) for row in table) for i in range(len(table[0]))]
    out = []
    for n, row in enumerate(table):
        out.append("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip())
        if n == 0:
            out.append("  ".join("-" * w for w in widths))
    out += [LEGEND, *pairs]
    return "\n".join(out)


def write_summary(summary: dict[str, Any], path: str | Path) -> Path:
    """``summary_file`` written to ``path``."""
    write_atomic(path, summary_file(summary, path))
    return Path(path)


def summary_file(summary: dict[str, Any], path: str | Path) -> str:
    """The summary as the file ``path`` names: ``.json`` JSON, ``.md`` Markdown (``check_summary_path``
    has refused anything else)."""
    fmt = "json" if Path(path).suffix.lower() == ".json" else "markdown"
    return render_summary(summary, fmt) + "\n"


def check_summary_path(path: str | Path) -> None:
    from petrigrasp.errors import InputError

    if Path(path).suffix.lower() not in (".md", ".json"):
        raise InputError(f"--summary {path}: expected a .md or .json file")
