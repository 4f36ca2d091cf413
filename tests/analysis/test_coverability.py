"""Karp-Miller coverability: hand-computed unbounded nets, bounded nets against a BFS and the MCC
oracle, refusal of non-monotone nets, budgets, and random monotone nets against a capped BFS."""

from __future__ import annotations

import csv
from collections import deque

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from petrigrasp.analysis.coverability import OMEGA, CoverabilityBudgetExceeded, PumpingWitness, karp_miller
from petrigrasp.errors import BudgetExceeded, InputError
from petrigrasp.io.pnml import read_pnml
from petrigrasp.model.expr import SignalRef
from petrigrasp.model.net import Marking, Net, Place, Signal, TransitionSpec
from petrigrasp.model.semantics import fire_sequence
from tests.paths import MCC
from tests.strategies import nets


# -- helpers (independent of the code under test) -----------------------------------------------------
class CapHit(Exception):
    pass


def bfs(net: Net, cap: int = 100_000) -> tuple[set[tuple[int, ...]], int]:
    """Reachable markings and firing count of a monotone net (weighted and read arcs) by plain BFS;
    raises CapHit when more than ``cap`` markings are found."""
    need = np.maximum(np.asarray(net.pre), np.asarray(net.read)).tolist()
    eff = (np.asarray(net.post) - np.asarray(net.pre)).tolist()
    m0 = net.initial_marking.counts
    seen = {m0}
    queue = deque([m0])
    edges = 0
    while queue:
        m = queue.popleft()
        for a, d in zip(need, eff, strict=True):
            if all(x >= w for x, w in zip(m, a, strict=True)):
                edges += 1
                m2 = tuple(x + e for x, e in zip(m, d, strict=True))
                if m2 not in seen:
                    seen.add(m2)
                    if len(seen) > cap:
                        raise CapHit
                    queue.append(m2)
    return seen, edges


def bounds_of(net: Net, markings: set[tuple[int, ...]]) -> dict[str, int]:
    arr = np.array(sorted(markings))
    return {p.name: int(arr[:, i].max()) for i, p in enumerate(net.places)}


def rows(result) -> set[tuple[int | str, ...]]:
    """KM node markings with 'w' for omega."""
    return {tuple("w" if v == OMEGA else int(v) for v in row) for row in result.markings}


def check_witness(net: Net, w: PumpingWitness, times: int = 3) -> None:
    """Replay prefix then the repeat sequence ``times`` times: every repeat is enabled, never loses a
    token anywhere, and strictly gains on exactly the pumped places."""
    m = fire_sequence(net, net.initial_marking, list(w.prefix))
    pumped = {net.place(p) for p in w.pumped}
    assert pumped
    assert w.repeat
    for _ in range(times):
        m2 = fire_sequence(net, m, list(w.repeat))
        for i in range(len(net.places)):
            assert m2[i] >= m[i]
            assert (m2[i] > m[i]) == (i in pumped)
        m = m2


# -- hand-computed unbounded nets ---------------------------------------------------------------------
def test_doubling():
    """t: p -> 2p from p=1. The successor p=2 strictly covers the root, so p becomes omega; t then
    loops on {p: omega}. Two nodes, two firings."""
    net = Net.build("double", [("p", 1)], [{"name": "t", "inputs": {"p": 1}, "outputs": {"p": 2}}])
    r = karp_miller(net)
    assert not r.bounded
    assert r.unbounded_places == ("p",)
    assert r.place_bounds == {"p": None}
    assert rows(r) == {(1,), ("w",)}
    assert r.nodes == 2
    assert len(r.edges) == 2
    assert r.witness == PumpingWitness(prefix=(), repeat=("t",), pumped=("p",))
    check_witness(net, r.witness)
    assert r.max_tokens_in_place is None
    assert r.max_tokens_per_marking is None
    assert r.covers({"p": 10**9})
    assert r.covers(Marking((0,)))


def test_producer_without_consumer():
    """ready -produce-> produced -deliver-> ready + buffer. After produce, deliver the marking
    (1, 0, 1) covers the root (1, 0, 0), so buffer is omega. Nodes: (1,0,0), (0,1,0), (1,0,w),
    (0,1,w); ready and produced stay 1-bounded."""
    net = Net.build(
        "producer",
        [("ready", 1), "produced", "buffer"],
        [
            {"name": "produce", "inputs": {"ready": 1}, "outputs": {"produced": 1}},
            {"name": "deliver", "inputs": {"produced": 1}, "outputs": {"ready": 1, "buffer": 1}},
        ],
    )
    r = karp_miller(net)
    assert not r.bounded
    assert r.unbounded_places == ("buffer",)
    assert r.place_bounds == {"ready": 1, "produced": 1, "buffer": None}
    assert rows(r) == {(1, 0, 0), (0, 1, 0), (1, 0, "w"), (0, 1, "w")}
    assert r.witness == PumpingWitness(prefix=(), repeat=("produce", "deliver"), pumped=("buffer",))
    check_witness(net, r.witness)
    assert not r.covers({"ready": 1, "produced": 1})  # the producer is 1-safe as a whole


def test_unbounded_only_after_a_choice():
    """p0 chooses t1 (to a, then stop) or t2 (to b, where t3 loops adding a token to q). Only q is
    unbounded; the witness goes through the choice: prefix (t2,), repeat (t3,)."""
    net = Net.build(
        "choice",
        [("p0", 1), "a", "b", "q"],
        [
            {"name": "t1", "inputs": {"p0": 1}, "outputs": {"a": 1}},
            {"name": "t2", "inputs": {"p0": 1}, "outputs": {"b": 1}},
            {"name": "t3", "inputs": {"b": 1}, "outputs": {"b": 1, "q": 1}},
        ],
    )
    r = karp_miller(net)
    assert r.unbounded_places == ("q",)
    assert r.place_bounds == {"p0": 1, "a": 1, "b": 1, "q": None}
    assert rows(r) == {(1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 1, "w")}
    assert r.witness == PumpingWitness(prefix=("t2",), repeat=("t3",), pumped=("q",))
    assert r.path_to(int(np.flatnonzero((r.markings == OMEGA).any(axis=1))[0])) == ("t2", "t3")
    check_witness(net, r.witness)


def test_second_order_omega():
    """Adding t4: 2 q -> a to the choice net makes a unbounded too, but only through the omega in q
    (t3 t3 t4 repeated): a is named unbounded, yet only q has a direct witness."""
    net = Net.build(
        "choice2",
        [("p0", 1), "a", "b", "q"],
        [
            {"name": "t1", "inputs": {"p0": 1}, "outputs": {"a": 1}},
            {"name": "t2", "inputs": {"p0": 1}, "outputs": {"b": 1}},
            {"name": "t3", "inputs": {"b": 1}, "outputs": {"b": 1, "q": 1}},
            {"name": "t4", "inputs": {"q": 2}, "outputs": {"a": 1}},
        ],
    )
    r = karp_miller(net)
    assert r.unbounded_places == ("a", "q")
    assert r.place_bounds == {"p0": 1, "a": None, "b": 1, "q": None}
    assert set(r.witnesses) == {"q"}
    check_witness(net, r.witnesses["q"])
    # a really is unbounded: (t3 t3 t4) pumps it from b = 1.
    check_witness(net, PumpingWitness(prefix=("t2",), repeat=("t3", "t3", "t4"), pumped=("a",)))


def test_omega_minus_a_constant_is_omega():
    """gen pumps q while g holds; stop moves g to h; eat takes from q. Nodes (g, q, h): the root
    (1,0,0); gen gives (1,1,0) > root, so (1,w,0); stop gives (0,0,1) from the root (eat dead there)
    and (0,w,1) from (1,w,0); eat loops on (0,w,1) since w - 1 = w (and no ancestor is covered there).
    Firings: 2 at the root, 2 at (1,w,0), 1 at (0,w,1)."""
    net = Net.build(
        "eat",
        [("g", 1), "q", "h"],
        [
            {"name": "gen", "inputs": {"g": 1}, "outputs": {"g": 1, "q": 1}},
            {"name": "stop", "inputs": {"g": 1}, "outputs": {"h": 1}},
            {"name": "eat", "inputs": {"q": 1, "h": 1}, "outputs": {"h": 1}},
        ],
    )
    r = karp_miller(net)
    assert rows(r) == {(1, 0, 0), (1, "w", 0), (0, 0, 1), (0, "w", 1)}
    assert r.place_bounds == {"g": 1, "q": None, "h": 1}
    assert len(r.edges) == 5


def test_read_arcs_are_monotone():
    """gen reads the switch (not consumed) and adds to out: out unbounded; switch stays 1."""
    net = Net.build(
        "reads",
        [("switch", 1), "out"],
        [
            {"name": "gen", "reads": {"switch": 1}, "outputs": {"out": 1}},
        ],
    )
    r = karp_miller(net)
    assert r.unbounded_places == ("out",)
    assert r.place_bounds["switch"] == 1
    assert r.witness is not None
    check_witness(net, r.witness)


def test_weights_and_no_transitions():
    """t takes 2 from p and gives 3: from p = 2, one firing gives 3 >= 2, so p is omega; with p = 1
    t is dead and the only node is the initial marking."""
    net = Net.build("w", [("p", 2)], [{"name": "t", "inputs": {"p": 2}, "outputs": {"p": 3}}])
    assert karp_miller(net).unbounded_places == ("p",)
    net = Net.build("w", [("p", 1)], [{"name": "t", "inputs": {"p": 2}, "outputs": {"p": 3}}])
    r = karp_miller(net)
    assert r.bounded
    assert r.nodes == 1
    assert len(r.edges) == 0
    assert r.witness is None
    r = karp_miller(Net.build("none", [("p", 3)], []))
    assert r.bounded
    assert r.place_bounds == {"p": 3}
    assert r.max_tokens_per_marking == 3


# -- bounded nets -------------------------------------------------------------------------------------
def test_bounded_mutex_matches_bfs():
    """The 2-process mutex has 3 reachable markings (both idle, 1 critical, 2 critical), 4 firings."""
    net = Net.build(
        "mutex",
        [("idle1", 1), "cs1", ("idle2", 1), "cs2", ("mutex", 1)],
        [
            {"name": "enter1", "inputs": {"idle1": 1, "mutex": 1}, "outputs": {"cs1": 1}},
            {"name": "exit1", "inputs": {"cs1": 1}, "outputs": {"idle1": 1, "mutex": 1}},
            {"name": "enter2", "inputs": {"idle2": 1, "mutex": 1}, "outputs": {"cs2": 1}},
            {"name": "exit2", "inputs": {"cs2": 1}, "outputs": {"idle2": 1, "mutex": 1}},
        ],
    )
    r = karp_miller(net)
    assert r.bounded
    assert r.unbounded_places == ()
    assert r.witness is None
    assert r.nodes == 3
    assert len(r.edges) == 4
    assert r.place_bounds == {p.name: 1 for p in net.places}
    seen, edges = bfs(net)
    assert rows(r) == seen
    assert len(r.edges) == edges


def load_oracle() -> dict[str, dict[str, str]]:
    with open(MCC / "oracle.csv") as fh:
        return {row["model"]: row for row in csv.DictReader(fh)}


@pytest.mark.parametrize(
    "model",
    [
        "ERK-PT-000001",
        "Philosophers-PT-000005",
        "SharedMemory-PT-000005",
        "BridgeAndVehicles-PT-V04P05N02",
        "FMS-PT-00002",
        "CSRepetitions-PT-02",
    ],
)
def test_bounded_mcc_nets_match_the_oracle(model: str):
    """On a bounded net no acceleration happens: the nodes are the reachable markings."""
    oracle = load_oracle()[model]
    r = karp_miller(read_pnml(MCC / f"{model}.pnml"))
    assert r.bounded
    assert r.nodes == int(oracle["states"])
    assert len(r.edges) == int(oracle["rg_edges"])
    assert r.max_tokens_in_place == int(oracle["max_tokens_in_place"])
    assert r.max_tokens_per_marking == int(oracle["max_tokens_per_marking"])


# -- refusals and budgets -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("feature", "spec", "places"),
    [
        ("inhibitor arcs", {"inhibitors": {"p": 1}}, ["p"]),
        ("reset arcs", {"resets": ["p"]}, ["p"]),
        ("priorities", {"priority": 2}, ["p"]),
        ("place capacities", {}, [Place("p", 0, capacity=3)]),
    ],
)
def test_non_monotone_nets_are_refused(feature, spec, places):
    net = Net.build("nm", places, [{"name": "t", "outputs": {"p": 1}, **spec}])
    with pytest.raises(InputError, match=feature):
        karp_miller(net)


def test_guards_are_refused():
    net = Net.build(
        "g", ["p"], [{"name": "t", "outputs": {"p": 1}, "guard": SignalRef("go")}], signals=(Signal("go"),)
    )
    with pytest.raises(InputError, match=r"monotone.*guards"):
        karp_miller(net)


def counter_net(k: int) -> Net:
    """k independent 2-state switches: 2**k reachable markings, bounded."""
    places = [n for i in range(k) for n in ((f"off{i}", 1), f"on{i}")]
    trans = [
        t
        for i in range(k)
        for t in (
            TransitionSpec(name=f"up{i}", inputs={f"off{i}": 1}, outputs={f"on{i}": 1}),
            TransitionSpec(name=f"down{i}", inputs={f"on{i}": 1}, outputs={f"off{i}": 1}),
        )
    ]
    return Net.build(f"switches{k}", places, trans)


def test_node_budget():
    assert karp_miller(counter_net(6)).nodes == 2**6
    with pytest.raises(BudgetExceeded, match="budget of 1000 nodes") as info:
        karp_miller(counter_net(12), max_nodes=1000)
    assert isinstance(info.value, CoverabilityBudgetExceeded)
    assert info.value.nodes == 1000
    assert info.value.unbounded_places == ()
    assert info.value.exit_code == 3


def test_budget_keeps_what_was_found():
    """A generator next to a large bounded part: the omega in q is found at depth 2, long before the
    budget runs out, and is reported with its witness."""
    base = counter_net(12)
    net = Net.build(
        "mixed",
        [*base.places, ("g", 1), "q"],
        [
            {"name": "gen", "inputs": {"g": 1}, "outputs": {"g": 1, "q": 1}},
            *(
                TransitionSpec(
                    name=t.name,
                    inputs=[(base.places[p].name, w) for p, w in t.inputs],
                    outputs=[(base.places[p].name, w) for p, w in t.outputs],
                )
                for t in base.transitions
            ),
        ],
    )
    with pytest.raises(CoverabilityBudgetExceeded, match="already known to be unbounded: q") as info:
        karp_miller(net, max_nodes=500)
    assert info.value.unbounded_places == ("q",)
    assert info.value.witness is not None
    check_witness(net, info.value.witness)


def test_time_budget():
    with pytest.raises(CoverabilityBudgetExceeded, match="time budget"):
        karp_miller(counter_net(14), time_budget_s=0.0)


# -- random monotone nets against a capped BFS --------------------------------------------------------
MONOTONE_NETS = nets(
    places=(1, 5),
    transitions=(1, 5),
    net_name="rand",
    tokens=st.integers(0, 3),
    weights=st.integers(1, 2),
    inputs=(0, 2),
    outputs=2,
    reads=1,
)


@settings(max_examples=200, deadline=None)
@given(MONOTONE_NETS)
def test_random_monotone_nets(net: Net):
    try:
        r = karp_miller(net, max_nodes=2_000)
    except BudgetExceeded:
        assume(False)
        return
    if r.bounded:
        reached, edges = bfs(net, cap=5_000)
        assert rows(r) == reached
        assert len(r.edges) == edges
        assert r.place_bounds == bounds_of(net, reached)
        assert r.witness is None
        return
    cap = 300
    with pytest.raises(CapHit):
        bfs(net, cap=cap)
    assert r.witness is not None
    check_witness(net, r.witness)
    for place, w in r.witnesses.items():
        assert place in w.pumped
        check_witness(net, w, times=2)
    assert set(r.witnesses) <= set(r.unbounded_places)
    # Soundness of the finite bounds and completeness of the cover, on what a capped BFS can see.
    seen: set[tuple[int, ...]] = set()
    m0 = net.initial_marking.counts
    queue = deque([m0])
    seen.add(m0)
    need = np.maximum(np.asarray(net.pre), np.asarray(net.read)).tolist()
    eff = (np.asarray(net.post) - np.asarray(net.pre)).tolist()
    while queue and len(seen) < cap:
        m = queue.popleft()
        assert r.covers(Marking(m))
        for a, d in zip(need, eff, strict=True):
            if all(x >= w for x, w in zip(m, a, strict=True)):
                m2 = tuple(x + e for x, e in zip(m, d, strict=True))
                if m2 not in seen:
                    seen.add(m2)
                    queue.append(m2)
    for i, p in enumerate(net.places):
        b = r.place_bounds[p.name]
        if b is not None:
            assert max(m[i] for m in seen) <= b
