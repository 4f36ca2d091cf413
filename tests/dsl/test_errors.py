"""Labelled bad inputs: each must fail with the right error class, message and position."""

from __future__ import annotations

import pytest

from petrigrasp.dsl import loads
from petrigrasp.errors import DSLSemanticError, DSLSyntaxError, PetrigraspError

T = "net a over J = (thumb, fore)\n"  # a template header, one line

# label, source, error class, message fragment, line, column
CASES = [
    ("missing end", "net a place p", DSLSyntaxError, "expected one of", 1, 14),
    ("stray character", "net a place p $ end", DSLSyntaxError, "unexpected character '$'", 1, 15),
    ("marking without value", "net a place p = end", DSLSyntaxError, "an integer", 1, 17),
    (
        "guard without expression",
        "net a\nplace p\ntrans t: p -> p when\nend",
        DSLSyntaxError,
        "unexpected 'end'",
        4,
        1,
    ),
    ("arrow missing", "net a place p trans t: p p end", DSLSyntaxError, "'->'", 1, 26),
    ("keyword as name", "net a place end end", DSLSyntaxError, "a name", 1, 13),
    ("unknown place", "net a place p trans t: p -> q end", DSLSemanticError, "unknown place 'q'", 1, 29),
    (
        "misspelt place",
        "net a place approach trans t: aproach -> end",
        DSLSemanticError,
        "did you mean 'approach'",
        1,
        31,
    ),
    ("duplicate place", "net a place p, p end", DSLSemanticError, "already declared", 1, 16),
    (
        "place and transition share a name",
        "net a place p trans p: -> p end",
        DSLSemanticError,
        "already declared as a place",
        1,
        15,
    ),
    ("zero weight", "net a place p trans t: p*0 -> end", DSLSemanticError, "must be positive, got 0", 1, 24),
    ("negative weight", "net a place p trans t: p*-2 -> end", DSLSemanticError, "got -2", 1, 24),
    ("zero read weight", "net a place p trans t: p?0 -> end", DSLSemanticError, "got 0", 1, 24),
    ("negative marking", "net a place p = -1 end", DSLSemanticError, "must not be negative", 1, 13),
    (
        "marking over capacity",
        "net a place p = 3 capacity 2 end",
        DSLSemanticError,
        "exceeds its capacity",
        1,
        13,
    ),
    (
        "guard on undeclared signal",
        "net a place p trans t: p -> when C end",
        DSLSemanticError,
        "unknown signal 'C'",
        1,
        34,
    ),
    (
        "misspelt signal",
        "net a signal contact: bool place p trans t: p -> when contcat end",
        DSLSemanticError,
        "did you mean 'contact'",
        1,
        55,
    ),
    (
        "guard reads a place",
        "net a place p, q trans t: p -> when q end",
        DSLSemanticError,
        "read arc ('q?1')",
        1,
        37,
    ),
    (
        "template index out of range",
        T + "place p[j in J]\ntrans t: p[pinky] -> end",
        DSLSemanticError,
        "out of range",
        3,
        10,
    ),
    ("unknown index set", T + "place p[j in K] end", DSLSemanticError, "unknown index set 'K'", 2, 8),
    (
        "family used without index",
        T + "place p[j in J]\ntrans t: p -> end",
        DSLSemanticError,
        "declared over J",
        3,
        10,
    ),
    ("plain place indexed", T + "place p\ntrans t: p[thumb] -> end", DSLSemanticError, "not indexed", 3, 10),
    (
        "int signal used as a condition",
        "net a signal n: int in 0..3 place p trans t: p -> when n end",
        DSLSemanticError,
        "needs a condition",
        1,
        56,
    ),
    (
        "arithmetic on a condition",
        "net a signal c: bool place p trans t: p -> when c + 1 > 0 end",
        DSLSemanticError,
        "needs numbers",
        1,
        49,
    ),
    (
        "env on unknown signal",
        "net a place p env D: rise when p end",
        DSLSemanticError,
        "not a declared signal",
        1,
        15,
    ),
    (
        "reset arc on the output side",
        "net a place p trans t: -> reset p end",
        DSLSemanticError,
        "put it left of '->'",
        1,
        27,
    ),
    (
        "empty signal domain",
        "net a signal n: int in 3..1 place p end",
        DSLSemanticError,
        "empty signal domain",
        1,
        17,
    ),
    (
        "aggregate over non-family",
        "net a signal c: bool place p trans t: p -> when all(c) end",
        DSLSemanticError,
        "not declared over an index set",
        1,
        49,
    ),
    ("net declared twice", "net a place p end\nnet a place q end", DSLSemanticError, "declared twice", 2, 1),
    ("no places", "net a end", DSLSemanticError, "declares no places", 1, 1),
]


@pytest.mark.parametrize(
    ("label", "source", "cls", "fragment", "line", "column"), CASES, ids=[c[0] for c in CASES]
)
def test_bad_input_is_reported_with_position(
    label: str, source: str, cls: type[PetrigraspError], fragment: str, line: int, column: int
) -> None:
    with pytest.raises(cls) as info:
        loads(source, "bad.pn")
    err = info.value
    text = err.format()
    assert fragment in text, text
    assert err.span is not None
    assert (err.span.line, err.span.column) == (line, column), text
    assert text.startswith(f"bad.pn:{line}:{column}: ")
    # The caret line points under the reported column of the echoed source line.
    lines = text.splitlines()
    assert lines[1] == "  " + source.splitlines()[line - 1]
    assert lines[2].index("^") == column + 1


def test_syntax_and_semantic_errors_are_distinct_types() -> None:
    assert not issubclass(DSLSyntaxError, DSLSemanticError)
    assert not issubclass(DSLSemanticError, DSLSyntaxError)


def test_expected_list_names_tokens_as_written() -> None:
    with pytest.raises(DSLSyntaxError) as info:
        loads("net a place p trans t p -> end")
    assert "':'" in info.value.message
    assert "'['" in info.value.message
