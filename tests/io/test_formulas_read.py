"""The contest's property XML: every shipped file reads, each element maps to the formula tree, and bad
files fail with the file, line and column (exit code 2 from the command line)."""

from __future__ import annotations

import pytest

from petrigrasp.errors import InputError, InterchangeError
from petrigrasp.io.formulas import parse_formulas, read_formulas
from petrigrasp.io.pnml import read_pnml
from petrigrasp.model.expr import Arith, Compare, Const, Not
from petrigrasp.model.formula import (
    Bound,
    DeadlockAtom,
    Finally,
    Fireable,
    Implies,
    Next,
    PathQuantifier,
    TokenSum,
    Until,
)
from tests.paths import MCC

CATEGORIES = (
    "ReachabilityCardinality",
    "ReachabilityFireability",
    "UpperBounds",
    "CTLCardinality",
    "CTLFireability",
    "LTLCardinality",
    "LTLFireability",
)


def doc(*formulas: str) -> str:
    props = "".join(
        f"<property><id>f{i}</id><description>d</description><formula>{f}</formula></property>"
        for i, f in enumerate(formulas)
    )
    return f'<?xml version="1.0"?>\n<property-set xmlns="http://mcc.lip6.fr/">{props}</property-set>\n'


@pytest.mark.parametrize("category", CATEGORIES)
def test_every_shipped_file_reads_with_sixteen_formulas(category: str) -> None:
    for model_dir in sorted((MCC / "formulas").iterdir()):
        net = read_pnml(MCC / f"{model_dir.name}.pnml")
        qs = read_formulas(model_dir / f"{category}.xml", net)
        assert [q.name for q in qs] == [f"{model_dir.name}-{category}-{i:02d}" for i in range(16)]
        assert all(q.logic == ("ltl" if category.startswith("LTL") else "ctl") for q in qs)


def test_elements_map_to_the_formula_tree() -> None:
    tc = "<tokens-count><place>p</place><place>q</place></tokens-count>"
    qs = parse_formulas(
        doc(
            f"<exists-path><finally><integer-le><integer-constant>2</integer-constant>{tc}</integer-le>"
            "</finally></exists-path>",
            "<all-paths><until><before><is-fireable><transition>t</transition></is-fireable></before>"
            "<reach><deadlock/></reach></until></all-paths>",
            "<place-bound><place>p</place><place>q</place></place-bound>",
            "<all-paths><next><implication><true/><negation><false/></negation></implication></next></all-paths>",
            f"<exists-path><finally><integer-eq><integer-sum>{tc}<integer-constant>1</integer-constant>"
            "</integer-sum><integer-constant>3</integer-constant></integer-eq></finally></exists-path>",
        )
    )
    ts = TokenSum(("p", "q"))
    assert qs[0].formula == PathQuantifier("E", Finally(Compare("<=", Const(2), ts)))
    assert qs[1].formula == PathQuantifier("A", Until(Fireable(("t",)), DeadlockAtom()))
    assert qs[2].formula == Bound(ts)
    assert qs[3].formula == PathQuantifier("A", Next(Implies(Const(True), Not(Const(False)))))
    assert qs[4].formula == PathQuantifier("E", Finally(Compare("==", Arith("+", ts, Const(1)), Const(3))))


# label, the text, message fragment, where the error points: line, and the text it points at there
BAD = [
    ("malformed XML", "<property-set><property></oops>", "malformed XML: mismatched tag", 1, "oops"),
    (
        "document type refused",
        '<?xml version="1.0"?>\n<!DOCTYPE x [<!ENTITY a "aaaa">]>\n<property-set/>',
        "document type declarations",
        2,
        "<!DOCTYPE",
    ),
    ("undefined entity", "<property-set>&lol;</property-set>", "undefined entity", 1, "&lol;"),
    ("not a property file", "<pnml/>", "expected <property-set>", 1, "<pnml/>"),
    ("unknown element", doc("<always/>"), "unknown formula element <always>", 2, "<always"),
    (
        "integer where a formula goes",
        doc("<integer-constant>1</integer-constant>"),
        "integer expression",
        2,
        "<integer-constant>",
    ),
    (
        "formula where an integer goes",
        doc("<integer-le><true/><false/></integer-le>"),
        "not an integer",
        2,
        "<true/>",
    ),
    (
        "bad constant",
        doc(
            "<integer-le><integer-constant>x</integer-constant><integer-constant>1"
            "</integer-constant></integer-le>"
        ),
        "'x' is not a non-negative integer",
        2,
        "<integer-constant>x",
    ),
    ("negation of two", doc("<negation><true/><true/></negation>"), "takes one formula", 2, "<negation>"),
    (
        "until without reach",
        doc("<all-paths><until><before><true/></before></until></all-paths>"),
        "a <before> and a <reach>",
        2,
        "<until>",
    ),
    (
        "duplicate id",
        doc("<true/>", "<false/>").replace("<id>f1</id>", "<id>f0</id>"),
        "defined twice",
        2,
        "<id>f0</id><description>d</description><formula><false/>",
    ),
    (
        "bound inside a formula",
        doc(
            "<integer-le><place-bound><place>p</place></place-bound>"
            "<integer-constant>1</integer-constant></integer-le>"
        ),
        "stands alone",
        2,
        "<place-bound>",
    ),
]


@pytest.mark.parametrize(("label", "text", "fragment", "line", "at"), BAD, ids=[b[0] for b in BAD])
def test_bad_files_are_positioned(label: str, text: str, fragment: str, line: int, at: str) -> None:
    with pytest.raises(InterchangeError) as info:
        parse_formulas(text, "f.xml")
    err = info.value
    assert fragment in err.message, err.format()
    column = text.splitlines()[line - 1].index(at) + 1
    assert err.span is not None
    assert (err.span.file, err.span.line, err.span.column) == ("f.xml", line, column), err.format()


def test_names_are_checked_against_the_net() -> None:
    net = read_pnml(MCC / "ERK-PT-000001.pnml")
    with pytest.raises(InterchangeError) as info:
        parse_formulas(
            doc(
                "<exists-path><finally><is-fireable><transition>r99</transition></is-fireable>"
                "</finally></exists-path>"
            ),
            "f.xml",
            net,
        )
    assert "unknown transition 'r99'" in info.value.message
    assert "did you mean" in (info.value.hint or "")
    with pytest.raises(InterchangeError) as info:
        parse_formulas(doc("<place-bound><place>ERKP</place></place-bound>"), "f.xml", net)
    assert "unknown place 'ERKP'" in info.value.message


def test_missing_file() -> None:
    with pytest.raises(InputError, match="no such property file"):
        read_formulas(MCC / "nope.xml")
