"""Queries on nets small enough to decide by hand: the maximal-path semantics at dead states (the README's
example), witnesses and lassos, on-the-fly reachability, bounds, and the sampled state space."""

from __future__ import annotations

from unittest.mock import patch

import pytest

from petrigrasp.analysis import query as Q
from petrigrasp.analysis import query_graph as G
from petrigrasp.analysis.check import run_check
from petrigrasp.analysis.statespace import explore
from petrigrasp.dsl import loads
from petrigrasp.model.formula import Query
from petrigrasp.model.net import Net
from petrigrasp.model.semantics import fire_sequence

# The README's example. States: s0 = {start}, s1 = {left} (dead), s2 = {right} (stay loops on it).
THREE = """
net three
  place start = 1, left, right
  trans go_left:  start -> left
  trans go_right: start -> right
  trans stay:     right -> right
end
"""

# every way a search does a level: one product over all edges (masks for sets), or the edges
# into the frontier, or out of the open states (index lists)
MODES = ((0.0, "all"), (2.0, "push"), (2.0, "open"))


def _three() -> tuple[Net, Q.Evaluator, dict[str, int]]:
    net = loads(THREE)
    space = explore(net)
    ids = {
        name: next(s for s in range(space.n_states) if space.markings[s][net.place(name)])
        for name in ("start", "left", "right")
    }
    return net, Q.Evaluator(Q.graph_of(space)), ids


def _formula(net: Net, text: str, source: str = THREE):
    """``text`` as a property of the net ``source`` (resolved by the net language)."""
    return loads(source.replace("end\n", f"  property x: {text}\nend\n")).properties[0].formula


# formula -> the states where it holds (by hand, over maximal paths: s1's only path is s1 itself)
BY_HAND = [
    ("EX left", {"start"}),  # s1 has no successor: EX fails there
    ("AX left", {"left"}),  # s0 -> s2 breaks it; at s1 no successor can: vacuous
    ("AX false", {"left"}),
    ("EX true", {"start", "right"}),
    ("deadlock", {"left"}),
    ("AF left", {"left"}),  # s0 s2 s2 ... never reaches left
    ("EF left", {"start", "left"}),
    ("EG not right", {"start", "left"}),  # s0 s1: a maximal (finite) path without right
    ("AG not right", {"left"}),
    ("EG right", {"right"}),  # the loop on s2
    ("A[start U left]", {"left"}),  # s0 s2: start stops holding before left
    ("E[start U left]", {"start", "left"}),
    ("AG EF right", {"right"}),  # from s1 right is unreachable; s2 loops in it
    ("EF AG left", {"start", "left"}),
    ("AX AX left", {"left"}),  # s0 -> s2 -> s2 without left; at s1 vacuous
    ("EX fireable(stay)", {"start", "right"}),
]


@pytest.mark.parametrize(("text", "where"), BY_HAND)
def test_maximal_paths_by_hand(text: str, where: set[str]) -> None:
    net, ev, ids = _three()
    got = ev.sat(_formula(net, text))
    for share, how in MODES:  # every way of doing a level of a search
        with (
            patch.object(G, "PULL_SHARE", share),
            patch.object(G, "DENSE_SHARE", share),
            patch.object(G, "_level", lambda g, f, o, how=how: how),
        ):
            again = Q.Evaluator(Q.graph_of(explore(net))).sat(_formula(net, text))
            assert (again == got).all()
    assert {name for name, s in ids.items() if got[s]} == where


def test_ltl_repeats_the_dead_state_where_ctl_ends_the_path() -> None:
    """The contest's two readings of a finite path differ only in a next step at a dead state: at s1 the
    CTL ``AX false`` holds (no successor), the LTL ``A X false`` fails (s1 s1 s1 ...)."""
    dead = "net d\n  place p = 1\nend\n"  # one dead state
    net = loads(dead)
    ev = Q.Evaluator(Q.graph_of(explore(net)))
    f = _formula(net, "AX false", dead)
    assert ev.answer(Query("ctl", f)).value is True
    assert ev.answer(Query("ltl", f, logic="ltl")).value is False
    g = _formula(net, "AX p > 0", dead)
    assert ev.answer(Query("ltl", g, logic="ltl")).value is True  # p holds at the repeated state


def test_witnesses_counterexamples_and_lassos_replay() -> None:
    net, ev, _ = _three()
    cases = {
        "EF left": ("witness", ("go_left",), None),
        "AG not right": ("counterexample", ("go_right",), None),
        "AF left": ("counterexample", ("go_right",), ("stay",)),  # avoids left forever: a lasso
        "EG right or EG not right": None,  # a boolean combination: no single path
        "not EF left": ("counterexample", ("go_left",), None),
    }
    for text, expected in cases.items():
        a = ev.answer(Query(text, _formula(net, text)))
        if expected is None:
            assert a.witness is None
            continue
        role, seq, loop = expected
        assert a.witness is not None
        assert (a.role, a.witness.sequence, a.loop) == (role, seq, loop), text
        end = fire_sequence(net, net.initial_marking, a.witness.sequence)
        assert net.marking_dict(end) == a.witness.marking
    # a finite maximal path: EG not right ends in the dead s1, and says so
    a = ev.answer(Query("eg", _formula(net, "EG not right")))
    assert a.witness is not None
    assert a.note is not None
    assert a.value is True
    assert a.witness.sequence == ("go_left",)
    assert a.loop is None
    assert "dead marking" in a.note


def test_bounds_and_their_witness() -> None:
    net = loads("net b\n  place p = 1, q\n  trans t: p -> q*3\n  trans u: q*3 -> p\nend\n")
    from petrigrasp.model.formula import Bound, TokenSum

    ev = Q.Evaluator(Q.graph_of(explore(net)))
    a = ev.answer(Query("b", Bound(TokenSum(("q",)))))
    assert a.witness is not None
    assert a.value == 3
    assert a.witness.marking == {"q": 3}
    assert a.witness.sequence == ("t",)
    assert ev.answer(Query("c", Bound(TokenSum(("p", "q"))))).value == 3


def test_on_the_fly_stops_at_the_witness_of_an_infinite_net() -> None:
    """p pumps tokens into q forever: the state space is infinite, but EF q >= 3 is decided after four
    BFS levels, and AG q < 3 fails with the same path."""
    net = loads(PUMP)
    queries = [Query("ef", _formula(net, "EF q >= 3", PUMP)), Query("ag", _formula(net, "AG q < 3", PUMP))]
    assert Q.on_the_fly(net, queries)
    answers, space = Q.answer(net, queries, max_states=1000)
    assert space is not None
    assert not space.complete
    assert space.n_states == 4
    assert [a.value for a in answers] == [True, False]
    assert all(
        a.witness is not None
        and a.witness.sequence == ("t", "t", "t")
        and a.note is not None
        and "on the fly" in a.note
        for a in answers
    )
    # a query that needs the whole space is left undecided when the budget runs out
    answers, _ = Q.answer(net, [Query("never", _formula(net, "EF q < 0", PUMP))], max_states=50)
    assert answers[0].note is not None
    assert answers[0].value is None
    assert "not decided" in answers[0].note


PUMP = "net pump\n  place p = 1, q\n  trans t: p -> p, q\nend\n"


def test_check_requires_the_net_properties() -> None:
    ok = loads(THREE.replace("end\n", "  property reach: EF left\nend\n"))
    assert run_check(ok, None).properties[0].value is True
    bad = loads(THREE.replace("end\n", "  property stuck: AF left\nend\n"))
    r = run_check(bad)
    v = next(v for v in r.violations if v.requirement == "property stuck")
    assert v.witness is not None
    assert v.witness.sequence == ("go_right",)
    assert "repeats forever: stay" in v.message
    assert r.exit_code == 1


SAMPLED = """
net one
  signal C: bool
  place approach = 1, wait, grasp
  trans touch: approach -> wait when C
  trans grip:  wait -> grasp    when not C
  env C: rise when approach; fall when wait
  final grasp
  property gripped: AF grasp
  property may_grip: EF grasp and AG (grasp -> deadlock)
  property contact_first: AG (wait -> C)
end
"""


def test_sampled_semantics_by_hand() -> None:
    """The README's sampled example (3 states, 5 edges): (approach, C=0) may stay forever, so AF grasp
    fails with a lasso of one idle sample; in (grasp, 0) no sample fires anything: deadlock; C is
    remembered, and true in (wait, 1)."""
    r = run_check(loads(SAMPLED))
    answers = {a.id: a for a in r.properties}
    assert answers["gripped"].value is False
    assert answers["gripped"].loop == ("signals {}: nothing fires",)
    gripped = answers["gripped"].witness
    assert gripped is not None
    assert gripped.sequence == ()
    assert answers["may_grip"].value is True
    assert answers["contact_first"].value is True
