"""Length is not depth: chains of 'and'/'or' of any length are one node; nesting beyond MAX_NESTING
levels is refused with the position where it passes the limit (README, "Limits of the input")."""

from __future__ import annotations

import pytest

from petrigrasp.dsl import loads
from petrigrasp.errors import DSLSemanticError
from petrigrasp.limits import MAX_NESTING
from petrigrasp.model.expr import BoolOp


def _net(final: str) -> str:
    return f"net n\n  place p = 1, q\n  trans t: p -> q\n  final {final}\nend\n"


@pytest.mark.parametrize("op", ["and", "or"])
def test_a_chain_of_a_thousand_terms_is_one_node(op: str) -> None:
    net = loads(_net(f" {op} ".join(["q"] * 1000)))
    final = net.final
    assert isinstance(final, BoolOp)
    assert final.op == op
    assert len(final.operands) == 1000


def test_a_parenthesised_chain_is_flattened_into_its_own_operator() -> None:
    final = loads(_net("(q and q) and (q and (q and q))")).final
    assert isinstance(final, BoolOp)
    assert len(final.operands) == 5


def test_mixed_chains_keep_their_precedence() -> None:
    final = loads(_net("q or q and q or q")).final  # q or (q and q) or q
    assert isinstance(final, BoolOp)
    assert final.op == "or"
    assert len(final.operands) == 3
    assert isinstance(final.operands[1], BoolOp)
    assert final.operands[1].op == "and"


def test_nesting_at_the_limit_loads() -> None:
    loads(_net("not (" * (MAX_NESTING - 1) + "q" + ")" * (MAX_NESTING - 1)))


@pytest.mark.parametrize("depth", [MAX_NESTING + 1, 500, 20_000])
def test_nesting_beyond_the_limit_is_refused_where_it_passes_it(depth: int) -> None:
    text = _net("not (" * (depth - 1) + "q" + ")" * (depth - 1))
    with pytest.raises(DSLSemanticError, match="too deeply nested") as info:
        loads(text, "deep.pn")
    span = info.value.span
    assert span is not None
    assert span.line == 4
    # the operator at level MAX_NESTING + 1: "  final " then MAX_NESTING times "not ("
    assert span.column == len("  final ") + MAX_NESTING * len("not (") + 1


def test_parentheses_alone_do_not_nest() -> None:
    loads(_net("(" * 5000 + "q" + ")" * 5000))
