"""Syntax nodes: what the text says, with positions, before names are resolved.

These mirror the grammar one to one; ``resolve`` turns them into the model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from petrigrasp.errors import Span


@dataclass(frozen=True)
class Binder:
    """``[j in J]``: a template index variable over an index set."""

    var: str
    set_name: str
    span: Span


@dataclass(frozen=True)
class NodeRef:
    """``name`` or ``name[index]``; the index is a bound variable or a member of an index set."""

    name: str
    index: str | None
    span: Span


# -- expressions ------------------------------------------------------------------------------
@dataclass(frozen=True)
class XNumber:
    """A number; ``unit`` (rules only) is one of ``UNITS`` as written, e.g. ``0.02 Nm``."""

    value: int | float
    span: Span
    unit: str | None = None


@dataclass(frozen=True)
class XBool:
    value: bool
    span: Span


@dataclass(frozen=True)
class XRef:
    ref: NodeRef
    span: Span


@dataclass(frozen=True)
class XAggregate:
    func: str
    family: str
    span: Span


@dataclass(frozen=True)
class XAggregateExpr:
    """``all(expr)`` / ``any(expr)`` / ``count(expr)`` with an expression evaluated per joint (rules)."""

    func: str
    operand: SyntaxExpr
    span: Span


@dataclass(frozen=True)
class XIndex:
    """``name[expr]`` where the index is not a plain name: a trajectory at a sample (rules)."""

    name: str
    index: SyntaxExpr
    name_span: Span
    span: Span


@dataclass(frozen=True)
class XCall:
    """``func(args)``: clamp, min, max, abs, defined, samples (rules)."""

    func: str
    args: tuple[SyntaxExpr, ...]
    span: Span


@dataclass(frozen=True)
class XCond:
    """``if c then a else b`` (rules)."""

    cond: SyntaxExpr
    then: SyntaxExpr
    other: SyntaxExpr
    span: Span


@dataclass(frozen=True)
class XSize:
    set_name: str
    span: Span


@dataclass(frozen=True)
class XUnary:
    op: str  # "not" or "-"
    operand: SyntaxExpr
    span: Span


@dataclass(frozen=True)
class XBinary:
    op: str  # '->', comparison or arithmetic operator
    left: SyntaxExpr
    right: SyntaxExpr
    span: Span


@dataclass(frozen=True)
class XBoolOp:
    """``a and b and c`` / ``a or b or c``: one node for a whole chain, so its length is not nesting."""

    op: str  # and, or
    operands: tuple[SyntaxExpr, ...]
    span: Span


@dataclass(frozen=True)
class XTemporal:
    """``AG p``, ``EF p``, ...: a path quantifier (A, E) and a path operator (G, F, X) over ``operand``
    (properties only)."""

    op: str
    operand: SyntaxExpr
    span: Span


@dataclass(frozen=True)
class XUntil:
    """``A[p U q]`` / ``E[p U q]`` (properties only)."""

    quantifier: str
    left: SyntaxExpr
    right: SyntaxExpr
    span: Span


@dataclass(frozen=True)
class XDeadlock:
    """``deadlock``: nothing can fire (properties only)."""

    span: Span


SyntaxExpr = (
    XNumber
    | XBool
    | XRef
    | XAggregate
    | XAggregateExpr
    | XIndex
    | XCall
    | XCond
    | XSize
    | XUnary
    | XBinary
    | XBoolOp
    | XTemporal
    | XUntil
    | XDeadlock
)

UNITS = ("Nm", "mNm", "rad", "mrad", "deg", "s", "ms", "samples")
# units written as a multiple of the SI unit the rules compute in: unit -> (SI unit, factor)
SCALED_UNITS = {"mNm": ("Nm", 1e-3), "mrad": ("rad", 1e-3), "deg": ("rad", math.pi / 180), "ms": ("s", 1e-3)}


# -- declarations -----------------------------------------------------------------------------
@dataclass(frozen=True)
class SignalDecl:
    name: str
    binder: Binder | None
    kind: str
    domain: tuple[int, int] | None
    initial: bool | int | None
    span: Span


@dataclass(frozen=True)
class PlaceDecl:
    name: str
    binder: Binder | None
    initial: int
    capacity: int | None
    span: Span


@dataclass(frozen=True)
class ArcDecl:
    """kind: normal, read, inhibit, reset. ``forall`` = (var, set) replicates the arc over a set."""

    kind: str
    node: NodeRef
    weight: int
    forall: tuple[str, str] | None
    span: Span


@dataclass(frozen=True)
class TransDecl:
    name: str
    binder: Binder | None
    inputs: tuple[ArcDecl, ...]
    outputs: tuple[ArcDecl, ...]
    guard: SyntaxExpr | None
    priority: int
    span: Span


@dataclass(frozen=True)
class EnvDecl:
    signal: str
    binder: Binder | None
    rise: SyntaxExpr | None
    fall: SyntaxExpr | None
    span: Span


@dataclass(frozen=True)
class FinalDecl:
    predicate: SyntaxExpr
    span: Span


@dataclass(frozen=True)
class PropertyDecl:
    """``property NAME: FORMULA``, or ``property NAME[j in J]: ...`` for one property per joint."""

    name: str
    binder: Binder | None
    formula: SyntaxExpr
    span: Span


@dataclass(frozen=True)
class NetBlock:
    name: str
    index_set: str | None
    members: tuple[str, ...] | None
    statements: tuple[SignalDecl | PlaceDecl | TransDecl | EnvDecl | FinalDecl | PropertyDecl, ...]
    span: Span


# -- rules (Table I) -------------------------------------------------------------------------
@dataclass(frozen=True)
class ParamDecl:
    name: str
    value: SyntaxExpr
    span: Span


@dataclass(frozen=True)
class RequireDecl:
    predicate: SyntaxExpr
    span: Span


@dataclass(frozen=True)
class MarkerDecl:
    """``marker k_PC = first k where M_r[k] > 0``."""

    name: str
    var: str
    condition: SyntaxExpr
    span: Span


@dataclass(frozen=True)
class RSignalDecl:
    """``signal release = ...``: a net signal the coordinator computes from the plan and the markers."""

    name: str
    value: SyntaxExpr
    span: Span


@dataclass(frozen=True)
class Assign:
    target: str
    value: SyntaxExpr
    span: Span


@dataclass(frozen=True)
class PhaseDecl:
    """``phase grasp = 3: phi = ...; M = ...``; the number is optional."""

    family: str
    number: int | None
    assigns: tuple[Assign, ...]
    span: Span


@dataclass(frozen=True)
class RulesBlock:
    name: str
    net: str
    net_span: Span
    statements: tuple[ParamDecl | RequireDecl | MarkerDecl | RSignalDecl | PhaseDecl, ...]
    span: Span


@dataclass(frozen=True)
class SourceFile:
    nets: tuple[NetBlock, ...]
    filename: str | None
    text: str
    rules: tuple[RulesBlock, ...] = ()
