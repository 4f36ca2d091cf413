"""``property NAME: FORMULA`` in the net language: the syntax, templates over joints, and labelled errors."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from petrigrasp.dsl import loads
from petrigrasp.errors import DSLSemanticError, DSLSyntaxError, PetrigraspError
from petrigrasp.model.expr import BoolOp, Compare, Const, Not, PlaceRef
from petrigrasp.model.formula import (
    DeadlockAtom,
    Finally,
    Fireable,
    Globally,
    Implies,
    Next,
    PathQuantifier,
    Until,
)
from tests.paths import DATA, NETS, ROOT

NET = """net a over J = (thumb, fore)
  signal C[j in J]: bool
  signal go: bool
  place p[j in J] = 1, q[j in J]
  trans t[j in J]: p[j] -> q[j] when C[j]
  env C[j in J]: rise when p[j]
"""


def props(*lines: str):
    return loads(NET + "".join(f"  {x}\n" for x in lines) + "end\n").properties


def test_operators_and_their_precedence() -> None:
    (q,) = props("property x: AG EF all(q) and not deadlock -> A[any(p) U fireable(t)]")
    f = q.formula
    # '->' binds loosest, then 'and'; a temporal operator binds like 'not'
    assert isinstance(f, Implies)
    left, right = f.left, f.right
    assert isinstance(left, BoolOp)
    assert left.op == "and"
    ag, dl = left.operands
    assert isinstance(ag, PathQuantifier)
    assert isinstance(ag.path, Globally)
    inner = ag.path.operand
    assert isinstance(inner, PathQuantifier)
    assert isinstance(inner.path, Finally)
    assert ag == PathQuantifier("A", Globally(PathQuantifier("E", Finally(inner.path.operand))))
    assert dl == Not(DeadlockAtom())
    assert isinstance(right, PathQuantifier)
    assert isinstance(right.path, Until)
    assert right.path.right == Fireable(("t[thumb]", "t[fore]"))  # a family: any of its members


def test_each_quantifier_and_path_operator() -> None:
    ops = {
        "AG": ("A", Globally),
        "AF": ("A", Finally),
        "AX": ("A", Next),
        "EG": ("E", Globally),
        "EF": ("E", Finally),
        "EX": ("E", Next),
    }
    for op, (quant, path) in ops.items():
        (q,) = props(f"property x: {op} q[fore] >= 1")
        assert q.formula == PathQuantifier(quant, path(Compare(">=", PlaceRef("q[fore]"), Const(1))))
    (q,) = props("property x: E[p[thumb] U C[thumb]]")
    assert isinstance(q.formula.path, Until)


def test_template_property_one_per_joint() -> None:
    qs = props("property done[j in J]: AF q[j]", "property once: fireable(t[thumb])")
    assert [q.name for q in qs] == ["done[thumb]", "done[fore]", "once"]
    assert qs[1].formula == PathQuantifier("A", Finally(PlaceRef("q[fore]")))
    assert str(qs[0].formula) == "AF q[thumb]"


def test_formulas_print_back_in_the_language() -> None:
    (q,) = props("property x: AG (not (any(p) and any(q)) or E[p[thumb] U q[thumb] > 0])")
    again = loads(NET + f"  property y: {q.formula}\nend\n").properties[0]
    assert again.formula == q.formula


# label, property text, error class, message fragment, column (on the property's line)
CASES = [
    ("temporal operator in a guard", None, DSLSemanticError, "belong in 'property' statements", None),
    ("unknown place", "property x: AG r > 0", DSLSemanticError, "unknown place or signal 'r'", 18),
    ("misspelt transition", "property x: EF fireable(tt)", DSLSemanticError, "did you mean 't'", 27),
    (
        "fireable of a place",
        "property x: EF fireable(p[thumb])",
        DSLSemanticError,
        "'p' is a place, expected a transition",
        27,
    ),
    ("a count is not a condition", "property x: AG count(q)", DSLSemanticError, "needs a condition", 18),
    (
        "a temporal formula compared",
        "property x: (AG p[thumb]) + 1 > 0",
        DSLSemanticError,
        "cannot be compared",
        15,
    ),
    (
        "a signal the state does not keep",
        "property x: AG go",
        DSLSemanticError,
        "not part of the analysed state",
        18,
    ),
    ("property twice", "property x: AG true\n  property x: EF true", DSLSemanticError, "declared twice", 3),
    ("until without U", "property x: A[p[thumb] q[thumb]]", DSLSyntaxError, "'U'", 26),
    ("quantifier without brackets", "property x: A p[thumb]", DSLSyntaxError, "'['", 17),
    ("missing colon", "property x AG true", DSLSyntaxError, "':'", 14),
]


@pytest.mark.parametrize(("label", "text", "cls", "fragment", "column"), CASES, ids=[c[0] for c in CASES])
def test_labelled_errors(
    label: str, text: str | None, cls: type[PetrigraspError], fragment: str, column: int | None
) -> None:
    if text is None:
        source = NET.replace("when C[j]", "when AG C[j]") + "end\n"
        line = 5
    else:
        source = NET + f"  {text}\nend\n"
        line = NET.count("\n") + 1
    with pytest.raises(cls) as info:
        loads(source, "x.pn")
    err = info.value
    assert fragment in err.format(), err.format()
    assert err.span is not None
    assert err.span.line in (line, line + 1)
    if column is not None and err.span.line == line:
        assert err.span.column == column, err.format()


@pytest.mark.parametrize("word", ["AG", "AF", "AX", "EG", "EF", "EX", "A", "E", "U", "deadlock", "property"])
def test_keywords_are_reserved(word: str) -> None:
    with pytest.raises(DSLSyntaxError):
        loads(f"net a place {word} end")


def test_no_shipped_net_or_test_uses_a_keyword_as_a_name() -> None:
    """The new keywords cannot clash with a name written before they existed."""
    words = {"AG", "AF", "AX", "EG", "EF", "EX", "A", "E", "U", "deadlock", "property"}
    declared = re.compile(r"\b(?:place|trans|signal|env)\s+([^:\n]*)")
    for path in [*NETS.rglob("*.pn"), *DATA.rglob("*.pn"), *ROOT.glob("examples/**/*.pn")]:
        for names in declared.findall(Path(path).read_text(encoding="utf-8")):
            for name in re.findall(r"[A-Za-z_]\w*", names):
                assert name not in words, f"{path}: '{name}'"
    for net_path in [*NETS.rglob("*.pn"), *DATA.rglob("*.pn")]:
        loads(Path(net_path).read_text(encoding="utf-8"), str(net_path))  # and every one still parses
