"""Graphviz DOT drawing of a net and a marking.

Places are circles holding their tokens (dots up to three, a number above) with the name beside them;
transitions are boxes labelled with their name, guard and priority. Arc weights above 1 are edge labels;
read arcs are dashed lines without arrowhead, inhibitor arcs end in a circle (``odot``), reset arcs in a
double arrowhead with the label ``reset``. Node ids are ``p<i>``/``t<i>``, so any name is safe (and a
place and a transition may share one).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from petrigrasp.errors import InterchangeError
from petrigrasp.model.net import Marking, Net


def dot_quote(text: str) -> str:
    """A DOT double-quoted string; backslashes are doubled so no name turns into a Graphviz escape."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\r", "").replace("\n", "\\n") + '"'


def _tokens(count: int) -> str:
    return "\u2022" * count if count <= 3 else str(count)


def net_to_dot(net: Net, marking: Marking | Mapping[str, int] | None = None) -> str:
    """The net as a DOT digraph, showing ``marking`` (default: the initial marking)."""
    if marking is None:
        m = net.initial_marking
    elif isinstance(marking, Marking):
        m = marking
    else:
        m = net.marking(marking)
    if len(m) != len(net.places):
        raise InterchangeError(f"marking has {len(m)} places, net '{net.name}' has {len(net.places)}")
    out = [
        f"digraph {dot_quote(net.name)} {{",
        "  rankdir=LR;",
        '  node [fontname="Helvetica"];',
        '  edge [fontname="Helvetica"];',
    ]
    for i, place in enumerate(net.places):
        name = place.name if place.capacity is None else f"{place.name} (cap {place.capacity})"
        out.append(
            f"  p{i} [shape=circle, width=0.5, fixedsize=true, label={dot_quote(_tokens(m[i]))}, "
            f"xlabel={dot_quote(name)}];"
        )
    for i, t in enumerate(net.transitions):
        label = t.name
        if t.guard is not None:
            label += f"\n[{t.guard}]"
        if t.priority:
            label += f"\nprio {t.priority}"
        out.append(f"  t{i} [shape=box, label={dot_quote(label)}];")

    def arc(a: str, b: str, w: int, *style: str) -> str:  # the weight as a label when above 1
        attrs = [*style, *([f"label={dot_quote(str(w))}"] if w != 1 else [])]
        return f"  {a} -> {b}" + (f" [{', '.join(attrs)}]" if attrs else "") + ";"

    for i, t in enumerate(net.transitions):
        out += [arc(f"p{p}", f"t{i}", w) for p, w in t.inputs]
        out += [arc(f"t{i}", f"p{p}", w) for p, w in t.outputs]
        out += [arc(f"p{p}", f"t{i}", w, "style=dashed", "dir=none") for p, w in t.reads]
        out += [arc(f"p{p}", f"t{i}", w, "arrowhead=odot") for p, w in t.inhibitors]
        for p in t.resets:
            out.append(f'  p{p} -> t{i} [arrowhead=normalnormal, label="reset"];')
    out += ["}", ""]
    return "\n".join(out)


def write_dot(net: Net, path: str | Path, marking: Marking | Mapping[str, int] | None = None) -> None:
    """Write the DOT drawing of ``net`` to ``path``."""
    from petrigrasp.io.output import write_rendered

    write_rendered(path, lambda: net_to_dot(net, marking))
