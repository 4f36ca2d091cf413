"""Trajectory-modification rules (paper Table I, eqs. 1-12) as immutable data.

A ``Rules`` value holds parameters with units, sign constraints, markers (the points in time k_PC, k_PDE,
k_RC, k_SP3, k_EQ, k_SP5), signals the coordinator computes for the net (``release``, ``timeout``), and one
rule per phase place family giving the modified references phi_s[k] and M_s[k]. Rules are written once
for any set of joints: expressions are evaluated against a ``Context`` that names the current joint, and
``all``/``any``/``count`` range over the participating joints.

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
import operator
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from petrigrasp.errors import InputError, ModelError, Span
from petrigrasp.model.expr import Aggregate, Arith, BoolOp, Compare, Const, Expr, Not, PlaceRef, SignalRef

Value = bool | int | float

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
    measured: Mapping[str, np.ndarray] = field(default_factory=dict)
    vars: dict[str, int] = field(default_factory=dict)

    def joint_index(self) -> int:
        if self.joint is None:  # the resolver makes this unreachable
            raise ModelError("a per-joint quantity was read outside a joint context")
        return self.joint


Use = tuple[str, frozenset[str]]  # a marker read, and the markers known defined at that point (guards)


class RExpr:
    """Base of rule expression nodes."""

    def eval(self, ctx: Context) -> Value:  # pragma: no cover - abstract
        raise NotImplementedError

    def children(self) -> tuple[RExpr, ...]:
        return ()

    def uses(self, assumed: frozenset[str] = frozenset()) -> set[Use]:
        """Markers read, each with the markers a ``defined(...)`` guard proves defined at that point."""
        out: set[Use] = set()
        for c in self.children():
            out |= c.uses(assumed)
        return out

    def markers(self) -> frozenset[str]:
        return frozenset(m for m, _ in self.uses())

    def to_net(self, joints: Sequence[str], joint: str | None) -> Expr | None:
        """The same predicate over the net's signals and places, or None if it reads the plan, markers,
        parameters, time or measurements (then the analysis cannot decide it from a marking)."""
        return None


@dataclass(frozen=True)
class Num(RExpr):
    value: int | float

    def eval(self, ctx: Context) -> Value:
        return self.value

    def to_net(self, joints: Sequence[str], joint: str | None) -> Expr | None:
        return Const(self.value)

    def __str__(self) -> str:
        return repr(self.value)


@dataclass(frozen=True)
class Bool(RExpr):
    value: bool

    def eval(self, ctx: Context) -> Value:
        return self.value

    def to_net(self, joints: Sequence[str], joint: str | None) -> Expr | None:
        return Const(self.value)

    def __str__(self) -> str:
        return str(self.value).lower()


@dataclass(frozen=True)
class ParamRef(RExpr):
    name: str

    def eval(self, ctx: Context) -> Value:
        return ctx.params[self.name]

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class Now(RExpr):
    """``k``: the current sample."""

    def eval(self, ctx: Context) -> Value:
        return ctx.k

    def __str__(self) -> str:
        return "k"


@dataclass(frozen=True)
class Var(RExpr):
    """The variable bound by ``first VAR where``."""

    name: str

    def eval(self, ctx: Context) -> Value:
        return ctx.vars[self.name]

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class KMax(RExpr):
    def eval(self, ctx: Context) -> Value:
        return ctx.k_max

    def __str__(self) -> str:
        return "k_max"


@dataclass(frozen=True)
class MarkerRef(RExpr):
    name: str
    scope: str  # "joint" | "global"

    def eval(self, ctx: Context) -> Value:
        v = (ctx.joint_markers[self.name][ctx.joint_index()] if self.scope == "joint"
             else ctx.global_markers[self.name])
        if v is None:
            raise Undefined(self.name)
        return v

    def uses(self, assumed: frozenset[str] = frozenset()) -> set[Use]:
        return set() if self.name in assumed else {(self.name, assumed)}

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class Defined(RExpr):
    """``defined(m)``: the marker has a value; inside its guard, ``m`` counts as defined."""

    name: str
    scope: str

    def eval(self, ctx: Context) -> Value:
        v = (ctx.joint_markers[self.name][ctx.joint_index()] if self.scope == "joint"
             else ctx.global_markers[self.name])
        return v is not None

    def uses(self, assumed: frozenset[str] = frozenset()) -> set[Use]:
        return set()

    def __str__(self) -> str:
        return f"defined({self.name})"


@dataclass(frozen=True)
class Traj(RExpr):
    """``phi_r[index]`` / ``M_r[index]`` of the current joint; raises ``OutOfPlan`` outside 1..k_max."""

    name: str
    index: RExpr

    def eval(self, ctx: Context) -> Value:
        i = self.index.eval(ctx)
        if isinstance(i, float):
            if not i.is_integer():
                raise RuleEvaluationError(f"{self.name}[{self.index}]: index {i} is not a whole sample")
            i = int(i)
        if not 1 <= i <= ctx.k_max:
            raise OutOfPlan(self.name, int(i), ctx.k_max)
        return float(ctx.plan[self.name][int(i) - 1, ctx.joint_index()])

    def children(self) -> tuple[RExpr, ...]:
        return (self.index,)

    def __str__(self) -> str:
        return f"{self.name}[{self.index}]"


@dataclass(frozen=True)
class SignalVal(RExpr):
    """A net signal at the current sample: ``C`` (this joint's member of a family) or ``release``."""

    name: str
    indexed: bool

    def instance(self, joints: Sequence[str], joint: int | str | None) -> str:
        if not self.indexed:
            return self.name
        member = joints[joint] if isinstance(joint, int) else joint
        return f"{self.name}[{member}]"

    def eval(self, ctx: Context) -> Value:
        name = self.instance(ctx.joints, ctx.joint_index() if self.indexed else None)
        try:
            return ctx.signals[name]
        except KeyError:
            raise RuleEvaluationError(f"signal '{name}' has no value in this sample") from None

    def to_net(self, joints: Sequence[str], joint: str | None) -> Expr | None:
        return SignalRef(self.instance(joints, joint))

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class PhaseIs(RExpr):
    """A place family as a condition: this joint's place of the family holds a token (a plain place:
    it holds one)."""

    name: str
    indexed: bool

    def instance(self, joints: Sequence[str], joint: int | str | None) -> str:
        if not self.indexed:
            return self.name
        member = joints[joint] if isinstance(joint, int) else joint
        return f"{self.name}[{member}]"

    def eval(self, ctx: Context) -> Value:
        if ctx.places is None:
            raise RuleEvaluationError(f"phase '{self.name}' is not readable here")
        return ctx.places.get(self.instance(ctx.joints, ctx.joint_index() if self.indexed else None), 0) > 0

    def to_net(self, joints: Sequence[str], joint: str | None) -> Expr | None:
        return Compare(">", PlaceRef(self.instance(joints, joint)), Const(0))

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class Measured(RExpr):
    """A measurement of the current joint at the current sample (``M_z``: estimated contact torque)."""

    name: str

    def eval(self, ctx: Context) -> Value:
        try:
            return float(ctx.measured[self.name][ctx.joint_index()])
        except KeyError:
            raise RuleEvaluationError(
                f"measurement '{self.name}' was not supplied to the coordinator") from None

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class Agg(RExpr):
    """``all``/``any``/``count`` of a per-joint condition over the participating joints."""

    func: str
    operand: RExpr

    def eval(self, ctx: Context) -> Value:
        saved = ctx.joint
        try:
            values = []
            for j in range(len(ctx.joints)):
                ctx.joint = j
                values.append(bool(self.operand.eval(ctx)))
        finally:
            ctx.joint = saved
        if self.func == "all":
            return all(values)
        if self.func == "any":
            return any(values)
        return sum(values)

    def children(self) -> tuple[RExpr, ...]:
        return (self.operand,)

    def to_net(self, joints: Sequence[str], joint: str | None) -> Expr | None:
        ops = [self.operand.to_net(joints, j) for j in joints]
        if any(o is None for o in ops):
            return None
        return Aggregate(self.func, str(self.operand), tuple(o for o in ops if o is not None))

    def __str__(self) -> str:
        return f"{self.func}({self.operand})"


_ARITH: dict[str, Callable[[Value, Value], Value]] = {"+": operator.add, "-": operator.sub, "*": operator.mul}
_COMPARE: dict[str, Callable[[Value, Value], bool]] = {
    "==": operator.eq, "!=": operator.ne, "<": operator.lt, "<=": operator.le, ">": operator.gt,
    ">=": operator.ge}


@dataclass(frozen=True)
class Binary(RExpr):
    """Arithmetic (``+ - *``) or a comparison."""

    op: str
    left: RExpr
    right: RExpr

    def eval(self, ctx: Context) -> Value:
        a, b = self.left.eval(ctx), self.right.eval(ctx)
        if self.op in _ARITH:
            return _ARITH[self.op](a, b)
        return _COMPARE[self.op](a, b)

    def children(self) -> tuple[RExpr, ...]:
        return (self.left, self.right)

    def to_net(self, joints: Sequence[str], joint: str | None) -> Expr | None:
        a, b = self.left.to_net(joints, joint), self.right.to_net(joints, joint)
        if a is None or b is None:
            return None
        return Arith(self.op, a, b) if self.op in _ARITH else Compare(self.op, a, b)

    def __str__(self) -> str:
        return f"({self.left} {self.op} {self.right})"


@dataclass(frozen=True)
class Negate(RExpr):
    operand: RExpr

    def eval(self, ctx: Context) -> Value:
        return -self.operand.eval(ctx)

    def children(self) -> tuple[RExpr, ...]:
        return (self.operand,)

    def to_net(self, joints: Sequence[str], joint: str | None) -> Expr | None:
        inner = self.operand.to_net(joints, joint)
        return None if inner is None else Arith("-", Const(0), inner)

    def __str__(self) -> str:
        return f"-{self.operand}"


@dataclass(frozen=True)
class NotOp(RExpr):
    operand: RExpr

    def eval(self, ctx: Context) -> Value:
        return not self.operand.eval(ctx)

    def children(self) -> tuple[RExpr, ...]:
        return (self.operand,)

    def to_net(self, joints: Sequence[str], joint: str | None) -> Expr | None:
        inner = self.operand.to_net(joints, joint)
        return None if inner is None else Not(inner)

    def __str__(self) -> str:
        return f"not {self.operand}"


def _guards(e: RExpr) -> frozenset[str]:
    """Markers proved defined when ``e`` is true: ``defined(m)``, conjunctions of them."""
    if isinstance(e, Defined):
        return frozenset({e.name})
    if isinstance(e, Logic) and e.op == "and":
        return frozenset().union(*(_guards(o) for o in e.operands))
    return frozenset()


@dataclass(frozen=True)
class Logic(RExpr):
    """``and``/``or`` with short-circuit, so ``defined(k_SP3) and k - k_SP3 > 0`` never reads an undefined
    marker."""

    op: str
    operands: tuple[RExpr, ...]

    def eval(self, ctx: Context) -> Value:
        if self.op == "and":
            return all(bool(o.eval(ctx)) for o in self.operands)
        return any(bool(o.eval(ctx)) for o in self.operands)

    def children(self) -> tuple[RExpr, ...]:
        return self.operands

    def uses(self, assumed: frozenset[str] = frozenset()) -> set[Use]:
        out: set[Use] = set()
        for o in self.operands:
            out |= o.uses(assumed)
            if self.op == "and":  # later operands are evaluated only where this one holds
                assumed = assumed | _guards(o)
        return out

    def to_net(self, joints: Sequence[str], joint: str | None) -> Expr | None:
        ops = [o.to_net(joints, joint) for o in self.operands]
        if any(o is None for o in ops):
            return None
        return BoolOp(self.op, tuple(o for o in ops if o is not None))

    def __str__(self) -> str:
        return "(" + f" {self.op} ".join(str(o) for o in self.operands) + ")"


@dataclass(frozen=True)
class Cond(RExpr):
    """``if c then a else b``; in ``a`` the markers ``c`` proves defined count as defined."""

    cond: RExpr
    then: RExpr
    other: RExpr

    def eval(self, ctx: Context) -> Value:
        return self.then.eval(ctx) if self.cond.eval(ctx) else self.other.eval(ctx)

    def children(self) -> tuple[RExpr, ...]:
        return (self.cond, self.then, self.other)

    def uses(self, assumed: frozenset[str] = frozenset()) -> set[Use]:
        return (self.cond.uses(assumed) | self.then.uses(assumed | _guards(self.cond))
                | self.other.uses(assumed))

    def __str__(self) -> str:
        return f"(if {self.cond} then {self.then} else {self.other})"


@dataclass(frozen=True)
class Call(RExpr):
    """``clamp(x)`` to [1, k_max] (Table I's 'else M_r[k_max]'), ``clamp(x, lo, hi)``, ``min``, ``max``,
    ``abs``, ``samples(t)`` (seconds to whole samples of t_a)."""

    func: str
    args: tuple[RExpr, ...]

    def eval(self, ctx: Context) -> Value:
        v = [a.eval(ctx) for a in self.args]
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

    def children(self) -> tuple[RExpr, ...]:
        return self.args

    def __str__(self) -> str:
        return f"{self.func}({', '.join(str(a) for a in self.args)})"


# -- declarations ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Param:
    """``param M_hold = 0.02 Nm``; ``value`` is an expression of constants and earlier parameters,
    in SI units (deg are converted to rad)."""

    name: str
    value: RExpr
    unit: str  # "Nm", "rad", "s", "samples", "1"
    span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Requirement:
    """A sign constraint on the parameters, e.g. ``M_hold > 0 Nm`` (eq. 7)."""

    predicate: RExpr
    text: str
    builtin: bool = False
    span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Marker:
    name: str
    var: str
    condition: RExpr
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
    value: RExpr
    scope: str  # "joint" (the net declares a family name[j in J]) | "global"
    span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True)
class PhaseRule:
    """Table I, one row: the modified references while a joint is in a place of ``family``."""

    family: str
    number: int
    phi: RExpr  # phi_s[k], rad
    M: RExpr  # M_s[k], Nm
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
            raise InputError(f"rules '{self.name}': unknown parameter(s) {', '.join(unknown)} "
                             f"(declared: {', '.join(sorted(known)) or 'none'})")
        values: dict[str, Value] = {}
        ctx = Context(0, None, (), {}, 0, 1.0, values, {}, {})
        for p in self.params:
            values[p.name] = overrides[p.name] if p.name in overrides else p.value.eval(ctx)
        for r in self.requirements:
            if not r.predicate.eval(ctx):
                shown = ", ".join(f"{n} = {values[n]:g}" for n in sorted(_params_of(r.predicate)))
                raise InputError(f"rules '{self.name}': sign constraint {r.text} does not hold ({shown})",
                                 r.span, source=self.source)
        return values


def _params_of(e: RExpr) -> set[str]:
    out = {e.name} if isinstance(e, ParamRef) else set()
    for c in e.children():
        out |= _params_of(c)
    return out


def marker_requirements(rules: Rules) -> dict[str, frozenset[str]]:
    """For each phase place family: the markers its rule needs defined whenever a joint is in it,
    following marker dependencies (k_EQ needs k_RC) and minus those a ``defined(...)`` guard covers."""
    by_name = {m.name: m for m in rules.markers}
    out: dict[str, frozenset[str]] = {}
    for p in rules.phases:
        need: set[str] = set()
        todo = list(p.phi.uses() | p.M.uses())
        while todo:
            name, assumed = todo.pop()
            if name in need or name in assumed:
                continue
            need.add(name)
            todo.extend(by_name[name].condition.uses(assumed))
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
            conds: dict[str | None, Expr | None] = {j: m.condition.to_net(joints, j) for j in joints}
        else:
            conds = {None: m.condition.to_net(joints, None)}
        out[m.name] = MarkerEvent(m.name, m.scope, conds)
    return out
