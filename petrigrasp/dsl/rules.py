"""Rules blocks (syntax) -> ``model.rules.Rules``: names, units, scopes and the static checks of Table I.

Checks, each a ``DSLSemanticError`` with the span of the offending text and "did you mean" where a name
is close to a known one:

- the rules name a net of the same file, and give exactly one rule (``phi`` and ``M``) for every phase
  place family of it (every place family declared over the joint set);
- unknown names; duplicate parameters, markers, signals and phases; names that shadow the net's or the
  built-in ones (``k``, ``k_max``, ``phi_r``, ``M_r``, ``M_z``);
- units: ``Nm``, ``rad`` (``deg`` converted), ``s``, ``samples``; ``+ - < ...`` need equal units, a bare
  number takes its partner's unit, ``*`` scales by a plain number, an index counts samples, ``phi`` is
  rad and ``M`` is Nm (``M = phi_r[k]`` is an error);
- sign constraints (``require M_hold > 0 Nm``), and built in the paper's: M_hold > 0 (eq. 7),
  M_release < 0 (eqs. 9, 12) for parameters of those names;
- markers may read markers, but not in a cycle (a marker used before it can be defined);
- computed signals (``signal release = ...``) name a signal the net declares, per joint iff the net's is.
"""

from __future__ import annotations

from dataclasses import dataclass

from petrigrasp.dsl import syntax as S
from petrigrasp.errors import DSLSemanticError, Span, did_you_mean
from petrigrasp.model import rules as R
from petrigrasp.model.expr import (
    ARITH,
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
    Value,
)

_BUILTINS = {
    "k": "the current sample",
    "k_max": "the plan length",
    "phi_r": "a trajectory of the plan",
    "M_r": "a trajectory of the plan",
    "M_z": "a measurement",
    "phi": "a phase rule's output",
    "M": "a phase rule's output",
}
_UNIT_OF = {"phi_r": "rad", "M_r": "Nm", "M_z": "Nm"}
_DESCRIBE = {
    "Nm": "Nm (a torque)",
    "rad": "rad (an angle)",
    "s": "s (a time)",
    "samples": "samples",
    "1": "a plain number",
    "lit": "a plain number",
    "bool": "a condition",
}
_BUILTIN_SIGNS = {"M_hold": (">", "eq. 7"), "M_release": ("<", "eqs. 9, 12")}


@dataclass(frozen=True)
class _Typed:
    """The static type of an expression: ``unit`` ("bool", a unit, "1" or "lit" for a bare number),
    whether it reads one joint outside an aggregate, and what it reads (signal, place, now, measured)."""

    unit: str
    joint: bool = False
    reads: frozenset[str] = frozenset()


def _merge(*ts: _Typed) -> tuple[bool, frozenset[str]]:
    return any(t.joint for t in ts), frozenset().union(*(t.reads for t in ts))


@dataclass
class _Scope:
    where: str  # "param" | "require" | "marker" | "signal" | "phase"
    bound: str | None = None
    joint_ok: bool = True  # per-joint reads allowed outside aggregates
    owner: str = ""  # for messages: "signal 'release'"


class _RulesResolver:
    def __init__(self, block: S.RulesBlock, net: S.NetBlock, source: str | None) -> None:
        self.block = block
        self.netblock = net
        self.source = source
        self.place_families: dict[str, bool] = {}  # name -> indexed
        self.signal_families: dict[str, tuple[bool, str]] = {}  # name -> (indexed, kind)
        for d in net.statements:
            if isinstance(d, S.PlaceDecl):
                self.place_families[d.name] = d.binder is not None
            elif isinstance(d, S.SignalDecl):
                self.signal_families[d.name] = (d.binder is not None, d.kind)
        self.params: dict[str, R.Param] = {}
        self.param_spans: dict[str, Span] = {}
        self.marker_decls: dict[str, S.MarkerDecl] = {}
        self.markers: dict[str, R.Marker] = {}
        self.signal_decls: dict[str, S.RSignalDecl] = {}
        self.computed: list[str] = []  # computed signals resolved so far, in order
        self.names: dict[str, tuple[str, Span]] = {}

    def error(self, message: str, span: Span, hint: str | None = None) -> DSLSemanticError:
        return DSLSemanticError(message, span, source=self.source, hint=hint)

    # -- declarations ----------------------------------------------------------------------------
    def _declare(self, name: str, kind: str, span: Span) -> None:
        if name in self.names:
            prev_kind, prev = self.names[name]
            raise self.error(f"'{name}' is already declared as a {prev_kind} at line {prev.line}", span)
        if name in _BUILTINS:
            raise self.error(f"'{name}' is built in ({_BUILTINS[name]}); choose another name", span)
        if name in R.FUNCTIONS:
            raise self.error(f"'{name}' is a built-in function; choose another name", span)
        if name in self.place_families or name in self.signal_families:
            what = "place" if name in self.place_families else "signal"
            raise self.error(f"'{name}' is a {what} of net '{self.netblock.name}'; choose another name", span)
        self.names[name] = (kind, span)

    def resolve(self) -> R.Rules:
        b = self.block
        if b.net != self.netblock.name:  # pragma: no cover - the caller pairs them
            raise self.error(f"rules '{b.name}' are for net '{b.net}'", b.net_span)
        phase_decls: list[S.PhaseDecl] = []
        requires: list[S.RequireDecl] = []
        param_decls: list[S.ParamDecl] = []
        for d in b.statements:
            if isinstance(d, S.ParamDecl):
                self._declare(d.name, "parameter", d.span)
                param_decls.append(d)
            elif isinstance(d, S.MarkerDecl):
                self._declare(d.name, "marker", d.span)
                self.marker_decls[d.name] = d
            elif isinstance(d, S.RSignalDecl):
                self._declare_signal(d)
            elif isinstance(d, S.PhaseDecl):
                phase_decls.append(d)
            else:
                requires.append(d)
        for d in param_decls:
            self._param(d)
        self._markers()
        signals = [self._signal(self.signal_decls[n]) for n in self.signal_decls]
        phases = self._phases(phase_decls)
        requirements = self._requirements(requires)
        return R.Rules(
            b.name,
            b.net,
            tuple(self.params.values()),
            tuple(requirements),
            tuple(self.markers.values()),
            tuple(signals),
            tuple(phases),
            b.span,
            self.source,
        )

    def _declare_signal(self, d: S.RSignalDecl) -> None:
        if d.name not in self.signal_families:
            known = list(self.signal_families)
            raise self.error(
                f"signal '{d.name}' is not declared in net '{self.netblock.name}'",
                d.span,
                did_you_mean(d.name, known) or f"declare it in the net: 'signal {d.name}: bool'",
            )
        if d.name in self.signal_decls:
            prev = self.signal_decls[d.name]
            raise self.error(f"signal '{d.name}' is already computed at line {prev.span.line}", d.span)
        self.signal_decls[d.name] = d

    def _param(self, d: S.ParamDecl) -> None:
        e, t = self.expr(d.value, _Scope("param", joint_ok=False, owner=f"parameter '{d.name}'"))
        if t.unit == "bool":
            raise self.error(f"parameter '{d.name}' must be a number with a unit, e.g. 0.02 Nm", d.value.span)
        unit = "1" if t.unit == "lit" else t.unit
        self.params[d.name] = R.Param(d.name, e, unit, d.span)
        self.param_spans[d.name] = d.span

    # -- markers -------------------------------------------------------------------------------------
    def _markers(self) -> None:
        deps = {n: _names_in(d.condition) & set(self.marker_decls) for n, d in self.marker_decls.items()}
        order: list[str] = []
        state: dict[str, int] = {}  # 1 visiting, 2 done

        def visit(n: str, path: list[str]) -> None:
            if state.get(n) == 2:
                return
            if state.get(n) == 1:
                cycle = [*path[path.index(n) :], n]
                d = self.marker_decls[cycle[0]]
                raise self.error(
                    f"marker '{cycle[0]}' depends on itself: {' -> '.join(cycle)}; no marker "
                    "of the cycle can be defined first",
                    d.span,
                )
            state[n] = 1
            for m in sorted(deps[n], key=lambda x: self.marker_decls[x].span.line):
                visit(m, [*path, n])
            state[n] = 2
            order.append(n)

        for n in self.marker_decls:
            visit(n, [])
        for n in order:
            d = self.marker_decls[n]
            e, t = self.expr(d.condition, _Scope("marker", bound=d.var, owner=f"marker '{n}'"))
            if t.unit != "bool":
                raise self.error(
                    f"marker '{n}': 'first {d.var} where' needs a condition; compare this number, e.g. '> 0'",
                    d.condition.span,
                )
            kind = "event" if t.reads & {"signal", "place", "now", "measured"} else "plan"
            scope = "joint" if t.joint else "global"
            depends = R.markers_read(e)
            self.markers[n] = R.Marker(n, d.var, e, kind, scope, depends, d.span)

    # -- computed signals --------------------------------------------------------------------------
    def _signal(self, d: S.RSignalDecl) -> R.ComputedSignal:
        indexed, kind = self.signal_families[d.name]
        scope = _Scope("signal", joint_ok=indexed, owner=f"signal '{d.name}'")
        e, t = self.expr(d.value, scope)
        if kind == "bool" and t.unit != "bool":
            raise self.error(
                f"signal '{d.name}' is bool in net '{self.netblock.name}'; give a condition", d.value.span
            )
        if kind != "bool" and t.unit == "bool":
            raise self.error(
                f"signal '{d.name}' is {kind} in net '{self.netblock.name}'; give a number", d.value.span
            )
        self.computed.append(d.name)
        return R.ComputedSignal(d.name, e, "joint" if indexed else "global", d.span)

    # -- phases ------------------------------------------------------------------------------------
    def _phases(self, decls: list[S.PhaseDecl]) -> list[R.PhaseRule]:
        families = [n for n, indexed in self.place_families.items() if indexed]
        seen: dict[str, S.PhaseDecl] = {}
        out: list[R.PhaseRule] = []
        for d in decls:
            if d.family not in self.place_families:
                raise self.error(
                    f"phase '{d.family}' is not a place of net '{self.netblock.name}'",
                    d.span,
                    did_you_mean(d.family, families),
                )
            if not self.place_families[d.family]:
                raise self.error(
                    f"'{d.family}' is a single place, not a phase of each joint (declare it "
                    f"over {self.netblock.index_set or 'the joint set'})",
                    d.span,
                )
            if d.family in seen:
                raise self.error(
                    f"phase '{d.family}' already has a rule at line {seen[d.family].span.line}", d.span
                )
            seen[d.family] = d
            targets: dict[str, Expr] = {}
            for a in d.assigns:
                if a.target not in ("phi", "M"):
                    raise self.error(
                        f"a phase rule sets 'phi' (phi_s, rad) and 'M' (M_s, Nm), not '{a.target}'",
                        a.span,
                        did_you_mean(a.target, ["phi", "M"]),
                    )
                if a.target in targets:
                    raise self.error(f"phase '{d.family}' sets '{a.target}' twice", a.span)
                e, t = self.expr(a.value, _Scope("phase", owner=f"phase '{d.family}'"))
                want = "rad" if a.target == "phi" else "Nm"
                if t.unit not in (want, "lit"):
                    what = "phi_s is an angle (rad)" if want == "rad" else "M_s is a torque (Nm)"
                    raise self.error(f"{what}; this expression is {_DESCRIBE[t.unit]}", a.value.span)
                targets[a.target] = e
            for target in ("phi", "M"):
                if target not in targets:
                    raise self.error(f"phase '{d.family}' does not set '{target}'", d.span)
            number = d.number if d.number is not None else families.index(d.family) + 1
            out.append(R.PhaseRule(d.family, number, targets["phi"], targets["M"], d.span))
        missing = [f for f in families if f not in seen]
        if missing:
            plural = "s" if len(missing) > 1 else ""
            raise self.error(
                f"rules '{self.block.name}' give no rule for phase{plural} "
                f"{', '.join(repr(m) for m in missing)} of net '{self.netblock.name}'",
                self.block.span,
                f"add 'phase {missing[0]}: phi = ...; M = ...'",
            )
        return out

    # -- sign constraints ------------------------------------------------------------------------------
    def _requirements(self, decls: list[S.RequireDecl]) -> list[R.Requirement]:
        out: list[R.Requirement] = []
        mentioned: set[str] = set()
        for d in decls:
            e, t = self.expr(d.predicate, _Scope("require", joint_ok=False, owner="a requirement"))
            if t.unit != "bool":
                raise self.error(
                    "'require' needs a condition on parameters, e.g. M_hold > 0 Nm", d.predicate.span
                )
            mentioned |= R.params_of(e)
            out.append(R.Requirement(e, _text(self.source, d.predicate.span), False, d.span))
        for name, (op, eq) in _BUILTIN_SIGNS.items():
            p = self.params.get(name)
            if p is None or name in mentioned:
                continue
            if p.unit not in ("Nm", "1"):
                raise self.error(
                    f"parameter '{name}' is a torque ({eq}); give it in Nm", p.span or self.block.span
                )
            pred = Compare(op, R.ParamRef(name), Const(0))
            out.append(R.Requirement(pred, f"{name} {op} 0 Nm ({eq})", True, p.span))
        values: dict[str, Value] = {}
        ctx = R.Context(0, None, (), {}, 0, 1.0, values, {}, {})
        for p in self.params.values():
            values[p.name] = p.value.evaluate(ctx)
        for r in out:
            if not r.predicate.evaluate(ctx):
                names = sorted(R.params_of(r.predicate))
                span = self.param_spans[names[0]] if names else (r.span or self.block.span)
                shown = ", ".join(f"{n} = {values[n]:g}" for n in names)
                where = (
                    "built in, per the paper"
                    if r.builtin
                    else f"required at line {r.span.line}"
                    if r.span
                    else "required"
                )
                raise self.error(f"sign constraint {r.text} does not hold: {shown}", span, where)
        return out

    # -- expressions ---------------------------------------------------------------------------------
    def expr(self, x: S.SyntaxExpr, sc: _Scope) -> tuple[Expr, _Typed]:
        e, t = self._expr(x, sc)
        return e, t

    def _per_joint(self, what: str, x: S.SyntaxExpr, sc: _Scope) -> None:
        if not sc.joint_ok:
            raise self.error(
                f"{what} is per joint; {sc.owner} is one value for all joints: aggregate over "
                "the joints with all(...) or any(...)",
                x.span,
            )

    def _constant_only(self, name: str, x: S.SyntaxExpr, sc: _Scope) -> None:
        if sc.where in ("param", "require"):
            raise self.error(
                f"'{name}' is not a constant; {sc.owner} may read numbers and parameters only", x.span
            )

    def _visible(self, sc: _Scope) -> list[str]:
        names = [
            *self.params,
            *self.marker_decls,
            *self.place_families,
            *self.signal_families,
            "k",
            "k_max",
            *_UNIT_OF,
        ]
        if sc.bound:
            names.append(sc.bound)
        return names

    def _name(self, name: str, x: S.SyntaxExpr, sc: _Scope) -> tuple[Expr, _Typed]:
        if sc.bound is not None and name == sc.bound:
            return R.Var(name), _Typed("samples")
        if name == "k":
            self._constant_only(name, x, sc)
            return R.Now(), _Typed("samples", reads=frozenset({"now"}))
        if name == "k_max":
            self._constant_only(name, x, sc)
            return R.KMax(), _Typed("samples")
        if name in self.params:
            return R.ParamRef(name), _Typed(self.params[name].unit)
        if name in self.names and self.names[name][0] == "parameter":
            raise self.error(f"parameter '{name}' is declared later; a parameter reads earlier ones", x.span)
        if name in self.marker_decls:
            self._constant_only(name, x, sc)
            m = self.markers.get(name)
            if m is None:  # pragma: no cover - markers resolve in dependency order
                raise self.error(f"marker '{name}' is used before it can be defined", x.span)
            if m.scope == "joint":
                self._per_joint(f"marker '{name}'", x, sc)
            return R.MarkerRef(name, m.scope), _Typed("samples", m.scope == "joint")
        if name in _UNIT_OF and name != "M_z":
            raise self.error(f"'{name}' is a trajectory; index it at a sample, e.g. {name}[k]", x.span)
        if name == "M_z":
            self._constant_only(name, x, sc)
            self._per_joint("'M_z'", x, sc)
            return R.Measured(name), _Typed("Nm", True, frozenset({"measured"}))
        if name in ("phi", "M"):
            raise self.error(f"'{name}' is what a phase rule sets; read the plan as {name}_r[...]", x.span)
        if name in self.signal_families:
            self._constant_only(name, x, sc)
            indexed, kind = self.signal_families[name]
            if name in self.signal_decls and sc.where == "signal" and name not in self.computed:
                raise self.error(
                    f"signal '{name}' is computed later (line "
                    f"{self.signal_decls[name].span.line}); a computed signal reads earlier "
                    "ones",
                    x.span,
                )
            if indexed:
                self._per_joint(f"signal '{name}'", x, sc)
            unit = "bool" if kind == "bool" else "1"
            e: Expr = R.JointSignal(name) if indexed else SignalRef(name)
            return e, _Typed(unit, indexed, frozenset({"signal"}))
        if name in self.place_families:
            self._constant_only(name, x, sc)
            indexed = self.place_families[name]
            if indexed:
                self._per_joint(f"phase '{name}'", x, sc)
            marked = R.JointPlace(name) if indexed else Compare(">", PlaceRef(name), Const(0))
            return marked, _Typed("bool", indexed, frozenset({"place"}))
        if name in R.FUNCTIONS:
            raise self.error(f"'{name}' is a function; call it: {name}(...)", x.span)
        raise self.error(f"unknown name '{name}'", x.span, did_you_mean(name, self._visible(sc)))

    def _index(self, name: str, index: S.SyntaxExpr, x: S.SyntaxExpr, sc: _Scope) -> tuple[Expr, _Typed]:
        if name in ("phi_r", "M_r"):
            self._constant_only(name, x, sc)
            self._per_joint(f"trajectory '{name}'", x, sc)
            ie, it = self._expr(index, sc)
            if it.unit not in ("samples", "lit"):
                raise self.error(f"an index counts samples; this is {_DESCRIBE[it.unit]}", index.span)
            _, reads = _merge(it)
            return R.Traj(name, ie), _Typed(_UNIT_OF[name], True, reads)
        if name in self.signal_families or name == "M_z":
            now = (
                isinstance(index, S.XRef)
                and index.ref.index is None
                and (index.ref.name == "k" or index.ref.name == sc.bound)
            )
            if not now:
                raise self.error(
                    f"'{name}' is known at the current sample only; write {name} or {name}[k]", x.span
                )
            e, t = self._name(name, x, sc)
            return e, t
        if name in self.place_families:
            raise self.error(f"a phase is read at the current sample: write {name}, or all({name})", x.span)
        if name in self.names or name in ("k", "k_max", "phi", "M"):
            raise self.error(f"'{name}' is not a trajectory; only phi_r and M_r take a sample index", x.span)
        raise self.error(f"unknown trajectory '{name}'", x.span, did_you_mean(name, ["phi_r", "M_r"]))

    def _expr(self, x: S.SyntaxExpr, sc: _Scope) -> tuple[Expr, _Typed]:
        if isinstance(x, S.XNumber):
            if x.unit is None:
                return Const(x.value), _Typed("lit")
            if x.unit in S.SCALED_UNITS:
                si, factor = S.SCALED_UNITS[x.unit]
                return Const(x.value * factor), _Typed(si)
            if x.unit == "samples" and isinstance(x.value, float) and not x.value.is_integer():
                raise self.error("a number of samples is whole", x.span)
            return Const(int(x.value) if x.unit == "samples" else x.value), _Typed(x.unit)
        if isinstance(x, S.XBool):
            return Const(x.value), _Typed("bool")
        if isinstance(x, S.XRef):
            if x.ref.index is None:
                return self._name(x.ref.name, x, sc)
            index = S.XRef(S.NodeRef(x.ref.index, None, x.span), x.span)
            return self._index(x.ref.name, index, x, sc)
        if isinstance(x, S.XIndex):
            return self._index(x.name, x.index, x, sc)
        if isinstance(x, S.XSize):
            raise self.error("size(...) is for nets; in rules use count(...) over a condition", x.span)
        if isinstance(x, S.XAggregate | S.XAggregateExpr):
            return self._aggregate(x, sc)
        if isinstance(x, S.XCall):
            return self._call(x, sc)
        if isinstance(x, S.XCond):
            ce, ct = self._expr(x.cond, sc)
            self._want_bool(ct, x.cond, "if")
            ae, at = self._expr(x.then, sc)
            be, bt = self._expr(x.other, sc)
            unit = self._join(at, bt, "if ... else", x)
            joint, reads = _merge(ct, at, bt)
            return Cond(ce, ae, be), _Typed(unit, joint, reads)
        if isinstance(x, S.XUnary):
            e, t = self._expr(x.operand, sc)
            if x.op == "not":
                self._want_bool(t, x.operand, "not")
                return Not(e), _Typed("bool", t.joint, t.reads)
            if t.unit == "bool":
                raise self.error("'-' needs a number", x.span)
            return Neg(e), t
        if isinstance(x, S.XBoolOp):
            resolved = [self._expr(o, sc) for o in x.operands]
            for (_, t), o in zip(resolved, x.operands, strict=True):
                self._want_bool(t, o, x.op)
            ops: list[Expr] = []
            for e, _ in resolved:  # a nested chain of the same operator is one node
                ops.extend(e.operands if isinstance(e, BoolOp) and e.op == x.op else [e])
            joint, reads = _merge(*(t for _, t in resolved))
            return BoolOp(x.op, tuple(ops)), _Typed("bool", joint, reads)
        assert isinstance(x, S.XBinary)
        le, lt = self._expr(x.left, sc)
        re_, rt = self._expr(x.right, sc)
        joint, reads = _merge(lt, rt)
        if x.op == "*":
            for t, side in ((lt, x.left), (rt, x.right)):
                if t.unit == "bool":
                    raise self.error("'*' needs numbers; this is a condition", side.span)
            if lt.unit in ("lit", "1"):
                unit = rt.unit if not (rt.unit == "lit" and lt.unit == "1") else "1"
            elif rt.unit in ("lit", "1"):
                unit = lt.unit
            else:
                raise self.error(
                    f"a product of {lt.unit} and {rt.unit} has no unit here; scale by a plain number", x.span
                )
            return _binary("*", le, re_), _Typed(unit, joint, reads)
        if x.op in ("+", "-"):
            for t, side in ((lt, x.left), (rt, x.right)):
                if t.unit == "bool":
                    raise self.error(f"'{x.op}' needs numbers; this is a condition", side.span)
            return _binary(x.op, le, re_), _Typed(self._join(lt, rt, x.op, x), joint, reads)
        # comparison
        if x.op not in ("==", "!=") and "bool" in (lt.unit, rt.unit):
            raise self.error(f"'{x.op}' compares numbers; a condition is not a number", x.span)
        if (lt.unit == "bool") != (rt.unit == "bool"):
            raise self.error(f"'{x.op}' compares a condition with a number", x.span)
        if lt.unit != "bool":
            self._join(lt, rt, x.op, x)
        return _binary(x.op, le, re_), _Typed("bool", joint, reads)

    def _join(self, a: _Typed, b: _Typed, op: str, x: S.SyntaxExpr) -> str:
        if a.unit == "lit":
            return b.unit
        if b.unit == "lit" or a.unit == b.unit:
            return a.unit
        if "bool" in (a.unit, b.unit):
            raise self.error(f"'{op}' joins a condition and a number", x.span)
        raise self.error(
            f"units do not match: '{op}' between {_DESCRIBE[a.unit]} and {_DESCRIBE[b.unit]}", x.span
        )

    def _want_bool(self, t: _Typed, x: S.SyntaxExpr, op: str) -> None:
        if t.unit != "bool":
            raise self.error(f"'{op}' needs a condition; compare this number (for example '> 0')", x.span)

    def _aggregate(self, x: S.XAggregate | S.XAggregateExpr, sc: _Scope) -> tuple[Expr, _Typed]:
        inner = _Scope(sc.where, sc.bound, True, sc.owner)
        if isinstance(x, S.XAggregate):
            name = x.family
            indexed = (
                self.place_families[name]
                if name in self.place_families
                else self.signal_families[name][0]
                if name in self.signal_families
                else True
            )
            if not indexed:
                raise self.error(f"{x.func}({name}): '{name}' is not declared over the joints", x.span)
            operand: S.SyntaxExpr = S.XRef(S.NodeRef(name, None, x.span), x.span)
        else:
            operand = x.operand
        e, t = self._expr(operand, inner)
        if t.unit != "bool":
            raise self.error(f"{x.func}(...) needs a condition per joint; compare this number", operand.span)
        return R.JointAggregate(x.func, e), _Typed("bool" if x.func != "count" else "1", False, t.reads)

    def _call(self, x: S.XCall, sc: _Scope) -> tuple[Expr, _Typed]:
        f, n = x.func, len(x.args)
        if f not in R.FUNCTIONS:
            raise self.error(f"unknown function '{f}'", x.span, did_you_mean(f, R.FUNCTIONS))
        if f == "defined":
            a = x.args[0] if n == 1 else None
            if not (isinstance(a, S.XRef) and a.ref.index is None and a.ref.name in self.marker_decls):
                raise self.error(
                    "defined(...) takes one marker name",
                    x.span,
                    did_you_mean(a.ref.name, list(self.marker_decls)) if isinstance(a, S.XRef) else None,
                )
            m = self.markers[a.ref.name]
            if m.scope == "joint":
                self._per_joint(f"marker '{m.name}'", a, sc)
            return R.Defined(m.name, m.scope), _Typed("bool", m.scope == "joint")
        arity = {"clamp": (1, 3), "min": (2,), "max": (2,), "abs": (1,), "samples": (1,)}[f]
        if n not in arity and not (f in ("min", "max") and n >= 2):
            want = " or ".join(str(a) for a in arity)
            raise self.error(f"{f}(...) takes {want} argument{'s' if arity != (1,) else ''}, got {n}", x.span)
        resolved = [self._expr(a, sc) for a in x.args]
        ts = [t for _, t in resolved]
        for (_, t), a in zip(resolved, x.args, strict=True):
            if t.unit == "bool":
                raise self.error(f"{f}(...) needs numbers; this is a condition", a.span)
        joint, reads = _merge(*ts)
        args = tuple(e for e, _ in resolved)
        if f == "samples":
            if ts[0].unit != "s":
                raise self.error(
                    f"samples(...) converts a time in s; this is {_DESCRIBE[ts[0].unit]}", x.args[0].span
                )
            return R.Call(f, args), _Typed("samples", joint, reads)
        if f == "clamp" and n == 1:
            if ts[0].unit not in ("samples", "lit"):
                raise self.error(
                    f"clamp(x) keeps a sample index in 1..k_max; this is {_DESCRIBE[ts[0].unit]}",
                    x.args[0].span,
                )
            return R.Call(f, args), _Typed("samples", joint, reads)
        unit = ts[0]
        for t, a in zip(ts[1:], x.args[1:], strict=True):
            unit = _Typed(self._join(unit, t, f, a))
        return R.Call(f, args), _Typed(unit.unit, joint, reads)


def _binary(op: str, left: Expr, right: Expr) -> Expr:
    return Arith(op, left, right) if op in ARITH else Compare(op, left, right)


def _names_in(x: S.SyntaxExpr) -> set[str]:
    """Every plain name an expression mentions (for the marker dependency graph)."""
    out: set[str] = set()
    stack: list[object] = [x]
    while stack:
        n = stack.pop()
        if isinstance(n, S.XRef):
            out.add(n.ref.name)
            if n.ref.index:
                out.add(n.ref.index)
        elif isinstance(n, S.XAggregate):
            out.add(n.family)
        elif isinstance(n, S.XAggregateExpr):
            stack.append(n.operand)
        elif isinstance(n, S.XIndex):
            stack.append(n.index)
        elif isinstance(n, S.XCall):
            stack.extend(n.args)
        elif isinstance(n, S.XCond):
            stack.extend((n.cond, n.then, n.other))
        elif isinstance(n, S.XUnary):
            stack.append(n.operand)
        elif isinstance(n, S.XBinary):
            stack.extend((n.left, n.right))
        elif isinstance(n, S.XBoolOp):
            stack.extend(n.operands)
    return out


def _text(source: str | None, span: Span) -> str:
    if source is None or span.end_line != span.line or span.end_column is None:
        return "the requirement"
    line = source.splitlines()[span.line - 1]
    return line[span.column - 1 : span.end_column - 1]


def resolve_rules(block: S.RulesBlock, net: S.NetBlock, source: str | None = None) -> R.Rules:
    return _RulesResolver(block, net, source).resolve()
