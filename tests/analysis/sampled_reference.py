"""Rule-consistency checks of a coordination net on its sampled semantics (a small explicit exploration).

An independent, deliberately simple explorer (no symmetry, markers tracked by a backward search of its
own) that the tests compare ``petrigrasp check`` with; it was the first rule check of the project.

The sampled semantics explored here (docs/design.md): a state is (marking, signal values) after a
sample. From a state, the environment chooses the next signal values, each signal free unless the net's
``env`` rules say it may rise/fall only where a predicate holds (evaluated on the state); then the net
fires until stable. The initial state is the initial marking stepped with the initial signal values.

Checks:

- every joint is in exactly one phase place (of the families the rules give rules for);
- every marker a phase's rule needs (``marker_requirements``) is defined on every path that reaches a
  state with a joint in that phase: an event marker is defined at the first state of a path where its
  condition (``marker_events``) holds, so it is undefined in a state exactly when some path from the
  initial state reaches it through states where the condition is false; the witness is such a path;
- a final marking (the net's ``final`` predicate) is reachable from every reachable state: no
  environment behaviour leaves the grasp stuck (a joint waiting for a contact that cannot come).
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

from petrigrasp.errors import BudgetExceeded, LivelockError, ModelError
from petrigrasp.model.expr import Expr, Scope, Value
from petrigrasp.model.net import Marking, Net
from petrigrasp.model.rules import Rules, marker_events, marker_requirements
from petrigrasp.model.semantics import step

DEFAULT_MAX_STATES = 200_000

State = tuple[Marking, tuple[Value, ...]]


@dataclass(frozen=True)
class SampledGraph:
    net: Net
    states: tuple[State, ...]
    successors: tuple[tuple[int, ...], ...]
    parent: tuple[int, ...]  # BFS tree (-1 at the root): shortest witnesses

    @property
    def edges(self) -> int:
        return sum(len(s) for s in self.successors)

    def scope(self, i: int) -> Scope:
        m, sig = self.states[i]
        return Scope(
            dict(zip((s.name for s in self.net.signals), sig, strict=True)),
            {p.name: c for p, c in zip(self.net.places, m.counts, strict=True)},
        )

    def describe(self, i: int) -> str:
        m, sig = self.states[i]
        on = [s.name for s, v in zip(self.net.signals, sig, strict=True) if v is True]
        other = [
            f"{s.name}={v}" for s, v in zip(self.net.signals, sig, strict=True) if not isinstance(v, bool)
        ]
        return f"signals {{{', '.join(on + other)}}} -> {self.net.format_marking(m)}"


def _allowed(net: Net, state: State) -> list[tuple[Value, ...]]:
    marking, sig = state
    rules = {r.signal: r for r in net.environment}
    scope = Scope(
        dict(zip((s.name for s in net.signals), sig, strict=True)),
        {p.name: c for p, c in zip(net.places, marking.counts, strict=True)},
    )
    choices: list[tuple[Value, ...]] = []
    for s, v in zip(net.signals, sig, strict=True):
        if s.kind != "bool":
            choices.append(s.values())
            continue
        rule = rules.get(s.name)
        guard = None if rule is None else (rule.fall if v else rule.rise)
        may_change = guard is None or bool(guard.evaluate(scope))
        choices.append((v, not v) if may_change else (v,))
    return list(itertools.product(*choices))


class _Livelock(LivelockError):
    """A livelock with the samples that reach it, one line each."""

    witness: tuple[str, ...] = ()


def explore_sampled(net: Net, max_states: int = DEFAULT_MAX_STATES) -> SampledGraph:
    """Breadth-first exploration of the sampled semantics; ``BudgetExceeded`` beyond ``max_states``."""
    initial_sig = tuple(s.initial for s in net.signals)
    sig_names = [s.name for s in net.signals]
    first = step(net, net.initial_marking, dict(zip(sig_names, initial_sig, strict=True))).marking
    root: State = (first, initial_sig)
    index: dict[State, int] = {root: 0}
    states: list[State] = [root]
    parent: list[int] = [-1]
    succ: list[tuple[int, ...]] = []
    queue = deque([0])
    while queue:
        i = queue.popleft()
        out: list[int] = []
        for sig in _allowed(net, states[i]):
            try:
                m = step(net, states[i][0], dict(zip(sig_names, sig, strict=True))).marking
            except LivelockError as exc:
                path = _path_text(states, parent, i, net)
                err = _Livelock(f"{exc.message}; reached after {len(path)} sample(s)")
                err.witness = (
                    *path,
                    "signals {"
                    + ", ".join(n for n, v in zip(sig_names, sig, strict=True) if v is True)
                    + "} -> no stable marking",
                )
                raise err from None
            nxt = (m, sig)
            j = index.get(nxt)
            if j is None:
                if len(states) >= max_states:
                    raise BudgetExceeded(
                        f"net '{net.name}': more than {max_states} sampled states (raise --max-states)"
                    )
                j = len(states)
                index[nxt] = j
                states.append(nxt)
                parent.append(i)
                queue.append(j)
            if j not in out:
                out.append(j)
        while len(succ) <= i:
            succ.append(())
        succ[i] = tuple(out)
    return SampledGraph(net, tuple(states), tuple(succ), tuple(parent))


def _path_text(states: Sequence[State], parent: Sequence[int], i: int, net: Net) -> list[str]:
    g = SampledGraph(net, tuple(states), (), tuple(parent))
    path = []
    while i >= 0:
        path.append(i)
        i = parent[i]
    return [g.describe(j) for j in reversed(path)]


@dataclass(frozen=True)
class Violation:
    kind: str  # "phases", "marker", "final"
    message: str
    witness: tuple[str, ...] = ()  # one line per sample, from the initial state


@dataclass(frozen=True)
class RulesCheck:
    net: str
    rules: str
    states: int
    edges: int
    violations: tuple[Violation, ...] = field(default=())

    @property
    def ok(self) -> bool:
        return not self.violations

    def format(self) -> str:
        lines = [
            f"net '{self.net}' with rules '{self.rules}': {self.states} sampled states, {self.edges} edges"
        ]
        if self.ok:
            lines.append(
                "  every joint in exactly one phase; every marker a rule reads is defined on every "
                "path; a final marking reachable from every state"
            )
        for v in self.violations:
            lines.append(f"  VIOLATED ({v.kind}): {v.message}")
            lines.extend(f"    {n + 1}. {w}" for n, w in enumerate(v.witness))
        return "\n".join(lines)


def _witness(g: SampledGraph, target: int, parents: dict[int, int]) -> tuple[str, ...]:
    path = []
    i: int | None = target
    while i is not None and i >= 0:
        path.append(i)
        i = parents.get(i, -1)
    return tuple(g.describe(j) for j in reversed(path))


def check_rules(
    net: Net, rules: Rules, max_states: int = DEFAULT_MAX_STATES, graph: SampledGraph | None = None
) -> RulesCheck:
    """The checks of this module on ``net`` with ``rules`` (see the module docstring)."""
    if rules.net != net.name:
        raise ModelError(f"rules '{rules.name}' are for net '{rules.net}', not '{net.name}'")
    try:
        g = graph or explore_sampled(net, max_states)
    except LivelockError as exc:
        return RulesCheck(
            net.name,
            rules.name,
            0,
            0,
            (Violation("livelock", exc.message, tuple(getattr(exc, "witness", ()))),),
        )
    joints = net.joints
    families = [p.family for p in rules.phases]
    cells = {(f, j): net.place_index[f"{f}[{j}]"] for f in families for j in joints}
    violations: list[Violation] = []
    bfs_parent = {i: p for i, p in enumerate(g.parent)}

    # each joint in exactly one phase
    for i, (m, _) in enumerate(g.states):
        bad = [(j, [f for f in families if m.counts[cells[(f, j)]] > 0]) for j in joints]
        bad = [(j, fs) for j, fs in bad if len(fs) != 1]
        if bad:
            joint, fs = bad[0]
            violations.append(
                Violation(
                    "phases",
                    f"joint '{joint}' is in {len(fs)} phases ({', '.join(fs) or 'none'})",
                    _witness(g, i, bfs_parent),
                )
            )
            break

    # markers defined on every path
    needs = marker_requirements(rules)
    events = marker_events(rules, joints)
    undefined_cache: dict[tuple[str, str | None], dict[int, int]] = {}

    def undefined_states(marker: str, inst: str | None) -> dict[int, int]:
        """States some path reaches with the marker's condition false all along, with BFS parents."""
        key = (marker, inst)
        if key in undefined_cache:
            return undefined_cache[key]
        cond: Expr | None = events[marker].conditions[inst]

        def holds(i: int) -> bool:
            return cond is not None and bool(cond.evaluate(g.scope(i)))

        seen: dict[int, int] = {}
        if not holds(0):
            seen[0] = -1
            queue = deque([0])
            while queue:
                i = queue.popleft()
                for j in g.successors[i]:
                    if j not in seen and not holds(j):
                        seen[j] = i
                        queue.append(j)
        undefined_cache[key] = seen
        return seen

    reported: set[tuple[str, str]] = set()
    for family in families:
        for marker in sorted(needs.get(family, ())):
            if marker not in events:
                continue  # a plan marker: defined by the plan once its own inputs are (checked through them)
            for joint in joints:
                inst = joint if events[marker].scope == "joint" else None
                undef = undefined_states(marker, inst)
                cell = cells[(family, joint)]
                hit = next((i for i in sorted(undef) if g.states[i][0].counts[cell] > 0), None)
                if hit is None or (family, marker) in reported:
                    continue
                reported.add((family, marker))
                what = (
                    "cannot be decided from the net (it reads the plan or time); assumed undefined"
                    if events[marker].conditions[inst] is None
                    else "is not defined"
                )
                violations.append(
                    Violation(
                        "marker",
                        f"phase '{family}' reads marker '{marker}'"
                        f"{'' if inst is None else f' of joint {inst!r}'}, which {what} on this path to a "
                        f"marking with '{family}[{joint}]'",
                        _witness(g, hit, undef),
                    )
                )

    # the declared final markings are reachable, from every reachable state
    if net.final is not None:
        final = [i for i in range(len(g.states)) if bool(net.final.evaluate(g.scope(i)))]
        if not final:
            violations.append(
                Violation("final", f"no reachable marking satisfies the final predicate {net.final}")
            )
        else:
            preds: list[list[int]] = [[] for _ in g.states]
            for i, out in enumerate(g.successors):
                for j in out:
                    preds[j].append(i)
            can = set(final)
            queue = deque(final)
            while queue:
                j = queue.popleft()
                for i in preds[j]:
                    if i not in can:
                        can.add(i)
                        queue.append(i)
            stuck = next((i for i in range(len(g.states)) if i not in can), None)
            if stuck is not None:
                violations.append(
                    Violation(
                        "final",
                        f"from {g.net.format_marking(g.states[stuck][0])} no environment behaviour "
                        f"reaches the final predicate {net.final}",
                        _witness(g, stuck, bfs_parent),
                    )
                )
    return RulesCheck(net.name, rules.name, len(g.states), g.edges, tuple(violations))
