"""Every contest formula of the eight nets is answered as the oracle says (tests/data/mcc/formula_oracle.csv).

The five required categories are answered in full; the two LTL categories (the stretch goal) may leave a
formula undecided (its note says why), never answer it wrongly. Witnesses are checked independently of
the evaluator: the firing sequence replays to the claimed marking with ``model.semantics``, a lasso's
loop fires from that marking back to it, and for reachability formulas the predicate is decided again
at the end of the path by a small interpreter written here (the witness of ``EF p`` ends where ``p``
holds, the counterexample of ``AG p`` where it does not).
"""

from __future__ import annotations

import csv
from functools import cache

import pytest

from petrigrasp.analysis.query import evaluate
from petrigrasp.analysis.statespace import StateSpace, explore
from petrigrasp.io.formulas import read_formulas
from petrigrasp.io.pnml import read_pnml
from petrigrasp.model.expr import Arith, BoolOp, Compare, Const, Expr, Not, PlaceRef
from petrigrasp.model.formula import (
    DeadlockAtom,
    Finally,
    Fireable,
    Globally,
    Implies,
    PathQuantifier,
    TokenSum,
    is_predicate,
)
from petrigrasp.model.net import Marking, Net
from petrigrasp.model.semantics import enabled_transitions, fire_sequence
from tests.paths import MCC

REQUIRED = (
    "ReachabilityCardinality",
    "ReachabilityFireability",
    "UpperBounds",
    "CTLCardinality",
    "CTLFireability",
)
LTL = ("LTLCardinality", "LTLFireability")
SMALL = (
    "ERK-PT-000001",
    "Philosophers-PT-000005",
    "SharedMemory-PT-000005",
    "BridgeAndVehicles-PT-V04P05N02",
    "FMS-PT-00002",
    "CSRepetitions-PT-02",
    "SwimmingPool-PT-01",
)
LARGE = "Kanban-PT-00005"
LTL_SLOW = ("SwimmingPool-PT-01",)


@cache
def _oracle() -> dict[str, str]:
    with (MCC / "formula_oracle.csv").open(newline="") as f:
        return {row["formula"]: row["answer"] for row in csv.DictReader(f)}


@cache
def _space(model: str) -> StateSpace:
    return explore(read_pnml(MCC / f"{model}.pnml"))


def _expected(answer: str) -> bool | int:
    return answer == "TRUE" if answer in ("TRUE", "FALSE") else int(answer)


def _holds(net: Net, m: Marking, e: Expr) -> bool | int:
    """A predicate at one marking, written out again (fireable: enabled by ``model.semantics``)."""
    if isinstance(e, Const):
        return e.value  # type: ignore[return-value]
    if isinstance(e, TokenSum):
        return sum(m[net.place(p)] for p in e.names)
    if isinstance(e, PlaceRef):
        return m[net.place(e.name)]
    if isinstance(e, Arith):
        a, b = _holds(net, m, e.left), _holds(net, m, e.right)
        return a + b if e.op == "+" else a - b if e.op == "-" else a * b
    if isinstance(e, Compare):
        a, b = _holds(net, m, e.left), _holds(net, m, e.right)
        return {"<=": a <= b, "<": a < b, ">=": a >= b, ">": a > b, "==": a == b, "!=": a != b}[e.op]
    if isinstance(e, Not):
        return not _holds(net, m, e.operand)
    if isinstance(e, Implies):
        return not _holds(net, m, e.left) or bool(_holds(net, m, e.right))
    if isinstance(e, BoolOp):
        parts = [bool(_holds(net, m, o)) for o in e.operands]
        return all(parts) if e.op == "and" else any(parts)
    enabled = {net.transitions[i].name for i in enabled_transitions(net, m)}
    if isinstance(e, Fireable):
        return bool(enabled & set(e.names))
    assert isinstance(e, DeadlockAtom), e
    return not enabled


def _check_answers(model: str, category: str, *, decided: bool) -> None:
    space = _space(model)
    net = space.net
    queries = read_formulas(MCC / "formulas" / model / f"{category}.xml", net)
    assert len(queries) == 16
    oracle = _oracle()
    answers = evaluate(space, queries)
    for q, a in zip(queries, answers, strict=True):
        want = _expected(oracle[q.name])
        if a.value is None:
            assert not decided, f"{q.name} undecided: {a.note}"
            assert a.note, a.note
            assert a.note.startswith("not decided"), a.note
            continue
        assert a.value == want, f"{q.name}: {a.value}, the oracle says {want}"
        if a.witness is None:
            continue
        end = fire_sequence(net, net.initial_marking, a.witness.sequence)
        assert net.marking_dict(end) == dict(a.witness.marking)
        if a.loop is not None:
            assert fire_sequence(net, end, a.loop) == end
            assert a.loop
        e, flipped = q.formula, False
        while isinstance(e, Not):
            e, flipped = e.operand, not flipped
        if (
            isinstance(e, PathQuantifier)
            and isinstance(e.path, Finally | Globally)
            and (e.quantifier == "E") == isinstance(e.path, Finally)
            and is_predicate(e.path.operand)
        ):
            # EF p: a witness ends where p holds; AG p: a counterexample ends where p fails
            assert bool(_holds(net, end, e.path.operand)) == (e.quantifier == "E")


@pytest.mark.parametrize("category", REQUIRED)
@pytest.mark.parametrize("model", SMALL)
def test_required_categories_answer_as_the_oracle(model: str, category: str) -> None:
    _check_answers(model, category, decided=True)


@pytest.mark.slow
def test_kanban_answers_as_the_oracle() -> None:
    """2.5 million states; benchmarks/queries.py times the same formulas."""
    for category in REQUIRED:
        _check_answers(LARGE, category, decided=True)


@pytest.mark.parametrize("category", LTL)
@pytest.mark.parametrize(
    "model", [pytest.param(m, marks=[pytest.mark.slow] if m in LTL_SLOW else []) for m in SMALL]
)
def test_ltl_is_answered_as_the_oracle(model: str, category: str) -> None:
    """The stretch goal: every LTL formula of the six smaller nets is decided; on SwimmingPool one
    product exceeds its budget, which its answer says (slow: a minute)."""
    _check_answers(model, category, decided=model not in LTL_SLOW)
