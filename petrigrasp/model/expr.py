"""Guard and predicate expressions over signals and place counts.

Expressions are immutable trees. They are evaluated against an ``Env``: a mapping from signal names to
values, and optionally a marking (token counts by place name) for environment predicates. Signal
families (``C`` with members ``C[thumb]``, ``C[forefinger]``) are resolved to their members when a net is
built, so ``all(C)`` holds the concrete member names.
"""

from __future__ import annotations

import operator
from collections.abc import Callable, Mapping
from dataclasses import dataclass

Value = bool | int | float

_COMPARE: dict[str, Callable[[Value, Value], bool]] = {
    "==": operator.eq, "!=": operator.ne, "<": operator.lt,
    "<=": operator.le, ">": operator.gt, ">=": operator.ge,
}
_ARITH: dict[str, Callable[[Value, Value], Value]] = {
    "+": operator.add, "-": operator.sub, "*": operator.mul,
}


@dataclass(frozen=True)
class Scope:
    """What an expression is evaluated against: signal values and, for predicates, place counts."""

    signals: Mapping[str, Value]
    places: Mapping[str, int] | None = None


class Expr:
    """Base of expression nodes."""

    def evaluate(self, scope: Scope) -> Value:  # pragma: no cover - abstract
        raise NotImplementedError

    def signals(self) -> frozenset[str]:
        """The concrete signal names this expression reads."""
        return frozenset()

    def places(self) -> frozenset[str]:
        """The place names this expression reads."""
        return frozenset()


@dataclass(frozen=True)
class Const(Expr):
    value: Value

    def evaluate(self, scope: Scope) -> Value:
        return self.value

    def __str__(self) -> str:
        return str(self.value).lower() if isinstance(self.value, bool) else str(self.value)


@dataclass(frozen=True)
class SignalRef(Expr):
    name: str

    def evaluate(self, scope: Scope) -> Value:
        try:
            return scope.signals[self.name]
        except KeyError:
            raise KeyError(f"signal '{self.name}' has no value in this sample") from None

    def signals(self) -> frozenset[str]:
        return frozenset({self.name})

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class PlaceRef(Expr):
    """Token count of a place; only in environment predicates."""

    name: str

    def evaluate(self, scope: Scope) -> Value:
        if scope.places is None:
            raise KeyError(f"place '{self.name}' is not readable here")
        return scope.places[self.name]

    def places(self) -> frozenset[str]:
        return frozenset({self.name})

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class Not(Expr):
    operand: Expr

    def evaluate(self, scope: Scope) -> Value:
        return not self.operand.evaluate(scope)

    def signals(self) -> frozenset[str]:
        return self.operand.signals()

    def places(self) -> frozenset[str]:
        return self.operand.places()

    def __str__(self) -> str:
        return f"not {_paren(self.operand)}"


@dataclass(frozen=True)
class BoolOp(Expr):
    """``and`` / ``or`` over two or more operands; short-circuit."""

    op: str
    operands: tuple[Expr, ...]

    def evaluate(self, scope: Scope) -> Value:
        if self.op == "and":
            return all(bool(o.evaluate(scope)) for o in self.operands)
        return any(bool(o.evaluate(scope)) for o in self.operands)

    def signals(self) -> frozenset[str]:
        return frozenset().union(*(o.signals() for o in self.operands))

    def places(self) -> frozenset[str]:
        return frozenset().union(*(o.places() for o in self.operands))

    def __str__(self) -> str:
        return f" {self.op} ".join(_paren(o) for o in self.operands)


@dataclass(frozen=True)
class Compare(Expr):
    op: str
    left: Expr
    right: Expr

    def evaluate(self, scope: Scope) -> Value:
        return _COMPARE[self.op](self.left.evaluate(scope), self.right.evaluate(scope))

    def signals(self) -> frozenset[str]:
        return self.left.signals() | self.right.signals()

    def places(self) -> frozenset[str]:
        return self.left.places() | self.right.places()

    def __str__(self) -> str:
        return f"{_paren(self.left)} {self.op} {_paren(self.right)}"


@dataclass(frozen=True)
class Arith(Expr):
    op: str
    left: Expr
    right: Expr

    def evaluate(self, scope: Scope) -> Value:
        return _ARITH[self.op](self.left.evaluate(scope), self.right.evaluate(scope))

    def signals(self) -> frozenset[str]:
        return self.left.signals() | self.right.signals()

    def places(self) -> frozenset[str]:
        return self.left.places() | self.right.places()

    def __str__(self) -> str:
        return f"{_paren(self.left)} {self.op} {_paren(self.right)}"


@dataclass(frozen=True)
class Aggregate(Expr):
    """``all(C)``, ``any(C)``, ``count(C)`` over the members of a family (signals or places).

    A member counts as true when its value is truthy: a true signal, a place holding a token.
    """

    func: str
    family: str
    operands: tuple[Expr, ...]

    def evaluate(self, scope: Scope) -> Value:
        values = (bool(o.evaluate(scope)) for o in self.operands)
        if self.func == "all":
            return all(values)
        if self.func == "any":
            return any(values)
        return sum(values)

    def signals(self) -> frozenset[str]:
        return frozenset().union(*(o.signals() for o in self.operands))

    def places(self) -> frozenset[str]:
        return frozenset().union(*(o.places() for o in self.operands))

    def __str__(self) -> str:
        return f"{self.func}({self.family})"


def _paren(e: Expr) -> str:
    text = str(e)
    return f"({text})" if isinstance(e, BoolOp | Compare | Arith) else text


TRUE = Const(True)
