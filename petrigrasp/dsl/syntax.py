"""Syntax nodes: what the text says, with positions, before names are resolved.

These mirror the grammar one to one; ``resolve`` turns them into the model.
"""

from __future__ import annotations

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
    value: int | float
    span: Span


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
    op: str  # and, or, comparison or arithmetic operator
    left: SyntaxExpr
    right: SyntaxExpr
    span: Span


SyntaxExpr = XNumber | XBool | XRef | XAggregate | XSize | XUnary | XBinary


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
class NetBlock:
    name: str
    index_set: str | None
    members: tuple[str, ...] | None
    statements: tuple[SignalDecl | PlaceDecl | TransDecl | EnvDecl | FinalDecl, ...]
    span: Span


@dataclass(frozen=True)
class SourceFile:
    nets: tuple[NetBlock, ...]
    filename: str | None
    text: str
