"""The net language (``.pn``) as output: a net as text that ``petrigrasp.dsl`` reads back to an equal net.

Everything a ``Net`` holds has a spelling: weights, read, inhibitor and reset arcs, capacities, priorities,
signals and guards, environment rules, the final predicate and the joints (``over J = (...)``). Names that
are not identifiers, or are keywords, are written in double quotes (``place "cId-12"``).

Templates come back where the net has the shape a template gives: places ``p[m]`` for every joint ``m``
in joint order with one marking and capacity become ``place p[j in J]``, and transitions ``t[m]`` whose
arcs, guard and priority are the same up to the joint become ``trans t[j in J]``, with ``p[j]`` for the
instance's own joint, ``p[thumb]`` for a fixed one and ``p[k] for k in J`` for all of them. Signal
families (``signal C[j in J]``) and their environment rules are always templates, since the model
records the family. Anything else is written instance by instance, under quoted names.

The text is read back before it is returned: a net the language cannot express (a place and a transition
sharing a name, a capacity of 0, a guard that reads a place) raises :class:`InterchangeError` with the
language's own reason, never a file that means something else.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from petrigrasp.errors import InputError, InterchangeError
from petrigrasp.model.expr import Aggregate, Arith, BoolOp, Compare, Const, Expr, Not, PlaceRef, SignalRef
from petrigrasp.model.formula import rename
from petrigrasp.model.net import Net, SignalRule, Transition

if TYPE_CHECKING:  # pragma: no cover - annotations only
    from pathlib import Path

_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NUMBER = re.compile(r"[0-9]+|[0-9]+\.[0-9]+([eE][-+]?[0-9]+)?|[0-9]+[eE][-+]?[0-9]+")  # INT, FLOAT
_KINDS = ("inputs", "reads", "inhibitors", "outputs")  # the additive arc kinds; resets are a set


def bare_names(names: Iterable[str]) -> set[str]:
    """The names the language's lexer reads as one name token each: identifiers that are no keyword (such
    as ``end``) and no aggregate (``all``). Lexed in one go, since lark builds its lexer per call."""
    from petrigrasp.dsl.parser import build_parser

    candidates = sorted({n for n in names if _IDENTIFIER.fullmatch(n)})
    if not candidates:
        return set()
    lines: dict[int, list[tuple[str, str]]] = {}
    for tok in build_parser(strict=False).lex("\n".join(candidates)):
        lines.setdefault(tok.line or 0, []).append((tok.type, tok.value))
    return {n for i, n in enumerate(candidates, 1) if lines.get(i) == [("NAME", n)]}


def quote(name: str, bare: set[str] | None = None) -> str:
    """A name as the language spells it: bare when the lexer reads it as a name (``bare``: the names known
    to be, from :func:`bare_names`), else in double quotes with ``"`` and ``\\`` escaped."""
    if name in (bare_names([name]) if bare is None else bare):
        return name
    if "\n" in name or "\r" in name:
        raise InterchangeError(f"name {name!r} holds a line break, which the .pn language cannot carry")
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


@dataclass(frozen=True)
class _Family:
    """A run of instances ``base[m]`` for every joint ``m``, in joint order, from ``start``."""

    base: str
    start: int


def _runs(names: Sequence[str], members: Sequence[str]) -> list[_Family]:
    """The maximal template-shaped runs in ``names``, left to right."""
    if not members:
        return []
    n, out, i = len(members), [], 0
    first = f"[{members[0]}]"
    while i + n <= len(names):
        name = names[i]
        base = name[: -len(first)] if name.endswith(first) else None
        if base is not None and all(names[i + k] == f"{base}[{m}]" for k, m in enumerate(members)):
            out.append(_Family(base, i))
            i += n
        else:
            i += 1
    return out


def _fresh(base: str, taken: set[str]) -> str:
    name, k = base, 1
    while name in taken:
        k += 1
        name = f"{base}{k}"
    return name


class _Writer:
    def __init__(self, net: Net) -> None:
        self.net = net
        self.members = net.joints
        self.n = len(net.joints)
        signal_runs = self._signal_families()
        place_runs = _runs([p.name for p in net.places], self.members)
        transition_runs = _runs([t.name for t in net.transitions], self.members)
        forced = self._aggregated_place_families()
        flat = (
            {s.name for s in net.signals if s.family is None}
            | {p.name for p in net.places}
            | {t.name for t in net.transitions}
        )
        for r in place_runs + transition_runs:  # names inside a run are not declared when it is a template
            flat -= {f"{r.base}[{m}]" for m in self.members}
        declared = {r.base for r in signal_runs}
        self.place_family: dict[str, tuple[str, str]] = {}  # instance name -> (base, member)
        self.place_runs: dict[int, str] = {}
        for r in place_runs:
            alike = len({(p.initial, p.capacity) for p in net.places[r.start : r.start + self.n]}) == 1
            if alike and r.base not in declared and r.base not in flat:
                declared.add(r.base)
                self.place_runs[r.start] = r.base
                for m in self.members:
                    self.place_family[f"{r.base}[{m}]"] = (r.base, m)
        missing = forced - {base for base, _ in self.place_family.values()}
        if missing:
            raise InterchangeError(
                f"net '{net.name}': an aggregate reads the places of '{min(missing)}', "
                "which are not one place per joint in joint order with one marking and "
                "capacity under a name of their own"
            )
        self.transition_runs = {
            r.start: r.base for r in transition_runs if r.base not in declared and r.base not in flat
        }
        self.signal_family = {
            s.name: (s.family, s.name[len(s.family) + 1 : -1]) for s in net.signals if s.family is not None
        }
        names = declared | flat | set(self.transition_runs.values())
        self.set_name = _fresh("J", names)
        self.var = _fresh("j", set(self.members) | names)
        self.forall_var = _fresh("k", set(self.members) | names | {self.var})
        self.bare = bare_names(
            [
                net.name,
                *self.members,
                *names,
                *(b for b, _ in self.place_family.values()),
                *(f for f, _ in self.signal_family.values()),
                *(n for q in net.properties for n in (q.name, q.name.partition("[")[0])),
            ]
        )

    def q(self, name: str) -> str:
        return quote(name, self.bare)

    # -- families ------------------------------------------------------------------------------
    def _signal_families(self) -> list[_Family]:
        signals = self.net.signals
        out, i = [], 0
        while i < len(signals):
            s = signals[i]
            if s.family is None:
                i += 1
                continue
            run = signals[i : i + self.n]
            if (
                not self.n
                or [t.name for t in run] != [f"{s.family}[{m}]" for m in self.members]
                or any(
                    (t.family, t.kind, t.domain, t.initial) != (s.family, s.kind, s.domain, s.initial)
                    for t in run
                )
            ):
                raise InterchangeError(
                    f"net '{self.net.name}': signal '{s.name}' belongs to family "
                    f"'{s.family}', which is not one signal per joint, alike, in joint "
                    "order"
                )
            out.append(_Family(s.family, i))
            i += self.n
        return out

    def _aggregated_place_families(self) -> set[str]:
        forced = set()
        for e in self._expressions():
            for a in _walk(e):
                if isinstance(a, Aggregate) and a.operands and isinstance(a.operands[0], PlaceRef):
                    forced.add(a.family)
        return forced

    def _expressions(self) -> list[Expr]:
        net = self.net
        out = [t.guard for t in net.transitions if t.guard is not None]
        out += [e for r in net.environment for e in (r.rise, r.fall) if e is not None]
        return out + ([net.final] if net.final is not None else [])

    # -- names ---------------------------------------------------------------------------------
    def ref(self, name: str, families: dict[str, tuple[str, str]]) -> str:
        if name in families:
            base, member = families[name]
            return f"{self.q(base)}[{self.q(member)}]"
        return self.q(name)

    def place(self, index: int) -> str:
        return self.ref(self.net.places[index].name, self.place_family)

    # -- expressions ---------------------------------------------------------------------------
    def expr(self, es: Sequence[Expr], *, template: bool = False) -> str | None:
        """The text whose instance for the ``m``-th joint is ``es[m]`` (a ``template``), or of the one
        expression ``es[0]``; None when the expressions differ by more than the joint."""
        e = es[0]
        if any(type(x) is not type(e) for x in es):
            return None
        if isinstance(e, Const):
            return _const(e.value) if all(x == e for x in es) else None
        if isinstance(e, Aggregate):
            return self._aggregate(e) if all(x == e for x in es) else None
        if isinstance(e, SignalRef):
            return self._ref([x.name for x in es if isinstance(x, SignalRef)], self.signal_family, template)
        if isinstance(e, PlaceRef):
            return self._ref([x.name for x in es if isinstance(x, PlaceRef)], self.place_family, template)
        if isinstance(e, Not):
            return self._join(e, [[x.operand for x in es if isinstance(x, Not)]], "not {}", template)
        if isinstance(e, BoolOp):
            if len(e.operands) < 2 or any(isinstance(o, BoolOp) and o.op == e.op for o in e.operands):
                raise InterchangeError(
                    f"the expression {e} is not in the form the language reads back "
                    "(an and/or of two or more operands, nested ones of one kind "
                    "flattened)"
                )
            ops = [x for x in es if isinstance(x, BoolOp)]
            if any(x.op != e.op or len(x.operands) != len(e.operands) for x in ops):
                return None
            return self._join(
                e,
                [[x.operands[i] for x in ops] for i in range(len(e.operands))],
                f" {e.op} ".join(["{}"] * len(e.operands)),
                template,
            )
        if isinstance(e, Compare | Arith):
            pairs = [x for x in es if isinstance(x, Compare | Arith)]
            if any(x.op != e.op for x in pairs):
                return None
            return self._join(
                e, [[x.left for x in pairs], [x.right for x in pairs]], f"{{}} {e.op} {{}}", template
            )
        raise InterchangeError(f"the expression {e} has no spelling in the .pn language")

    def _join(self, parent: Expr, children: list[list[Expr]], form: str, template: bool) -> str | None:
        parts = []
        for es in children:
            text = self.expr(es, template=template)
            if text is None:
                return None
            parts.append(f"({text})" if _needs_parens(parent, es[0]) else text)
        return form.format(*parts)

    def _ref(self, names: list[str], families: dict[str, tuple[str, str]], template: bool) -> str | None:
        if template:
            found = [families.get(n) for n in names]
            bases = {f[0] for f in found if f is not None}
            if len(bases) == 1 and [f[1] if f else None for f in found] == list(self.members):
                return f"{self.q(bases.pop())}[{self.var}]"
        return self.ref(names[0], families) if all(n == names[0] for n in names) else None

    def _aggregate(self, a: Aggregate) -> str:
        kind = PlaceRef if a.operands and isinstance(a.operands[0], PlaceRef) else SignalRef
        families = self.place_family if kind is PlaceRef else self.signal_family
        members = [f"{a.family}[{m}]" for m in self.members]
        if a.operands != tuple(kind(n) for n in members) or any(n not in families for n in members):
            raise InterchangeError(f"{a.func}({a.family}) does not read one member of '{a.family}' per joint")
        return f"{a.func}({self.q(a.family)})"

    # -- arcs ----------------------------------------------------------------------------------
    def arcs(self, t: Transition) -> tuple[list[str], list[str]]:
        ins = [_arc(self.place(p), w, kind) for kind in _KINDS[:3] for p, w in getattr(t, kind)]
        ins += [_arc(self.place(p), 1, "resets") for p in t.resets]
        return ins, [_arc(self.place(p), w, "outputs") for p, w in t.outputs]

    def template_arcs(self, ts: Sequence[Transition]) -> tuple[list[str], list[str]] | None:
        """Arcs of a template whose instance for joint ``m`` has the arcs of ``ts[m]``, or None."""
        ins: list[str] = []
        outs: list[str] = []
        for kind in (*_KINDS, "resets"):
            side = outs if kind == "outputs" else ins
            weights = [dict(getattr(t, kind)) if kind != "resets" else dict.fromkeys(t.resets, 1) for t in ts]
            used = sorted({p for w in weights for p in w})
            families: dict[str, list[int]] = {}
            for p in used:
                name = self.net.places[p].name
                if name in self.place_family:
                    families.setdefault(self.place_family[name][0], []).append(p)
                elif len({w.get(p, 0) for w in weights}) > 1:
                    return None
                else:
                    side.append(_arc(self.place(p), weights[0][p], kind))
            for base in families:
                index = {m: self.net.place(f"{base}[{m}]") for m in self.members}
                terms = _decompose(
                    [[w.get(index[x], 0) for x in self.members] for w in weights], boolean=kind == "resets"
                )
                if terms is None:
                    return None
                own, every, fixed = terms
                if own:
                    side.append(_arc(f"{self.q(base)}[{self.var}]", own, kind))
                if every:
                    side.append(
                        _arc(f"{self.q(base)}[{self.forall_var}]", every, kind)
                        + f" for {self.forall_var} in {self.set_name}"
                    )
                side += [
                    _arc(f"{self.q(base)}[{self.q(m)}]", w, kind)
                    for m, w in zip(self.members, fixed, strict=True)
                    if w
                ]
        return ins, outs

    # -- statements ----------------------------------------------------------------------------
    def binder(self) -> str:
        return f"[{self.var} in {self.set_name}]"

    def lines(self) -> list[str]:
        net = self.net
        head = f"net {self.q(net.name)}"
        if self.members:
            head += f" over {self.set_name} = ({', '.join(self.q(m) for m in self.members)})"
        out = [head]
        i = 0
        while i < len(net.signals):
            s = net.signals[i]
            if s.family is not None:
                decl, i = self.q(s.family) + self.binder(), i + self.n
            else:
                decl, i = self.q(s.name), i + 1
            out.append(f"  signal {decl}: {_signal_type(s.kind, s.domain, s.initial)}")
        i = 0
        while i < len(net.places):
            p = net.places[i]
            if i in self.place_runs:
                decl, i = self.q(self.place_runs[i]) + self.binder(), i + self.n
            else:
                decl, i = self.q(p.name), i + 1
            out.append(
                f"  place {decl}"
                + (f" = {p.initial}" if p.initial else "")
                + (f" capacity {p.capacity}" if p.capacity is not None else "")
            )
        i = 0
        while i < len(net.transitions):
            if i in self.transition_runs:
                line = self._template_transition(self.transition_runs[i], net.transitions[i : i + self.n])
                if line is not None:
                    out.append(line)
                    i += self.n
                    continue
            out.append(self._transition(net.transitions[i]))
            i += 1
        out += self._environment()
        if net.final is not None:
            out.append(f"  final {self.expr([net.final])}")
        out += self._properties()
        return [*out, "end", ""]

    def _properties(self) -> list[str]:
        """``property`` lines; the instances of a template, one per joint in joint order whose formulas
        differ only in the joint, come back as the template. Formulas print in the language
        (``model.formula``) and are read back with the rest."""
        props, members, out, i = self.net.properties, self.members, [], 0
        while i < len(props):
            q = props[i]
            if members and q.name.endswith(f"[{members[0]}]"):
                base = q.name[: -len(members[0]) - 2]
                run = props[i : i + len(members)]
                generic = rename(q.formula, _member_to(members[0], self.var))
                if len(run) == len(members) and all(
                    r.name == f"{base}[{m}]" and rename(r.formula, _member_to(m, self.var)) == generic
                    for r, m in zip(run, members, strict=True)
                ):
                    out.append(f"  property {self.q(base)}{self.binder()}: {generic}")
                    i += len(members)
                    continue
            out.append(f"  property {self.q(q.name)}: {q.formula}")
            i += 1
        return out

    def _transition(self, t: Transition) -> str:
        ins, outs = self.arcs(t)
        guard = None if t.guard is None else self.expr([t.guard])
        return _trans_line(self.q(t.name), ins, outs, guard, t.priority)

    def _template_transition(self, base: str, ts: Sequence[Transition]) -> str | None:
        if len({t.priority for t in ts}) > 1 or len({t.guard is None for t in ts}) > 1:
            return None
        arcs = self.template_arcs(ts)
        guards = [t.guard for t in ts if t.guard is not None]
        guard = self.expr(guards, template=True) if guards else None
        if arcs is None or (guards and guard is None):
            return None
        return _trans_line(self.q(base) + self.binder(), *arcs, guard, ts[0].priority)

    def _environment(self) -> list[str]:
        rules = self.net.environment
        out, i = [], 0
        while i < len(rules):
            r = rules[i]
            if r.signal in self.signal_family:
                base = self.signal_family[r.signal][0]
                run = rules[i : i + self.n]
                if [x.signal for x in run] != [f"{base}[{m}]" for m in self.members]:
                    raise InterchangeError(
                        f"net '{self.net.name}': the environment rules of family '{base}' "
                        "are not one rule per joint in joint order"
                    )
                clauses = self._clauses(run, template=True)
                if clauses is None:
                    raise InterchangeError(
                        f"net '{self.net.name}': the environment rules of family '{base}' "
                        "differ by more than the joint"
                    )
                out.append(f"  env {self.q(base)}{self.binder()}: {clauses}")
                i += self.n
            else:
                out.append(f"  env {self.q(r.signal)}: {self._clauses([r], template=False)}")
                i += 1
        return out

    def _clauses(self, run: Sequence[SignalRule], *, template: bool) -> str | None:
        parts = []
        for word in ("rise", "fall"):
            es = [getattr(r, word) for r in run]
            if all(e is None for e in es):
                continue
            if any(e is None for e in es):
                return None
            text = self.expr([e for e in es if e is not None], template=template)
            if text is None:
                return None
            parts.append(f"{word} when {text}")
        if not parts:
            raise InterchangeError(
                f"net '{self.net.name}': the environment rule of '{run[0].signal}' "
                "constrains nothing (neither rise nor fall)"
            )
        return "; ".join(parts)


_ATOMS = (Const, SignalRef, PlaceRef, Aggregate)


def _needs_parens(parent: Expr, child: Expr) -> bool:
    """Whether ``child`` needs parentheses under ``parent``, by the grammar's precedence (or < and < not
    < comparison < + - < *); a subtraction's or product's compound operand always gets them."""
    if isinstance(parent, BoolOp):
        return isinstance(child, BoolOp)
    if isinstance(parent, Not):
        return isinstance(child, BoolOp | Compare)
    if isinstance(parent, Compare):
        return isinstance(child, Not | BoolOp | Compare)
    return not isinstance(child, _ATOMS)


def _decompose(w: list[list[int]], *, boolean: bool) -> tuple[int, int, list[int]] | None:
    """``w[m][x]``, the weight of instance ``m``'s arc to member ``x``, as ``own * [x == m] + every +
    fixed[x]`` (for reset arcs, ``or`` instead of ``+``), or None when it has no such form."""
    n = len(w)
    if n == 1:
        return w[0][0], 0, [0]
    # the weight at x seen from every other instance: the part that does not depend on the instance
    others = []
    for x in range(n):
        seen = {w[m][x] for m in range(n) if m != x}
        if len(seen) > 1:
            return None
        others.append(seen.pop())
    if boolean:
        if any(o and not w[x][x] for x, o in enumerate(others)):
            return None
        own = {w[x][x] for x, o in enumerate(others) if not o}
        if len(own) > 1:
            return None
        every = int(all(others))
        return (own.pop() if own else 0), every, [0 if every else o for o in others]
    own = {w[x][x] - o for x, o in enumerate(others)}
    if len(own) > 1 or min(own) < 0:
        return None
    every = min(others)
    return own.pop(), every, [o - every for o in others]


def _arc(node: str, weight: int, kind: str) -> str:
    if kind == "resets":
        return f"reset {node}"
    if kind == "reads":
        return f"{node}?{weight}"
    if kind == "inhibitors":
        return f"{node}?-{weight}"
    return node if weight == 1 else f"{node}*{weight}"


def _trans_line(decl: str, ins: list[str], outs: list[str], guard: str | None, priority: int) -> str:
    line = f"  trans {decl}: {', '.join(ins)} -> {', '.join(outs)}".rstrip()
    if guard is not None:
        line += f" when {guard}"
    if priority:
        line += f" priority {priority}"
    return line


def _signal_type(kind: str, domain: tuple[int, int] | None, initial: object) -> str:
    if kind == "bool":
        return "bool" + (" = true" if initial is True else "" if initial is False else _bad_initial(initial))
    if kind == "int" and domain is not None:
        text = f"int in {domain[0]}..{domain[1]}"
        return text + ("" if initial == domain[0] else f" = {_integer(initial)}")
    if kind == "real":
        return "real" + ("" if initial == 0 else f" = {_integer(initial)}")
    raise InterchangeError(
        f"a signal of kind {kind!r}"
        + (" without a domain" if kind == "int" else "")
        + " has no spelling in the .pn language"
    )


def _integer(value: object) -> str:
    if isinstance(value, bool) or not isinstance(value, int | float) or value != int(value):
        return _bad_initial(value)
    return str(int(value))


def _bad_initial(value: object) -> str:
    raise InterchangeError(
        f"the signal value {value!r} has no spelling in the .pn language (its initial "
        "values are true, false and integers)"
    )


def _const(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    text = repr(value)
    if not isinstance(value, int | float) or not math.isfinite(value) or not _NUMBER.fullmatch(text):
        raise InterchangeError(
            f"the constant {value!r} has no spelling in the .pn language (numbers are "
            "written without a sign; a negative one is a subtraction)"
        )
    return text


def _member_to(member: str, var: str) -> Callable[[str], str]:
    """A name ``x[member]`` as ``x[var]``; other names unchanged."""
    tail = f"[{member}]"
    return lambda n: n[: -len(tail)] + f"[{var}]" if n.endswith(tail) else n


def _walk(e: Expr) -> list[Expr]:
    out, todo = [], [e]
    while todo:
        x = todo.pop()
        out.append(x)
        todo.extend(x.children())
    return out


def _first_difference(a: Net, b: Net) -> str:
    for what in ("name", "joints", "final"):
        if getattr(a, what) != getattr(b, what):
            return f"its {what}"
    for what in ("places", "transitions", "signals", "environment", "properties"):
        mine, theirs = getattr(a, what), getattr(b, what)
        for x, y in zip(mine, theirs, strict=False):
            if x != y:
                return (
                    f"{what[:-1] if what != 'environment' else 'the environment rule of'} "
                    f"'{getattr(x, 'name', getattr(x, 'signal', '?'))}'"
                )
        if len(mine) != len(theirs):
            return f"the number of {what}"
    return "an unknown part"  # pragma: no cover - unequal nets differ somewhere above


def to_pn(net: Net) -> str:
    """The net in the ``.pn`` language; raises :class:`InterchangeError` when the language cannot say it."""
    from petrigrasp.dsl import loads

    text = "\n".join(_Writer(net).lines())
    try:
        again = loads(text, "<.pn output>")
    except InputError as exc:
        raise InterchangeError(
            f"net '{net.name}' cannot be written in the .pn language: {exc.message}"
        ) from None
    if again != net:
        raise InterchangeError(
            f"net '{net.name}': the .pn text written for it would read back with a "
            f"different {_first_difference(net, again)}, a fault of the writer; the text "
            "is withheld"
        )
    return text


def write_pn(net: Net, path: str | Path) -> None:
    """Write ``net`` in the ``.pn`` language to ``path``."""
    from petrigrasp.io.output import write_rendered

    write_rendered(path, lambda: to_pn(net))
