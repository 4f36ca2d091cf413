"""Expressions: the one hierarchy of immutable expression trees of the project.

Guards, environment rules and ``final`` predicates of nets are built from the nodes here, and so are
the trajectory-modification rules (``model.rules`` adds the leaves only rules have: markers, the plan,
parameters, time). Every node evaluates against a scope that provides ``signals`` (signal name ->
value) and ``places`` (place name -> token count, or None where the marking is not readable). Signal
and place families (``C`` with members ``C[thumb]``, ``C[forefinger]``) are resolved to their members
when a net is built, so ``all(C)`` holds the concrete member names.
"""

from __future__ import annotations

import operator
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import Protocol

from petrigrasp.errors import ModelError

Value = bool | int | float

COMPARE: dict[str, Callable[[Value, Value], bool]] = {
    "==": operator.eq,
    "!=": operator.ne,
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
}
ARITH: dict[str, Callable[[Value, Value], Value]] = {
    "+": operator.add,
    "-": operator.sub,
    "*": operator.mul,
}


class Bindings(Protocol):
    """What an expression reads: signal values and, where the marking is readable, place counts."""

    @property
    def signals(self) -> Mapping[str, Value]: ...

    @property
    def places(self) -> Mapping[str, int] | None: ...


class UnboundValue(ModelError):
    """An expression read a signal or place that has no value in its scope."""


@dataclass(frozen=True)
class Scope:
    """The bindings of a net's expressions: signal values and, for predicates, place counts."""

    signals: Mapping[str, Value]
    places: Mapping[str, int] | None = None


class Expr:
    """Base of expression nodes. ``children`` are the direct subexpressions; ``signals`` and ``places``
    name the concrete signals and places the whole tree reads."""

    __slots__ = ()

    def evaluate(self, scope: Bindings) -> Value:  # pragma: no cover - abstract
        raise NotImplementedError

    def children(self) -> tuple[Expr, ...]:
        return ()

    def signals(self) -> frozenset[str]:
        return frozenset().union(*(c.signals() for c in self.children()))

    def places(self) -> frozenset[str]:
        return frozenset().union(*(c.places() for c in self.children()))


def walk(e: Expr) -> Iterator[Expr]:
    """``e`` and all its subexpressions, parents first."""
    stack = [e]
    while stack:
        x = stack.pop()
        yield x
        stack.extend(reversed(x.children()))


@dataclass(frozen=True)
class Const(Expr):
    value: Value

    def evaluate(self, scope: Bindings) -> Value:
        return self.value

    def __str__(self) -> str:
        return str(self.value).lower() if isinstance(self.value, bool) else str(self.value)


@dataclass(frozen=True)
class SignalRef(Expr):
    name: str

    def evaluate(self, scope: Bindings) -> Value:
        try:
            return scope.signals[self.name]
        except KeyError:
            raise UnboundValue(f"signal '{self.name}' has no value in this sample") from None

    def signals(self) -> frozenset[str]:
        return frozenset({self.name})

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class PlaceRef(Expr):
    """The token count of a place; readable in predicates over markings (not in guards)."""

    name: str

    def evaluate(self, scope: Bindings) -> Value:
        places = scope.places
        if places is None:
            raise UnboundValue(f"place '{self.name}' is not readable here")
        try:
            return places[self.name]
        except KeyError:
            raise UnboundValue(f"place '{self.name}' has no count in this marking") from None

    def places(self) -> frozenset[str]:
        return frozenset({self.name})

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class Not(Expr):
    operand: Expr

    def evaluate(self, scope: Bindings) -> Value:
        return not self.operand.evaluate(scope)

    def children(self) -> tuple[Expr, ...]:
        return (self.operand,)

    def __str__(self) -> str:
        return f"not {_paren(self.operand)}"


@dataclass(frozen=True)
class Neg(Expr):
    """Arithmetic negation."""

    operand: Expr

    def evaluate(self, scope: Bindings) -> Value:
        return -self.operand.evaluate(scope)

    def children(self) -> tuple[Expr, ...]:
        return (self.operand,)

    def __str__(self) -> str:
        return f"-{_paren(self.operand)}"


@dataclass(frozen=True)
class BoolOp(Expr):
    """``and`` / ``or`` over two or more operands, short-circuit: in ``defined(m) and m > 0`` the second
    operand is evaluated only where the first holds."""

    op: str
    operands: tuple[Expr, ...]

    def evaluate(self, scope: Bindings) -> Value:
        if self.op == "and":
            return all(bool(o.evaluate(scope)) for o in self.operands)
        return any(bool(o.evaluate(scope)) for o in self.operands)

    def children(self) -> tuple[Expr, ...]:
        return self.operands

    def __str__(self) -> str:
        return f" {self.op} ".join(_paren(o) for o in self.operands)


@dataclass(frozen=True)
class Compare(Expr):
    op: str
    left: Expr
    right: Expr

    def evaluate(self, scope: Bindings) -> Value:
        return COMPARE[self.op](self.left.evaluate(scope), self.right.evaluate(scope))

    def children(self) -> tuple[Expr, ...]:
        return (self.left, self.right)

    def __str__(self) -> str:
        return f"{_paren(self.left)} {self.op} {_paren(self.right)}"


@dataclass(frozen=True)
class Arith(Expr):
    op: str
    left: Expr
    right: Expr

    def evaluate(self, scope: Bindings) -> Value:
        return ARITH[self.op](self.left.evaluate(scope), self.right.evaluate(scope))

    def children(self) -> tuple[Expr, ...]:
        return (self.left, self.right)

    def __str__(self) -> str:
        return f"{_paren(self.left)} {self.op} {_paren(self.right)}"


@dataclass(frozen=True)
class Cond(Expr):
    """``if cond then a else b``."""

    cond: Expr
    then: Expr
    other: Expr

    def evaluate(self, scope: Bindings) -> Value:
        return self.then.evaluate(scope) if self.cond.evaluate(scope) else self.other.evaluate(scope)

    def children(self) -> tuple[Expr, ...]:
        return (self.cond, self.then, self.other)

    def __str__(self) -> str:
        return f"if {self.cond} then {self.then} else {self.other}"


@dataclass(frozen=True)
class Aggregate(Expr):
    """``all(C)``, ``any(C)``, ``count(C)`` over the members of a family (signals or places).

    A member counts as true when its value is truthy: a true signal, a place holding a token.
    """

    func: str
    family: str
    operands: tuple[Expr, ...]

    def evaluate(self, scope: Bindings) -> Value:
        return aggregate(self.func, (bool(o.evaluate(scope)) for o in self.operands))

    def children(self) -> tuple[Expr, ...]:
        return self.operands

    def __str__(self) -> str:
        return f"{self.func}({self.family})"


def aggregate(func: str, values: Iterable[bool]) -> Value:
    """``all``, ``any`` or ``count`` of booleans."""
    if func == "all":
        return all(values)
    if func == "any":
        return any(values)
    return sum(values)


def _paren(e: Expr) -> str:
    text = str(e)
    return f"({text})" if isinstance(e, BoolOp | Compare | Arith | Cond) else text


TRUE = Const(True)
