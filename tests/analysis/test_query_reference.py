"""Differential tests of the query evaluator against a deliberately simple one written here.

Random small nets are explored by the tests' own reference explorer (``explorer_reference``: dicts and
tuples, its own firing rule), and random CTL formulas are decided on that graph by explicit fixpoints
over a dict of successor lists, one state at a time, straight from the textbook definitions over
maximal paths: a dead state ends its path, so ``AX`` holds vacuously there, ``EX`` fails, and the other
operators are decided by the dead state alone. The evaluator (vectorised, over the project's state
space) must agree in every state, not only the initial one.

LTL is checked on its fragment shared with CTL: ``A (f and g)`` for ``f``, ``g`` among ``F p``, ``G p``,
``p U q`` equals ``AF p and ...``, so the automaton route (``analysis.query_ltl``) must agree with the
CTL route on nets without dead states, where the two readings of finite paths cannot differ.
"""

from __future__ import annotations

from collections.abc import Callable
from unittest.mock import patch

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from petrigrasp.analysis import query as Q
from petrigrasp.analysis import query_graph as G
from petrigrasp.analysis.statespace import explore
from petrigrasp.model.expr import BoolOp, Compare, Const, Expr, Not
from petrigrasp.model.formula import (
    DeadlockAtom,
    Finally,
    Fireable,
    Globally,
    Next,
    PathQuantifier,
    Query,
    TokenSum,
    Until,
)
from petrigrasp.model.net import Net
from tests.analysis.explorer_reference import explore_reference, firings
from tests.strategies import reference_nets

Marking = tuple[int, ...]
SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])

# every way a search does a level: one product over all edges (masks for sets), or the edges
# into the frontier, or out of the open states (index lists)
MODES = ((0.0, "all"), (2.0, "push"), (2.0, "open"))


# -- the reference evaluator ------------------------------------------------------------------------------
def reference(net: Net, succ: dict[Marking, list[Marking]], e: Expr) -> dict[Marking, object]:
    """``e`` in every state, by explicit fixpoints over ``succ``."""
    states = list(succ)

    def rec(x: Expr) -> dict[Marking, object]:
        return reference(net, succ, x)

    if isinstance(e, Const):
        return dict.fromkeys(states, e.value)
    if isinstance(e, TokenSum):
        return {m: sum(m[net.place(p)] for p in e.names) for m in states}
    if isinstance(e, Compare):
        a, b = rec(e.left), rec(e.right)
        ops: dict[str, Callable[[object, object], bool]] = {
            ">=": lambda u, v: u >= v,  # type: ignore[operator]
            "<=": lambda u, v: u <= v,  # type: ignore[operator]
            "==": lambda u, v: u == v,
        }
        return {m: ops[e.op](a[m], b[m]) for m in states}
    if isinstance(e, Not):
        a = rec(e.operand)
        return {m: not a[m] for m in states}
    if isinstance(e, BoolOp):
        parts = [rec(o) for o in e.operands]
        return {m: (all if e.op == "and" else any)(p[m] for p in parts) for m in states}
    if isinstance(e, Fireable):
        names = {net.transition(t) for t in e.names}
        return {m: any(t in names for t, _ in firings(net, m)) for m in states}
    if isinstance(e, DeadlockAtom):
        return {m: not succ[m] for m in states}
    assert isinstance(e, PathQuantifier)
    p, q = e.path, e.quantifier
    if isinstance(p, Next):
        z = rec(p.operand)
        if q == "E":
            return {m: any(z[s] for s in succ[m]) for m in states}
        return {m: all(z[s] for s in succ[m]) for m in states}
    if isinstance(p, Until):
        hold, goal = rec(p.left), rec(p.right)
    elif isinstance(p, Finally):
        hold, goal = dict.fromkeys(states, True), rec(p.operand)
    else:
        assert isinstance(p, Globally)
        z = rec(p.operand)
        inside = {m for m in states if z[m]}
        while True:  # greatest fixpoint: drop states whose path cannot go on inside
            if q == "E":
                keep = {m for m in inside if not succ[m] or any(s in inside for s in succ[m])}
            else:
                keep = {m for m in inside if all(s in inside for s in succ[m])}
            if keep == inside:
                return {m: m in inside for m in states}
            inside = keep
    reached = {m for m in states if goal[m]}
    while True:  # least fixpoint
        if q == "E":
            more = {m for m in states if hold[m] and any(s in reached for s in succ[m])}
        else:
            more = {m for m in states if hold[m] and succ[m] and all(s in reached for s in succ[m])}
        if more <= reached:
            return {m: m in reached for m in states}
        reached |= more


# -- random formulas ------------------------------------------------------------------------------------
def atoms(net: Net) -> st.SearchStrategy[Expr]:
    places = [p.name for p in net.places]
    names = [t.name for t in net.transitions]
    count = st.builds(
        lambda ps, k, op: Compare(op, TokenSum(tuple(ps)), Const(k)),
        st.lists(st.sampled_from(places), min_size=1, max_size=2, unique=True),
        st.integers(0, 3),
        st.sampled_from([">=", "<=", "=="]),
    )
    fire = st.builds(
        lambda ts: Fireable(tuple(ts)), st.lists(st.sampled_from(names), min_size=1, max_size=2, unique=True)
    )
    return st.one_of(count, count, fire, st.just(DeadlockAtom()), st.just(Const(True)))


def ctl(net: Net) -> st.SearchStrategy[Expr]:
    def extend(inner: st.SearchStrategy[Expr]) -> st.SearchStrategy[Expr]:
        unary = st.builds(
            lambda q, op, x: PathQuantifier(q, op(x)),
            st.sampled_from("AE"),
            st.sampled_from([Next, Finally, Globally]),
            inner,
        )
        until = st.builds(lambda q, a, b: PathQuantifier(q, Until(a, b)), st.sampled_from("AE"), inner, inner)
        boolean = st.builds(lambda op, a, b: BoolOp(op, (a, b)), st.sampled_from(["and", "or"]), inner, inner)
        return st.one_of(unary, unary, until, boolean, st.builds(Not, inner))

    return st.recursive(atoms(net), extend, max_leaves=6)


@st.composite
def net_and_formulas(draw, logic: str = "ctl"):
    net = draw(reference_nets(plain=False, max_places=3, max_transitions=4))
    ref = explore_reference(net, max_states=300)
    assume(ref is not None)
    if logic == "ctl":
        formulas = draw(st.lists(ctl(net), min_size=1, max_size=4))
    else:
        paths = st.one_of(
            st.builds(Finally, atoms(net)),
            st.builds(Globally, atoms(net)),
            st.builds(Until, atoms(net), atoms(net)),
        )
        formulas = draw(st.lists(st.lists(paths, min_size=1, max_size=3), min_size=1, max_size=3))
    return net, ref, formulas


def _succ(ref) -> dict[Marking, list[Marking]]:
    return {m: [s for _, s in out] for m, out in ref.succ().items()}


@SETTINGS
@given(net_and_formulas())
def test_ctl_agrees_with_explicit_fixpoints_in_every_state(case) -> None:
    """Both directions of every search: small graphs would otherwise take the dense one only."""
    net, ref, formulas = case
    space = explore(net)
    succ = _succ(ref)
    index = {tuple(int(c) for c in space.markings[s]): s for s in range(space.n_states)}
    assert set(index) == set(succ)
    for share, how in MODES:  # every way of doing a level of a search
        with (
            patch.object(G, "PULL_SHARE", share),
            patch.object(G, "DENSE_SHARE", share),
            patch.object(G, "_level", lambda g, f, o, how=how: how),
        ):
            ev = Q.Evaluator(Q.graph_of(space))
            for f in formulas:
                want = reference(net, succ, f)
                got = ev.sat(f)
                assert {m: bool(got[index[m]]) for m in succ} == {m: bool(v) for m, v in want.items()}, (
                    f"{f} ({how})"
                )


@SETTINGS
@given(net_and_formulas(logic="ltl"))
def test_ltl_agrees_with_ctl_on_their_common_fragment(case) -> None:
    net, ref, conjunctions = case
    assume(all(out for out in ref.succ().values()))  # no dead state: finite paths cannot matter
    ev = Q.Evaluator(Q.graph_of(explore(net)))
    for parts in conjunctions:
        ltl = PathQuantifier("A", BoolOp("and", tuple(parts)) if len(parts) > 1 else parts[0])
        as_ctl = BoolOp("and", tuple(PathQuantifier("A", p) for p in parts))
        assert ev.ltl(Query("ltl", ltl)).value == ev.holds(as_ctl), str(ltl)
