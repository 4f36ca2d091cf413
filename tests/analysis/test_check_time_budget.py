"""``--time-budget`` bounds the whole check: the Karp-Miller fallback after the state budget and every
formula, not only the exploration. The clock is replaced by one that jumps, so each test decides without
depending on this machine's speed; with the real clock the same checks decide (the control)."""

from __future__ import annotations

import itertools
from types import SimpleNamespace

import pytest

from petrigrasp.analysis import check as C
from petrigrasp.analysis import query as Q
from petrigrasp.analysis import query_ltl as L
from petrigrasp.analysis.check import run_check
from petrigrasp.analysis.result import OUT_OF_TIME, PHASES, CheckOptions
from petrigrasp.analysis.statespace import explore
from petrigrasp.dsl import loads
from petrigrasp.errors import EXIT_BUDGET, EXIT_OK, EXIT_VIOLATED
from petrigrasp.model.formula import Query

# t then u pumps r (neither only adds tokens, so the exploration runs into its state budget); the 33 idle
# places keep the check from its small early Karp-Miller search, as a net of that size would
PUMP = "net pump\n  place p = 1, q, r\n" + "".join(f"  place idle{i}\n" for i in range(33))
PUMP += "  trans t: p -> q\n  trans u: q -> p, r\nend\n"

# a ring of three states: s0 -> s1 -> s2 -> s0, each with one token in its place
RING = "net ring\n  place a = 1, b, c\n  trans t: a -> b\n  trans u: b -> c\n  trans v: c -> a\nend\n"


def _jumping_clock(step_s: float) -> SimpleNamespace:
    """A stand-in for the ``time`` module whose clock advances ``step_s`` at every reading."""
    ticks = itertools.count()
    return SimpleNamespace(perf_counter=lambda: next(ticks) * step_s)


def test_karp_miller_after_the_state_budget_runs_within_the_check_budget(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    net = loads(PUMP)
    options = CheckOptions(max_states=1, time_budget_s=5.0)
    control = run_check(net, options)
    assert control.bounded is False  # Karp-Miller decides with time to spare ...
    assert control.unbounded_places == ("r",)
    assert control.exit_code == EXIT_VIOLATED
    monkeypatch.setattr(C, "time", _jumping_clock(10.0))  # ... and is not started once the budget is spent
    late = run_check(net, options)
    assert late.bounded is None
    assert late.budget_message is not None
    assert "no time was left of the check's budget for Karp-Miller" in late.budget_message
    assert late.exit_code == EXIT_BUDGET


def _ring_queries() -> tuple[Query, ...]:
    text = RING.replace(
        "end\n",
        "  property back: AG EF a == 1\n  property never_c: AG c == 0\nend\n",
    )
    return loads(text).properties


def test_formulas_not_begun_when_the_budget_is_spent_are_undecided_and_exit_3(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    queries = _ring_queries()
    net = loads(RING)
    options = CheckOptions(time_budget_s=60.0, formulas=queries)
    control = run_check(net, options)
    assert [a.value for a in control.formulas] == [True, False]  # by hand: the ring returns; c is reached
    assert control.exit_code == EXIT_OK  # formula values are answers, not requirements
    # the query module's clock reads past any deadline: the budget is spent before formula 1
    monkeypatch.setattr(Q, "time", SimpleNamespace(perf_counter=lambda: float("inf")))
    late = run_check(net, options)
    assert [a.value for a in late.formulas] == [None, None]
    assert all(OUT_OF_TIME in (a.note or "") for a in late.formulas)
    assert (
        late.budget_message == "time budget exhausted (60 s) while answering the formulas: 2 of 2 not decided"
    )
    assert late.exit_code == EXIT_BUDGET


def test_an_ltl_product_is_abandoned_past_the_deadline() -> None:
    space = explore(loads(RING))
    g = Q.graph_of(space)
    ev = Q.Evaluator(g)
    formula = loads(RING.replace("end\n", "  property f: AG a + b + c == 1\nend\n")).properties[0]
    ltl = Query(formula.name, formula.formula, logic="ltl")  # by the automaton route
    assert ev.answer(ltl).value is True  # one token goes round the ring
    past = Q.Evaluator(g, deadline=-1.0)
    answer = past.answer(ltl)
    assert answer.value is None
    assert answer.note is not None
    assert answer.note.startswith(f"not decided: {OUT_OF_TIME} after 0 product edges")
    with pytest.raises(L.TooLarge):
        L.accepting_run(g.n, g.indptr, g.dst, g.dead, lambda i: g.dead, L.automaton(L.TRUE), deadline=-1.0)


def test_the_check_says_which_phase_runs() -> None:
    seen: list[str] = []
    run_check(loads(PUMP), CheckOptions(max_states=1, time_budget_s=60.0, phase=seen.append))
    # the state budget runs out, so Karp-Miller decides after the T-semiflows; no properties of a space
    assert seen == ["P-semiflows", "exploration", "T-semiflows", "Karp-Miller coverability"]
    seen.clear()
    run_check(loads(RING), CheckOptions(formulas=_ring_queries(), phase=seen.append))
    assert seen == ["P-semiflows", "exploration", "properties", "T-semiflows", "formulas"]
    assert set(seen) <= set(PHASES)
