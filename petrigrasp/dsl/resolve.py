"""Syntax nodes -> model: names, templates over the joint index set, types and semantic checks.

Semantic errors (``DSLSemanticError``) carry the span of the offending text. Decisions (README, "DSL"):

- A template ``place approach[j in J]`` declares one place per member of ``J``, named ``approach[thumb]``.
- An index inside brackets is a bound variable or a literal member of the index set; anything else is
  "out of range" for the template.
- Places, transitions and signals share one namespace, so a name means one thing everywhere.
- ``property NAME: FORMULA`` is a required temporal property (``model.formula``); ``property
  NAME[j in J]`` declares one per joint, named ``NAME[thumb]``. Its predicates read places and the
  signals a sampled state remembers; ``fireable(t)`` names transitions (a family: any member).
- In predicates (``env``, ``final``) a place stands for its token count; in a boolean position it means
  "holds at least one token". Guards read signals only: a guard that names a place is an error (test a
  place with a read arc instead).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from petrigrasp.dsl import syntax as S
from petrigrasp.errors import DSLSemanticError, Span, did_you_mean
from petrigrasp.limits import MAX_JOINTS
from petrigrasp.model import (
    Aggregate,
    Arith,
    BoolOp,
    Compare,
    Const,
    Expr,
    Neg,
    Net,
    Not,
    Place,
    PlaceRef,
    Signal,
    SignalRef,
    SignalRule,
    Transition,
)
from petrigrasp.model.formula import (
    DeadlockAtom,
    Finally,
    Fireable,
    Globally,
    Implies,
    Next,
    PathQuantifier,
    Query,
    Until,
)

Joints = int | Sequence[str] | None


@dataclass(frozen=True)
class _Family:
    """A declared name: plain (one member) or a template over the index set."""

    kind: str  # "place", "signal", "transition"
    indexed: bool
    span: Span
    signal_kind: str = "bool"


def _joint_names(joints: Joints, block: S.NetBlock) -> tuple[str, ...]:
    if joints is None:
        if block.members is None:
            if block.index_set is None:
                return ()
            raise DSLSemanticError(
                f"net '{block.name}' is a template over '{block.index_set}' without default members; "
                f"give them as 'over {block.index_set} = (a, b)' or with --joints",
                block.span,
            )
        members = block.members
    elif isinstance(joints, int):
        if not 1 <= joints <= MAX_JOINTS:
            raise DSLSemanticError(f"--joints must be from 1 to {MAX_JOINTS}, got {joints}", block.span)
        members = tuple(f"j{i}" for i in range(1, joints + 1))
    else:
        members = tuple(joints)
    if len(members) > MAX_JOINTS:
        raise DSLSemanticError(
            f"{len(members)} joints: a template takes at most {MAX_JOINTS} (a five-finger hand has about 20)",
            block.span,
        )
    if len(set(members)) != len(members):
        dup = next(m for m in members if members.count(m) > 1)
        raise DSLSemanticError(f"joint '{dup}' is listed twice in '{block.index_set}'", block.span)
    if block.index_set is None and joints is not None:
        raise DSLSemanticError(
            f"net '{block.name}' is not a template ('over ...'); it takes no joints", block.span
        )
    return members


class _Resolver:
    def __init__(self, block: S.NetBlock, joints: Joints, source: str | None) -> None:
        self.block = block
        self.source = source
        self.set_name = block.index_set
        self.members = _joint_names(joints, block)
        self.families: dict[str, _Family] = {}
        self.places: list[Place] = []
        self.signals: list[Signal] = []
        self.transitions: list[Transition] = []
        self.rules: list[SignalRule] = []
        self.final: Expr | None = None
        self.properties: list[Query] = []
        self.place_index: dict[str, int] = {}

    def error(self, message: str, span: Span, hint: str | None = None) -> DSLSemanticError:
        return DSLSemanticError(message, span, source=self.source, hint=hint)

    # -- index sets and names ------------------------------------------------------------------
    def _check_set(self, set_name: str, span: Span) -> None:
        if self.set_name is None:
            raise self.error(
                f"unknown index set '{set_name}': net '{self.block.name}' declares none "
                f"(write 'net {self.block.name} over {set_name} = (...)')",
                span,
            )
        if set_name != self.set_name:
            raise self.error(f"unknown index set '{set_name}'", span, f"did you mean '{self.set_name}'?")

    def _instances(self, binder: S.Binder | None) -> list[dict[str, str]]:
        if binder is None:
            return [{}]
        self._check_set(binder.set_name, binder.span)
        return [{binder.var: m} for m in self.members]

    def _declare(self, name: str, fam: _Family) -> None:
        if name in self.families:
            prev = self.families[name]
            raise self.error(
                f"'{name}' is already declared as a {prev.kind} at line {prev.span.line}", fam.span
            )
        if self.set_name is not None and name == self.set_name:
            raise self.error(f"'{name}' is the name of the index set", fam.span)
        self.families[name] = fam

    @staticmethod
    def _instance_name(name: str, member: str | None) -> str:
        return name if member is None else f"{name}[{member}]"

    def _member(self, index: str, env: dict[str, str], span: Span) -> str:
        if index in env:
            return env[index]
        if index in self.members:
            return index
        if self.set_name is None:
            raise self.error(f"index '{index}' used, but net '{self.block.name}' is not a template", span)
        hint = did_you_mean(index, [*env, *self.members])
        raise self.error(
            f"template index '{index}' is out of range: not a bound variable nor a member of "
            f"{self.set_name} = ({', '.join(self.members)})",
            span,
            hint,
        )

    def _lookup(self, ref: S.NodeRef, env: dict[str, str], want: tuple[str, ...]) -> tuple[_Family, str]:
        fam = self.families.get(ref.name)
        if fam is None:
            candidates = [n for n, f in self.families.items() if f.kind in want]
            raise self.error(
                f"unknown {' or '.join(want)} '{ref.name}'", ref.span, did_you_mean(ref.name, candidates)
            )
        if fam.kind not in want:
            hint = (
                f"a guard reads signals; test a place with a read arc ('{ref.name}?1') instead"
                if fam.kind == "place" and want == ("signal",)
                else None
            )
            raise self.error(f"'{ref.name}' is a {fam.kind}, expected a {' or '.join(want)}", ref.span, hint)
        if fam.indexed and ref.index is None:
            raise self.error(
                f"'{ref.name}' is declared over {self.set_name}; write {ref.name}[...] or all({ref.name})",
                ref.span,
            )
        if not fam.indexed and ref.index is not None:
            raise self.error(f"'{ref.name}' is not indexed; write it without [{ref.index}]", ref.span)
        member = None if ref.index is None else self._member(ref.index, env, ref.span)
        return fam, self._instance_name(ref.name, member)

    # -- declarations --------------------------------------------------------------------------
    def declare_place(self, d: S.PlaceDecl) -> None:
        self._declare(d.name, _Family("place", d.binder is not None, d.span))
        if d.initial < 0:
            raise self.error(
                f"place '{d.name}': initial marking must not be negative, got {d.initial}", d.span
            )
        if d.capacity is not None:
            if d.capacity < 1:
                raise self.error(f"place '{d.name}': capacity must be positive, got {d.capacity}", d.span)
            if d.initial > d.capacity:
                raise self.error(
                    f"place '{d.name}': initial marking {d.initial} exceeds its capacity {d.capacity}", d.span
                )
        for env in self._instances(d.binder):
            member = env.get(d.binder.var) if d.binder else None
            self.places.append(Place(self._instance_name(d.name, member), d.initial, d.capacity, d.span))

    def declare_signal(self, d: S.SignalDecl) -> None:
        self._declare(d.name, _Family("signal", d.binder is not None, d.span, d.kind))
        initial: bool | int | float
        if d.kind == "bool":
            if d.initial is not None and not isinstance(d.initial, bool):
                raise self.error(
                    f"signal '{d.name}' is bool; its initial value must be true or false", d.span
                )
            initial = bool(d.initial) if d.initial is not None else False
        else:
            if isinstance(d.initial, bool):
                raise self.error(f"signal '{d.name}' is {d.kind}; its initial value must be a number", d.span)
            initial = d.initial if d.initial is not None else (d.domain[0] if d.domain else 0)
            if d.domain is not None and not d.domain[0] <= initial <= d.domain[1]:
                raise self.error(
                    f"signal '{d.name}': initial value {initial} outside {d.domain[0]}..{d.domain[1]}", d.span
                )
        for env in self._instances(d.binder):
            member = env.get(d.binder.var) if d.binder else None
            self.signals.append(
                Signal(
                    self._instance_name(d.name, member),
                    d.kind,
                    d.domain,
                    initial,
                    d.name if d.binder else None,
                    d.span,
                )
            )

    def declare_transition(self, d: S.TransDecl) -> None:
        self._declare(d.name, _Family("transition", d.binder is not None, d.span))

    def build_transition(self, d: S.TransDecl) -> None:
        for env in self._instances(d.binder):
            member = env.get(d.binder.var) if d.binder else None
            name = self._instance_name(d.name, member)
            inputs: list[tuple[int, int]] = []
            outputs: list[tuple[int, int]] = []
            reads: list[tuple[int, int]] = []
            inhibitors: list[tuple[int, int]] = []
            resets: set[int] = set()
            for arc in d.inputs:
                for p, w in self._arc_instances(arc, env):
                    if arc.kind == "normal":
                        inputs.append((p, w))
                    elif arc.kind == "read":
                        reads.append((p, w))
                    elif arc.kind == "inhibit":
                        inhibitors.append((p, w))
                    else:
                        resets.add(p)
            for arc in d.outputs:
                if arc.kind != "normal":
                    raise self.error(
                        f"a {arc.kind} arc goes from a place into a transition; put it left of '->'", arc.span
                    )
                outputs.extend(self._arc_instances(arc, env))
            guard = self.expr(d.guard, env, "guard") if d.guard is not None else None
            self.transitions.append(
                Transition(
                    name=name,
                    inputs=_merge(inputs),
                    outputs=_merge(outputs),
                    reads=_merge(reads),
                    inhibitors=_merge(inhibitors),
                    resets=tuple(sorted(resets)),
                    guard=guard,
                    priority=d.priority,
                    span=d.span,
                )
            )

    def _arc_instances(self, arc: S.ArcDecl, env: dict[str, str]) -> list[tuple[int, int]]:
        if arc.weight <= 0:
            raise self.error(f"arc weight must be positive, got {arc.weight}", arc.span)
        envs = [env]
        if arc.forall is not None:
            var, set_name = arc.forall
            self._check_set(set_name, arc.span)
            if var in env:
                raise self.error(f"index variable '{var}' is already bound by the transition", arc.span)
            envs = [{**env, var: m} for m in self.members]
        out = []
        for e in envs:
            _, pname = self._lookup(arc.node, e, ("place",))
            out.append((self.place_index[pname], arc.weight))
        return out

    def build_env(self, d: S.EnvDecl) -> None:
        fam = self.families.get(d.signal)
        if fam is None or fam.kind != "signal":
            hint = did_you_mean(d.signal, [n for n, f in self.families.items() if f.kind == "signal"])
            raise self.error(f"env names '{d.signal}', which is not a declared signal", d.span, hint)
        if fam.signal_kind != "bool":
            raise self.error(f"env rules constrain bool signals; '{d.signal}' is {fam.signal_kind}", d.span)
        if fam.indexed != (d.binder is not None):
            raise self.error(
                f"signal '{d.signal}' is {'' if fam.indexed else 'not '}indexed; write "
                "env " + (f"{d.signal}[j in {self.set_name}]" if fam.indexed else d.signal),
                d.span,
            )
        for env in self._instances(d.binder):
            member = env.get(d.binder.var) if d.binder else None
            name = self._instance_name(d.signal, member)
            if any(r.signal == name for r in self.rules):
                raise self.error(f"signal '{name}' already has env rules", d.span)
            rise = self.expr(d.rise, env, "predicate") if d.rise is not None else None
            fall = self.expr(d.fall, env, "predicate") if d.fall is not None else None
            self.rules.append(SignalRule(name, rise, fall, d.span))

    def build_final(self, d: S.FinalDecl) -> None:
        if self.final is not None:
            raise self.error("a net declares its final markings once", d.span)
        self.final = self.expr(d.predicate, {}, "final")

    # -- properties ----------------------------------------------------------------------------
    def build_property(self, d: S.PropertyDecl) -> None:
        for env in self._instances(d.binder):
            member = env.get(d.binder.var) if d.binder else None
            name = self._instance_name(d.name, member)
            prev = next((q for q in self.properties if q.name == name), None)
            if prev is not None:
                line = prev.span.line if prev.span is not None else "?"
                raise self.error(f"property '{name}' is declared twice (first at line {line})", d.span)
            self.properties.append(Query(name, self._formula(d.formula, env), d.span))

    def _formula(self, x: S.SyntaxExpr, env: dict[str, str]) -> Expr:
        """A property's formula: temporal operators and boolean structure here, predicates by ``_expr``."""
        if isinstance(x, S.XTemporal):
            path = {"G": Globally, "F": Finally, "X": Next}[x.op[1]]
            return PathQuantifier(x.op[0], path(self._formula(x.operand, env)))
        if isinstance(x, S.XUntil):
            left, right = self._formula(x.left, env), self._formula(x.right, env)
            return PathQuantifier(x.quantifier, Until(left, right))
        if isinstance(x, S.XDeadlock):
            return DeadlockAtom()
        if isinstance(x, S.XCall) and x.func == "fireable":
            return Fireable(tuple(t for a in x.args for t in self._transitions(a, env)))
        if isinstance(x, S.XUnary) and x.op == "not":
            return Not(self._formula(x.operand, env))
        if isinstance(x, S.XBinary) and x.op == "->":
            return Implies(self._formula(x.left, env), self._formula(x.right, env))
        if isinstance(x, S.XBoolOp):
            return _bool_op(x.op, [self._formula(o, env) for o in x.operands])
        if _temporal_inside(x):
            raise self.error("a temporal formula is a condition: it cannot be compared or counted", x.span)
        e, t = self._expr(x, env, ("place", "signal"))
        self._want_bool(t, x, "property")
        for name in e.signals():
            if name not in self._remembered:
                raise self.error(
                    f"signal '{name}' is not part of the analysed state: the environment "
                    "chooses it afresh in every sample",
                    x.span,
                    "a property may read a signal with 'env' rules, or one they read",
                )
        return e

    def _transitions(self, a: S.SyntaxExpr, env: dict[str, str]) -> list[str]:
        """The transitions a ``fireable`` argument names: one, or every member of a family."""
        if not isinstance(a, S.XRef):
            raise self.error("fireable(...) takes transition names", a.span)
        fam = self.families.get(a.ref.name)
        if fam is not None and fam.kind == "transition" and fam.indexed and a.ref.index is None:
            return [self._instance_name(a.ref.name, m) for m in self.members]
        return [self._lookup(a.ref, env, ("transition",))[1]]

    @property
    def _remembered(self) -> set[str]:
        """The signals a sampled state keeps (``analysis.sampled``): those with rules, and those the rules'
        predicates read."""
        out = {r.signal for r in self.rules}
        for r in self.rules:
            for e in (r.rise, r.fall):
                if e is not None:
                    out |= e.signals()
        return out

    # -- expressions ---------------------------------------------------------------------------
    def expr(self, x: S.SyntaxExpr, env: dict[str, str], context: str) -> Expr:
        """``context``: guard (signals only), predicate (places and signals), final (places only)."""
        want = {"guard": ("signal",), "predicate": ("place", "signal"), "final": ("place",)}[context]
        e, t = self._expr(x, env, want)
        self._want_bool(t, x, "when" if context == "guard" else context)
        return e

    def _expr(self, x: S.SyntaxExpr, env: dict[str, str], want: tuple[str, ...]) -> tuple[Expr, str]:
        if isinstance(x, S.XNumber) and x.unit is not None:
            raise self.error(f"units ('{x.unit}') belong in rules blocks; a net reads plain numbers", x.span)
        if isinstance(x, S.XIndex):
            raise self.error(f"'{x.name}[...]': in a net an index is a joint or a bound variable", x.span)
        if isinstance(x, S.XCall | S.XCond):
            what = f"'{x.func}(...)'" if isinstance(x, S.XCall) else "'if ... then ... else'"
            raise self.error(f"{what} belongs in rules blocks, not in a net", x.span)
        if isinstance(x, S.XAggregateExpr):
            raise self.error(f"{x.func}(...) in a net takes a family name, e.g. {x.func}(C)", x.span)
        if isinstance(x, S.XNumber):
            return Const(x.value), "num"
        if isinstance(x, S.XBool):
            return Const(x.value), "bool"
        if isinstance(x, S.XSize):
            self._check_set(x.set_name, x.span)
            return Const(len(self.members)), "num"
        if isinstance(x, S.XRef):
            fam, name = self._lookup(x.ref, env, want)
            if fam.kind == "signal":
                return SignalRef(name), "bool" if fam.signal_kind == "bool" else "num"
            return PlaceRef(name), "count"
        if isinstance(x, S.XAggregate):
            family = self.families.get(x.family)
            if family is None or family.kind not in want:
                hint = did_you_mean(x.family, [n for n, f in self.families.items() if f.kind in want])
                raise self.error(
                    f"{x.func}({x.family}): '{x.family}' is not a {' or '.join(want)} family", x.span, hint
                )
            if not family.indexed:
                raise self.error(
                    f"{x.func}({x.family}): '{x.family}' is not declared over an index set", x.span
                )
            if family.kind == "signal" and family.signal_kind != "bool":
                raise self.error(
                    f"{x.func}({x.family}) needs bool signals; '{x.family}' is {family.signal_kind}", x.span
                )
            ctor: type[SignalRef] | type[PlaceRef] = SignalRef if family.kind == "signal" else PlaceRef
            operands = tuple(ctor(self._instance_name(x.family, m)) for m in self.members)
            return Aggregate(x.func, x.family, operands), "num" if x.func == "count" else "bool"
        if isinstance(x, S.XUnary):
            inner, t = self._expr(x.operand, env, want)
            if x.op == "not":
                self._want_bool(t, x.operand, "not")
                return Not(inner), "bool"
            if t == "bool":
                raise self.error("'-' needs a number", x.span)
            return Neg(inner), "num"
        if isinstance(x, S.XBoolOp):
            parts = []
            for o in x.operands:
                e, t = self._expr(o, env, want)
                self._want_bool(t, o, x.op)
                parts.append(e)
            return _bool_op(x.op, parts), "bool"
        assert isinstance(x, S.XBinary)
        left, lt = self._expr(x.left, env, want)
        right, rt = self._expr(x.right, env, want)
        if x.op in ("+", "-", "*"):
            for t, side in ((lt, x.left), (rt, x.right)):
                if t == "bool":
                    raise self.error(f"'{x.op}' needs numbers; this is a condition", _span(side))
            return Arith(x.op, left, right), "num"
        if x.op not in ("==", "!=") and "bool" in (lt, rt):
            raise self.error(f"'{x.op}' compares numbers; a condition is not a number", x.span)
        return Compare(x.op, left, right), "bool"

    def _want_bool(self, t: str, x: S.SyntaxExpr, op: str) -> None:
        if t == "num":
            raise self.error(f"'{op}' needs a condition; compare this number (for example '> 0')", _span(x))

    # -- the net ---------------------------------------------------------------------------------
    def net(self) -> Net:
        stmts = self.block.statements
        for d in stmts:  # declarations first, so statements may refer forwards
            if isinstance(d, S.PlaceDecl):
                self.declare_place(d)
            elif isinstance(d, S.SignalDecl):
                self.declare_signal(d)
            elif isinstance(d, S.TransDecl):
                self.declare_transition(d)
        self.place_index = {p.name: i for i, p in enumerate(self.places)}  # every place is declared now
        for d in stmts:
            if isinstance(d, S.TransDecl):
                self.build_transition(d)
            elif isinstance(d, S.EnvDecl):
                self.build_env(d)
            elif isinstance(d, S.FinalDecl):
                self.build_final(d)
        for d in stmts:  # properties last: they may read every signal rule
            if isinstance(d, S.PropertyDecl):
                self.build_property(d)
        if not self.places:
            raise self.error(f"net '{self.block.name}' declares no places", self.block.span)
        return Net(
            self.block.name,
            tuple(self.places),
            tuple(self.transitions),
            tuple(self.signals),
            tuple(self.rules),
            self.members,
            self.final,
            self.source,
            tuple(self.properties),
        )


def _temporal_inside(x: object) -> bool:
    if isinstance(x, S.XTemporal | S.XUntil | S.XDeadlock):
        return True
    if isinstance(x, S.XCall):
        return x.func == "fireable"
    if isinstance(x, S.XBinary):
        return x.op == "->" or _temporal_inside(x.left) or _temporal_inside(x.right)
    if isinstance(x, S.XBoolOp):
        return any(_temporal_inside(o) for o in x.operands)
    if isinstance(x, S.XUnary):
        return _temporal_inside(x.operand)
    return False


def _bool_op(op: str, parts: list[Expr]) -> Expr:
    """One ``BoolOp`` for a chain, a nested chain of the same operator flattened into it."""
    ops: list[Expr] = []
    for part in parts:
        ops.extend(part.operands if isinstance(part, BoolOp) and part.op == op else [part])
    return BoolOp(op, tuple(ops))


def _merge(arcs: list[tuple[int, int]]) -> tuple[tuple[int, int], ...]:
    total: dict[int, int] = {}
    for p, w in arcs:  # duplicate arcs between one pair add up
        total[p] = total.get(p, 0) + w
    return tuple(sorted(total.items()))


def _span(x: S.SyntaxExpr) -> Span:
    return x.span


def resolve(block: S.NetBlock, joints: Joints = None, source: str | None = None) -> Net:
    return _Resolver(block, joints, source).net()
