"""A ``CheckResult`` as JSON, text and Markdown. Formatting only: every answer comes from the result.

``check_to_dict`` is the JSON object of ``petrigrasp check --format json`` (keys in the README); the text
and Markdown reports are rendered from the same object, so the three always say the same thing.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

from petrigrasp.analysis.result import CheckResult, FormulaAnswer, Witness
from petrigrasp.model.net import quote


def _w(w: Witness | None) -> dict[str, Any] | None:
    return None if w is None else {"marking": dict(w.marking), "sequence": list(w.sequence)}


def _answer(a: FormulaAnswer) -> dict[str, Any]:
    w = _w(a.witness)
    if w is not None:
        w["role"] = a.role
        if a.loop is not None:
            w["loop"] = list(a.loop)
    d: dict[str, Any] = {"id": a.id, "formula": a.formula, "value": a.value, "witness": w}
    if a.note:
        d["note"] = a.note
    return d


def _flows(flows: Sequence[Mapping[str, int]] | None) -> list[dict[str, int]] | None:
    return None if flows is None else [dict(f) for f in flows]


def check_to_dict(r: CheckResult) -> dict[str, Any]:
    """The JSON object of one check (keys documented in the README)."""
    net = r.net
    d: dict[str, Any] = {
        "net": net.name,
        "places": len(net.places),
        "transitions": len(net.transitions),
        "arcs": net.arc_count,
        "semantics": r.semantics,
    }
    if r.sampled is not None:
        d["symmetry"] = r.sampled.symmetric
        d["joints"] = list(r.sampled.joints)
    ss = r.state_space
    d["state_space"] = (
        None
        if ss is None
        else {
            "states": ss.states,
            "edges": ss.edges,
            "max_tokens_place": ss.max_tokens_place,
            "max_tokens_marking": ss.max_tokens_marking,
        }
    )
    d["bounded"] = r.bounded
    d["unbounded_places"] = list(r.unbounded_places)
    dl = r.deadlock
    d["deadlock"] = (
        None
        if dl is None
        else {  # null: not decided (``undecided`` says why when required)
            "found": dl.found,
            "dead_markings": dl.dead_markings,
            "unexpected": dl.unexpected,
            "witness": _w(dl.witness),
        }
    )
    if r.sampled is not None:
        d["terminal_markings"] = [_w(w) for w in r.sampled.terminal_markings]
        d["livelocks"] = r.sampled.livelocks
    if ss is not None:
        d["quasi_live"] = r.quasi_live
        d["dead_transitions"] = list(r.dead_transitions)
        d["live"] = r.live
        d["non_live"] = {t: _w(w) for t, w in r.non_live.items()}
        d["one_safe"] = r.one_safe
        d["reversible"] = r.reversible
        if r.semantics == "pt":
            d["stable_marking"] = r.stable_marking
            d["stable_places"] = list(r.stable_places)
            d["home_state"] = r.home_state
    if r.place_bounds is not None:
        d["place_bounds"] = dict(r.place_bounds)
    for ext in r.extensions:
        e: dict[str, Any] = {k: (list(v) if isinstance(v, tuple) else v) for k, v in ext.attributes.items()}
        for f in ext.findings:
            e[f.key] = _w(f.witness) if f.witness is not None else f.holds
        d[ext.name] = e
    flows = r.semiflows
    d["p_semiflows"] = None if flows is None else _flows(flows.p)
    d["t_semiflows"] = None if flows is None else _flows(flows.t)
    if flows is not None and flows.note:
        d["semiflow_note"] = flows.note
    if r.net.properties:
        d["properties"] = [_answer(a) for a in r.properties]
    if r.options.formulas:
        d["formulas"] = [_answer(a) for a in r.formulas]
    d["required"] = sorted(r.required)
    d["violations"] = [
        {"property": v.requirement, "message": v.message, "witness": _w(v.witness)} for v in r.violations
    ]
    d["budget_exhausted"] = r.budget_message
    d["undecided"] = dict(r.undecided)
    d["exit_code"] = r.exit_code
    d["elapsed_s"] = round(r.elapsed_s, 4)
    return d


def _yes(v: object) -> str:
    return "n/a" if v is None else ("yes" if v else "no")


def _seq(seq: Sequence[str] | None, limit: int | None = None) -> str:
    if seq is None:
        return "-"
    if not seq:
        return "(the initial marking)"
    sampled = any(x.startswith("signals {") for x in seq)  # samples of a signal net are sentences
    sep = " | " if sampled else " "
    items = list(seq) if sampled else [quote(x) for x in seq]
    if limit is not None and len(items) > limit:
        return sep.join(items[:limit]) + f" ... ({len(items)} steps; all of them with --format json)"
    return sep.join(items)


def _flow_lines(flows: list[dict[str, int]] | None, limit: int = 8) -> list[str]:
    if flows is None:
        return ["not computed"]
    out = [" + ".join(f"{c}*{quote(n)}" if c != 1 else quote(n) for n, c in f.items()) for f in flows[:limit]]
    if len(flows) > limit:
        out.append(f"... and {len(flows) - limit} more (see --format json)")
    return out or ["none"]


def _marking(m: Mapping[str, int]) -> str:
    return "{" + ", ".join(f"{quote(p)}*{c}" if c != 1 else quote(p) for p, c in m.items()) + "}"


def _rows(d: dict[str, Any]) -> list[tuple[str, str]]:
    rows: list[tuple[str, str]] = []
    ss = d.get("state_space")
    if ss:
        sampled = d["semantics"] == "sampled"
        states = f"{ss['states']:,}"
        if d.get("symmetry"):
            states += f" (up to joint symmetry, {len(d['joints'])} joints)"
        edges = "edges (samples)" if sampled else "edges (firings)"
        rows += [
            ("states", states),
            (edges, f"{ss['edges']:,}"),
            ("max tokens in a place", str(ss["max_tokens_place"])),
            ("max tokens in a marking", str(ss["max_tokens_marking"])),
        ]
    rows.append(("bounded", _yes(d.get("bounded"))))
    if d.get("unbounded_places"):
        rows.append(("unbounded places", ", ".join(map(quote, d["unbounded_places"]))))
    if d.get("deadlock") is None:
        rows.append(("deadlock", "not decided"))
    else:
        dl = d["deadlock"]
        text = _yes(dl["found"])
        n_dead, n_bad = dl["dead_markings"], dl["unexpected"]
        if n_dead:
            parts = [
                f"{n_dead} {'terminal' if d['semantics'] == 'sampled' else 'dead'} "
                f"marking{'s' if n_dead != 1 else ''}"
            ]
            if n_dead - n_bad:
                parts.append(f"{n_dead - n_bad} of them declared final")
            text += f" ({', '.join(parts)})"
        rows.append(("deadlock", text))
    for key, label in (
        ("quasi_live", "quasi-live"),
        ("live", "live (L4)"),
        ("one_safe", "1-safe"),
        ("stable_marking", "stable marking"),
        ("reversible", "reversible"),
        ("home_state", "home state exists"),
    ):
        if key == "live" and d.get("live") is False and terminates(d):
            rows.append((label, "no (the net terminates in its declared final markings)"))
        elif key in d:
            rows.append((label, _yes(d[key])))
    if d.get("dead_transitions"):
        rows.append(
            (
                "dead transitions",
                ", ".join(map(quote, d["dead_transitions"][:10]))
                + (" ..." if len(d["dead_transitions"]) > 10 else ""),
            )
        )
    if d.get("livelocks"):
        rows.append(("livelocks", str(d["livelocks"])))
    return rows


def _extension_rows(r: CheckResult) -> list[tuple[str, list[tuple[str, str, Witness | None]]]]:
    """(title, [(label, verdict, witness)]) for every extension."""
    return [(ext.title, [(f.label, _yes(f.holds), f.witness) for f in ext.findings]) for ext in r.extensions]


LINE_WIDTH = 200  # no line of the text report is longer; --verbose and --format json give the rest


def clip(text: str, width: int = LINE_WIDTH, rest: str = "--verbose or --format json") -> str:
    """``text`` cut to ``width`` characters, saying where the rest is."""
    if len(text) <= width:
        return text
    tail = f" ... ({rest})"
    return text[: width - len(tail)] + tail


def terminates(d: dict[str, Any]) -> bool:
    """The net declares final markings and every terminal (dead) marking it reaches is one of them."""
    dl = d.get("deadlock")
    return bool(d.get("final") and dl and dl["dead_markings"] and not dl["unexpected"])


def render_text(r: CheckResult, verbose: bool = False) -> str:
    d = check_to_dict(r)
    d["final"] = r.net.final is not None
    lines = [
        f"net {d['net']}: {d['places']} places, {d['transitions']} transitions, {d['arcs']} arcs"
        + (_SAMPLED if d["semantics"] == "sampled" else "")
    ]
    rows = _rows(d)
    width = max(len(k) for k, _ in rows)
    lines += [f"  {k:<{width}}  {v}" for k, v in rows]
    witnesses = bool((d.get("deadlock") or {}).get("witness"))
    if witnesses:
        lines.append(f"  shortest path to a dead marking: {_seq(d['deadlock']['witness']['sequence'], 12)}")
    terminal = d.get("terminal_markings", [])
    for w in terminal if verbose else terminal[:4]:
        lines.append(f"  terminal marking: {_marking(w['marking'])}")
    non_live = d.get("non_live", {})
    if non_live and verbose:
        for t, w in non_live.items():
            lines.append(f"  {quote(t)} is not live: after {_seq(w['sequence'], 12)} it can never fire again")
    elif non_live and terminates(d):
        lines.append(
            f"  not live: {len(non_live)} of {d['transitions']} transitions, as in every net that "
            "terminates: nothing fires in a final marking (--verbose lists them)"
        )
    elif non_live:
        t, w = next(iter(non_live.items()))
        more = f" (and {len(non_live) - 1} more: --verbose)" if len(non_live) > 1 else ""
        lines.append(f"  not live: {quote(t)} can never fire again after {_seq(w['sequence'], 6)}{more}")
        witnesses = True
    lines.append("  P-semiflows: " + "; ".join(_flow_lines(d["p_semiflows"])))
    lines.append("  T-semiflows: " + "; ".join(_flow_lines(d["t_semiflows"])))
    if d.get("semiflow_note"):
        lines.append(f"  note: {d['semiflow_note']}")
    for title, findings in _extension_rows(r):
        lines.append(f"  {title}:")
        width = max(len(label) for label, _, _ in findings)
        for label, verdict, w in findings:
            lines.append(f"    {label:<{width}}  {verdict}")
            if w is not None:
                lines.append(f"      after {len(w.sequence)} samples: {_seq(list(w.sequence)[-3:])}")
    for key, title in (("properties", "properties (required)"), ("formulas", "formulas")):
        if d.get(key):
            lines.append(f"  {title}:")
            lines += _answer_lines(d[key])
    if d["budget_exhausted"]:
        lines.append(f"BUDGET EXHAUSTED: {d['budget_exhausted']}")
    for name, why in d["undecided"].items():
        lines.append(f"NOT DECIDED: required {name}: {why}")
    for v in d["violations"]:
        lines.append(f"VIOLATED {v['property']}: {v['message']}")
        if v["witness"]:
            witnesses = True
            lines.append(f"  witness: {_seq(v['witness']['sequence'], 12)}")
            lines.append(f"  reaches: {_marking(v['witness']['marking'])}")
    if d["semantics"] == "sampled" and (
        witnesses or any(w for _, _, w in (f for _, fs in _extension_rows(r) for f in fs))
    ):
        lines.append(f"  {WITNESS_NOTATION}")
    lines.append(f"{_verdict(d)} (required: {_required(d)}; {d['elapsed_s']:.2f} s)")
    return "\n".join(line if verbose else clip(line) for line in lines)


# How a sampled witness reads (README, "Nets with signals"), said once in every report that shows one.
WITNESS_NOTATION = (
    "witness notation: one controller sample per 'signals {the signals true in it}: what "
    "fired', samples separated by ' | '"
)


def _required(d: dict[str, Any]) -> str:
    text = ", ".join(d["required"])
    n = len(d.get("properties", ()))
    return text + (f" and the net's {n} propert{'y' if n == 1 else 'ies'}" if n else "")


def _value(v: object) -> str:
    return "not decided" if v is None else str(v).lower()


def _short(text: str, limit: int = 90) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _path(w: dict[str, Any]) -> str:
    if not w["sequence"]:
        return f"{w['role']}: the initial marking {_marking(w['marking'])}"
    return f"{w['role']}: {_seq(w['sequence'], 12)}, reaching {_marking(w['marking'])}"


def _answer_lines(answers: list[dict[str, Any]]) -> list[str]:
    width = max(len(a["id"]) for a in answers)
    out = []
    last_note = None
    for a in answers:
        out.append(f"    {a['id']:<{width}}  {_value(a['value']):<5}  {_short(a['formula'])}")
        w = a["witness"]
        if w is not None:
            out.append(f"      {_path(w)}")
            if "loop" in w:
                out.append(f"      then repeats forever: {_seq(w['loop'], 12)}")
        note = a.get("note")
        if note and (note != last_note or w is not None):  # a template's instances share theirs
            out.append(f"      note: {note}")
        last_note = note
    return out


_SAMPLED = "; sampled semantics (one edge per controller sample)"
_VERDICT = {
    0: "OK: every required property holds",
    1: "FAILED: a required property is violated",
    3: "INCOMPLETE: the budget ran out before an answer",
}


def _verdict(d: dict[str, Any]) -> str:
    if d["exit_code"] == 3 and not d["budget_exhausted"]:
        return "INCOMPLETE: a required property is not decided"
    return _VERDICT[d["exit_code"]]


def render_markdown(r: CheckResult) -> str:
    d = check_to_dict(r)
    sem = _SAMPLED if d["semantics"] == "sampled" else ""
    out = [
        f"# Reachability analysis of `{d['net']}`",
        "",
        f"{d['places']} places, {d['transitions']} transitions, {d['arcs']} arcs{sem}; "
        f"analysed in {d['elapsed_s']:.2f} s.",
        "",
        "| property | result |",
        "| --- | --- |",
    ]
    out += [f"| {k} | {v} |" for k, v in _rows(d)]
    out.append("")
    if d["violations"] or d["budget_exhausted"] or d["undecided"]:
        out += ["## Findings", ""]
        if d["budget_exhausted"]:
            out.append(f"- **Budget exhausted**: {d['budget_exhausted']}")
        for name, why in d["undecided"].items():
            out.append(f"- **{name} not decided**: {why}")
        for v in d["violations"]:
            w = v["witness"]
            tail = f" Witness: `{_seq(w['sequence'])}`, reaching `{_marking(w['marking'])}`." if w else ""
            out.append(f"- **{v['property']} violated**: {v['message']}.{tail}")
        out.append("")
    if (d.get("deadlock") or {}).get("witness"):
        out += [f"Shortest path to a dead marking: `{_seq(d['deadlock']['witness']['sequence'])}`.", ""]
    if d.get("terminal_markings"):
        out += ["## Terminal markings", ""]
        out += [f"- `{_marking(w['marking'])}` after `{_seq(w['sequence'])}`" for w in d["terminal_markings"]]
        out.append("")
    for title, findings in _extension_rows(r):
        out += [f"## {title[0].upper()}{title[1:]}", "", "| check | result |", "| --- | --- |"]
        out += [f"| {label} | {verdict} |" for label, verdict, _ in findings]
        out += (
            [""]
            + [
                f"- {label}: after `{_seq(w.sequence)}`, reaching `{_marking(w.marking)}`."
                for label, _, w in findings
                if w is not None
            ]
            + [""]
        )
    for key, title in (("properties", "Properties (required)"), ("formulas", "Formulas")):
        if d.get(key):
            out += [f"## {title}", "", "| id | answer | formula |", "| --- | --- | --- |"]
            out += [f"| {a['id']} | {_value(a['value'])} | `{a['formula']}` |" for a in d[key]]
            out.append("")
            for a in d[key]:
                w = a["witness"]
                if w is not None:
                    tail = f"; then repeats forever: `{_seq(w['loop'])}`" if "loop" in w else ""
                    out.append(
                        f"- {a['id']}: {w['role']} `{_seq(w['sequence'])}`, reaching "
                        f"`{_marking(w['marking'])}`{tail}."
                    )
                if a.get("note"):
                    out.append(f"- {a['id']}: {a['note']}.")
            out.append("")
    non_live = d.get("non_live") or {}
    if non_live:
        out += [
            "## Transitions that are not live",
            "",
            "| transition | witness (can never fire after) |",
            "| --- | --- |",
        ]
        out += [f"| `{t}` | `{_seq(w['sequence'])}` |" for t, w in list(non_live.items())[:20]]
        out.append("")
    out += ["## Invariants", "", "P-semiflows:", ""] + [f"- `{f}`" for f in _flow_lines(d["p_semiflows"])]
    out += ["", "T-semiflows:", ""] + [f"- `{f}`" for f in _flow_lines(d["t_semiflows"])]
    if d.get("semiflow_note"):
        out += ["", f"Note: {d['semiflow_note']}."]
    verdict = _verdict(d).split(": ", 1)[1]
    out += ["", f"**Verdict**: {verdict} (required: {_required(d)})."]
    return "\n".join(out)


def json_text(value: object, level: int = 0) -> str:
    """``value`` as JSON indented by two spaces per level, each list of numbers and strings (a list whose
    first item is one) on one line: a witness of a million firings is one line from json's C encoder
    (``indent`` alone switches to its pure-Python encoder, seconds for such a list, a line per name)."""
    pad, inner = "  " * level, "  " * (level + 1)
    if isinstance(value, dict) and value:
        items = [f"{inner}{json.dumps(str(k))}: {json_text(v, level + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + f"\n{pad}}}"
    if isinstance(value, list | tuple) and value and isinstance(value[0], dict | list | tuple):
        return "[\n" + ",\n".join(f"{inner}{json_text(v, level + 1)}" for v in value) + f"\n{pad}]"
    return json.dumps(value)


def render_check(r: CheckResult, fmt: str = "text", verbose: bool = False) -> str:
    """The report in ``fmt``: ``text`` (``verbose``: every detail, lines uncut), ``markdown`` or
    ``json``."""
    if fmt == "json":
        return json_text(check_to_dict(r))
    if fmt == "markdown":
        return render_markdown(r)
    return render_text(r, verbose)
