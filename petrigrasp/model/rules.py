"""Trajectory-modification rules (paper Table I, eqs. 1-12) as immutable data.

A ``Rules`` value holds parameters with units, sign constraints, markers (the points in time k_PC, k_PDE,
k_RC, k_SP3, k_EQ, k_SP5), signals the coordinator computes for the net (``release``, ``timeout``), and one
rule per phase place family giving the modified references phi_s[k] and M_s[k]. Rules are written once
for any set of joints: expressions are evaluated against a ``Context`` that names the current joint, and
``all``/``any``/``count`` range over the participating joints. Rule expressions are the nodes of
``model.expr`` (constants, arithmetic, comparisons, ``and``/``or``/``not``, ``if``) plus the leaves defined
here, which read what only the coordinator knows: the plan, markers, parameters, the sample and the
current joint.

Conventions (the paper's): samples count from 1, so ``phi_r[k]`` is row ``k - 1`` of the plan array;
``k_max`` is the plan length. Markers are either

- **plan** markers: a search ``first k where ...`` over k = 1..k_max of the planned trajectories, done
  once all markers the condition reads are defined (k_PC, k_PDE at the start; k_EQ once k_RC is known);
  an index outside the plan makes the condition false at that k (eq. 2 at k = 1 has no k - 1);
- **event** markers: the first sample of the run at which the condition holds; the condition reads
  signals or phases (k_RC: ``C``; k_SP3: ``all(grasp)``), evaluated after the net's step of the sample.

A marker is per joint (``scope == "joint"``) when its condition reads anything of one joint outside an
aggregate, else global (k_SP3, k_SP5: eqs. 8 and 11 quantify over all joints).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from petrigrasp.errors import InputError, ModelError, Span
from petrigrasp.model.expr import (
    Aggregate,
    Arith,
    Bindings,
    BoolOp,
    Compare,
    Cond,
    Const,
    Expr,
    Neg,
    Not,
    PlaceRef,
    SignalRef,
    Value,
    aggregate,
)

TRAJECTORIES = ("phi_r", "M_r")  # the plan, per joint: rad, Nm
MEASURED = ("M_z",)  # per joint, from the plant: estimated contact torque (Nm)
FUNCTIONS = ("clamp", "min", "max", "abs", "defined", "samples")


class Undefined(Exception):
    """A marker read before it is defined."""

    def __init__(self, marker: str) -> None:
        super().__init__(marker)
        self.marker = marker


class OutOfPlan(Exception):
    """A trajectory indexed outside 1..k_max."""

    def __init__(self, name: str, index: int, k_max: int) -> None:
        super().__init__(name)
        self.name, self.index, self.k_max = name, index, k_max


class RuleEvaluationError(ModelError):
    """A rule could not be evaluated at run time (an undefined marker, an index outside the plan)."""


@dataclass(slots=True)
class Context:
    """What an expression reads: the sample, the joint, the plan, markers, signals, phases, measurements.

    ``plan[name]`` is a (k_max, joints) array; ``joint_markers[name][j]`` and ``global_markers[name]`` are
    sample numbers or None; ``signals`` and ``places`` use the net's instance names (``C[thumb]``).
    """

    k: int
    joint: int | None
    joints: tuple[str, ...]
    plan: Mapping[str, np.ndarray]
    k_max: int
    t_a_s: float
    params: Mapping[str, Value]
    joint_markers: Mapping[str, list[int | None]]
    global_markers: Mapping[str, int | None]
    signals: Mapping[str, Value] = field(default_factory=dict)
    places: Mapping[str, int] | None = None
    measured: Mapping[str, Sequence[float] | np.ndarray] = field(default_factory=dict)
    vars: dict[str, int] = field(default_factory=dict)

    def joint_index(self) -> int:
        if self.joint is None:  # the resolver makes this unreachable
            raise ModelError("a per-joint quantity was read outside a joint context")
        return self.joint


Use = tuple[str, frozenset[str]]  # a marker read, and the markers known defined at that point (guards)


def _ctx(scope: Bindings) -> Context:
    if not isinstance(scope, Context):
        raise ModelError(
            "this expression reads the plan, markers or parameters: it is evaluated by the coordinator only"
        )
    return scope


@dataclass(frozen=True)
class ParamRef(Expr):
    name: str

    def evaluate(self, scope: Bindings) -> Value:
        return _ctx(scope).params[self.name]

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class Now(Expr):
    """``k``: the current sample."""

    def evaluate(self, scope: Bindings) -> Value:
        return _ctx(scope).k

    def __str__(self) -> str:
        return "k"


@dataclass(frozen=True)
class Var(Expr):
    """The variable bound by ``first VAR where``."""

    name: str

    def evaluate(self, scope: Bindings) -> Value:
        return _ctx(scope).vars[self.name]

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class KMax(Expr):
    def evaluate(self, scope: Bindings) -> Value:
        return _ctx(scope).k_max

    def __str__(self) -> str:
        return "k_max"


def _marker_value(ctx: Context, name: str, scope: str) -> int | None:
    return ctx.joint_markers[name][ctx.joint_index()] if scope == "joint" else ctx.global_markers[name]


@dataclass(frozen=True)
class MarkerRef(Expr):
    name: str
    scope: str  # "joint" | "global"

    def evaluate(self, scope: Bindings) -> Value:
        v = _marker_value(_ctx(scope), self.name, self.scope)
        if v is None:
            raise Undefined(self.name)
        return v

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class Defined(Expr):
    """``defined(m)``: the marker has a value; inside its guard, ``m`` counts as defined."""

    name: str
    scope: str

    def evaluate(self, scope: Bindings) -> Value:
        return _marker_value(_ctx(scope), self.name, self.scope) is not None

    def __str__(self) -> str:
        return f"defined({self.name})"


@dataclass(frozen=True)
class Traj(Expr):
    """``phi_r[index]`` / ``M_r[index]`` of the current joint; raises ``OutOfPlan`` outside 1..k_max."""

    name: str
    index: Expr

    def evaluate(self, scope: Bindings) -> Value:
        ctx = _ctx(scope)
        i = self.index.evaluate(ctx)
        if isinstance(i, float):
            if not i.is_integer():
                raise RuleEvaluationError(f"{self.name}[{self.index}]: index {i} is not a whole sample")
            i = int(i)
        if not 1 <= i <= ctx.k_max:
            raise OutOfPlan(self.name, int(i), ctx.k_max)
        return float(ctx.plan[self.name][int(i) - 1, ctx.joint_index()])

    def children(self) -> tuple[Expr, ...]:
        return (self.index,)

    def __str__(self) -> str:
        return f"{self.name}[{self.index}]"


def _member(joints: Sequence[str], joint: int | str) -> str:
    return joints[joint] if isinstance(joint, int) else joint


@dataclass(frozen=True)
class JointSignal(Expr):
    """This joint's member of a signal family: ``C`` in a per-joint rule reads ``C[thumb]`` for the thumb."""

    family: str

    def instance(self, joints: Sequence[str], joint: int | str) -> str:
        return f"{self.family}[{_member(joints, joint)}]"

    def evaluate(self, scope: Bindings) -> Value:
        ctx = _ctx(scope)
        return SignalRef(self.instance(ctx.joints, ctx.joint_index())).evaluate(ctx)

    def __str__(self) -> str:
        return self.family


@dataclass(frozen=True)
class JointPlace(Expr):
    """This joint's place of a phase family as a condition: it holds a token."""

    family: str

    def instance(self, joints: Sequence[str], joint: int | str) -> str:
        return f"{self.family}[{_member(joints, joint)}]"

    def evaluate(self, scope: Bindings) -> Value:
        ctx = _ctx(scope)
        return PlaceRef(self.instance(ctx.joints, ctx.joint_index())).evaluate(ctx) > 0

    def __str__(self) -> str:
        return self.family


@dataclass(frozen=True)
class Measured(Expr):
    """A measurement of the current joint at the current sample (``M_z``: estimated contact torque)."""

    name: str

    def evaluate(self, scope: Bindings) -> Value:
        ctx = _ctx(scope)
        try:
            return float(ctx.measured[self.name][ctx.joint_index()])
        except KeyError:
            raise RuleEvaluationError(
                f"measurement '{self.name}' was not supplied to the coordinator"
            ) from None

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class JointAggregate(Expr):
    """``all``/``any``/``count`` of a per-joint condition over the participating joints."""

    func: str
    operand: Expr

    def evaluate(self, scope: Bindings) -> Value:
        ctx = _ctx(scope)
        saved = ctx.joint
        try:
            values = []
            for j in range(len(ctx.joints)):
                ctx.joint = j
                values.append(bool(self.operand.evaluate(ctx)))
        finally:
            ctx.joint = saved
        return aggregate(self.func, values)

    def children(self) -> tuple[Expr, ...]:
        return (self.operand,)

    def __str__(self) -> str:
        return f"{self.func}({self.operand})"


@dataclass(frozen=True)
class Call(Expr):
    """``clamp(x)`` to [1, k_max] (Table I's 'else M_r[k_max]'), ``clamp(x, lo, hi)``, ``min``, ``max``,
    ``abs``, ``samples(t)`` (seconds to whole samples of t_a)."""

    func: str
    args: tuple[Expr, ...]

    def evaluate(self, scope: Bindings) -> Value:
        ctx = _ctx(scope)
        v = [a.evaluate(ctx) for a in self.args]
        if self.func == "clamp":
            lo, hi = (1, ctx.k_max) if len(v) == 1 else (v[1], v[2])
            return min(max(v[0], lo), hi)
        if self.func == "min":
            return min(v)
        if self.func == "max":
            return max(v)
        if self.func == "abs":
            return abs(v[0])
        if self.func == "samples":
            return math.ceil(v[0] / ctx.t_a_s - 1e-9)
        raise ModelError(f"unknown function '{self.func}'")  # pragma: no cover - the resolver checks

    def children(self) -> tuple[Expr, ...]:
        return self.args

    def __str__(self) -> str:
        return f"{self.func}({', '.join(str(a) for a in self.args)})"


# -- what a rule expression reads ------------------------------------------------------------------
def _guards(e: Expr) -> frozenset[str]:
    """Markers proved defined when ``e`` is true: ``defined(m)``, conjunctions of them."""
    if isinstance(e, Defined):
        return frozenset({e.name})
    if isinstance(e, BoolOp) and e.op == "and":
        return frozenset().union(*(_guards(o) for o in e.operands))
    return frozenset()


def marker_uses(e: Expr, assumed: frozenset[str] = frozenset()) -> set[Use]:
    """Markers ``e`` reads, each with the markers a ``defined(...)`` guard proves defined at that point
    (``and`` and ``if`` short-circuit, so ``defined(k_SP3) and k - k_SP3 > 0`` is safe)."""
    if isinstance(e, MarkerRef):
        return set() if e.name in assumed else {(e.name, assumed)}
    if isinstance(e, Defined):
        return set()
    if isinstance(e, BoolOp):
        out: set[Use] = set()
        for o in e.operands:
            out |= marker_uses(o, assumed)
            if e.op == "and":  # later operands are evaluated only where this one holds
                assumed = assumed | _guards(o)
        return out
    if isinstance(e, Cond):
        return (
            marker_uses(e.cond, assumed)
            | marker_uses(e.then, assumed | _guards(e.cond))
            | marker_uses(e.other, assumed)
        )
    return set().union(*(marker_uses(c, assumed) for c in e.children()))


def markers_read(e: Expr) -> frozenset[str]:
    return frozenset(m for m, _ in marker_uses(e))


def params_of(e: Expr) -> set[str]:
    """The parameters ``e`` reads."""
    out = {e.name} if isinstance(e, ParamRef) else set()
    for c in e.children():
        out |= params_of(c)
    return out


def to_net(e: Expr, joints: Sequence[str], joint: str | None) -> Expr | None:
    """The same predicate over the net's signals and places, for ``joint`` (None outside a joint), or
    None where it reads the plan, markers, parameters, time or measurements (the analysis cannot decide
    it from a marking)."""
    if isinstance(e, Const | SignalRef | PlaceRef):
        return e
    if isinstance(e, JointSignal):
        return None if joint is None else SignalRef(e.instance(joints, joint))
    if isinstance(e, JointPlace):
        return None if joint is None else Compare(">", PlaceRef(e.instance(joints, joint)), Const(0))
    if isinstance(e, JointAggregate):
        ops = [to_net(e.operand, joints, j) for j in joints]
        if any(o is None for o in ops):
            return None
        return Aggregate(e.func, str(e.operand), tuple(o for o in ops if o is not None))
    if type(e) not in _STRUCTURAL:
        return None
    kids = [to_net(c, joints, joint) for c in e.children()]
    if any(k is None for k in kids):
        return None
    return _STRUCTURAL[type(e)](e, [k for k in kids if k is not None])


_STRUCTURAL: dict[type, Callable[[Any, list[Expr]], Expr]] = {
    Not: lambda e, k: Not(k[0]),
    Neg: lambda e, k: Neg(k[0]),
    BoolOp: lambda e, k: BoolOp(e.op, tuple(k)),
    Compare: lambda e, k: Compare(e.op, k[0], k[1]),
    Arith: lambda e, k: Arith(e.op, k[0], k[1]),
    Cond: lambda e, k: Cond(k[0], k[1], k[2]),
}


# -- declarations ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Param:
    """``param M_hold = 0.02 Nm``; ``value`` is an expression of constants and earlier parameters,
    in SI units (deg are converted to rad)."""

    name: str
    value: Expr
    unit: str  # "Nm", "rad", "s", "samples", "1"
    span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Requirement:
    """A sign constraint on the parameters, e.g. ``M_hold > 0 Nm`` (eq. 7)."""

    predicate: Expr
    text: str
    builtin: bool = False
    span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Marker:
    name: str
    var: str
    condition: Expr
    kind: str  # "plan" | "event"
    scope: str  # "joint" | "global"
    depends: frozenset[str] = frozenset()  # markers the condition reads (unguarded)
    span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True)
class ComputedSignal:
    """A net signal the coordinator computes each sample before stepping the net (markers of earlier
    samples, the plan, the contact of this sample, the marking before the step). Reading an undefined
    marker makes the signal false."""

    name: str
    value: Expr
    scope: str  # "joint" (the net declares a family name[j in J]) | "global"
    span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True)
class PhaseRule:
    """Table I, one row: the modified references while a joint is in a place of ``family``."""

    family: str
    number: int
    phi: Expr  # phi_s[k], rad
    M: Expr  # M_s[k], Nm
    span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True)
class MarkerEvent:
    """What defines an event marker: its condition over the net's signals and places, per joint
    (``conditions[joint]``) or once (``conditions[None]``). None where it cannot be decided from a
    marking (it reads the plan, time or measurements)."""

    marker: str
    scope: str
    conditions: Mapping[str | None, Expr | None]


@dataclass(frozen=True)
class Rules:
    name: str
    net: str
    params: tuple[Param, ...]
    requirements: tuple[Requirement, ...]
    markers: tuple[Marker, ...]  # in dependency order
    signals: tuple[ComputedSignal, ...]
    phases: tuple[PhaseRule, ...]
    span: Span | None = field(default=None, compare=False)
    source: str | None = field(default=None, compare=False, repr=False)

    def marker(self, name: str) -> Marker:
        for m in self.markers:
            if m.name == name:
                return m
        raise KeyError(name)

    def phase(self, family: str) -> PhaseRule:
        for p in self.phases:
            if p.family == family:
                return p
        raise KeyError(family)

    @property
    def phase_numbers(self) -> dict[str, int]:
        return {p.family: p.number for p in self.phases}

    def param_values(self, overrides: Mapping[str, float] | None = None) -> dict[str, Value]:
        """Parameter values in declaration order, ``overrides`` replacing declared values (in the
        parameter's SI unit); the sign constraints are checked on the result."""
        overrides = dict(overrides or {})
        known = {p.name for p in self.params}
        unknown = sorted(set(overrides) - known)
        if unknown:
            raise InputError(
                f"rules '{self.name}': unknown parameter(s) {', '.join(unknown)} "
                f"(declared: {', '.join(sorted(known)) or 'none'})"
            )
        values: dict[str, Value] = {}
        ctx = Context(0, None, (), {}, 0, 1.0, values, {}, {})
        for p in self.params:
            values[p.name] = overrides[p.name] if p.name in overrides else p.value.evaluate(ctx)
        for r in self.requirements:
            if not r.predicate.evaluate(ctx):
                shown = ", ".join(f"{n} = {values[n]:g}" for n in sorted(params_of(r.predicate)))
                raise InputError(
                    f"rules '{self.name}': sign constraint {r.text} does not hold ({shown})",
                    r.span,
                    source=self.source,
                )
        return values


def marker_requirements(rules: Rules) -> dict[str, frozenset[str]]:
    """For each phase place family: the markers its rule needs defined whenever a joint is in it,
    following marker dependencies (k_EQ needs k_RC) and minus those a ``defined(...)`` guard covers."""
    by_name = {m.name: m for m in rules.markers}
    out: dict[str, frozenset[str]] = {}
    for p in rules.phases:
        need: set[str] = set()
        todo = list(marker_uses(p.phi) | marker_uses(p.M))
        while todo:
            name, assumed = todo.pop()
            if name in need or name in assumed:
                continue
            need.add(name)
            todo.extend(marker_uses(by_name[name].condition, assumed))
        out[p.family] = frozenset(need)
    return out


def marker_events(rules: Rules, joints: Sequence[str]) -> dict[str, MarkerEvent]:
    """For each event marker, the predicate over the net's signals and places that defines it (the
    first sample where it holds, evaluated on the marking after the step), instantiated for ``joints``."""
    out: dict[str, MarkerEvent] = {}
    for m in rules.markers:
        if m.kind != "event":
            continue
        if m.scope == "joint":
            conds: dict[str | None, Expr | None] = {j: to_net(m.condition, joints, j) for j in joints}
        else:
            conds = {None: to_net(m.condition, joints, None)}
        out[m.name] = MarkerEvent(m.name, m.scope, conds)
    return out
