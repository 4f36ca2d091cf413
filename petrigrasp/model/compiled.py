"""Expressions compiled to Python functions, for the paths that evaluate the same expressions every sample
(the coordinator's guards and Table I rules).

A compiled expression gives what ``Expr.evaluate`` gives, raising the same ``Undefined``, ``OutOfPlan``
and ``UnboundValue`` conditions, at a fraction of the cost: each expression becomes the source of one
Python function (one call instead of one per node, no dispatch on node types), parameters, ``k_max``
and ``samples(t)`` folded in as constants, instance names (``C[thumb]``) resolved once, the plan read
from nested lists instead of numpy scalars, and ``all(C)`` kept for the sample it was computed in, since
many guards read it. ``tests/model/test_compiled.py`` holds compiled and evaluated expressions equal on
every rule of the shipped nets.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from petrigrasp.errors import ModelError
from petrigrasp.model.expr import (
    Aggregate,
    Arith,
    BoolOp,
    Compare,
    Cond,
    Const,
    Expr,
    Neg,
    Not,
    PlaceRef,
    SignalRef,
    UnboundValue,
    Value,
    walk,
)
from petrigrasp.model.rules import (
    Call,
    Context,
    Defined,
    JointAggregate,
    JointPlace,
    JointSignal,
    KMax,
    MarkerRef,
    Measured,
    Now,
    OutOfPlan,
    ParamRef,
    RuleEvaluationError,
    Traj,
    Undefined,
    Var,
)

Fn = Callable[[Context], Value]


def _undefined(name: str) -> Any:
    raise Undefined(name)


def _trajectory(
    rows: Sequence[Sequence[float]], name: str, text: str, i: Value, joint: int, k_max: int
) -> float:
    if isinstance(i, float):
        if not i.is_integer():
            raise RuleEvaluationError(f"{name}[{text}]: index {i} is not a whole sample")
        i = int(i)
    if not 1 <= i <= k_max:
        raise OutOfPlan(name, int(i), k_max)
    return rows[int(i) - 1][joint]


def _over_joints(c: Context, operand: Fn, n: int, func: str) -> Value:
    saved = c.joint
    try:
        values = []
        for j in range(n):
            c.joint = j
            values.append(bool(operand(c)))
    finally:
        c.joint = saved
    return all(values) if func == "all" else any(values) if func == "any" else sum(values)


def _unbound(exc: KeyError, signals: frozenset[str]) -> UnboundValue:
    """The ``UnboundValue`` that ``evaluate`` raises for the signal or place a lookup missed."""
    name = exc.args[0] if exc.args else "?"
    if name in signals:
        return UnboundValue(f"signal '{name}' has no value in this sample")
    return UnboundValue(f"place '{name}' has no count in this marking")


_RUNTIME = {
    "_undefined": _undefined,
    "_trajectory": _trajectory,
    "_over_joints": _over_joints,
    "_ceil": math.ceil,
    "UnboundValue": UnboundValue,
    "_unbound": _unbound,
}


class Compiler:
    """Compiles expressions for one coordinator: its parameters, joints, plan (``plan[name][k - 1][j]``,
    nested lists), ``k_max`` and sample time."""

    def __init__(
        self,
        *,
        params: Mapping[str, Value],
        joints: Sequence[str],
        plan: Mapping[str, Sequence[Sequence[float]]],
        k_max: int,
        t_a_s: float,
    ) -> None:
        self.params, self.joints, self.plan = params, tuple(joints), plan
        self.k_max, self.t_a_s = k_max, t_a_s

    def compile(self, e: Expr) -> Fn:
        """``e`` as a function of the coordinator's ``Context``."""
        env: dict[str, Any] = dict(_RUNTIME)
        body = self._code(e, env)
        env["_signals"] = frozenset(_signals_read(e, self.joints))
        source = (
            "def compiled(c):\n"
            "    try:\n"
            f"        return {body}\n"
            "    except KeyError as exc:\n"
            "        raise _unbound(exc, _signals) from None\n"
            "    except TypeError:\n"
            "        if c.places is None:\n"
            "            raise UnboundValue('a place is not readable here') from None\n"
            "        raise\n"
        )
        exec(compile(source, f"<compiled {type(e).__name__}>", "exec"), env)
        fn: Fn = env["compiled"]
        return fn

    # -- source of one node ----------------------------------------------------------------------
    def _code(self, e: Expr, env: dict[str, Any]) -> str:
        if _constant(e):  # parameters, k_max and samples(t) are fixed for the run: folded once
            value = e.evaluate(Context(0, None, self.joints, {}, self.k_max, self.t_a_s, self.params, {}, {}))
            return self._bind(env, value)
        method = getattr(self, f"_{type(e).__name__}", None)
        if method is None:  # pragma: no cover - every node type has a method; a new one must get one
            raise ModelError(f"no compiled form for {type(e).__name__}")
        code: str = method(e, env)
        return code

    @staticmethod
    def _bind(env: dict[str, Any], value: object) -> str:
        """A name for ``value`` in the function's globals."""
        name = f"_v{len(env)}"
        env[name] = value
        return name

    def _Const(self, e: Const, env: dict[str, Any]) -> str:  # pragma: no cover - folded as a constant
        return self._bind(env, e.value)

    def _SignalRef(self, e: SignalRef, env: dict[str, Any]) -> str:
        return f"c.signals[{e.name!r}]"

    def _PlaceRef(self, e: PlaceRef, env: dict[str, Any]) -> str:
        return f"c.places[{e.name!r}]"

    def _Not(self, e: Not, env: dict[str, Any]) -> str:
        return f"(not {self._code(e.operand, env)})"

    def _Neg(self, e: Neg, env: dict[str, Any]) -> str:
        return f"(-{self._code(e.operand, env)})"

    def _BoolOp(self, e: BoolOp, env: dict[str, Any]) -> str:
        return "(" + f" {e.op} ".join(f"bool({self._code(o, env)})" for o in e.operands) + ")"

    def _Compare(self, e: Compare | Arith, env: dict[str, Any]) -> str:
        return f"({self._code(e.left, env)} {e.op} {self._code(e.right, env)})"

    _Arith = _Compare  # the same infix form: left op right

    def _Cond(self, e: Cond, env: dict[str, Any]) -> str:
        return f"({self._code(e.then, env)} if {self._code(e.cond, env)} else {self._code(e.other, env)})"

    def _Aggregate(self, e: Aggregate, env: dict[str, Any]) -> str:
        """``all(C)`` reads the same members in every guard that mentions it: the value is kept for the
        bindings it was computed on (the coordinator makes new bindings for every sample and step, and
        only adds computed signals to a sample's, which changes their number)."""
        operands = tuple(self.compile(o) for o in e.operands)
        func = e.func
        memo: list[object] = [None, None, -1, None]  # signals, places, len(signals), value

        def aggregate(c: Context) -> Value:
            s, p = c.signals, c.places
            if memo[0] is s and memo[1] is p and memo[2] == len(s):
                return memo[3]  # type: ignore[return-value]
            values = [bool(f(c)) for f in operands]
            v: Value = all(values) if func == "all" else any(values) if func == "any" else sum(values)
            memo[:] = [s, p, len(s), v]
            return v

        return f"{self._bind(env, aggregate)}(c)"

    def _ParamRef(self, e: ParamRef, env: dict[str, Any]) -> str:  # pragma: no cover - folded
        return self._bind(env, self.params[e.name])

    def _Now(self, e: Now, env: dict[str, Any]) -> str:
        return "c.k"

    def _Var(self, e: Var, env: dict[str, Any]) -> str:
        return f"c.vars[{e.name!r}]"

    def _KMax(self, e: KMax, env: dict[str, Any]) -> str:  # pragma: no cover - folded
        return self._bind(env, self.k_max)

    def _marker(self, e: MarkerRef | Defined) -> str:
        if e.scope == "joint":
            return f"c.joint_markers[{e.name!r}][c.joint]"
        return f"c.global_markers[{e.name!r}]"

    def _MarkerRef(self, e: MarkerRef, env: dict[str, Any]) -> str:
        v = self._bind(env, None)  # a fresh name for the walrus
        return f"({v} if ({v} := {self._marker(e)}) is not None else _undefined({e.name!r}))"

    def _Defined(self, e: Defined, env: dict[str, Any]) -> str:
        return f"({self._marker(e)} is not None)"

    def _Traj(self, e: Traj, env: dict[str, Any]) -> str:
        rows = self._bind(env, self.plan[e.name])
        return (
            f"_trajectory({rows}, {e.name!r}, {str(e.index)!r}, {self._code(e.index, env)}, c.joint, "
            f"{self.k_max})"
        )

    def _JointSignal(self, e: JointSignal, env: dict[str, Any]) -> str:
        names = self._bind(env, tuple(e.instance(self.joints, j) for j in self.joints))
        return f"c.signals[{names}[c.joint]]"

    def _JointPlace(self, e: JointPlace, env: dict[str, Any]) -> str:
        names = self._bind(env, tuple(e.instance(self.joints, j) for j in self.joints))
        return f"(c.places[{names}[c.joint]] > 0)"

    def _Measured(self, e: Measured, env: dict[str, Any]) -> str:
        name = e.name

        def measured(c: Context) -> float:
            try:
                return float(c.measured[name][c.joint_index()])
            except KeyError:
                raise RuleEvaluationError(
                    f"measurement '{name}' was not supplied to the coordinator"
                ) from None

        return f"{self._bind(env, measured)}(c)"

    def _JointAggregate(self, e: JointAggregate, env: dict[str, Any]) -> str:
        operand = self._bind(env, self.compile(e.operand))
        return f"_over_joints(c, {operand}, {len(self.joints)}, {e.func!r})"

    def _Call(self, e: Call, env: dict[str, Any]) -> str:
        args = [self._code(a, env) for a in e.args]
        if e.func == "clamp" and len(args) == 1:
            return f"min(max({args[0]}, 1), {self.k_max})"
        if e.func == "clamp":
            return f"min(max({args[0]}, {args[1]}), {args[2]})"
        if e.func in ("min", "max"):
            return f"{e.func}({', '.join(args)})"
        if e.func == "abs":
            return f"abs({args[0]})"
        if e.func == "samples":  # seconds to whole samples of t_a
            return f"_ceil({args[0]} / {self.t_a_s!r} - 1e-9)"
        raise ModelError(f"unknown function '{e.func}'")  # pragma: no cover - the resolver checks


_FOLDABLE = (Const, ParamRef, KMax, Not, Neg, BoolOp, Compare, Arith, Cond, Call)


def _constant(e: Expr) -> bool:
    """Whether ``e`` reads nothing that changes during a run (constants, parameters, k_max)."""
    return isinstance(e, _FOLDABLE) and all(_constant(c) for c in e.children())


def _signals_read(e: Expr, joints: Sequence[str]) -> set[str]:
    """The instance names of the signals ``e`` reads (a joint's signal for every joint)."""
    out = set(e.signals())
    for node in walk(e):
        if isinstance(node, JointSignal):
            out.update(node.instance(joints, j) for j in joints)
    return out
