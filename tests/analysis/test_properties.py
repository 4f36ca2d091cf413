"""Properties on small nets whose answers are worked out by hand."""

from __future__ import annotations

import pytest

from petrigrasp.analysis.properties import ALL_PROPERTIES, analyse, backward_reachable
from petrigrasp.analysis.statespace import StateSpace, explore
from petrigrasp.errors import ModelError
from petrigrasp.model.net import Net
from petrigrasp.model.semantics import fire_sequence


def two_traps() -> Net:
    """From s, 'left' or 'right' enters one of two cycles (l1 <-> l2, r1 <-> r2), never to come back.

    States: s, l1, l2, r1, r2 (5); bottom SCCs {l1, l2} and {r1, r2}; no deadlock; not reversible, no
    home state; no transition is live (left/right fire once; each cycle lacks the other's transitions).
    """
    return Net.build(
        "traps",
        [("s", 1), "l1", "l2", "r1", "r2"],
        [
            {"name": "left", "inputs": {"s": 1}, "outputs": {"l1": 1}},
            {"name": "right", "inputs": {"s": 1}, "outputs": {"r1": 1}},
            {"name": "lf", "inputs": {"l1": 1}, "outputs": {"l2": 1}},
            {"name": "lb", "inputs": {"l2": 1}, "outputs": {"l1": 1}},
            {"name": "rf", "inputs": {"r1": 1}, "outputs": {"r2": 1}},
            {"name": "rb", "inputs": {"r2": 1}, "outputs": {"r1": 1}},
        ],
    )


def test_two_bottom_sccs() -> None:
    net = two_traps()
    space = explore(net)
    props = analyse(net, space)
    assert (space.n_states, space.n_edges) == (5, 6)
    assert props.deadlock is False
    assert props.dead_markings == 0
    assert props.quasi_live is True
    assert props.dead_transitions == ()
    assert props.non_live is not None
    assert props.live is False
    assert set(props.non_live) == {t.name for t in net.transitions}
    assert props.reversible is False
    assert props.home_state is False
    assert props.bottom_sccs == 2
    # 'lf' can never fire again after 'right': the witness is a state of the right cycle, one step away
    w = props.non_live["lf"]
    assert w.sequence == ("right",)
    assert w.marking == {"r1": 1}
    assert fire_sequence(net, net.initial_marking, w.sequence) == net.marking(w.marking)
    assert props.one_safe
    assert props.stable_marking is False
    assert props.place_bounds == {"s": 1, "l1": 1, "l2": 1, "r1": 1, "r2": 1}


def test_home_state_without_reversibility() -> None:
    """s -> a <-> b: {a, b} is the only bottom SCC, so a is a home state; s is never seen again."""
    net = Net.build(
        "home",
        [("s", 1), "a", "b"],
        [
            {"name": "go", "inputs": {"s": 1}, "outputs": {"a": 1}},
            {"name": "ab", "inputs": {"a": 1}, "outputs": {"b": 1}},
            {"name": "ba", "inputs": {"b": 1}, "outputs": {"a": 1}},
        ],
    )
    props = analyse(net, explore(net))
    assert props.reversible is False
    assert props.home_state is True
    assert props.bottom_sccs == 1
    assert props.home_witness is not None
    assert props.non_live is not None
    assert props.home_witness.marking == {"a": 1}
    assert props.home_witness.sequence == ("go",)
    assert props.live is False
    assert set(props.non_live) == {"go"}


def test_deadlock_witness_is_shortest_and_stable_places() -> None:
    """Two ways to a dead end: 'long' needs three firings, 'short' one. The counter place is constant."""
    net = Net.build(
        "dead",
        [("p", 1), "q", "r", "done", ("const", 2)],
        [
            {"name": "long1", "inputs": {"p": 1}, "outputs": {"q": 1}},
            {"name": "long2", "inputs": {"q": 1}, "outputs": {"r": 1}},
            {"name": "long3", "inputs": {"r": 1}, "outputs": {"done": 1}},
            {"name": "short", "inputs": {"p": 1}, "outputs": {"done": 1}, "reads": {"const": 2}},
        ],
    )
    space = explore(net)
    props = analyse(net, space)
    assert props.deadlock
    assert props.dead_markings == 1
    assert props.deadlock_witness is not None
    assert props.unsafe_witness is not None
    assert props.deadlock_witness.sequence == ("short",)
    assert props.stable_marking
    assert props.stable_places == ("const",)
    assert props.one_safe is False
    assert props.unsafe_witness.sequence == ()  # const holds 2 from the start
    assert props.reversible is False
    assert props.home_state is True
    assert props.live is False


def test_selection_skips_work() -> None:
    net = two_traps()
    space = explore(net)
    props = analyse(net, space, properties={"deadlock", "bounds"})
    assert props.deadlock is False
    assert props.place_bounds is not None
    assert props.live is None
    assert props.reversible is None
    assert props.quasi_live is None
    with pytest.raises(ModelError, match="unknown properties"):
        analyse(net, space, properties={"liveness"})
    assert "live" in ALL_PROPERTIES


def test_backward_reachable() -> None:
    net = two_traps()
    space = explore(net)
    target = space.find(net.marking({"l2": 1}).counts)
    assert target is not None
    reach = backward_reachable(space, [target])
    names = {net.format_marking(space.marking(s)) for s in range(space.n_states) if reach[s]}
    assert names == {"{s}", "{l1}", "{l2}"}


def test_networkx_limit() -> None:
    net = two_traps()
    space = explore(net)
    assert space.to_networkx().number_of_edges() == 6
    with pytest.raises(ModelError, match="networkx"):
        space.to_networkx(limit=3)


@pytest.mark.parametrize("large", [False, True], ids=["numpy", "scipy"])
def test_reverse_graph_is_the_transposition(read_net, mcc_dir, monkeypatch, large: bool) -> None:
    """Both transpositions (numpy's counting sort, here split into many blocks of sources, and scipy's
    compiled one for large graphs) against numpy's stable sort of all edges by target, on a space of
    89,621 states (more than 2**16: both 16-bit digit passes run)."""
    import numpy as np

    import petrigrasp.analysis.properties as properties

    monkeypatch.setattr(properties, "_REVERSE_BLOCK", 1000)
    monkeypatch.setattr(properties, "_LARGE_GRAPH", 0 if large else 10**12)
    compiled = properties._compiled_transpose
    calls: list[bool] = []

    def recording(space: StateSpace) -> object:
        calls.append(True)
        return compiled(space)

    monkeypatch.setattr(properties, "_compiled_transpose", recording)
    space = explore(read_net(mcc_dir / "SwimmingPool-PT-01.pnml"))
    assert space.n_states > 1 << 16
    rev = properties.reverse_csr(space)
    order = np.argsort(space.dst, kind="stable")
    assert np.array_equal(rev.indices, space.src[order])
    assert np.array_equal(rev.indptr[1:], np.cumsum(np.bincount(space.dst, minlength=space.n_states)))
    assert rev.indptr[0] == 0
    assert calls == ([True] if large else [])


def test_python_sccs_are_scipys(read_net, mcc_dir, monkeypatch) -> None:
    """Tarjan in plain Python (small graphs) against scipy's strong components on contest nets, the
    same partition of the states (labels may be numbered otherwise)."""
    import numpy as np
    from scipy.sparse.csgraph import connected_components

    import petrigrasp.analysis.properties as properties

    for name in ("Philosophers-PT-000005", "SharedMemory-PT-000005", "BridgeAndVehicles-PT-V04P05N02"):
        space = explore(read_net(mcc_dir / f"{name}.pnml"))
        n_ours, ours = properties.tarjan(space.n_states, space.indptr.tolist(), space.dst.tolist())
        n_scipy, theirs = connected_components(space.csr, directed=True, connection="strong")
        assert n_ours == n_scipy
        pairs = np.unique(np.stack([ours, theirs]), axis=1)  # a bijection between the two numberings
        assert pairs.shape[1] == n_ours == np.unique(pairs[0]).size == np.unique(pairs[1]).size


@pytest.mark.parametrize("deep", [False, True], ids=["python", "scipy"])
def test_deep_graphs_are_searched_by_scipy(monkeypatch, deep: bool) -> None:
    """A graph deeper than ``_DEEP_GRAPH`` levels is searched by scipy's BFS (the Python levels would cost
    more than its import), with the answers of the Python search: on a chain 0 -> ... -> 2000 the last
    state is reached from every state and the first from none but itself; with a way back, from all."""
    import petrigrasp.analysis.properties as properties

    monkeypatch.setattr(properties, "_DEEP_GRAPH", 1000 if deep else 10**12)
    counts: list[int | None] = []
    scipy_count = properties._scipy_bfs_count

    def recording(rev: object, start: int, n: int) -> int | None:
        counts.append(scipy_count(rev, start, n))  # type: ignore[arg-type]
        return counts[-1]

    monkeypatch.setattr(properties, "_scipy_bfs_count", recording)
    one_way = explore(
        Net.build("chain", [("a", 2000), "b"], [{"name": "move", "inputs": {"a": 1}, "outputs": {"b": 1}}])
    )
    assert one_way.max_depth == 2000
    assert properties.reaches_all(one_way, one_way.n_states - 1)
    assert not properties.reaches_all(one_way, 0)
    both_ways = explore(
        Net.build(
            "shuttle",
            [("a", 2000), "b"],
            [
                {"name": "move", "inputs": {"a": 1}, "outputs": {"b": 1}},
                {"name": "back", "inputs": {"b": 1}, "outputs": {"a": 1}},
            ],
        )
    )
    assert properties.reaches_all(both_ways, 0)
    assert counts == ([2001, 1, 2001] if deep else [])
