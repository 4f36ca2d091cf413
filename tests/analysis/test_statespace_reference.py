"""Differential tests: the vectorised explorer against the simple reference explorer on random nets.

Random small nets with weights, read, inhibitor and reset arcs, capacities and priorities. Same state
set, same BFS distances, same edge multiset, same deadlocks and the same liveness, quasi-liveness,
reversibility and home-state answers; witnesses replay with ``fire_sequence`` and are shortest.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections import Counter
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import ModuleType
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from petrigrasp.analysis.properties import analyse
from petrigrasp.analysis.statespace import StateSpace, UnboundedNet, explore
from petrigrasp.errors import BudgetExceeded
from petrigrasp.model.net import Net, Place, Transition, TransitionSpec
from petrigrasp.model.semantics import enabled_transitions, fire_sequence
from tests.analysis.explorer_reference import explore_reference
from tests.paths import MCC
from tests.strategies import reference_nets

MAX_STATES = 400


@st.composite
def conservative_nets(draw) -> Net:
    """Token-preserving transitions (bounded, often live, tens to hundreds of states), with some
    read/inhibitor/reset arcs and priorities on top."""
    n_p = draw(st.integers(2, 5))
    n_t = draw(st.integers(2, 6))
    places = [Place(f"p{i}", draw(st.sampled_from([0, 1, 2, 3]))) for i in range(n_p)]
    transitions = []
    for j in range(n_t):
        a, b = draw(st.lists(st.integers(0, n_p - 1), min_size=2, max_size=2, unique=True))
        w = draw(st.sampled_from([1, 1, 2]))
        reads = draw(st.dictionaries(st.integers(0, n_p - 1), st.integers(1, 2), max_size=1))
        inhib = draw(st.dictionaries(st.integers(0, n_p - 1), st.integers(1, 3), max_size=1))
        resets = tuple(sorted(draw(st.sets(st.integers(0, n_p - 1), max_size=1)))) if j == 0 else ()
        transitions.append(
            Transition(
                f"t{j}",
                ((a, w),),
                ((b, w),),
                tuple(sorted(reads.items())),
                tuple(sorted(inhib.items())),
                resets,
                priority=draw(st.sampled_from([0, 0, 0, 1])),
            )
        )
    return Net("conservative", tuple(places), tuple(transitions))


# The explorer's level paths (``_Explorer``), each forced: whole-array levels only; plain-Python levels
# only, with every visited state in the dict and no merged levels; and a mix that switches between the
# two on levels of more than a few states, looks states up in the visited set from the Python side,
# merges its dict into the set every few states and merges levels along chains of two steps already;
# and whole-array levels expanded in blocks of two sources (provisional targets patched per level).
MODES: dict[str, dict[str, int]] = {
    "array": {"_SCALAR_WORK": 0},
    "blocked": {"_SCALAR_WORK": 0, "_BLOCK_STATES": 2},
    "scalar": {"_SCALAR_WORK": 10**9, "_SEEN_SEED": 10**9, "_SEEN_MAX": 10**9, "_RAY_AFTER": 10**9},
    "mixed": {"_SCALAR_WORK": 40, "_SEEN_SEED": 0, "_SEEN_MAX": 8, "_RAY_AFTER": 2, "_RAY_MIN": 2},
}
FIELDS = (
    "markings",
    "dst",
    "transition",
    "indptr",
    "parent",
    "parent_transition",
    "level_offsets",
    "firing_counts",
)


@contextmanager
def level_paths(mode: str) -> Iterator[None]:
    from petrigrasp.analysis.statespace import explorer  # the module whose settings these are

    saved = {name: getattr(explorer, name) for name in MODES[mode]}
    for name, value in MODES[mode].items():
        setattr(explorer, name, value)
    try:
        yield
    finally:
        for name, value in saved.items():
            setattr(explorer, name, value)


def explore_each_way(net: Net, **kwargs) -> dict[str, StateSpace]:
    """The state space by each level path; they must agree array for array (same ids and parents)."""
    spaces = {}
    for mode in MODES:
        with level_paths(mode):
            spaces[mode] = explore(net, **kwargs)
    first = spaces["array"]
    for mode, space in spaces.items():
        for field in FIELDS:
            assert np.array_equal(getattr(space, field), getattr(first, field)), (mode, field)
    return spaces


def _check(net: Net) -> None:
    ref = explore_reference(net, MAX_STATES)
    if ref is None:
        for mode in MODES:
            with level_paths(mode), pytest.raises(BudgetExceeded):
                explore(net, max_states=MAX_STATES)
        return
    space = explore_each_way(net, max_states=MAX_STATES)["mixed"]
    ours = [tuple(int(c) for c in row) for row in space.markings]
    assert set(ours) == ref.states
    assert len(ours) == len(ref.states)
    assert [ref.dist[m] for m in ours] == space.depth.tolist()
    assert ours[0] == tuple(p.initial for p in net.places)
    ours_edges = Counter(
        (ours[s], int(t), ours[d])
        for s, t, d in zip(space.src.tolist(), space.transition.tolist(), space.dst.tolist(), strict=True)
    )
    assert ours_edges == ref.edge_multiset()
    assert space.src.tolist() == sorted(space.src.tolist())  # source-major
    assert space.max_tokens_place == max(max(m) for m in ref.states)
    assert space.max_tokens_marking == max(sum(m) for m in ref.states)

    props = analyse(net, space)
    dead = ref.deadlocks()
    assert props.deadlock == bool(dead)
    assert props.dead_markings == len(dead)
    assert props.quasi_live == all(ref.quasi_live())
    live = ref.live()
    assert props.live == all(live)
    assert props.non_live is not None
    assert props.dead_transitions is not None
    assert set(props.non_live) == {net.transitions[t].name for t, ok in enumerate(live) if not ok}
    assert props.reversible == ref.reversible()
    assert props.home_state == ref.has_home_state()
    names = [t.name for t in net.transitions]
    assert set(props.dead_transitions) == {names[t] for t, q in enumerate(ref.quasi_live()) if not q}
    for name in props.non_live:
        w = props.non_live[name]
        m = fire_sequence(net, net.initial_marking, w.sequence)
        assert net.marking_dict(m) == w.marking
        assert len(w.sequence) == ref.dist[m.counts]
        assert not ref.can_fire_from(m.counts, names.index(name))
    if props.deadlock_witness is not None:
        w = props.deadlock_witness
        m = fire_sequence(net, net.initial_marking, w.sequence)
        assert enabled_transitions(net, m) == []
        assert len(w.sequence) == min(ref.dist[d] for d in dead)
    if props.unsafe_witness is not None:
        w = props.unsafe_witness
        m = fire_sequence(net, net.initial_marking, w.sequence)
        assert max(m.counts) > 1
        assert len(w.sequence) == min(ref.dist[x] for x in ref.states if max(x) > 1)
    # path_to is a shortest replayable sequence for every state
    for s in range(0, space.n_states, max(1, space.n_states // 25)):
        seq = space.path_to(s)
        assert fire_sequence(net, net.initial_marking, seq).counts == ours[s]
        assert len(seq) == ref.dist[ours[s]]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(reference_nets())
def test_against_reference_all_arc_kinds(net: Net) -> None:
    _check(net)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(conservative_nets())
def test_against_reference_conservative(net: Net) -> None:
    _check(net)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(reference_nets(plain=True))
def test_against_reference_plain(net: Net) -> None:
    _check(net)


def test_wide_fields_and_widening() -> None:
    """A place that grows to 300 tokens (fields widen several times, dtype goes to uint16)."""
    net = Net.build(
        "grow",
        [("a", 300), "b"],
        [
            {"name": "move", "inputs": {"a": 1}, "outputs": {"b": 1}},
        ],
    )
    space = explore(net)
    assert space.n_states == 301
    assert space.max_tokens_place == 300
    assert space.markings.dtype.itemsize >= 2
    assert space.path_to(300) == [0] * 300


def test_multiword_keys() -> None:
    """Two tokens walking a chain of 70 places: 70 fields that widen to 2 bits, so keys span 3 words."""
    n = 70
    places = [(f"p{i}", 2 if i == 0 else 0) for i in range(n)]
    trans: list[TransitionSpec] = [
        {"name": f"t{i}", "inputs": {f"p{i}": 1}, "outputs": {f"p{i + 1}": 1}} for i in range(n - 1)
    ]
    net = Net.build("chain", places, trans)
    ref = explore_reference(net, 100_000)
    assert ref is not None
    assert len(ref.states) == n * (n + 1) // 2
    space = explore(net)
    assert {tuple(int(c) for c in r) for r in space.markings} == ref.states
    assert space.n_edges == len(ref.edges)
    assert space.depth.tolist() == [ref.dist[tuple(int(c) for c in r)] for r in space.markings]


def _pump() -> Net:
    """Unbounded without a transition that only adds tokens: the cycle fwd, back adds one token to c."""
    return Net.build(
        "pump",
        [("a", 1), "b", "c"],
        [
            {"name": "fwd", "inputs": {"a": 1}, "outputs": {"b": 1, "c": 1}},
            {"name": "back", "inputs": {"b": 1}, "outputs": {"a": 1}},
        ],
    )


def test_budget_message() -> None:
    with pytest.raises(BudgetExceeded) as info:
        explore(_pump(), max_states=50)
    assert not isinstance(info.value, UnboundedNet)
    assert "more than 50 states" in info.value.message
    assert "depth" in info.value.message
    assert "--max-states" in (info.value.hint or "")


def test_time_budget() -> None:
    with pytest.raises(BudgetExceeded) as info:
        explore(_pump(), max_states=10**9, time_budget_s=0.05)
    assert "time budget" in info.value.message


@pytest.mark.parametrize("work", [0, 10**9])  # the array path, the scalar path
def test_a_transition_that_only_adds_tokens_stops_the_exploration(monkeypatch, work: int) -> None:
    """Once ``gen`` (effect +1 on p, nothing taken) is enabled in a monotone net, it fires forever: the
    exploration stops there with the way to it (three firings of ``step`` feed q up to gen's need)."""
    from petrigrasp.analysis.statespace import explorer

    monkeypatch.setattr(explorer, "_SCALAR_WORK", work)
    net = Net.build(
        "late",
        [("a", 3), "q", "p"],
        [
            {"name": "step", "inputs": {"a": 1}, "outputs": {"q": 1}},
            {"name": "gen", "reads": {"q": 3}, "outputs": {"p": 1}},
        ],
    )
    with pytest.raises(UnboundedNet) as info:
        explore(net)
    exc = info.value
    assert [net.transitions[t].name for t in exc.prefix] == ["step"] * 3
    assert net.transitions[exc.transition].name == "gen"
    assert exc.pumped == (2,)
    m = fire_sequence(net, net.initial_marking, [net.transitions[t].name for t in exc.prefix])
    for _ in range(3):  # the witness replays, and gen keeps firing from there
        m = fire_sequence(net, m, ["gen"])
    assert m.counts == (0, 3, 3)
    # not monotone (an inhibitor arc on p): no such conclusion, the budget decides
    capped = Net.build("capped", ["p"], [{"name": "gen", "outputs": {"p": 1}, "inhibitors": {"p": 5}}])
    assert explore(capped).n_states == 6


def test_progress_and_networkx() -> None:
    net = Net.build(
        "pair",
        [("a", 1), "b"],
        [
            {"name": "go", "inputs": {"a": 1}, "outputs": {"b": 1}},
            {"name": "back", "inputs": {"b": 1}, "outputs": {"a": 1}},
        ],
    )
    calls = []
    space = explore(net, progress=lambda s, d: calls.append((s, d)))
    assert calls
    assert calls[-1][0] == 2
    g = space.to_networkx()
    assert g.number_of_nodes() == 2
    assert g.number_of_edges() == 2
    assert space.marking(1).counts == (0, 1)
    assert space.find((0, 1)) == 1
    assert space.find((1, 1)) is None


def _graph(space) -> tuple[Counter, dict]:
    """The graph by markings: the multiset of (source, transition, target) and each marking's depth."""
    rows = [tuple(int(c) for c in row) for row in space.markings]
    triples = zip(space.src.tolist(), space.transition.tolist(), space.dst.tolist(), strict=True)
    edges = Counter((rows[s], int(t), rows[d]) for s, t, d in triples)
    return edges, dict(zip(rows, space.depth.tolist(), strict=True))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(conservative_nets(), st.data())
def test_bound_hints_change_nothing_but_the_layout(net: Net, data) -> None:
    """``bounds`` only widens key digits up front: exact, too small, too large or missing hints all give
    the same graph as no hint; with one-word keys (these nets) even the same state ids and parents."""
    try:
        plain = explore(net, max_states=MAX_STATES)
    except BudgetExceeded:
        assume(False)
    exact = plain.place_bounds.tolist()
    hint = data.draw(
        st.lists(
            st.one_of(st.none(), st.integers(0, 8), st.sampled_from(exact)),
            min_size=len(exact),
            max_size=len(exact),
        )
    )
    for bounds in (exact, hint, [1000] * len(exact), [2**20] * len(exact)):
        space = explore(net, max_states=MAX_STATES, bounds=bounds)
        for field in ("markings", "dst", "transition", "indptr", "parent", "parent_transition"):
            assert (getattr(space, field) == getattr(plain, field)).all(), field


def test_bound_hints_on_multiword_keys() -> None:
    """Keys of two words (twelve places of 8 bits): hints that move the word boundary renumber states
    within a level but leave the graph (edges by marking, depths) as it is, and a hint that would need
    more words is not taken. Two transitions each take one token from six places, 60 times at most:
    61 x 61 states, and t_a/t_b fire in every state where their sides are not empty."""
    k = 60
    places = [Place(f"a{i}", k) for i in range(12)] + [Place("b", 0), Place("c", 0)]
    t_a = Transition("t_a", tuple((i, 1) for i in range(6)), ((12, 1),))
    t_b = Transition("t_b", tuple((i, 1) for i in range(6, 12)), ((13, 1),))
    net = Net("two_sides", tuple(places), (t_a, t_b))
    plain = explore(net)
    assert plain.n_states == (k + 1) ** 2
    assert plain.n_edges == 2 * k * (k + 1)
    exact = [k] * 12 + [k, k]
    for bounds in (exact, [None] * 12 + [k, k], [2**30] * 14):
        space = explore(net, bounds=bounds)
        assert _graph(space) == _graph(plain)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(reference_nets())
def test_large_level_code_paths_against_reference(net: Net) -> None:
    """Levels above ``SMALL_LEVEL`` elements test arcs and decode keys one place at a time; the small
    nets here would never reach that code, so the threshold is dropped to 0 for them, in every module
    that reads it (``keys`` owns it; ``arcs`` imports it by name)."""
    threshold = "SMALL_LEVEL"
    readers = _modules_reading(threshold)
    assert {"keys", "arcs"} <= {m.__name__.rsplit(".", 1)[1] for m in readers}
    saved = [getattr(m, threshold) for m in readers]
    for m in readers:
        setattr(m, threshold, 0)
    try:
        _check(net)
    finally:
        for m, value in zip(readers, saved, strict=True):
            setattr(m, threshold, value)


def _modules_reading(name: str) -> list[ModuleType]:
    """The modules of the state-space package that hold ``name`` (a constant one owns, others import)."""
    import petrigrasp.analysis.statespace as statespace

    modules = [
        importlib.import_module(f"{statespace.__name__}.{info.name}")
        for info in pkgutil.iter_modules(statespace.__path__)
    ]
    return [m for m in modules if hasattr(m, name)]


def test_semiflow_bounds_spare_the_re_encodings_of_bridge_and_vehicles(monkeypatch) -> None:
    """What the hint is for (``explore``'s docstring): BridgeAndVehicles' places grow past their initial
    digits eleven times without it (twelve layouts); with its P-semiflow bounds the first is the last."""
    from petrigrasp.analysis.invariants import p_semiflows, semiflow_bounds
    from petrigrasp.analysis.statespace import keys
    from petrigrasp.io.pnml import read_pnml

    path = MCC / "BridgeAndVehicles-PT-V04P05N02.pnml"
    net = read_pnml(path)
    by_name = semiflow_bounds(net, p_semiflows(net))
    layouts: list[list[int]] = []
    make = keys.KeyLayout.make

    def recording(r: list[int]) -> keys.KeyLayout:
        layouts.append(r)
        return make(r)

    monkeypatch.setattr(keys.KeyLayout, "make", staticmethod(recording))
    plain = explore(net)
    assert len(layouts) == 12
    layouts.clear()
    hinted = explore(net, bounds=[by_name[p.name] for p in net.places])
    assert len(layouts) == 2  # the default one, and the hinted one that replaces it
    assert _graph(hinted) == _graph(plain)
    assert hinted.n_states == 2874


@st.composite
def chains(draw) -> Net:
    """A long chain (``move`` takes a token from a to b, 20 to 90 times) that side transitions, enabled
    from some count of b on (read arcs) or up to some count (inhibitor arcs, capacities), branch off,
    block or cut short: the shapes where levels are merged along a chain, and where that must stop."""
    k = draw(st.integers(20, 90))
    cap = draw(st.one_of(st.none(), st.integers(5, k)))
    places = [Place("a", k), Place("b", 0, cap), Place("c", 0)]
    transitions = [Transition("move", ((0, 1),), ((1, 1),), priority=draw(st.sampled_from([0, 0, 1])))]
    for j in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(["read", "inhibitor", "back"]))
        at = draw(st.integers(1, k))
        if kind == "read":  # fires once b holds ``at`` tokens: a branch off the chain
            transitions.append(
                Transition(
                    f"side{j}", ((0, 1),), ((2, 1),), reads=((1, at),), priority=draw(st.sampled_from([0, 1]))
                )
            )
        elif kind == "inhibitor":  # c grows while b is below ``at``
            transitions.append(Transition(f"side{j}", ((0, 1),), ((2, 1),), inhibitors=((1, at),)))
        else:  # a token back from b to a: the chain runs into visited states
            transitions.append(
                Transition(f"side{j}", ((1, at),), ((0, at),), priority=draw(st.sampled_from([0, 1])))
            )
    return Net("chain", tuple(places), tuple(transitions))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(chains())
def test_chains_against_reference(net: Net) -> None:
    _check(net)


def test_each_path_runs(monkeypatch) -> None:
    """The pinning above is not vacuous: on a chain the default settings merge levels, and the forced
    modes take the path they name (the array path only when it is forced)."""
    from petrigrasp.analysis.statespace import explorer

    calls: Counter[str] = Counter()

    def counted(method: Callable[..., Any], name: str) -> Callable[..., Any]:
        def run(self: object, *a: object) -> Any:
            calls.update([name])
            return method(self, *a)

        return run

    for name in ("_array_level", "_scalar_levels", "_ray_levels"):
        monkeypatch.setattr(explorer._Explorer, name, counted(getattr(explorer._Explorer, name), name))
    net = Net.build("chain", [("a", 5000), "b"], [{"name": "move", "inputs": {"a": 1}, "outputs": {"b": 1}}])
    space = explore(net, bounds=[5000, 5000])
    assert space.n_states == 5001
    assert space.max_depth == 5000
    assert calls["_ray_levels"] >= 1
    assert calls["_array_level"] == 0
    assert calls["_scalar_levels"] < 10  # 5000 levels, almost all merged
    for mode, used in (("array", "_array_level"), ("scalar", "_scalar_levels")):
        calls.clear()
        with level_paths(mode):
            explore(net)
        assert calls[used], mode
        assert not calls["_ray_levels"], mode


@pytest.mark.parametrize("mode", list(MODES))
def test_state_budget_is_exact_on_every_path(mode: str) -> None:
    """``max_states`` is the largest number of states returned: 1000 fit, 999 do not (a chain, where
    the merged levels must stop at the budget like single levels do)."""
    net = Net.build("chain", [("a", 999), "b"], [{"name": "move", "inputs": {"a": 1}, "outputs": {"b": 1}}])
    with level_paths(mode):
        assert explore(net, max_states=1000).n_states == 1000
        with pytest.raises(BudgetExceeded) as info:
            explore(net, max_states=999)
    assert not isinstance(info.value, UnboundedNet)
    assert "more than 999 states (found 1000 by BFS depth 999" in info.value.message


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(reference_nets(), conservative_nets()))
def test_large_graph_properties_against_reference(net: Net) -> None:
    """Graphs of more than ``_LARGE_GRAPH`` edges answer "every state reaches this one" by scipy's BFS
    over the block-built transposition, and the SCC passes go in blocks of sources; the small nets
    here take those paths with the threshold dropped to 0 and blocks of 3 sources."""
    import petrigrasp.analysis.properties as properties

    saved = properties._LARGE_GRAPH, properties._edge_blocks.__defaults__
    properties._LARGE_GRAPH, properties._edge_blocks.__defaults__ = 0, (3,)
    try:
        _check(net)
    finally:
        properties._LARGE_GRAPH, properties._edge_blocks.__defaults__ = saved
