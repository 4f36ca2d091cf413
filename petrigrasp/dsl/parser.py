"""Text -> syntax nodes. The only place lark is used; its errors become ``DSLSyntaxError``."""

from __future__ import annotations

import re
from dataclasses import fields, is_dataclass
from functools import cache
from importlib import resources
from typing import Any

from lark import Lark, Token, UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, v_args
from lark.exceptions import UnexpectedToken, VisitError
from lark.visitors import Transformer_NonRecursive

from petrigrasp.cachedir import user_cache_dir
from petrigrasp.dsl import syntax as S
from petrigrasp.errors import DSLSemanticError, DSLSyntaxError, Span, did_you_mean
from petrigrasp.limits import MAX_NESTING, finite, integer

# Names of terminals as a user reads them in "expected one of" lists.
_READABLE = {
    "NAME": "a name",
    "INT": "an integer",
    "FLOAT": "a number",
    "COMP_OP": "a comparison",
    "AGG_FUNC": "all/any/count",
    "$END": "end of file",
}


@cache
def grammar_text() -> str:
    return resources.files("petrigrasp.dsl").joinpath("grammar.lark").read_text(encoding="utf-8")


def cache_file() -> str | None:
    """Where the built parser is kept between processes (None: nowhere writable).

    Building the LALR tables takes a few hundred milliseconds, which every command would pay; lark
    pickles the built parser with a digest of the grammar and options and rebuilds it when they differ,
    so a stale file is never used. The file is named by the grammar's digest too: two installed versions
    of the language (two checkouts, two virtualenvs) each keep their own instead of rebuilding in turn.
    """
    import hashlib
    import os
    import sys

    import lark

    base = user_cache_dir()
    if base is None:
        return None
    py = "".join(map(str, sys.version_info[:2]))
    digest = hashlib.sha256(grammar_text().encode("utf-8")).hexdigest()[:16]
    return os.path.join(base, f"grammar-{digest}-lark{lark.__version__}-py{py}.cache")


def _unquote(tok: Token) -> Token:
    """A quoted name's token holds the name itself; its position still covers the quotes."""
    if tok.startswith('"'):
        return tok.update(value=re.sub(r'\\(["\\])', r"\1", tok[1:-1]))
    return tok


@cache
def _parser(strict: bool = False) -> Lark:
    options = {
        "parser": "lalr",
        "lexer": "basic",
        "propagate_positions": True,
        "maybe_placeholders": False,
        "lexer_callbacks": {"NAME": _unquote},
    }
    if strict:  # the grammar test: built from the source every time, refusing any conflict
        return Lark(grammar_text(), strict=True, **options)
    path = cache_file()
    return Lark(grammar_text(), cache=path if path is not None else False, **options)


def build_parser(strict: bool = True) -> Lark:
    """A parser from the grammar source; ``strict`` makes lark refuse any shift/reduce conflict (the
    grammar test)."""
    return _parser(strict)


def _describe_terminal(name: str) -> str:
    if name in _READABLE:
        return _READABLE[name]
    for term in _parser().terminals:
        if term.name == name:
            return f"'{term.pattern.value}'" if term.pattern.type == "str" else name.lower()
    return name.lower()


def _expected_list(expected: set[str] | frozenset[str]) -> str:
    items = sorted({_describe_terminal(e) for e in expected})
    if len(items) > 12:
        items = [*items[:12], "..."]
    return ", ".join(items)


def _token_text(tok: Token) -> str:
    if tok.type == "$END":
        return "end of file"
    return f"'{tok.value}'"


def _span_of(meta: Any, filename: str | None) -> Span:
    return Span(filename, meta.line, meta.column, meta.end_line, meta.end_column)


def _tok_span(tok: Token, filename: str | None) -> Span:
    return Span(filename, tok.line or 1, tok.column or 1, tok.end_line, tok.end_column)


def parse(text: str, filename: str | None = None) -> S.SourceFile:
    """Parse a source text into syntax nodes; raises ``DSLSyntaxError`` with position and expectations."""
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as exc:
        raise _syntax_error(exc, text, filename) from None
    try:
        items = _ToSyntax(filename).transform(tree)
    except VisitError as exc:
        if isinstance(exc.orig_exc, DSLSemanticError | DSLSyntaxError):
            err = exc.orig_exc
            err.source = text
            raise err from None
        raise
    nets = tuple(i for i in items if isinstance(i, S.NetBlock))
    rules = tuple(i for i in items if isinstance(i, S.RulesBlock))
    blocks: tuple[S.NetBlock | S.RulesBlock, ...] = (*nets, *rules)
    for block in blocks:
        for stmt in block.statements:
            _walk(stmt, text)
    return S.SourceFile(nets, filename, text, rules)


_EXPRESSIONS = tuple(getattr(S.SyntaxExpr, "__args__", ()))
_FIELDS: dict[type, tuple[str, ...]] = {}


def _children(node: object) -> list[object]:
    """The syntax nodes directly inside ``node`` (in declaration order)."""
    names = _FIELDS.get(type(node))
    if names is None:
        names = _FIELDS[type(node)] = tuple(
            f.name
            for f in fields(node)  # type: ignore[arg-type]
            if f.name != "span"
        )
    out: list[object] = []
    for name in names:
        value = getattr(node, name)
        for v in value if isinstance(value, tuple) else (value,):
            if is_dataclass(v) and not isinstance(v, Span):
                out.append(v)
    return out


def _walk(stmt: object, text: str) -> None:
    """Every expression of a statement, without recursion: nested at most ``MAX_NESTING`` levels (what
    resolves, evaluates and compiles an expression recurses over it), and temporal operators, '->',
    'deadlock' and fireable(...) only in 'property' statements, where they are the language."""
    in_property = isinstance(stmt, S.PropertyDecl)
    stack: list[tuple[object, int]] = [(stmt, 0)]
    while stack:
        node, depth = stack.pop()
        if not in_property:
            _no_temporal(node, text)
        for child in _children(node):
            level = depth + isinstance(child, _EXPRESSIONS)
            if level > MAX_NESTING:
                raise DSLSemanticError(
                    f"expression too deeply nested: more than {MAX_NESTING} levels of operators",
                    child.span,  # type: ignore[attr-defined]
                    source=text,
                    hint="a chain of 'and' or 'or' counts as one level; name parts of "
                    "the condition or split it",
                )
            stack.append((child, level))


def _no_temporal(node: object, text: str) -> None:
    what = None
    if isinstance(node, S.XTemporal | S.XUntil):
        what = "temporal operators"
    elif isinstance(node, S.XDeadlock):
        what = "'deadlock'"
    elif isinstance(node, S.XBinary) and node.op == "->":
        what = "'->' (implication)"
    elif isinstance(node, S.XCall) and node.func == "fireable":
        what = "fireable(...)"
    if what is not None:
        raise DSLSemanticError(
            f"{what} belong in 'property' statements",
            node.span,  # type: ignore[attr-defined]
            source=text,
            hint="write 'property NAME: FORMULA' inside the net",
        )


def _syntax_error(exc: UnexpectedInput, text: str, filename: str | None) -> DSLSyntaxError:
    line = getattr(exc, "line", None) or 1
    column = getattr(exc, "column", None) or 1
    if isinstance(exc, UnexpectedToken):
        tok = exc.token
        if tok.type == "$END":
            lines = text.splitlines() or [""]
            line, column = len(lines), len(lines[-1]) + 1
        expected: set[str] | frozenset[str] = exc.expected
        if exc.interactive_parser is not None:
            # LALR merges states, so exc.expected can list tokens that could not follow here; ask the
            # parser which ones it would really accept.
            try:
                expected = exc.interactive_parser.accepts() or expected
            except Exception:  # pragma: no cover - best effort only
                expected = exc.expected
        message = f"unexpected {_token_text(tok)}; expected one of: {_expected_list(expected)}"
    elif isinstance(exc, UnexpectedCharacters):
        pos: int | None = exc.pos_in_stream  # lark declares the attribute None on its base class
        char = text[pos] if pos is not None and 0 <= pos < len(text) else "?"
        allowed = exc.allowed or set()
        message = f"unexpected character {char!r}"
        if allowed:
            message += f"; expected one of: {_expected_list(allowed)}"
    elif isinstance(exc, UnexpectedEOF):
        lines = text.splitlines() or [""]
        line, column = len(lines), len(lines[-1]) + 1
        message = f"unexpected end of file; expected one of: {_expected_list(set(exc.expected))}"
    else:  # pragma: no cover - lark has no other kinds today
        message = str(exc).splitlines()[0]
    hint = None
    if isinstance(exc, UnexpectedToken) and "END" in exc.expected and exc.token.type == "$END":
        hint = "every 'net' and 'rules' block closes with 'end'"
    return DSLSyntaxError(message, Span(filename, line, column), source=text, hint=hint)


@v_args(meta=True)
class _ToSyntax(Transformer_NonRecursive):
    """lark tree -> syntax nodes, one method per grammar alias; without recursion, so a deeply nested
    text reaches the nesting test of ``parse`` instead of Python's recursion limit."""

    def __init__(self, filename: str | None) -> None:
        super().__init__()
        self.filename = filename

    def _span(self, meta: Any) -> Span:
        return _span_of(meta, self.filename)

    # file structure
    def file(self, meta: Any, items: list) -> list:
        return items

    def item_net(self, meta: Any, children: list) -> S.NetBlock:
        return children[0]

    def item_rules(self, meta: Any, children: list) -> S.RulesBlock:
        return children[0]

    # rules blocks (Table I)
    def rules_block(self, meta: Any, c: list) -> S.RulesBlock:
        name, net = c[0], c[1]
        statements: list = []
        for stmt in c[2:]:
            statements.extend(stmt if isinstance(stmt, list) else [stmt])
        return S.RulesBlock(
            str(name), str(net), _tok_span(net, self.filename), tuple(statements), self._span(meta)
        )

    def param_decl(self, meta: Any, c: list) -> list:
        return c

    def param_item(self, meta: Any, c: list) -> S.ParamDecl:
        return S.ParamDecl(str(c[0]), c[1], self._span(meta))

    def require_decl(self, meta: Any, c: list) -> S.RequireDecl:
        return S.RequireDecl(c[0], self._span(meta))

    def marker_decl(self, meta: Any, c: list) -> S.MarkerDecl:
        return S.MarkerDecl(str(c[0]), str(c[1]), c[2], self._span(meta))

    def rsignal_decl(self, meta: Any, c: list) -> S.RSignalDecl:
        return S.RSignalDecl(str(c[0]), c[1], self._span(meta))

    def phase_decl(self, meta: Any, c: list) -> S.PhaseDecl:
        number = next((x[1] for x in c[1:] if isinstance(x, tuple)), None)
        assigns = tuple(x for x in c[1:] if isinstance(x, S.Assign))
        return S.PhaseDecl(str(c[0]), number, assigns, self._span(meta))

    def phase_number(self, meta: Any, c: list) -> tuple:
        return ("number", self._int(c[0]))

    def assign(self, meta: Any, c: list) -> S.Assign:
        return S.Assign(str(c[0]), c[1], self._span(meta))

    def net_block(self, meta: Any, children: list) -> S.NetBlock:
        name = children[0]
        rest = children[1:]
        index_set, members = None, None
        if rest and isinstance(rest[0], tuple) and rest[0] and rest[0][0] == "over":
            _, index_set, members = rest[0]
            rest = rest[1:]
        statements: list = []
        for stmt in rest:  # a 'place a, b' statement declares several
            statements.extend(stmt if isinstance(stmt, list) else [stmt])
        return S.NetBlock(str(name), index_set, members, tuple(statements), self._span(meta))

    def over_default(self, meta: Any, c: list) -> tuple:
        return ("over", str(c[0]), None)

    def over_members(self, meta: Any, c: list) -> tuple:
        return ("over", str(c[0]), c[1])

    def name_list(self, meta: Any, c: list) -> tuple[str, ...]:
        return tuple(str(t) for t in c)

    def binder(self, meta: Any, c: list) -> S.Binder:
        return S.Binder(str(c[0]), str(c[1]), self._span(meta))

    # signals
    def signal_decl(self, meta: Any, c: list) -> list:
        return c  # flattened in net_block consumers below

    def signal_item(self, meta: Any, c: list) -> S.SignalDecl:
        name = str(c[0])
        binder = next((x for x in c[1:] if isinstance(x, S.Binder)), None)
        kind, domain = next(x for x in c[1:] if isinstance(x, tuple))
        init = next((x[1] for x in c[1:] if isinstance(x, list) and x and x[0] == "init"), None)
        return S.SignalDecl(name, binder, kind, domain, init, self._span(meta))

    def type_bool(self, meta: Any, c: list) -> tuple:
        return ("bool", None)

    def type_int(self, meta: Any, c: list) -> tuple:
        lo, hi = c
        if lo > hi:
            raise DSLSemanticError(f"empty signal domain {lo}..{hi}", self._span(meta))
        return ("int", (lo, hi))

    def type_real(self, meta: Any, c: list) -> tuple:
        return ("real", None)

    def signal_init(self, meta: Any, c: list) -> list:
        return ["init", c[0]]

    def lit_true(self, meta: Any, c: list) -> bool:
        return True

    def lit_false(self, meta: Any, c: list) -> bool:
        return False

    def lit_int(self, meta: Any, c: list) -> int:
        return c[0]

    def pos_int(self, meta: Any, c: list) -> int:
        return self._int(c[0])

    def neg_int(self, meta: Any, c: list) -> int:
        return -self._int(c[0])

    def _int(self, tok: Token) -> int:
        try:
            return integer(str(tok), "integer")
        except ValueError as exc:
            raise DSLSemanticError(str(exc), _tok_span(tok, self.filename)) from None

    def _number(self, tok: Token) -> int | float:
        text = str(tok)
        if not any(ch in text for ch in ".eE"):
            return self._int(tok)
        try:
            return finite(text, "number")
        except ValueError as exc:
            raise DSLSemanticError(str(exc), _tok_span(tok, self.filename)) from None

    # places
    def place_decl(self, meta: Any, c: list) -> list:
        return c

    def place_item(self, meta: Any, c: list) -> S.PlaceDecl:
        name = str(c[0])
        binder = next((x for x in c[1:] if isinstance(x, S.Binder)), None)
        initial = next((x[1] for x in c[1:] if isinstance(x, tuple) and x[0] == "marking"), 0)
        capacity = next((x[1] for x in c[1:] if isinstance(x, tuple) and x[0] == "capacity"), None)
        return S.PlaceDecl(name, binder, initial, capacity, self._span(meta))

    def marking(self, meta: Any, c: list) -> tuple:
        return ("marking", c[0])

    def capacity(self, meta: Any, c: list) -> tuple:
        return ("capacity", c[0])

    # transitions
    def trans_decl(self, meta: Any, c: list) -> S.TransDecl:
        name = str(c[0])
        i = 1
        binder = None
        if i < len(c) and isinstance(c[i], S.Binder):
            binder = c[i]
            i += 1
        inputs, outputs = c[i], c[i + 1]
        guard, priority = None, 0
        for extra in c[i + 2 :]:
            if extra[0] == "guard":
                guard = extra[1]
            else:
                priority = extra[1]
        return S.TransDecl(name, binder, tuple(inputs), tuple(outputs), guard, priority, self._span(meta))

    def arcs(self, meta: Any, c: list) -> list:
        return c

    def arc_single(self, meta: Any, c: list) -> S.ArcDecl:
        return c[0]

    def arc_forall(self, meta: Any, c: list) -> S.ArcDecl:
        arc: S.ArcDecl = c[0]
        return S.ArcDecl(arc.kind, arc.node, arc.weight, (str(c[1]), str(c[2])), self._span(meta))

    def arc_plain(self, meta: Any, c: list) -> S.ArcDecl:
        return S.ArcDecl("normal", c[0], 1, None, self._span(meta))

    def arc_weighted(self, meta: Any, c: list) -> S.ArcDecl:
        return S.ArcDecl("normal", c[0], c[-1], None, self._span(meta))

    def arc_read(self, meta: Any, c: list) -> S.ArcDecl:
        return S.ArcDecl("read", c[0], self._int(c[-1]), None, self._span(meta))

    def arc_inhibit(self, meta: Any, c: list) -> S.ArcDecl:
        return S.ArcDecl("inhibit", c[0], self._int(c[-1]), None, self._span(meta))

    def arc_reset(self, meta: Any, c: list) -> S.ArcDecl:
        return S.ArcDecl("reset", c[0], 1, None, self._span(meta))

    def node_plain(self, meta: Any, c: list) -> S.NodeRef:
        return S.NodeRef(str(c[0]), None, self._span(meta))

    def node_indexed(self, meta: Any, c: list) -> S.NodeRef:
        return S.NodeRef(str(c[0]), str(c[1]), self._span(meta))

    def guard(self, meta: Any, c: list) -> tuple:
        return ("guard", c[0])

    def priority(self, meta: Any, c: list) -> tuple:
        return ("priority", c[0])

    # environment and final markings
    def env_decl(self, meta: Any, c: list) -> S.EnvDecl:
        name = str(c[0])
        binder = c[1] if len(c) > 1 and isinstance(c[1], S.Binder) else None
        rise = fall = None
        for clause in c[1 + (binder is not None) :]:
            kind, expr, span = clause
            if kind == "rise":
                if rise is not None:
                    raise DSLSemanticError(f"signal '{name}' has two 'rise' clauses", span)
                rise = expr
            else:
                if fall is not None:
                    raise DSLSemanticError(f"signal '{name}' has two 'fall' clauses", span)
                fall = expr
        return S.EnvDecl(name, binder, rise, fall, self._span(meta))

    def env_rise(self, meta: Any, c: list) -> tuple:
        return ("rise", c[0], self._span(meta))

    def env_fall(self, meta: Any, c: list) -> tuple:
        return ("fall", c[0], self._span(meta))

    def final_decl(self, meta: Any, c: list) -> S.FinalDecl:
        return S.FinalDecl(c[0], self._span(meta))

    # properties: temporal formulas
    def property_decl(self, meta: Any, c: list) -> S.PropertyDecl:
        binder = c[1] if isinstance(c[1], S.Binder) else None
        return S.PropertyDecl(str(c[0]), binder, c[-1], self._span(meta))

    def implies_op(self, meta: Any, c: list) -> S.XBinary:
        return S.XBinary("->", c[0], c[1], self._span(meta))

    def _temporal(self, op: str, meta: Any, c: list) -> S.XTemporal:
        return S.XTemporal(op, c[0], self._span(meta))

    def t_ag(self, meta: Any, c: list) -> S.XTemporal:
        return self._temporal("AG", meta, c)

    def t_af(self, meta: Any, c: list) -> S.XTemporal:
        return self._temporal("AF", meta, c)

    def t_ax(self, meta: Any, c: list) -> S.XTemporal:
        return self._temporal("AX", meta, c)

    def t_eg(self, meta: Any, c: list) -> S.XTemporal:
        return self._temporal("EG", meta, c)

    def t_ef(self, meta: Any, c: list) -> S.XTemporal:
        return self._temporal("EF", meta, c)

    def t_ex(self, meta: Any, c: list) -> S.XTemporal:
        return self._temporal("EX", meta, c)

    def until_all(self, meta: Any, c: list) -> S.XUntil:
        return S.XUntil("A", c[0], c[1], self._span(meta))

    def until_exists(self, meta: Any, c: list) -> S.XUntil:
        return S.XUntil("E", c[0], c[1], self._span(meta))

    def deadlock(self, meta: Any, c: list) -> S.XDeadlock:
        return S.XDeadlock(self._span(meta))

    # expressions
    def or_op(self, meta: Any, c: list) -> S.XBoolOp:
        return self._chain("or", meta, c)

    def and_op(self, meta: Any, c: list) -> S.XBoolOp:
        return self._chain("and", meta, c)

    def _chain(self, op: str, meta: Any, c: list) -> S.XBoolOp:
        operands: list[S.SyntaxExpr] = []
        for part in c:  # (a and b) and c is one chain too
            operands.extend(part.operands if isinstance(part, S.XBoolOp) and part.op == op else [part])
        return S.XBoolOp(op, tuple(operands), self._span(meta))

    def not_op(self, meta: Any, c: list) -> S.XUnary:
        return S.XUnary("not", c[0], self._span(meta))

    def negate(self, meta: Any, c: list) -> S.XUnary:
        return S.XUnary("-", c[0], self._span(meta))

    def compare(self, meta: Any, c: list) -> S.XBinary:
        return S.XBinary(str(c[1]), c[0], c[2], self._span(meta))

    def add(self, meta: Any, c: list) -> S.XBinary:
        return S.XBinary("+", c[0], c[1], self._span(meta))

    def sub(self, meta: Any, c: list) -> S.XBinary:
        return S.XBinary("-", c[0], c[1], self._span(meta))

    def mul(self, meta: Any, c: list) -> S.XBinary:
        return S.XBinary("*", c[0], c[1], self._span(meta))

    def number(self, meta: Any, c: list) -> S.XNumber:
        return S.XNumber(self._number(c[0]), self._span(meta))

    def quantity(self, meta: Any, c: list) -> S.XNumber:
        unit = str(c[1])
        if unit not in S.UNITS:
            hint = did_you_mean(unit, S.UNITS) or f"units are {', '.join(S.UNITS)}"
            raise DSLSemanticError(f"unknown unit '{unit}'", _tok_span(c[1], self.filename), hint=hint)
        return S.XNumber(self._number(c[0]), self._span(meta), unit)

    def true(self, meta: Any, c: list) -> S.XBool:
        return S.XBool(True, self._span(meta))

    def false(self, meta: Any, c: list) -> S.XBool:
        return S.XBool(False, self._span(meta))

    def ref_name(self, meta: Any, c: list) -> S.XRef:
        span = self._span(meta)
        return S.XRef(S.NodeRef(str(c[0]), None, span), span)

    def ref_index(self, meta: Any, c: list) -> S.XRef | S.XIndex:
        span = self._span(meta)
        index = c[1]
        if isinstance(index, S.XRef) and index.ref.index is None:  # C[j]: a template index, as in arcs
            return S.XRef(S.NodeRef(str(c[0]), index.ref.name, span), span)
        return S.XIndex(str(c[0]), index, _tok_span(c[0], self.filename), span)

    def call(self, meta: Any, c: list) -> S.XCall:
        args = c[1] if len(c) > 1 else ()
        return S.XCall(str(c[0]), tuple(args), self._span(meta))

    def args(self, meta: Any, c: list) -> tuple:
        return tuple(c)

    def aggregate(self, meta: Any, c: list) -> S.XAggregate | S.XAggregateExpr:
        operand = c[1]
        if isinstance(operand, S.XRef) and operand.ref.index is None:
            return S.XAggregate(str(c[0]), operand.ref.name, self._span(meta))
        return S.XAggregateExpr(str(c[0]), operand, self._span(meta))

    def cond(self, meta: Any, c: list) -> S.XCond:
        return S.XCond(c[0], c[1], c[2], self._span(meta))

    def size(self, meta: Any, c: list) -> S.XSize:
        return S.XSize(str(c[0]), self._span(meta))

    def paren(self, meta: Any, c: list) -> Any:
        return c[0]
