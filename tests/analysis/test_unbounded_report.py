"""Unbounded nets: what the check can still decide, and a report that says what it could not.

The P-semiflow lower bounds are checked against the explored state space of bounded nets (a second
algorithm); the deadlock answers of the unbounded nets against hand reasoning stated beside each net."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given, settings

from petrigrasp import cli
from petrigrasp.analysis.check import never_dead
from petrigrasp.analysis.invariants import p_semiflows, semiflow_lower_bounds
from petrigrasp.analysis.result import Semiflows
from petrigrasp.analysis.statespace import explore
from petrigrasp.dsl import loads as _net
from petrigrasp.errors import BudgetExceeded
from petrigrasp.model import Net
from tests.strategies import reference_nets


@settings(max_examples=80, deadline=None)
@given(reference_nets(plain=True))
def test_structural_answers_agree_with_the_explored_space(net: Net) -> None:
    """On bounded random nets: every reachable marking keeps the lower bounds, and a net that the
    structural argument calls deadlock-free has no dead reachable marking."""
    try:
        space = explore(net, max_states=5_000)
    except BudgetExceeded:  # unbounded or too large: nothing to compare against
        return
    flows = p_semiflows(net)
    lower = semiflow_lower_bounds(net, flows)
    least = space.markings.min(axis=0)
    for i, p in enumerate(net.places):
        assert least[i] >= lower[p.name], p.name
    answer = never_dead(net, Semiflows(tuple(flows), None))
    if answer is not None:
        assert not answer.found
        assert space.dead_states.size == 0


def test_lower_bounds_by_hand() -> None:
    # a + b = 2 and b <= 2 (the same semiflow): nothing forces a token; c + d = 1 with d <= 0 forces c = 1
    net = _net("net h\n  place a = 2, b, c = 1, d\n  trans t: a -> b\n  trans s: b -> a\nend\n")
    assert semiflow_lower_bounds(net) == {"a": 0, "b": 0, "c": 1, "d": 0}


def _check(tmp_path: Path, capsys: pytest.CaptureFixture, text: str, *extra: str) -> tuple[int, str, dict]:
    f = tmp_path / "n.pn"
    f.write_text(text, encoding="utf-8")
    code = cli.main(["check", str(f), *extra])
    out = capsys.readouterr().out
    assert cli.main(["check", str(f), "--format", "json", *extra]) == code
    return code, out, json.loads(capsys.readouterr().out)


def test_an_always_enabled_transition_settles_deadlock(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    # t keeps its token in a (a = 1 by the P-semiflow a) and adds one to b: b is unbounded, t always fires
    code, out, d = _check(tmp_path, capsys, "net u\n  place a = 1, b\n  trans t: a -> a, b\nend\n")
    assert code == 1
    assert d["bounded"] is False
    assert d["deadlock"]["found"] is False
    assert "BUDGET EXHAUSTED" not in out
    assert d["budget_exhausted"] is None
    assert d["undecided"] == {}
    assert d["violations"][0]["witness"] == {"marking": {"a": 1, "b": 1}, "sequence": ["t"]}
    assert "reaches: {a, b}" in out


def test_a_marked_semiflow_of_single_token_transitions_settles_deadlock(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    # a + b = 1 always, and t needs one token of a, s one of b: one of them is always enabled
    code, _, d = _check(
        tmp_path,
        capsys,
        "net v\n  place a = 1, b, c\n  trans t: a -> b, c\n  trans s: b -> a, c\n  trans z: c ->\nend\n",
    )
    assert code == 1
    assert d["bounded"] is False
    assert d["deadlock"]["found"] is False
    assert d["undecided"] == {}


def test_what_is_not_decided_is_said_so(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    # t pumps b while a is marked; d takes a's token, after which nothing fires: a deadlock exists, but
    # no semiflow shows it and the state space is infinite
    code, out, d = _check(
        tmp_path,
        capsys,
        "net w\n  place a = 1, b\n  trans t: a -> a, b\n  trans d: a ->\nend\n",
        "--require",
        "deadlock-free",
    )
    assert code == 3  # nothing required is violated, one requirement is open
    assert d["deadlock"] is None
    assert "deadlock-free" in d["undecided"]
    assert "unbounded" in d["undecided"]["deadlock-free"]
    assert d["budget_exhausted"] is None
    assert "deadlock          not decided" in out
    assert "NOT DECIDED: required deadlock-free" in out
    assert "BUDGET EXHAUSTED" not in out
    assert "INCOMPLETE: a required property is not decided" in out


def test_a_budget_that_runs_out_is_still_one(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    text = "net big\n  place a = 30, b\n  trans t: a -> b\n  trans s: b -> a\nend\n"
    code, out, d = _check(tmp_path, capsys, text, "--max-states", "5")
    assert code == 3
    assert d["budget_exhausted"]
    assert "BUDGET EXHAUSTED" in out
