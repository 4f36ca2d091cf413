"""Formatting only: check results as text, Markdown, JSON and DOT. No analysis happens here."""

from __future__ import annotations

import json
from typing import Any

from petrigrasp.analysis.check import CheckResult

RG_DOT_LIMIT = 300  # states; larger graphs are unreadable as pictures


def _witness(marking: dict[str, int] | None, sequence: tuple[str, ...] | None) -> dict[str, Any] | None:
    if marking is None and sequence is None:
        return None
    return {"marking": marking, "sequence": list(sequence) if sequence is not None else None}


def _w(obj: Any) -> dict[str, Any] | None:
    return None if obj is None else _witness(obj.marking, obj.sequence)


def check_to_dict(r: CheckResult) -> dict[str, Any]:
    """The JSON object of DESIGN section 8 (keys documented in the README)."""
    net = r.net
    d: dict[str, Any] = {"net": net.name, "places": len(net.places), "transitions": len(net.transitions),
                         "arcs": net.arc_count}
    props = r.properties
    if props is not None:
        d["state_space"] = {"states": props.states, "edges": props.edges,
                            "max_tokens_place": props.max_tokens_place,
                            "max_tokens_marking": props.max_tokens_marking}
        d["bounded"] = True
        d["unbounded_places"] = []
        # found: a dead marking outside the declared final ones (any dead marking when none is declared,
        # the contest's ReachabilityDeadlock); dead_markings counts them all
        dw = r.deadlock_witness
        d["deadlock"] = {"found": bool(r.unexpected_dead), "dead_markings": props.dead_markings,
                         "unexpected": r.unexpected_dead,
                         "witness": None if dw is None else _witness(dw[0], dw[1])}
        d["quasi_live"] = props.quasi_live
        d["dead_transitions"] = list(props.dead_transitions or ())
        d["live"] = props.live
        d["non_live"] = {t: _w(w) for t, w in (props.non_live or {}).items()}
        d["one_safe"] = props.one_safe
        d["stable_marking"] = props.stable_marking
        d["stable_places"] = list(props.stable_places or ())
        d["reversible"] = props.reversible
        d["home_state"] = props.home_state
        d["place_bounds"] = props.place_bounds
    elif r.extra:
        d.update(r.extra)
    else:
        d["state_space"] = None
        cov = r.coverability
        if cov is not None:
            d["bounded"] = bool(cov.bounded)
            d["unbounded_places"] = list(cov.unbounded_places)
            d["place_bounds"] = cov.place_bounds
        else:
            unb = [v for v in r.violations if v.requirement == "bounded"]
            d["bounded"] = False if unb else None
    if r.report_lines:
        d["report_lines"] = list(r.report_lines)
    d["p_semiflows"] = r.p_semiflows
    d["t_semiflows"] = r.t_semiflows
    if r.semiflow_note:
        d["semiflow_note"] = r.semiflow_note
    d["required"] = sorted(r.options.require)
    d["violations"] = [{"property": v.requirement, "message": v.message,
                        "witness": _witness(v.marking, v.sequence)} for v in r.violations]
    d["budget_exhausted"] = r.budget_message
    d["exit_code"] = r.exit_code
    d["elapsed_s"] = round(r.elapsed_s, 4)
    return d


def _yes(v: bool | None) -> str:
    return "n/a" if v is None else ("yes" if v else "no")


def _seq(seq: list[str] | tuple[str, ...] | None, limit: int | None = None) -> str:
    if seq is None:
        return "-"
    if not seq:
        return "(the initial marking)"
    sep = " | " if any(" " in x for x in seq) else " "  # samples of a signal net are sentences
    if limit is not None and len(seq) > limit:
        return sep.join(seq[:limit]) + f" ... ({len(seq)} steps; all of them with --format json)"
    return sep.join(seq)


def _flows(flows: list[dict[str, int]] | None, limit: int = 8) -> list[str]:
    if flows is None:
        return ["not computed"]
    out = [" + ".join(f"{c}*{n}" if c != 1 else n for n, c in f.items()) for f in flows[:limit]]
    if len(flows) > limit:
        out.append(f"... and {len(flows) - limit} more (see --format json)")
    return out or ["none"]


def _rows(d: dict[str, Any]) -> list[tuple[str, str]]:
    rows: list[tuple[str, str]] = []
    ss = d.get("state_space")
    if ss:
        edges = "edges (samples)" if d.get("semantics") == "sampled" else "edges (firings)"
        rows += [("states", f"{ss['states']:,}"), (edges, f"{ss['edges']:,}"),
                 ("max tokens in a place", str(ss["max_tokens_place"])),
                 ("max tokens in a marking", str(ss["max_tokens_marking"]))]
    rows.append(("bounded", _yes(d.get("bounded"))))
    if d.get("unbounded_places"):
        rows.append(("unbounded places", ", ".join(d["unbounded_places"])))
    if "deadlock" in d:
        dl = d["deadlock"]
        text = _yes(dl["found"])
        n_dead, n_bad = dl["dead_markings"], dl.get("unexpected")
        if n_dead:
            final = n_dead - (n_bad or 0)
            parts = [f"{n_dead} dead marking{'s' if n_dead != 1 else ''}"]
            if final:
                parts.append(f"{final} of them declared final")
            text += f" ({', '.join(parts)})"
        rows.append(("deadlock", text))
    for key, label in (("quasi_live", "quasi-live"), ("live", "live (L4)"), ("one_safe", "1-safe"),
                       ("stable_marking", "stable marking"), ("reversible", "reversible"),
                       ("home_state", "home state exists")):
        if key in d:
            rows.append((label, _yes(d[key])))
    if d.get("dead_transitions"):
        rows.append(("dead transitions", ", ".join(d["dead_transitions"][:10])
                     + (" ..." if len(d["dead_transitions"]) > 10 else "")))
    return rows


def render_text(d: dict[str, Any]) -> str:
    lines = [f"net {d['net']}: {d['places']} places, {d['transitions']} transitions, {d['arcs']} arcs"]
    rows = _rows(d)
    width = max(len(k) for k, _ in rows) if rows else 0
    lines += [f"  {k:<{width}}  {v}" for k, v in rows]
    if d.get("deadlock", {}).get("witness"):
        w = d["deadlock"]["witness"]
        lines.append(f"  shortest path to a dead marking: {_seq(w['sequence'], 12)}")
    non_live = d.get("non_live", {})
    for t, w in list(non_live.items())[:3]:
        lines.append(f"  '{t}' is not live: after {_seq(w['sequence'], 12)} it can never fire again")
    if len(non_live) > 3:
        lines.append(f"  ... {len(non_live) - 3} more transitions are not live (see --format json)")
    lines.append("  P-semiflows: " + "; ".join(_flows(d["p_semiflows"])))
    lines.append("  T-semiflows: " + "; ".join(_flows(d["t_semiflows"])))
    lines += [f"  {line}" for line in d.get("report_lines", [])]
    if d.get("semiflow_note"):
        lines.append(f"  note: {d['semiflow_note']}")
    if d["budget_exhausted"]:
        lines.append(f"BUDGET EXHAUSTED: {d['budget_exhausted']}")
    for v in d["violations"]:
        lines.append(f"VIOLATED {v['property']}: {v['message']}")
        if v["witness"] and v["witness"]["sequence"] is not None:
            lines.append(f"  witness: {_seq(v['witness']['sequence'], 12)}")
    verdict = {0: "OK: every required property holds", 1: "FAILED: a required property is violated",
               3: "INCOMPLETE: the budget ran out"}[d["exit_code"]]
    lines.append(f"{verdict} (required: {', '.join(d['required'])}; {d['elapsed_s']:.2f} s)")
    return "\n".join(lines)


def render_markdown(d: dict[str, Any]) -> str:
    out = [f"# Reachability analysis of `{d['net']}`", "",
           f"{d['places']} places, {d['transitions']} transitions, {d['arcs']} arcs; "
           f"analysed in {d['elapsed_s']:.2f} s.", "", "| property | result |", "| --- | --- |"]
    out += [f"| {k} | {v} |" for k, v in _rows(d)]
    out.append("")
    if d["violations"] or d["budget_exhausted"]:
        out += ["## Findings", ""]
        if d["budget_exhausted"]:
            out.append(f"- **Budget exhausted**: {d['budget_exhausted']}")
        for v in d["violations"]:
            w = v["witness"]
            tail = f" Witness: `{_seq(w['sequence'])}`." if w and w["sequence"] is not None else ""
            out.append(f"- **{v['property']} violated**: {v['message']}.{tail}")
        out.append("")
    non_live = d.get("non_live") or {}
    if non_live:
        out += ["## Transitions that are not live", "", "| transition | witness (can never fire after) |",
                "| --- | --- |"]
        out += [f"| `{t}` | `{_seq(w['sequence'])}` |" for t, w in list(non_live.items())[:20]]
        out.append("")
    out += ["## Invariants", "", "P-semiflows:", ""] + [f"- `{f}`" for f in _flows(d["p_semiflows"])]
    out += ["", "T-semiflows:", ""] + [f"- `{f}`" for f in _flows(d["t_semiflows"])]
    verdict = {0: "every required property holds", 1: "a required property is violated",
               3: "the budget ran out before an answer"}[d["exit_code"]]
    out += ["", f"**Verdict**: {verdict} (required: {', '.join(d['required'])})."]
    return "\n".join(out)


def render_check(r: CheckResult, fmt: str = "text") -> str:
    d = check_to_dict(r)
    if fmt == "json":
        return json.dumps(d, indent=2)
    if fmt == "markdown":
        return render_markdown(d)
    return render_text(d)


def reachability_dot(r: CheckResult) -> str | None:
    """The reachability graph as DOT with dead markings highlighted, or None when too large."""
    space = r.space
    if space is None or space.n_states > RG_DOT_LIMIT:  # type: ignore[attr-defined]
        return None
    net = r.net
    dead = set(int(s) for s in (space.out_degree == 0).nonzero()[0])  # type: ignore[attr-defined]
    lines = [f'digraph "{net.name} reachability" {{', "  node [shape=box, fontsize=10];"]
    for s in range(space.n_states):  # type: ignore[attr-defined]
        label = net.format_marking(space.marking(s)).replace('"', '\\"')  # type: ignore[attr-defined]
        style = ', style=filled, fillcolor="#f4a6a6"' if s in dead else ""
        style += ", penwidth=2" if s == 0 else ""
        lines.append(f'  s{s} [label="{label}"{style}];')
    names = [t.name.replace('"', '\\"') for t in net.transitions]
    for a, b, t in zip(space.src, space.dst, space.transition, strict=True):  # type: ignore[attr-defined]
        lines.append(f'  s{a} -> s{b} [label="{names[t]}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def write_check_dot(r: CheckResult, path: str) -> list[str]:
    """Write the net to PATH and, when small enough, the reachability graph beside it (``.rg.dot``)."""
    from pathlib import Path

    from petrigrasp.io.dot import net_to_dot

    written = [path]
    Path(path).write_text(net_to_dot(r.net), encoding="utf-8")
    rg = reachability_dot(r)
    if rg is not None:
        rg_path = str(Path(path).with_suffix("")) + ".rg.dot"
        Path(rg_path).write_text(rg, encoding="utf-8")
        written.append(rg_path)
    return written
