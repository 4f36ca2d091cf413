"""Temporal formulas over a state space: CTL, LTL and the contest's bounds, on the one expression tree.

State predicates are the nodes of ``model.expr`` (``PlaceRef`` for a token count, ``Compare``, ``BoolOp``,
``Not``, ``Aggregate`` over a family, ...). What only a state space can answer is here:

- atoms: ``TokenSum`` (tokens in several places together, the contest's ``tokens-count``), ``Fireable``
  (some of the transitions can fire, ``is-fireable``) and ``DeadlockAtom`` (nothing can fire);
- path operators ``Next``, ``Finally``, ``Globally``, ``Until`` under a ``PathQuantifier`` (``A``: every
  maximal path, ``E``: some maximal path). A CTL formula puts a quantifier right above every path operator
  (``AG EF p`` is ``A(G(E(F p)))``); an LTL formula is ``A`` above a path formula built from path
  operators, ``BoolOp`` and ``Not`` over state predicates;
- ``Bound``: the largest value of a token sum over the reachable states (the contest's UpperBounds);
- ``Query``: a named formula, from a ``property`` statement of the net language or a contest file.

The nodes are frozen values. They are evaluated over every state at once by ``analysis.query``, so their
``evaluate`` (one state, one ``Scope``) serves only the atoms that a single marking decides.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, fields, replace

from petrigrasp.errors import ModelError, Span
from petrigrasp.model.expr import Arith, Bindings, BoolOp, Compare, Expr, PlaceRef, SignalRef, Value, walk


@dataclass(frozen=True)
class TokenSum(Expr):
    """The tokens in ``names`` together (the contest's ``tokens-count``)."""

    names: tuple[str, ...]

    def evaluate(self, scope: Bindings) -> Value:
        if scope.places is None:
            raise KeyError("token counts are not readable here")
        return sum(scope.places[n] for n in self.names)

    def places(self) -> frozenset[str]:
        return frozenset(self.names)

    def __str__(self) -> str:
        return " + ".join(self.names) if self.names else "0"


@dataclass(frozen=True)
class Fireable(Expr):
    """Some transition of ``names`` can fire (the contest's ``is-fireable``; none named: false).

    On the sampled semantics of nets with signals: some sample from the state fires it.
    """

    names: tuple[str, ...]

    def evaluate(self, scope: Bindings) -> Value:
        raise ModelError("fireable(...) is decided over a state space (petrigrasp.analysis.query)")

    def __str__(self) -> str:
        return f"fireable({', '.join(self.names)})"


@dataclass(frozen=True)
class DeadlockAtom(Expr):
    """Nothing can fire (on the sampled semantics: no sample from the state fires anything)."""

    def evaluate(self, scope: Bindings) -> Value:
        raise ModelError("deadlock is decided over a state space (petrigrasp.analysis.query)")

    def __str__(self) -> str:
        return "deadlock"


@dataclass(frozen=True)
class Implies(Expr):
    """``left -> right``: ``not left or right`` (printed in parentheses: it binds loosest)."""

    left: Expr
    right: Expr

    def evaluate(self, scope: Bindings) -> Value:
        return not self.left.evaluate(scope) or bool(self.right.evaluate(scope))

    def children(self) -> tuple[Expr, ...]:
        return (self.left, self.right)

    def __str__(self) -> str:
        return f"({self.left} -> {self.right})"


# -- path formulas --------------------------------------------------------------------------------------
class PathOp(Expr):
    """Base of the path operators: they hold of a path, never of a single state."""

    def evaluate(self, scope: Bindings) -> Value:
        raise ModelError(f"'{self}' is a path formula: it needs a path quantifier (A or E) and a state space")


@dataclass(frozen=True)
class Next(PathOp):
    operand: Expr

    def children(self) -> tuple[Expr, ...]:
        return (self.operand,)

    def __str__(self) -> str:
        return f"X {_paren(self.operand)}"


@dataclass(frozen=True)
class Finally(PathOp):
    operand: Expr

    def children(self) -> tuple[Expr, ...]:
        return (self.operand,)

    def __str__(self) -> str:
        return f"F {_paren(self.operand)}"


@dataclass(frozen=True)
class Globally(PathOp):
    operand: Expr

    def children(self) -> tuple[Expr, ...]:
        return (self.operand,)

    def __str__(self) -> str:
        return f"G {_paren(self.operand)}"


@dataclass(frozen=True)
class Until(PathOp):
    """``left U right``: ``right`` holds somewhere on the path and ``left`` at every state before."""

    left: Expr
    right: Expr

    def children(self) -> tuple[Expr, ...]:
        return (self.left, self.right)

    def __str__(self) -> str:
        return f"{_paren(self.left)} U {_paren(self.right)}"


@dataclass(frozen=True)
class PathQuantifier(Expr):
    """``A path`` (every maximal path from the state satisfies ``path``) or ``E path`` (some does)."""

    quantifier: str  # "A" | "E"
    path: Expr

    def children(self) -> tuple[Expr, ...]:
        return (self.path,)

    def evaluate(self, scope: Bindings) -> Value:
        raise ModelError(
            f"'{self}' is a temporal formula: it is decided over a state space (petrigrasp.analysis.query)"
        )

    def __str__(self) -> str:
        p = self.path
        if isinstance(p, Until) and is_state_formula(p.left) and is_state_formula(p.right):
            return f"{self.quantifier}[{p.left} U {p.right}]"
        if isinstance(p, Next | Finally | Globally) and is_state_formula(p.operand):
            op = {Next: "X", Finally: "F", Globally: "G"}[type(p)]
            return f"{self.quantifier}{op} {_paren(p.operand)}"
        return f"{self.quantifier} ({p})"


@dataclass(frozen=True)
class Bound(Expr):
    """The largest value of ``operand`` in any reachable state (the contest's ``place-bound``)."""

    operand: TokenSum

    def evaluate(self, scope: Bindings) -> Value:
        raise ModelError("a bound is decided over a state space (petrigrasp.analysis.query)")

    def children(self) -> tuple[Expr, ...]:
        return (self.operand,)

    def __str__(self) -> str:
        return f"bound({', '.join(self.operand.names)})"


@dataclass(frozen=True)
class Query:
    """A named formula: a ``property`` of a net, or one formula of a contest file (``name`` is its id).

    ``logic`` says how a path that ends in a dead state is read, as the contest reads its two logics:
    ``"ctl"`` (the path ends there: ``AX p`` holds vacuously at a dead state, ``EX p`` fails) or
    ``"ltl"`` (the dead state repeats forever: ``A X p`` holds there iff ``p`` does). Only formulas with
    a next step at a dead state can tell them apart.
    """

    name: str
    formula: Expr
    span: Span | None = field(default=None, compare=False, repr=False)
    logic: str = "ctl"

    def __str__(self) -> str:
        return f"{self.name}: {self.formula}"


# -- structure ------------------------------------------------------------------------------------------
def rename(e: Expr, name: Callable[[str], str]) -> Expr:
    """``e`` with every place, signal and transition name it reads mapped by ``name``."""
    if isinstance(e, PlaceRef | SignalRef):
        return replace(e, name=name(e.name))
    if isinstance(e, TokenSum | Fireable):
        return replace(e, names=tuple(name(n) for n in e.names))
    changes: dict[str, object] = {}
    for f in fields(e):  # type: ignore[arg-type]
        v = getattr(e, f.name)
        if isinstance(v, Expr):
            changes[f.name] = rename(v, name)
        elif isinstance(v, tuple) and v and all(isinstance(x, Expr) for x in v):
            changes[f.name] = tuple(rename(x, name) for x in v)
    return replace(e, **changes) if changes else e  # type: ignore[type-var]


def is_temporal(e: Expr) -> bool:
    return isinstance(e, PathOp | PathQuantifier | Bound)


def is_state_formula(e: Expr) -> bool:
    """No path operator outside a path quantifier: the formula holds or not of a single state."""
    if isinstance(e, PathOp):
        return False
    if isinstance(e, PathQuantifier):
        return True
    return all(is_state_formula(c) for c in e.children())


def is_predicate(e: Expr) -> bool:
    """A state formula without temporal operators: one marking decides it (with ``fireable``/``deadlock``
    its successors)."""
    return not any(is_temporal(x) for x in walk(e))


def _paren(e: Expr) -> str:
    text = str(e)
    return f"({text})" if isinstance(e, BoolOp | Compare | Arith | Until) else text
