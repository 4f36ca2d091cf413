"""P- and T-semiflows: hand-computed textbook nets, a brute-force second method, and MCC nets.

Expected values are derived by hand in each test (or by brute force), never copied from the code.
"""

from __future__ import annotations

import itertools
from collections import deque
from fractions import Fraction
from math import gcd

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from petrigrasp.analysis.invariants import (
    SemiflowBudgetExceeded,
    conservative,
    covered_by_p_semiflows,
    minimal_semiflows,
    p_semiflows,
    semiflow_bounds,
    strictly_conservative,
    t_semiflows,
    verify,
)
from petrigrasp.io.pnml import read_pnml
from petrigrasp.model.net import Net, TransitionSpec
from tests.paths import MCC
from tests.strategies import nets


# -- helpers (independent of the code under test) -----------------------------------------------------
def as_set(flows: list[dict[str, int]]) -> set[frozenset[tuple[str, int]]]:
    return {frozenset(f.items()) for f in flows}


def vec(net: Net, flow: dict[str, int], kind: str = "p") -> np.ndarray:
    names = [p.name for p in net.places] if kind == "p" else [t.name for t in net.transitions]
    return np.array([flow.get(n, 0) for n in names], dtype=np.int64)


def check_semiflow_properties(net: Net, flows: list[dict[str, int]], kind: str) -> None:
    """y C = 0 (resp. C x = 0) by numpy, positive entries, gcd 1, minimal and distinct supports."""
    c = np.asarray(net.incidence)
    supports = []
    for f in flows:
        v = vec(net, f, kind)
        assert (v >= 0).all()
        assert v.any()
        assert all(w > 0 for w in f.values())
        g = 0
        for w in f.values():
            g = gcd(g, w)
        assert g == 1
        if kind == "p":
            assert not (v @ c).any(), f
        else:
            assert not (c @ v).any(), f
        supports.append(frozenset(f))
    for a, b in itertools.permutations(supports, 2):
        assert not a <= b, f"support {sorted(a)} is inside {sorted(b)}: not minimal"


def bfs_markings(net: Net, cap: int = 100_000) -> np.ndarray:
    """All reachable markings of a plain P/T net by a tiny tuple BFS."""
    pre, post = np.asarray(net.pre).tolist(), np.asarray(net.post).tolist()
    m0 = net.initial_marking.counts
    seen = {m0}
    queue = deque([m0])
    while queue:
        m = queue.popleft()
        for a, b in zip(pre, post, strict=True):
            if all(x >= w for x, w in zip(m, a, strict=True)):
                m2 = tuple(x - u + v for x, u, v in zip(m, a, b, strict=True))
                if m2 not in seen:
                    seen.add(m2)
                    queue.append(m2)
                    assert len(seen) <= cap
    return np.array(sorted(seen), dtype=np.int64)


# -- textbook nets ------------------------------------------------------------------------------------
def mutex_net() -> Net:
    return Net.build(
        "mutex",
        [("idle1", 1), "cs1", ("idle2", 1), "cs2", ("mutex", 1)],
        [
            {"name": "enter1", "inputs": {"idle1": 1, "mutex": 1}, "outputs": {"cs1": 1}},
            {"name": "exit1", "inputs": {"cs1": 1}, "outputs": {"idle1": 1, "mutex": 1}},
            {"name": "enter2", "inputs": {"idle2": 1, "mutex": 1}, "outputs": {"cs2": 1}},
            {"name": "exit2", "inputs": {"cs2": 1}, "outputs": {"idle2": 1, "mutex": 1}},
        ],
    )


def test_mutex():
    """Each process is idle or critical (idle_i + cs_i = 1) and the mutex is held by at most one:
    mutex + cs1 + cs2 = 1. Each enter/exit pair is a cycle, the two T-semiflows."""
    net = mutex_net()
    ps = p_semiflows(net)
    assert as_set(ps) == as_set(
        [{"idle1": 1, "cs1": 1}, {"idle2": 1, "cs2": 1}, {"mutex": 1, "cs1": 1, "cs2": 1}]
    )
    assert as_set(t_semiflows(net)) == as_set([{"enter1": 1, "exit1": 1}, {"enter2": 1, "exit2": 1}])
    check_semiflow_properties(net, ps, "p")
    assert verify(net, ps, markings=bfs_markings(net)) == []
    assert covered_by_p_semiflows(net)
    assert conservative(net)
    assert not strictly_conservative(net)  # enter1 takes two tokens and gives one
    assert semiflow_bounds(net) == {"idle1": 1, "cs1": 1, "idle2": 1, "cs2": 1, "mutex": 1}


def test_producer_consumer():
    """Producer cycle (ready_p, produced), consumer cycle (ready_c, consumed), a buffer between them.
    Unbounded buffer: only the two cycle invariants; the buffer is in no semiflow. The T-semiflow fires
    each transition once (produce, deliver, take, consume). With a bounded buffer (place ``free``,
    k = 3 slots) buffer + free = 3 is a third invariant."""
    spec: list[TransitionSpec] = [
        {"name": "produce", "inputs": {"ready_p": 1}, "outputs": {"produced": 1}},
        {"name": "deliver", "inputs": {"produced": 1}, "outputs": {"ready_p": 1, "buffer": 1}},
        {"name": "take", "inputs": {"buffer": 1, "ready_c": 1}, "outputs": {"consumed": 1}},
        {"name": "consume", "inputs": {"consumed": 1}, "outputs": {"ready_c": 1}},
    ]
    net = Net.build("pc", [("ready_p", 1), "produced", "buffer", ("ready_c", 1), "consumed"], spec)
    assert as_set(p_semiflows(net)) == as_set([{"ready_p": 1, "produced": 1}, {"ready_c": 1, "consumed": 1}])
    assert as_set(t_semiflows(net)) == as_set([{"produce": 1, "deliver": 1, "take": 1, "consume": 1}])
    assert not covered_by_p_semiflows(net)
    assert semiflow_bounds(net)["buffer"] is None

    spec[1]["inputs"] = {"produced": 1, "free": 1}
    spec[2]["outputs"] = {"consumed": 1, "free": 1}
    net = Net.build(
        "pc3", [("ready_p", 1), "produced", "buffer", ("free", 3), ("ready_c", 1), "consumed"], spec
    )
    ps = p_semiflows(net)
    assert as_set(ps) == as_set(
        [{"ready_p": 1, "produced": 1}, {"ready_c": 1, "consumed": 1}, {"buffer": 1, "free": 1}]
    )
    assert covered_by_p_semiflows(net, ps)
    assert semiflow_bounds(net, ps)["buffer"] == 3
    assert verify(net, ps, markings=bfs_markings(net)) == []


def test_weighted_cycle():
    """t1 takes 2 from p1 and puts 3 in p2; t2 takes 3 from p2 and puts 2 in p1.
    y C = 0 at t1: -2 y1 + 3 y2 = 0, so y = (3, 2); C x = 0: x = (1, 1)."""
    net = Net.build(
        "w",
        [("p1", 2), "p2"],
        [
            {"name": "t1", "inputs": {"p1": 2}, "outputs": {"p2": 3}},
            {"name": "t2", "inputs": {"p2": 3}, "outputs": {"p1": 2}},
        ],
    )
    assert p_semiflows(net) == [{"p1": 3, "p2": 2}]
    assert t_semiflows(net) == [{"t1": 1, "t2": 1}]
    assert semiflow_bounds(net) == {"p1": 2, "p2": 3}  # 3*m1 + 2*m2 = 6


def test_self_loops_reads_and_isolated_places():
    """A self-loop and a read arc have zero effect; an isolated place is its own unit semiflow; a
    transition with no arcs at all is a T-semiflow by itself."""
    net = Net.build(
        "loops",
        [("a", 1), "b", "lone"],
        [
            {"name": "loop", "inputs": {"a": 1}, "outputs": {"a": 1}},
            {"name": "peek", "reads": {"a": 1}, "inputs": {"b": 1}},
            {"name": "idle"},
        ],
    )
    assert as_set(p_semiflows(net)) == as_set([{"a": 1}, {"lone": 1}])
    assert as_set(t_semiflows(net)) == as_set([{"loop": 1}, {"idle": 1}])


def test_no_transitions_and_no_places():
    net = Net.build("static", [("a", 2), "b"], [])
    assert as_set(p_semiflows(net)) == as_set([{"a": 1}, {"b": 1}])
    assert t_semiflows(net) == []
    net = Net.build("free", [], [{"name": "t"}, {"name": "u"}])
    assert p_semiflows(net) == []
    assert as_set(t_semiflows(net)) == as_set([{"t": 1}, {"u": 1}])


def choice_chain(k: int) -> Net:
    """A cycle of k stages; stage i goes from s_{i-1} to s_i through x_i (u_i, u2_i) or y_i (v_i, v2_i).

    One P-semiflow: every place once (each transition moves one token along). A T-semiflow fires one
    branch per stage and the back transition once; minimal ones choose exactly one branch per stage,
    so there are 2**k of them."""
    places = [("s0", 1)] + [n for i in range(1, k + 1) for n in (f"x{i}", f"y{i}", f"s{i}")]
    trans: list[TransitionSpec] = []
    for i in range(1, k + 1):
        trans += [
            {"name": f"u{i}", "inputs": {f"s{i - 1}": 1}, "outputs": {f"x{i}": 1}},
            {"name": f"u2_{i}", "inputs": {f"x{i}": 1}, "outputs": {f"s{i}": 1}},
            {"name": f"v{i}", "inputs": {f"s{i - 1}": 1}, "outputs": {f"y{i}": 1}},
            {"name": f"v2_{i}", "inputs": {f"y{i}": 1}, "outputs": {f"s{i}": 1}},
        ]
    trans.append({"name": "back", "inputs": {f"s{k}": 1}, "outputs": {"s0": 1}})
    return Net.build(f"chain{k}", places, trans)


def test_exponentially_many_t_semiflows_and_budget():
    net = choice_chain(4)
    ts = t_semiflows(net)
    assert len(ts) == 2**4
    expected = set()
    for branches in itertools.product("uv", repeat=4):
        f = {"back": 1}
        for i, b in enumerate(branches, start=1):
            f[f"{b}{i}"] = 1
            f[f"{b}2_{i}"] = 1
        expected.add(frozenset(f.items()))
    assert as_set(ts) == expected
    check_semiflow_properties(net, ts, "t")
    assert p_semiflows(net) == [{p.name: 1 for p in net.places}]
    with pytest.raises(SemiflowBudgetExceeded, match=r"would grow to \d+ rows, budget 200") as info:
        t_semiflows(choice_chain(12), max_rows=200)
    assert 0 < info.value.rows <= 200
    assert len(t_semiflows(choice_chain(10))) == 2**10


def test_time_budget_cuts_the_computation():
    """2**18 minimal T-semiflows take far longer than 0.1 s: the computation stops soon after the
    budget, and says how far it got."""
    with pytest.raises(SemiflowBudgetExceeded, match=r"rows after [\d.]+ s .*time budget 0.1 s") as info:
        t_semiflows(choice_chain(18), max_rows=10**7, time_budget_s=0.1)
    assert info.value.rows > 0
    assert 0.1 <= info.value.elapsed_s < 5.0
    assert info.value.reason == "time budget 0.1 s"


def test_large_coefficients_stay_exact():
    """Weights 10**12 and 10**12+1 (coprime) around a cycle: y = (10**12 + 1, 10**12) exactly; the
    engine switches to Python integers where int64 could overflow."""
    big = 10**12
    net = Net.build(
        "big",
        [("p", big), "q", "r"],
        [
            {"name": "t", "inputs": {"p": big}, "outputs": {"q": big + 1}},
            {"name": "u", "inputs": {"q": big + 1}, "outputs": {"r": big + 1}},
            {"name": "v", "inputs": {"r": big + 1}, "outputs": {"p": big}},
        ],
    )
    assert p_semiflows(net) == [{"p": big + 1, "q": big, "r": big}]
    huge = 2**63 - 1
    assert minimal_semiflows(np.array([[huge], [-huge + 1]], dtype=object)) == [(huge - 1, huge)]


def test_resets():
    """t resets q. The incidence says q + r is invariant (w and z move a token between q and r), but the reset
    empties q, so by default only semiflows avoiding q are reported (p + s here, untouched by the
    reset); ignore_resets gives the semiflows of the net with the reset arc deleted."""
    net = Net.build(
        "reset",
        [("p", 1), ("q", 2), "r", ("s", 1)],
        [
            {"name": "t", "inputs": {"p": 1}, "outputs": {"s": 1}, "resets": ["q"]},
            {"name": "u", "inputs": {"s": 1}, "outputs": {"p": 1}},
            {"name": "w", "inputs": {"q": 1}, "outputs": {"r": 1}},
            {"name": "z", "inputs": {"r": 1}, "outputs": {"q": 1}},
        ],
    )
    # Without the reset: {p, s} and {q, r}. With it, q + r drops from 2 to 0 (or 1) when t fires.
    assert as_set(p_semiflows(net, ignore_resets=True)) == as_set([{"p": 1, "s": 1}, {"q": 1, "r": 1}])
    assert as_set(p_semiflows(net)) == as_set([{"p": 1, "s": 1}])
    problems = verify(net, [{"q": 1, "r": 1}])
    assert len(problems) == 1
    assert "reset" in problems[0]
    assert verify(net, [{"q": 1, "r": 1}], ignore_resets=True) == []
    # T-semiflows: {t, u} contains the resetting t, so only {w, z} holds for the net with resets.
    assert as_set(t_semiflows(net, ignore_resets=True)) == as_set([{"t": 1, "u": 1}, {"w": 1, "z": 1}])
    assert as_set(t_semiflows(net)) == as_set([{"w": 1, "z": 1}])
    assert not conservative(net)


def test_verify_reports_problems():
    net = mutex_net()
    assert verify(net, [{"idle1": 1, "mutex": 1}])  # enter1 changes it by -1
    assert verify(net, [{}])
    assert verify(net, [{"idle1": -1}])
    # The invariant holds structurally, but a marking not reachable breaks y.m = y.m0:
    assert verify(net, [{"idle1": 1, "cs1": 1}], markings=[(1, 1, 1, 0, 1)])
    assert verify(net, [{"enter1": 1, "exit1": 1}], kind="t") == []
    assert verify(net, [{"enter1": 1}], kind="t")


# -- second method: brute force on random small nets --------------------------------------------------
BOUND = 6


def brute_force_minimal(c: np.ndarray) -> set[tuple[int, ...]]:
    """All y in {0..BOUND}^n, y != 0, y c = 0; keep those of minimal support, normalised to gcd 1."""
    n = c.shape[0]
    ys = np.array(list(itertools.product(range(BOUND + 1), repeat=n))[1:], dtype=np.int64)
    sol = ys[~(ys @ c).any(axis=1)] if c.shape[1] else ys
    supports = {frozenset(np.flatnonzero(y).tolist()) for y in sol}
    minimal = {s for s in supports if not any(o < s for o in supports)}
    out = set()
    for y in sol:
        if frozenset(np.flatnonzero(y).tolist()) in minimal:
            g = np.gcd.reduce(y)
            out.add(tuple(int(v) for v in y // g))
    return out


@st.composite
def small_matrix(draw):
    n = draw(st.integers(1, 4))
    m = draw(st.integers(0, 4))
    pre = draw(st.lists(st.lists(st.integers(0, 2), min_size=n, max_size=n), min_size=m, max_size=m))
    post = draw(st.lists(st.lists(st.integers(0, 2), min_size=n, max_size=n), min_size=m, max_size=m))
    places = [f"p{i}" for i in range(n)]
    trans: list[TransitionSpec] = [
        {
            "name": f"t{j}",
            "inputs": {places[i]: w for i, w in enumerate(pre[j]) if w},
            "outputs": {places[i]: w for i, w in enumerate(post[j]) if w},
        }
        for j in range(m)
    ]
    return Net.build("rand", places, trans)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(small_matrix())
def test_random_nets_against_brute_force(net: Net):
    c = np.asarray(net.incidence)
    ps = p_semiflows(net)
    ts = t_semiflows(net)
    check_semiflow_properties(net, ps, "p")
    check_semiflow_properties(net, ts, "t")
    got_p = {tuple(vec(net, f, "p").tolist()) for f in ps}
    got_t = {tuple(vec(net, f, "t").tolist()) for f in ts}
    # Every minimal semiflow has entries <= BOUND (else the brute force cannot see it); then every
    # semiflow's support is a union of minimal supports, so the filtered brute force is exact.
    assume(all(max(y) <= BOUND for y in got_p | got_t))
    assert got_p == brute_force_minimal(c)
    if c.shape[1]:
        assert got_t == brute_force_minimal(c.T)


def kernel(rows: list[list[int]]) -> list[list[Fraction]]:
    """A basis of {x : rows . x = 0} over the rationals (exact Gaussian elimination)."""
    ncols = len(rows[0]) if rows else 0
    mat = [[Fraction(v) for v in r] for r in rows]
    pivots: list[int] = []
    r = 0
    for col in range(ncols):
        piv = next((i for i in range(r, len(mat)) if mat[i][col] != 0), None)
        if piv is None:
            continue
        mat[r], mat[piv] = mat[piv], mat[r]
        lead = mat[r][col]
        mat[r] = [v / lead for v in mat[r]]
        for i in range(len(mat)):
            if i != r and mat[i][col] != 0:
                f = mat[i][col]
                mat[i] = [a - f * b for a, b in zip(mat[i], mat[r], strict=True)]
        pivots.append(col)
        r += 1
    basis = []
    for free in (c for c in range(ncols) if c not in pivots):
        x = [Fraction(0)] * ncols
        x[free] = Fraction(1)
        for i, pc in enumerate(pivots):
            x[pc] = -mat[i][free]
        basis.append(x)
    return basis


def minimal_supports_by_subsets(c: np.ndarray) -> set[tuple[int, ...]]:
    """Second method, no bound on the entries: S is the support of a minimal semiflow of y c = 0 iff
    the solutions with support inside S form a line spanned by a vector non-zero and of one sign on
    all of S (if the space had dimension >= 2, one could move inside it to a zero coordinate and get a
    smaller support). Each such S gives the semiflow, scaled to integers with gcd 1."""
    n = c.shape[0]
    out = set()
    for size in range(1, n + 1):
        for subset in itertools.combinations(range(n), size):
            # y restricted to S: y_S c[S] = 0, i.e. c[S]^T y_S = 0.
            rows = [[int(c[i, j]) for i in subset] for j in range(c.shape[1])]
            if rows:
                basis = kernel(rows)
            else:
                basis = [[Fraction(int(i == k)) for i in range(size)] for k in range(size)]
            if len(basis) != 1:
                continue
            x = basis[0]
            if not (all(v > 0 for v in x) or all(v < 0 for v in x)):
                continue
            den = 1
            for v in x:
                den = den * v.denominator // gcd(den, v.denominator)
            ints = [abs(int(v * den)) for v in x]
            g = 0
            for val in ints:
                g = gcd(g, val)
            y = [0] * n
            for i, val in zip(subset, ints, strict=True):
                y[i] = val // g
            out.add(tuple(y))
    return out


# Up to 7 places and 6 transitions that mostly move tokens (weights 1..3): rich in semiflows.
TOKEN_MOVING_NETS = nets(
    places=(2, 7),
    transitions=(1, 6),
    net_name="moving",
    tokens=st.just(0),
    weights=st.integers(1, 3),
    inputs=(1, 2),
    outputs=2,
)


@settings(max_examples=200, deadline=None)
@given(TOKEN_MOVING_NETS)
def test_random_nets_against_subset_kernels(net: Net):
    c = np.asarray(net.incidence)
    got_p = {tuple(vec(net, f, "p").tolist()) for f in p_semiflows(net)}
    got_t = {tuple(vec(net, f, "t").tolist()) for f in t_semiflows(net)}
    assert got_p == minimal_supports_by_subsets(c)
    assert got_t == minimal_supports_by_subsets(c.T)


# -- MCC nets -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("model", ["ERK-PT-000001", "Philosophers-PT-000005", "SharedMemory-PT-000005"])
def test_mcc_p_semiflows_constant_over_reachable_markings(model: str):
    net = read_pnml(MCC / f"{model}.pnml")
    ps = p_semiflows(net)
    ts = t_semiflows(net)
    check_semiflow_properties(net, ps, "p")
    check_semiflow_properties(net, ts, "t")
    reach = bfs_markings(net)
    for f in ps:
        y = vec(net, f)
        sums = reach @ y
        assert (sums == sums[0]).all(), f
    assert verify(net, ps, markings=reach) == []
    assert verify(net, ts, kind="t") == []
    bounds = semiflow_bounds(net, ps)
    top = reach.max(axis=0)
    for i, p in enumerate(net.places):
        assert bounds[p.name] is not None
        assert bounds[p.name] >= top[i]


def test_philosophers_5_invariants():
    """Philosopher i thinks (Think_i), holds one fork (Catch1_i: took fork i-1 first, Catch2_i: took
    fork i first) or eats (Eat_i): Think_i + Catch1_i + Catch2_i + Eat_i = 1, five invariants. Fork i
    lies on the table or is held by philosopher i (Catch2_i, Eat_i) or by philosopher i+1, who takes
    fork i as his left one (Catch1_{i+1}, Eat_{i+1}): Fork_i + Catch2_i + Eat_i + Catch1_{i+1} +
    Eat_{i+1} = 1, five more. No other minimal support exists (the table's 25 places are all covered
    and every place of a fork invariant is forced by the fork's four transitions), so 10 in all.
    T-semiflows: each philosopher's two ways round (FF1a, FF2a, End) and (FF1b, FF2b, End): 10."""
    net = read_pnml(MCC / "Philosophers-PT-000005.pnml")
    k = 5
    expected = set()
    for i in range(1, k + 1):
        j = i % k + 1
        expected.add(frozenset((p, 1) for p in (f"Think_{i}", f"Catch1_{i}", f"Catch2_{i}", f"Eat_{i}")))
        fork = (f"Fork_{i}", f"Catch2_{i}", f"Eat_{i}", f"Catch1_{j}", f"Eat_{j}")
        expected.add(frozenset((p, 1) for p in fork))
    assert as_set(p_semiflows(net)) == expected
    expected_t = set()
    for i in range(1, k + 1):
        expected_t.add(frozenset((t, 1) for t in (f"FF1a_{i}", f"FF2a_{i}", f"End_{i}")))
        expected_t.add(frozenset((t, 1) for t in (f"FF1b_{i}", f"FF2b_{i}", f"End_{i}")))
    assert as_set(t_semiflows(net)) == expected_t


@pytest.mark.parametrize("model", sorted(p.stem for p in MCC.glob("*.pnml")) if MCC.is_dir() else [])
def test_mcc_all_semiflows_check_against_incidence(model: str):
    net = read_pnml(MCC / f"{model}.pnml")
    ps = p_semiflows(net)
    ts = t_semiflows(net, max_rows=50_000)
    assert ps
    assert ts
    check_semiflow_properties(net, ps, "p")
    check_semiflow_properties(net, ts, "t")


# -- the two adjacency tests of the double description step ----------------------------------------
@st.composite
def supports_and_pairs(draw):
    n_bits = draw(st.integers(2, 130))
    rows = draw(st.lists(st.integers(1, 2**n_bits - 1), min_size=2, max_size=40, unique=True))
    pairs = draw(
        st.lists(
            st.tuples(st.integers(0, len(rows) - 1), st.integers(0, len(rows) - 1)), min_size=1, max_size=200
        )
    )
    return n_bits, rows, [(a, b) for a, b in pairs if a != b] or [(0, 1)]


def _packed(values: list[int], n_bits: int) -> np.ndarray:
    words = max(1, (n_bits + 63) // 64)
    return np.array([[(v >> (64 * w)) & (2**64 - 1) for w in range(words)] for v in values], dtype=np.uint64)


@settings(max_examples=300, deadline=None)
@given(supports_and_pairs())
def test_bit_sliced_adjacency_counts_rows_inside_each_union(case):
    """Both adjacency tests against a count of the rows inside each union, with Python integers as sets."""
    from petrigrasp.analysis.invariants import _adjacent, _adjacent_sliced

    n_bits, rows, pairs = case
    unions = [rows[a] | rows[b] for a, b in pairs]
    expected = np.array([sum(1 for r in rows if r & ~u == 0) == 2 for u in unions])
    old, union = _packed(rows, n_bits), _packed(unions, n_bits)
    assert (_adjacent_sliced(old, union) == expected).all()
    assert (_adjacent(old, union) == expected).all()


def test_bridge_t_semiflows_same_with_either_adjacency_test(monkeypatch):
    """BridgeAndVehicles' 688 minimal T-semiflows take the bit-sliced test in their last step; the
    direct test must give the same set."""
    import petrigrasp.analysis.invariants as invariants

    net = read_pnml(MCC / "BridgeAndVehicles-PT-V04P05N02.pnml")
    calls: list[int] = []
    real = invariants._adjacent_sliced

    def counting(old: np.ndarray, new: np.ndarray, deadline: float | None = None) -> np.ndarray:
        calls.append(1)
        return real(old, new, deadline)

    monkeypatch.setattr(invariants, "_adjacent_sliced", counting)
    sliced = t_semiflows(net)
    assert calls == [1]  # the last elimination step, 485 rows x 36,960 pairs
    monkeypatch.setattr(invariants, "_SLICED_ABOVE", 10**18)
    direct = t_semiflows(net)
    assert calls == [1]
    assert len(sliced) == 688
    assert sliced == direct
