"""State spaces as Graphviz DOT: the reachability graph of a P/T net, the sampled graph of a net with
signals. Dead (terminal) markings are filled red, the initial state has a bold border.
"""

from __future__ import annotations

from pathlib import Path

from petrigrasp.analysis.result import CheckResult
from petrigrasp.io.dot import dot_quote, net_to_dot
from petrigrasp.io.output import write_atomic
from petrigrasp.model.net import Marking

RG_DOT_LIMIT = 300  # states; larger graphs are unreadable as pictures


def state_space_dot(r: CheckResult) -> str | None:
    """The explored graph as DOT, or None when there is none or it has more than ``RG_DOT_LIMIT`` states.

    P/T edges are labelled with the transition that fires; sampled edges with what fires in the sample
    (``-`` when nothing does).
    """
    from petrigrasp.analysis.sampled import SampledSpace, backward_closure
    from petrigrasp.analysis.statespace import StateSpace

    space, net = r.space, r.net
    if space is None or space.n_states > RG_DOT_LIMIT:
        return None
    lines = [f"digraph {dot_quote(net.name + ' reachability')} {{", "  node [shape=box, fontsize=10];"]
    if isinstance(space, StateSpace):
        dead = set(space.dead_states.tolist())
        markings = [space.marking(s) for s in range(space.n_states)]
        names = [t.name for t in net.transitions]
        edges = [
            (int(a), int(b), names[t]) for a, b, t in zip(space.src, space.dst, space.transition, strict=True)
        ]
    else:
        assert isinstance(space, SampledSpace)
        markings = [Marking(m) for m in space.markings]
        # terminal: no state with another marking is reachable, whatever the environment does
        ms = space.markings
        moving = backward_closure(space, (a for a, b, _ in space.edges if ms[a] != ms[b]))
        dead = {s for s in range(space.n_states) if s not in moving}
        edges = [
            (a, b, " ".join(net.transitions[i].name for i in fired) or "-") for a, b, fired in space.edges
        ]
    for s, m in enumerate(markings):
        style = ', style=filled, fillcolor="#f4a6a6"' if s in dead else ""
        style += ", penwidth=2" if s == 0 else ""
        lines.append(f"  s{s} [label={dot_quote(net.format_marking(m))}{style}];")
    lines += [f"  s{a} -> s{b} [label={dot_quote(label)}];" for a, b, label in edges]
    lines.append("}")
    return "\n".join(lines) + "\n"


def state_space_dot_path(path: str | Path) -> Path:
    """Where ``check --dot FILE`` writes the state space: ``FILE`` without ``.dot``, plus ``.rg.dot``."""
    p = Path(path)
    return p.with_name((p.name[:-4] if p.name.lower().endswith(".dot") else p.name) + ".rg.dot")


def write_check_dot(r: CheckResult, path: str | Path) -> tuple[list[Path], str | None]:
    """Write the net to ``path`` and, when small enough, its state space beside it; the files written and,
    when the state space was not written, why."""
    write_atomic(path, net_to_dot(r.net))
    written = [Path(path)]
    graph = state_space_dot(r)
    if graph is None:
        why = (
            "no state space was explored"
            if r.space is None
            else f"the state space has {r.space.n_states:,} states, more than {RG_DOT_LIMIT} drawable ones"
        )
        return written, why
    rg = state_space_dot_path(path)
    write_atomic(rg, graph)
    return [*written, rg], None
