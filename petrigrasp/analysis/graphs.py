"""networkx views of a net and of its state spaces, for users who want graph algorithms on them.

The analysis itself never builds these (it works on arrays); they are conveniences, built on demand and
refused beyond ``limit`` nodes, where a Python object per node would cost more memory than the arrays.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from petrigrasp.analysis.statespace import NETWORKX_LIMIT
from petrigrasp.errors import ModelError
from petrigrasp.model.net import Net

if TYPE_CHECKING:  # pragma: no cover - annotations only
    from petrigrasp.analysis.sampled import SampledSpace
    from petrigrasp.analysis.statespace import StateSpace


def _too_large(what: str, n: int, limit: int) -> None:
    if n > limit:
        raise ModelError(
            f"{what} has {n:,} nodes; networkx views are built only up to {limit:,} "
            "(use the arrays, or pass limit=...)"
        )


def net_graph(net: Net) -> Any:
    """The net as a bipartite ``networkx.MultiDiGraph``: nodes ``("p", name)`` with ``initial`` and
    ``capacity``, ``("t", name)`` with ``guard`` and ``priority``; one edge per arc with ``kind``
    (input, output, read, inhibitor, reset) and ``weight``."""
    import networkx as nx

    g = nx.MultiDiGraph(name=net.name)
    for p in net.places:
        g.add_node(("p", p.name), kind="place", initial=p.initial, capacity=p.capacity)
    names = [p.name for p in net.places]
    for t in net.transitions:
        tn = ("t", t.name)
        guard = None if t.guard is None else str(t.guard)
        g.add_node(tn, kind="transition", guard=guard, priority=t.priority)
        for i, w in t.inputs:
            g.add_edge(("p", names[i]), tn, kind="input", weight=w)
        for i, w in t.outputs:
            g.add_edge(tn, ("p", names[i]), kind="output", weight=w)
        for i, w in t.reads:
            g.add_edge(("p", names[i]), tn, kind="read", weight=w)
        for i, w in t.inhibitors:
            g.add_edge(("p", names[i]), tn, kind="inhibitor", weight=w)
        for i in t.resets:
            g.add_edge(("p", names[i]), tn, kind="reset", weight=None)
    return g


def sampled_graph(space: SampledSpace, limit: int = NETWORKX_LIMIT) -> Any:
    """The sampled state space as a ``networkx.MultiDiGraph``: node = state id with ``marking`` (place ->
    count, zeros omitted); one edge per sample with ``signals`` (the values the environment chose) and
    ``fired`` (transition names, in firing order)."""
    import networkx as nx

    _too_large("the sampled state space", space.n_states, limit)
    from petrigrasp.model.net import Marking

    g = nx.MultiDiGraph()
    for s, m in enumerate(space.markings):
        g.add_node(s, marking=space.net.marking_dict(Marking(m)), depth=space.depth[s])
    names = [t.name for t in space.net.transitions]
    for (a, b, fired), values in zip(space.edges, space.edge_signals, strict=True):
        g.add_edge(
            a,
            b,
            signals=dict(zip(space.signal_names, values, strict=True)),
            fired=tuple(names[i] for i in fired),
        )
    return g


def to_networkx(obj: Net | StateSpace | SampledSpace, limit: int = NETWORKX_LIMIT) -> Any:
    """A networkx graph of a net, a reachability graph or a sampled state space (see ``net_graph``,
    ``StateSpace.to_networkx`` and ``sampled_graph``)."""
    from petrigrasp.analysis.sampled import SampledSpace
    from petrigrasp.analysis.statespace import StateSpace

    if isinstance(obj, Net):
        return net_graph(obj)
    if isinstance(obj, StateSpace):
        return obj.to_networkx(limit)
    if isinstance(obj, SampledSpace):
        return sampled_graph(obj, limit)
    raise TypeError(f"to_networkx takes a Net, a StateSpace or a SampledSpace, not {type(obj).__name__}")
