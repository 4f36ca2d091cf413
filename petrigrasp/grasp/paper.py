"""The paper's Tables III (with the low-level coordination, LC) and IV (without) as data, and how a run
compares with them: ``annotate`` adds the paper's row and what differs qualitatively to each run's row.
"""

from __future__ import annotations

from typing import Any

from petrigrasp.grasp.metrics import MINIMAL_AIM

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
    return {
        "phases": list(phases),
        "complete": set(MINIMAL_AIM) <= set(phases),
        "n_uP": nup,
        "n_uV": nuv,
        "dx_cm": dx,
        "dy_cm": dy,
        "Q_e": q,
    }


def _direction(with_lc: float, without: float) -> int:
    scale = max(abs(with_lc), abs(without), 1e-12)
    if abs(with_lc - without) <= EQUAL_TOLERANCE * scale:
        return 0
    return 1 if with_lc > without else -1


def annotate(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Add the paper's values and the differences to simulate rows (in place; returns them).

    ``differs`` lists what is qualitatively different from the paper: ``phases`` (another set of phases),
    ``complete`` (minimal aim), and for a metric the direction of the change coordination brings
    (``Q_e`` when ours rises with LC and the paper's falls, or one of them is unchanged).
    A coordinated row is compared with the paper's Table III only when it ran the scenario's own net
    (``own_net``, default true): another variant is not what the paper measured. Each is paired with the
    baseline row of its scenario."""
    baseline = {r["scenario"]: r for r in rows if not r["coordination"]}
    own = {r["scenario"]: r for r in rows if r["coordination"] and r.get("own_net", True)}
    for r in rows:
        if r["coordination"] and not r.get("own_net", True):
            r["paper"], r["differs"] = None, []
            continue
        p = paper_row(r.get("paper_scenario"), r["coordination"])
        r["paper"] = p
        differs: list[str] = []
        if p is not None:
            if list(r["phases"]) != p["phases"]:
                differs.append("phases")
            if r["complete"] != p["complete"]:
                differs.append("complete")
            other = (baseline if r["coordination"] else own).get(r["scenario"])
            p_other = paper_row(r.get("paper_scenario"), not r["coordination"])
            if other is not None and p_other is not None:
                lc, no = (r, other) if r["coordination"] else (other, r)
                plc, pno = (p, p_other) if r["coordination"] else (p_other, p)
                for m in METRICS:
                    if _direction(lc[m], no[m]) != _direction(plc[m], pno[m]):
                        differs.append(m)
        r["differs"] = differs
    return rows
