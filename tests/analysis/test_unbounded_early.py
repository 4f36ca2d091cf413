"""Obvious unboundedness answered before the exploration (check._unbounded_early): a net as trivial as
``trans t: -> p`` must not spend the whole default budget before it is called unbounded."""

from __future__ import annotations

import time

from petrigrasp.analysis.check import run_check
from petrigrasp.analysis.result import CheckOptions
from petrigrasp.dsl import loads

SLOW_BUDGET = CheckOptions(time_budget_s=60.0)


def _check(body: str):
    started = time.perf_counter()
    r = run_check(loads(f"net n\n{body}\nend\n"), SLOW_BUDGET)
    return r, time.perf_counter() - started


def test_a_source_transition_is_unbounded_at_once() -> None:
    r, took = _check("  place p\n  trans t: -> p")
    assert r.bounded is False
    assert r.unbounded_places == ("p",)
    assert r.pumping is not None
    assert r.pumping.repeat == ("t",)
    assert r.pumping.pumped == ("p",)
    assert took < 2.0


def test_a_transition_that_gives_back_what_it_takes_and_more() -> None:
    # t pumps b; u moves any number of b's tokens on to c: both are unbounded, a stays at 1
    r, _ = _check("  place a = 1, b, c\n  trans t: a -> a, b\n  trans u: b -> c")
    assert r.bounded is False
    assert set(r.unbounded_places) == {"b", "c"}
    assert r.place_bounds == {"a": 1, "b": None, "c": None}


def test_a_pump_of_two_transitions_is_found_by_karp_miller() -> None:
    # neither transition alone adds tokens without taking any: t then u takes a and gives a and b
    r, took = _check("  place a = 1, b\n  trans t: a -> b, b\n  trans u: b -> a")
    assert r.bounded is False
    assert set(r.unbounded_places) == {"a", "b"}
    assert took < 2.0


def test_a_disabled_source_is_no_evidence() -> None:
    # t gives more than it takes but needs a token in q, which never comes: bounded
    r, _ = _check("  place p = 1, q\n  trans t: q -> q, p")
    assert r.bounded is True


def test_bounded_nets_are_explored_as_before() -> None:
    r, _ = _check("  place a = 1, b\n  trans t: a -> b\n  trans u: b -> a")
    assert r.bounded is True
    assert r.place_bounds == {"a": 1, "b": 1}
