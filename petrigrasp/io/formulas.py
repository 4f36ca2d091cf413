"""The Model Checking Contest's property files (``<property-set>`` XML) -> ``model.formula.Query``.

Each ``<property>`` has an ``<id>`` and a ``<formula>``. The contest's property language maps onto the
one expression tree (``model.expr`` for predicates, ``model.formula`` for the rest):

- ``all-paths`` / ``exists-path`` -> ``PathQuantifier`` A / E; ``next``, ``finally``, ``globally``,
  ``until`` (``before``, ``reach``) -> the path operators;
- ``negation``, ``conjunction``, ``disjunction``, ``exclusive-disjunction``, ``implication``,
  ``equivalence``, ``true``, ``false`` -> ``Not``, ``BoolOp``, ``Const``;
- ``integer-le``, ``-lt``, ``-ge``, ``-gt``, ``-eq``, ``-ne`` -> ``Compare``; ``integer-constant``,
  ``tokens-count`` (``TokenSum``), ``integer-sum``, ``-difference``, ``-product`` -> integers;
- ``is-fireable`` -> ``Fireable``, ``deadlock`` -> ``DeadlockAtom``, ``place-bound`` -> ``Bound``
  (UpperBounds).

The formulas of the LTL categories (named in the id, ``<model>-LTLCardinality-07``, or the file name)
get ``logic="ltl"``: the contest reads a path that ends in a dead state differently there
(``model.formula.Query``).

Errors name the file, line and column of the offending element (exit code 2). Document type
declarations are refused, and with them every entity but XML's five predefined ones, so a file cannot
expand into gigabytes (the "billion laughs") or read other files. With ``net``, place and transition
names are checked against it.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from petrigrasp.errors import InterchangeError, Span, did_you_mean
from petrigrasp.limits import MAX_NESTING, integer
from petrigrasp.model.expr import Arith, BoolOp, Compare, Const, Expr, Not
from petrigrasp.model.formula import (
    Bound,
    DeadlockAtom,
    Finally,
    Fireable,
    Globally,
    Implies,
    Next,
    PathQuantifier,
    Query,
    TokenSum,
    Until,
)

if TYPE_CHECKING:  # pragma: no cover
    from pathlib import Path

    from petrigrasp.model.net import Net

_COMPARE = {
    "integer-le": "<=",
    "integer-lt": "<",
    "integer-ge": ">=",
    "integer-gt": ">",
    "integer-eq": "==",
    "integer-ne": "!=",
}
_ARITH = {"integer-sum": "+", "integer-difference": "-", "integer-product": "*"}
_UNARY_PATH = {"next": Next, "finally": Finally, "globally": Globally}
_QUANT = {"all-paths": "A", "exists-path": "E"}


@dataclass
class _Element:
    """An element with where it starts (expat keeps positions; ElementTree does not)."""

    tag: str
    line: int
    column: int
    children: list[_Element] = field(default_factory=list)
    text: str = ""


class _Refused(Exception):
    pass


class _TooDeep(Exception):
    """An element nested deeper than a formula may be (the reader recurses over formulas)."""


_MAX_ELEMENT_DEPTH = MAX_NESTING + 3  # <property-set><property><formula> above the formula


def _tree(data: bytes | str, filename: str | None, source: str) -> _Element:
    from xml.parsers import expat

    parser = expat.ParserCreate(namespace_separator="}")
    root: list[_Element] = []
    stack: list[_Element] = []

    def start(name: str, _attrs: dict[str, str]) -> None:
        el = _Element(name.rpartition("}")[2], parser.CurrentLineNumber, parser.CurrentColumnNumber + 1)
        if len(stack) >= _MAX_ELEMENT_DEPTH:
            raise _TooDeep(el)
        (stack[-1].children if stack else root).append(el)
        stack.append(el)

    def end(_name: str) -> None:
        stack.pop()

    def chars(text: str) -> None:
        if stack:
            stack[-1].text += text

    def doctype(*_args: object) -> None:
        raise _Refused

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = chars
    parser.StartDoctypeDeclHandler = doctype
    try:
        parser.Parse(data, True)
    except _TooDeep as deep:
        el = deep.args[0]
        raise InterchangeError(
            f"formula too deeply nested: more than {MAX_NESTING} levels of elements",
            Span(filename, el.line, el.column),
            source=source,
        ) from None
    except _Refused:
        at = source.find("<!DOCTYPE")  # expat stands inside the declaration by then: point at its start
        line = source.count("\n", 0, at) + 1
        where = Span(filename, line, at - (source.rfind("\n", 0, at) + 1) + 1)
        raise InterchangeError(
            "document type declarations (and the entities they define) are refused in property files",
            where,
            source=source,
        ) from None
    except expat.ExpatError as exc:
        raise InterchangeError(
            f"malformed XML: {expat.ErrorString(exc.code)}",
            Span(filename, exc.lineno, exc.offset + 1),
            source=source,
        ) from None
    return root[0]


class _Reader:
    def __init__(self, filename: str | None, source: str, net: Net | None) -> None:
        self.filename = filename
        self.source = source
        self.net = net

    def error(self, message: str, el: _Element, hint: str | None = None) -> InterchangeError:
        where = Span(self.filename, el.line, el.column)
        return InterchangeError(message, where, source=self.source, hint=hint)

    def only(self, el: _Element, n: int, what: str) -> list[_Element]:
        if len(el.children) != n:
            raise self.error(f"<{el.tag}> takes {what}, found {len(el.children)} elements", el)
        return el.children

    def child(self, el: _Element, tag: str) -> _Element:
        found = [c for c in el.children if c.tag == tag]
        if len(found) != 1:
            raise self.error(f"<{el.tag}> needs exactly one <{tag}>, found {len(found)}", el)
        return found[0]

    def names(self, el: _Element, tag: str) -> tuple[str, ...]:
        out = []
        for c in el.children:
            if c.tag != tag:
                raise self.error(f"<{el.tag}> lists <{tag}> elements, not <{c.tag}>", c)
            name = c.text.strip()
            if self.net is not None:
                known = self.net.place_index if tag == "place" else self.net.transition_index
                if name not in known:
                    raise self.error(
                        f"unknown {tag} '{name}' in net '{self.net.name}'", c, did_you_mean(name, list(known))
                    )
            out.append(name)
        return tuple(out)

    # -- formulas -------------------------------------------------------------------------------
    def boolean(self, el: _Element) -> Expr:
        tag = el.tag
        if tag in _QUANT:
            (inner,) = self.only(el, 1, "one path formula")
            return PathQuantifier(_QUANT[tag], self.boolean(inner))
        if tag in _UNARY_PATH:
            (inner,) = self.only(el, 1, "one formula")
            return _UNARY_PATH[tag](self.boolean(inner))
        if tag == "until":
            self.only(el, 2, "a <before> and a <reach>")
            before, reach = self.child(el, "before"), self.child(el, "reach")
            (hold,) = self.only(before, 1, "one formula")
            (goal,) = self.only(reach, 1, "one formula")
            return Until(self.boolean(hold), self.boolean(goal))
        if tag == "negation":
            (inner,) = self.only(el, 1, "one formula")
            return Not(self.boolean(inner))
        if tag in ("conjunction", "disjunction"):
            if not el.children:
                raise self.error(f"<{tag}> without operands", el)
            ops = tuple(self.boolean(c) for c in el.children)
            return ops[0] if len(ops) == 1 else BoolOp("and" if tag == "conjunction" else "or", ops)
        if tag in ("exclusive-disjunction", "equivalence", "implication"):
            first, second = self.only(el, 2, "two formulas")
            a, b = self.boolean(first), self.boolean(second)
            if tag == "implication":
                return Implies(a, b)
            same = BoolOp("or", (BoolOp("and", (a, b)), BoolOp("and", (Not(a), Not(b)))))
            return same if tag == "equivalence" else Not(same)
        if tag in ("true", "false"):
            self.only(el, 0, "no elements")
            return Const(tag == "true")
        if tag == "is-fireable":
            return Fireable(self.names(el, "transition"))
        if tag == "deadlock":
            self.only(el, 0, "no elements")
            return DeadlockAtom()
        if tag in _COMPARE:
            left, right = self.only(el, 2, "two integer expressions")
            return Compare(_COMPARE[tag], self.integer(left), self.integer(right))
        if tag in _ARITH or tag in ("integer-constant", "tokens-count", "place-bound"):
            raise self.error(f"<{tag}> is an integer expression; a formula is expected here", el)
        raise self.error(f"unknown formula element <{tag}>", el)

    def integer(self, el: _Element) -> Expr:
        tag = el.tag
        if tag == "integer-constant":
            self.only(el, 0, "a number")
            text = el.text.strip()
            if not text.isdigit():
                raise self.error(f"<integer-constant> {text!r} is not a non-negative integer", el)
            try:
                return Const(integer(text, "<integer-constant>"))
            except ValueError as exc:
                raise self.error(str(exc), el) from None
        if tag == "tokens-count":
            return TokenSum(self.names(el, "place"))
        if tag in _ARITH:
            if len(el.children) < 2:
                raise self.error(f"<{tag}> takes at least two integer expressions", el)
            ops = [self.integer(c) for c in el.children]
            if tag == "integer-difference":  # a - b - c = a - (b + c): exact on integers
                return Arith("-", ops[0], _balanced("+", ops[1:]))
            return _balanced(_ARITH[tag], ops)
        if tag == "place-bound":
            raise self.error("<place-bound> stands alone as the formula of an UpperBounds property", el)
        raise self.error(f"<{tag}> is not an integer expression", el)

    def formula(self, el: _Element) -> Expr:
        (top,) = self.only(el, 1, "one formula")
        if top.tag == "place-bound":
            return Bound(TokenSum(self.names(top, "place")))
        return self.boolean(top)

    def properties(self, root: _Element) -> tuple[Query, ...]:
        if root.tag != "property-set":
            raise self.error(
                f"not a property file: the root element is <{root.tag}>, expected <property-set>", root
            )
        out: list[Query] = []
        seen: dict[str, int] = {}
        for prop in root.children:
            if prop.tag != "property":
                raise self.error(f"<property-set> holds <property> elements, not <{prop.tag}>", prop)
            ident_el = self.child(prop, "id")
            ident = ident_el.text.strip()
            if not ident:
                raise self.error("empty <id>", ident_el)
            if ident in seen:
                raise self.error(
                    f"property '{ident}' is defined twice (first at line {seen[ident]})", ident_el
                )
            seen[ident] = ident_el.line
            formula = self.formula(self.child(prop, "formula"))
            out.append(Query(ident, formula, Span(self.filename, prop.line, prop.column), self.logic(ident)))
        return tuple(out)

    def logic(self, ident: str) -> str:
        """The contest names a formula's category in its id (``<model>-LTLFireability-03``) and file
        (``LTLFireability.xml``); LTL formulas read finite paths as the contest's LTL does."""
        stem = os.path.basename(self.filename or "")
        return "ltl" if "-LTL" in ident or stem.startswith("LTL") else "ctl"


def _balanced(op: str, ops: list[Expr]) -> Expr:
    """``ops`` joined by the associative ``op`` as a balanced tree: a sum of a thousand terms nests ten
    levels deep, not a thousand (what evaluates it recurses over it)."""
    if len(ops) == 1:
        return ops[0]
    half = len(ops) // 2
    return Arith(op, _balanced(op, ops[:half]), _balanced(op, ops[half:]))


def parse_formulas(
    data: bytes | str, filename: str | None = None, net: Net | None = None
) -> tuple[Query, ...]:
    """The properties of a contest property file, in file order; names checked against ``net`` if given."""
    from petrigrasp.sources import decode_xml

    if isinstance(data, bytes):
        data = decode_xml(data, filename)
    source = data.decode("utf-8", "replace") if isinstance(data, bytes) else data
    reader = _Reader(filename, source, net)
    return reader.properties(_tree(data, filename, source))


def read_formulas(path: str | Path, net: Net | None = None) -> tuple[Query, ...]:
    """``parse_formulas`` of a file, read as every input is (``petrigrasp.sources``)."""
    from petrigrasp.sources import read_bytes

    return parse_formulas(read_bytes(path, "property file"), os.fspath(path), net)
