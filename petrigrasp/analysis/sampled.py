"""State space of a net with signals under the sampled semantics the coordinator executes.

**Semantics** (docs/design.md). The coordinator runs once per sample: it reads the signals, then fires
enabled transitions until none is enabled, in a deterministic order (``model.semantics.step``). For
analysis the signals are an uncontrolled environment:

- A state is ``(m, v)``: a marking ``m`` that is stable (nothing enabled) under the signal values of the
  sample that produced it, and the values ``v`` of the *remembered* signals (below).
- Initial state: every signal at its ``initial`` value ``s0``; ``m0 = step(initial marking, s0).marking``.
- From ``(m, v)`` the environment picks any valuation ``s'`` (each signal one of its ``values()``)
  allowed by the net's ``SignalRule``s: a bool signal with a rule may go False -> True only if its
  ``rise`` predicate holds in ``m``, and True -> False only if its ``fall`` predicate holds in ``m``
  (predicates see the place counts and the current signal values; a missing predicate is free). Rules
  constrain bool signals; an int signal takes any value of its domain in every sample. The successor
  is ``(step(m, s').marking, v')``; the edge records ``s'`` and the fired transitions.
- A sample that never stabilises (``LivelockError``) is a finding, reported with the path to the state
  and the valuation, not a crash.

**Remembered signals.** A signal's current value matters for the next sample only through the rules:
a signal with a rule, or one a rule predicate reads, is part of the state. Any other signal is chosen
afresh every sample (its old value constrains nothing), so it is not stored, and a signal no guard and
no rule reads is held at its initial value (it changes nothing). This only drops state components that
cannot influence any marking; the reachable markings are exactly those of the full product.

**Grouping valuations.** From one state, valuations that give every transition the same guard value
give the same step; the step is computed once per distinct guard vector (and per remembered part).

**Symmetry** (for templates over joints, ``net.joints``). The grasp net for 15 joints has 2^15 contact
valuations per state and up to 9^15 joint configurations; permuting joints maps behaviours to
behaviours, so states are explored up to joint permutation. This is sound only when it is true, and it
is used only when checked:

1. every place, transition and signal name names at most one joint (``x[j]``), and renaming joints by a
   transposition and by a cycle (which generate all permutations) maps the net onto itself: places and
   initial marking, capacities, arcs, guards and environment rules (``all``/``any``/``count`` compare
   as sets), signal kinds and initial values;
2. in every sample that occurs, the transitions whose guards hold have equal priorities and any two of
   them are independent (neither changes a place the other reads or resets; additive changes commute)
   or have the same effect on every place. Then every firing order inside the sample ends in the same
   marking (the one-step diamond property), so the deterministic order of ``step`` does not break the
   symmetry. This is checked on the fly, per distinct set of guard-enabled transitions; with
   ``symmetry="auto"`` a failed check falls back to the exploration without symmetry.

A state is then canonicalised by sorting the joints by their local vector (their places' counts and
their remembered signals); from a canonical state only one valuation per orbit of its stabiliser is
tried (per group of joints with equal local vectors: how many of them see each value), which is exact.
Witnesses are replayed concretely (with the permutations tracked), so they are firing-by-firing
replayable with ``model.semantics.step``. Under symmetry, states, edges and terminal states count
orbits, "terminal" means "no state with a different marking up to joint permutation is reachable", and
liveness of joint-local transitions is reported as not decided (None) unless some orbit is already dead.

**Properties.** ``terminal`` states: no state with a different marking is reachable (a generalised
deadlock: the controller is stuck whatever the environment does), reported per marking with a shortest
witness (the sequence of samples). ``quasi_live``/``dead_transitions``/``live`` with "t fires on an
edge" as the event, ``one_safe``, per-place bounds.
"""

from __future__ import annotations

import itertools
import operator
import time
from collections import deque
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from petrigrasp.analysis.result import Witness
from petrigrasp.analysis.symmetry import (
    generators,
    joint_of,
    rename_joints,
    renamed,
    symmetry_check,
    template_name,
)
from petrigrasp.errors import BudgetExceeded, LivelockError, ModelError
from petrigrasp.limits import MAX_SIGNAL_VALUES
from petrigrasp.model.expr import Expr, Scope, Value
from petrigrasp.model.net import Marking, Net
from petrigrasp.model.semantics import FastTransition, fast_transitions, step_ready

DEFAULT_MAX_STATES = 200_000
_PROGRESS_S = 0.1  # progress is called at most this often


# ---------------------------------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class WitnessSample:
    """One controller sample of a witness: the valuation the environment chose and what fired."""

    signals: dict[str, Value]
    fired: tuple[str, ...]


@dataclass(frozen=True)
class SampledWitness:
    marking: dict[str, int]
    samples: tuple[WitnessSample, ...]


@dataclass(frozen=True)
class LivelockFinding:
    """A reachable state and a valuation under which the sample never stabilises."""

    marking: dict[str, int]
    samples: tuple[WitnessSample, ...]  # the path to the state
    signals: dict[str, Value]  # the valuation that livelocks
    message: str


@dataclass(frozen=True, eq=False)
class SampledSpace:
    """The explored graph: states (marking, remembered values), edges with the fired transitions."""

    net: Net
    markings: tuple[tuple[int, ...], ...]
    memory: tuple[tuple[Value, ...], ...]  # remembered signal values per state
    remembered: tuple[str, ...]
    edges: tuple[tuple[int, int, tuple[int, ...]], ...]  # (src, dst, fired transition indices)
    edge_signals: tuple[tuple[Value, ...], ...]  # per edge: the sampled values of ``signal_names``
    signal_names: tuple[str, ...]  # the signals the environment chooses (guards or rules read them)
    parent: tuple[int, ...]
    parent_choice: tuple[dict[str, Value] | None, ...]  # the valuation on the BFS tree edge
    depth: tuple[int, ...]
    livelocks: tuple[tuple[int, dict[str, Value], str], ...]
    symmetric: bool
    elapsed_s: float
    monitors: tuple[tuple[str, Expr], ...] = ()  # sticky observer bits kept in ``memory`` (see explore)

    @property
    def n_states(self) -> int:
        return len(self.markings)

    @property
    def n_edges(self) -> int:
        return len(self.edges)

    def successors(self, state: int) -> list[tuple[int, dict[str, Value], tuple[str, ...]]]:
        """``(successor, sampled signal values, fired transition names)`` for each edge of ``state``."""
        adj = self.__dict__.get("_adjacency")
        if adj is None:
            adj = [[] for _ in range(self.n_states)]
            for e, (a, _b, _f) in enumerate(self.edges):
                adj[a].append(e)
            self.__dict__["_adjacency"] = adj
        names = self.net.transitions
        return [
            (
                self.edges[e][1],
                dict(zip(self.signal_names, self.edge_signals[e], strict=True)),
                tuple(names[i].name for i in self.edges[e][2]),
            )
            for e in adj[state]
        ]


@dataclass(frozen=True)
class SampledProperties:
    net: str
    states: int
    edges: int
    symmetric: bool
    terminal: bool  # some terminal state is reachable
    terminal_markings: tuple[SampledWitness, ...]
    terminal_states: tuple[int, ...]  # their state ids, BFS order
    quasi_live: bool
    dead_transitions: tuple[str, ...]
    live: bool | None
    non_live: dict[str, SampledWitness]  # transition -> a state from which it can never fire again
    one_safe: bool
    unsafe_witness: SampledWitness | None
    reversible: bool  # the initial state is reachable from every state (exact under symmetry too: the
    irreversible_witness: SampledWitness | None  # symmetry check makes the initial marking invariant)
    place_bounds: dict[str, int]
    max_tokens_place: int
    max_tokens_marking: int
    livelocks: tuple[LivelockFinding, ...]


class _Diamond:
    """Checks, per set of transitions whose guards hold in a sample, that every firing order ends in the
    same marking: equal priorities, and any two are independent (neither changes a place the other
    reads or resets; additive changes of a shared place commute) or have the same effect. Transitions
    whose guards exclude each other never meet in one sample, so the check is made on the sets that
    actually occur, cached."""

    def __init__(self, net: Net) -> None:
        n_p = len(net.places)
        self.net = net
        self.writes, self.reads, self.effect = [], [], []
        self.resets = [frozenset(t.resets) for t in net.transitions]
        for t in net.transitions:
            eff = [0] * n_p
            for p, w in t.inputs:
                eff[p] -= w
            for p, w in t.outputs:
                eff[p] += w
            w_set = frozenset({p for p in range(n_p) if eff[p]} | set(t.resets))
            r_set = {p for p, _ in t.inputs} | {p for p, _ in t.reads} | {p for p, _ in t.inhibitors}
            r_set |= {p for p, _ in t.outputs if net.places[p].capacity is not None}
            self.writes.append(w_set)
            self.reads.append(frozenset(r_set))
            self.effect.append((tuple(eff), tuple(sorted(t.resets))))
        self.cache: dict[tuple[int, ...], str | None] = {}

    def check(self, ready: tuple[int, ...]) -> str | None:
        if ready in self.cache:
            return self.cache[ready]
        reason = None
        ts = self.net.transitions
        if len({ts[i].priority for i in ready}) > 1:
            reason = "transitions of different priorities are enabled in one sample"
        for a, b in itertools.combinations(ready, 2):
            if reason is not None:
                break
            # additive changes commute; a change to a place the other reads (its enabling) or resets
            # does not
            independent = not (self.writes[a] & (self.reads[b] | self.resets[b])) and not (
                self.writes[b] & (self.reads[a] | self.resets[a])
            )
            if not independent and self.effect[a] != self.effect[b]:
                reason = (
                    f"transitions '{ts[a].name}' and '{ts[b].name}' can both be enabled in one sample "
                    "and interfere, so the firing order inside a sample may matter"
                )
        self.cache[ready] = reason
        return reason


class _NotSymmetric(Exception):
    pass


# ---------------------------------------------------------------------------------------------------
# Exploration
# ---------------------------------------------------------------------------------------------------
class _Model:
    """What the exploration needs of a net, precomputed once."""

    def __init__(self, net: Net, symmetric: bool, monitors: tuple[tuple[str, Expr], ...] = ()) -> None:
        self.net = net
        self.monitors = monitors
        if monitors:  # evaluated on every successor: compiled to Python functions once
            from petrigrasp.model.compiled import Compiler

            compiler = Compiler(params={}, joints=net.joints, plan={}, k_max=0, t_a_s=1.0)
            self.monitor_fns = [(name, compiler.compile(cond)) for name, cond in monitors]
        self.ordered = fast_transitions(net)
        self.pnames = [p.name for p in net.places]
        rules = {r.signal: r for r in net.environment}
        unknown = set(rules) - {s.name for s in net.signals}
        if unknown:
            raise ModelError(f"environment rules for undeclared signals {sorted(unknown)}")
        guard_read: set[str] = set()
        for t in net.transitions:
            if t.guard is not None:
                guard_read |= t.guard.signals()
        pred_read: set[str] = set()
        for r in net.environment:
            for e in (r.rise, r.fall):
                if e is not None:
                    pred_read |= e.signals()
        self.rules = rules
        self.remembered = tuple(s.name for s in net.signals if s.name in rules or s.name in pred_read)
        self.remembered += tuple(name for name, _ in monitors)
        self.chosen = tuple(s.name for s in net.signals if s.name in guard_read or s.name in self.remembered)
        self.fixed = {s.name: s.initial for s in net.signals if s.name not in self.chosen}
        self.signal = {s.name: s for s in net.signals}
        self.symmetric = symmetric
        if symmetric:
            joints = net.joints
            self.joints = joints
            jp: dict[str, list[int]] = {j: [] for j in joints}
            self.global_places: list[int] = []
            for i, p in enumerate(net.places):
                j = joint_of(p.name, joints)
                (jp[j] if isinstance(j, str) else self.global_places).append(i)
            js: dict[str, list[str]] = {j: [] for j in joints}
            self.global_signals: list[str] = []
            for name in self.chosen:
                j = joint_of(name, joints)
                (js[j] if isinstance(j, str) else self.global_signals).append(name)
            # local slots in template order: joint j's k-th place corresponds to joint i's k-th place
            first = joints[0]
            self.local_places: dict[str, list[int]] = {}
            self.local_signals: dict[str, list[str]] = {}
            index = net.place_index
            for j in joints:
                perm = {first: j, j: first}
                self.local_places[j] = [index[rename_joints(self.pnames[p], perm)] for p in jp[first]]
                self.local_signals[j] = [rename_joints(s, perm) for s in js[first]]
            self.remembered_local = [s for s in js[first] if s in self.remembered]
            self.remembered_global = [s for s in self.global_signals if s in self.remembered]
            for name, _ in monitors:  # observer bits travel with their joint like remembered signals
                j = joint_of(name, joints)
                if j == first:
                    self.remembered_local.append(name)
                elif j is None:
                    self.remembered_global.append(name)
            self.local_mem = {
                j: [rename_joints(x, {first: j, j: first}) for x in self.remembered_local] for j in joints
            }
            # the hot path (every successor's key): each joint's slots read by one C call
            self._place_getters = [_getter(self.local_places[j]) for j in joints]
            self._mem_getters = [_getter(self.local_mem[j]) for j in joints]
            self._global_place_getter = _getter(self.global_places)
            self._global_mem_getter = _getter(self.remembered_global)

    # -- valuation choices ----------------------------------------------------------------------
    def allowed(self, name: str, m: tuple[int, ...], current: Mapping[str, Value]) -> tuple[Value, ...]:
        sig = self.signal[name]
        rule = self.rules.get(name)
        if rule is None or sig.kind != "bool":
            return sig.values()
        now = bool(current[name])
        change = rule.fall if now else rule.rise
        scope = Scope(signals=current, places=dict(zip(self.pnames, m, strict=True)))
        may = True if change is None else bool(change.evaluate(scope))
        return (now, not now) if may else (now,)

    # -- canonical form -------------------------------------------------------------------------
    def local_vectors(self, m: tuple[int, ...], s: Mapping[str, Value]) -> list[tuple]:
        """Each joint's local state in joint order: its places' counts and its remembered values."""
        return [(pg(m), mg(s)) for pg, mg in zip(self._place_getters, self._mem_getters, strict=True)]

    def permute(
        self, m: tuple[int, ...], mem: Mapping[str, Value], order: list[str]
    ) -> tuple[tuple[int, ...], dict[str, Value]]:
        """Move joint ``order[i]`` to position ``joints[i]``: marking and remembered values."""
        rm = list(m)
        rmem = dict(mem)
        for dst, src in zip(self.joints, order, strict=True):
            if dst == src:
                continue
            for pd, ps in zip(self.local_places[dst], self.local_places[src], strict=True):
                rm[pd] = m[ps]
            for xd, xs in zip(self.local_mem[dst], self.local_mem[src], strict=True):
                rmem[xd] = mem[xs]
        return tuple(rm), rmem

    def canonical(self, m: tuple[int, ...], s: Mapping[str, Value]) -> tuple[tuple, list[str]]:
        """The canonical key and the joint order that produces it (sorted by local vector; equal vectors
        keep the joints' order, as the sort is stable)."""
        vecs = self.local_vectors(m, s)
        ranks = sorted(range(len(vecs)), key=vecs.__getitem__)
        key = (self._global_place_getter(m), self._global_mem_getter(s), tuple([vecs[i] for i in ranks]))
        return key, [self.joints[i] for i in ranks]


def _getter(items: Sequence[Any]) -> Callable[[Any], tuple]:
    """``lambda x: tuple(x[i] for i in items)`` as one C call (``itemgetter``)."""
    if len(items) == 0:
        return lambda _x: ()
    if len(items) == 1:
        only = items[0]
        return lambda x: (x[only],)
    return operator.itemgetter(*items)


def _choices(model: _Model, m: tuple[int, ...], current: dict[str, Value]):
    """Valuations to try from (m, current): all, or one per stabiliser orbit under symmetry."""
    if not model.symmetric:
        axes = [model.allowed(x, m, current) for x in model.chosen]
        for values in itertools.product(*axes):
            yield dict(zip(model.chosen, values, strict=True))
        return
    joints = model.joints
    vecs = model.local_vectors(m, current)
    groups: dict[tuple, list[str]] = {}
    for j, v in zip(joints, vecs, strict=True):
        groups.setdefault(v, []).append(j)
    glob_axes = [model.allowed(x, m, current) for x in model.global_signals]
    group_opts = []
    for members in groups.values():
        # joints with equal local vectors: only how many of them see each local valuation matters
        local_axes = [model.allowed(x, m, current) for x in model.local_signals[members[0]]]
        per_joint = list(itertools.product(*local_axes))
        group_opts.append(
            [
                (members, tuple(per_joint[i] for i in combo))
                for combo in itertools.combinations_with_replacement(range(len(per_joint)), len(members))
            ]
        )
    for gvals in itertools.product(*glob_axes):
        base = dict(zip(model.global_signals, gvals, strict=True))
        for combo in itertools.product(*group_opts):
            val = dict(base)
            for members, assignment in combo:
                for j, local in zip(members, assignment, strict=True):
                    val.update(zip(model.local_signals[j], local, strict=True))
            yield val


def explore_sampled(
    net: Net,
    *,
    max_states: int = DEFAULT_MAX_STATES,
    time_budget_s: float | None = None,
    symmetry: bool | str = "auto",
    monitors: Mapping[str, Expr] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> SampledSpace:
    """Explore the sampled semantics (module docstring). ``symmetry``: True (required; error if the
    check fails), False, or "auto" (used when the check passes and the net has more than 3 joints).
    ``progress(states, depth)`` is called at most every 0.1 s.

    ``monitors`` are sticky observer bits (name -> condition over places and signals): a bit turns true
    at the first sample whose marking after the step and signal values satisfy its condition, and stays
    true. They are part of the state, so a state says which conditions held on the path to it; an
    event marker of the rules ("first k where C[k]") is defined exactly when its bit is set. A bit named
    ``x[j]`` belongs to joint ``j`` and travels with it under symmetry.
    """
    start = time.perf_counter()
    deadline = None if time_budget_s is None else start + time_budget_s
    mons = tuple(sorted((monitors or {}).items()))
    reason = symmetry_check(net) if symmetry is not False else "disabled"
    if reason is None and mons:
        reason = _monitor_symmetry(net, mons)
    if symmetry is True and reason is not None:
        raise ModelError(f"net '{net.name}': joint symmetry cannot be used: {reason}")
    use_sym = reason is None and (symmetry is True or len(net.joints) > 3)
    if use_sym:
        try:
            return _explore(net, True, max_states, deadline, start, mons, progress)
        except _NotSymmetric as exc:
            if symmetry is True:
                raise ModelError(f"net '{net.name}': joint symmetry cannot be used: {exc}") from None
    return _explore(net, False, max_states, deadline, start, mons, progress)


def _monitor_symmetry(net: Net, monitors: tuple[tuple[str, Expr], ...]) -> str | None:
    joints = net.joints
    if any(joint_of(name, joints) is False for name, _ in monitors):
        return "a monitor refers to several joints"
    base = frozenset((name, renamed(e, {})) for name, e in monitors)
    for perm in generators(joints):
        if frozenset((rename_joints(n, perm), renamed(e, perm)) for n, e in monitors) != base:
            return "the monitors are not invariant under renaming the joints"
    return None


def _update_monitors(
    model: _Model, m: tuple[int, ...], val: Mapping[str, Value], old: Mapping[str, Value]
) -> dict[str, Value]:
    """The observer bits after a sample that ended in ``m`` under ``val``."""
    if not model.monitors:
        return {}
    scope = Scope(signals=val, places=dict(zip(model.pnames, m, strict=True)))
    return {
        name: bool(old.get(name, False)) or bool(fn(scope))  # type: ignore[arg-type]
        for name, fn in model.monitor_fns
    }


def _explore(
    net: Net,
    use_sym: bool,
    max_states: int,
    deadline: float | None,
    start: float,
    monitors: tuple[tuple[str, Expr], ...] = (),
    progress: Callable[[int, int], None] | None = None,
) -> SampledSpace:
    time_budget_s = None if deadline is None else deadline - start
    next_progress = start + _PROGRESS_S
    model = _Model(net, use_sym, monitors)
    for x in model.chosen:  # every value of an int signal is tried in every sample
        sig = model.signal[x]
        if sig.kind != "int" or sig.domain is None:
            continue
        low, high = sig.domain
        if high - low >= MAX_SIGNAL_VALUES:
            raise BudgetExceeded(
                f"signal '{x}' ranges over {high - low + 1:,} values ({low}..{high}); the "
                f"analysis tries each in every sample, at most {MAX_SIGNAL_VALUES:,}",
                hint="narrow the signal's domain",
            )
    diamond = _Diamond(net) if use_sym else None
    ready_cache: dict[tuple, list[FastTransition]] = {}
    guard_cache: dict[tuple, bool] = {}

    by_valuation: dict[tuple, tuple[tuple, list[FastTransition]]] = {}
    chosen = model.chosen

    def ready_for(val: Mapping[str, Value]) -> tuple[tuple, list[FastTransition]]:
        vkey = tuple(val[x] for x in chosen)
        hit = by_valuation.get(vkey)
        if hit is None:
            hit = by_valuation[vkey] = _ready_for(val)
        return hit

    def _ready_for(val: Mapping[str, Value]) -> tuple[tuple, list[FastTransition]]:
        gv = []
        for t in model.ordered:
            if t.guard is None:
                gv.append(True)
                continue
            key = (t.index, *(val[x] for x in t.guard_signals))
            ok = guard_cache.get(key)
            if ok is None:
                ok = bool(t.guard.evaluate(Scope(val)))
                guard_cache[key] = ok
            gv.append(ok)
        gvt = tuple(gv)
        ready = ready_cache.get(gvt)
        if ready is None:
            ready = [t for t, ok in zip(model.ordered, gvt, strict=True) if ok]
            ready_cache[gvt] = ready
            if diamond is not None:
                why = diamond.check(tuple(sorted(t.index for t in ready)))
                if why is not None:
                    raise _NotSymmetric(why)
        return gvt, ready

    def full(val_chosen: Mapping[str, Value]) -> dict[str, Value]:
        return {**model.fixed, **val_chosen}

    def key_of(m: tuple[int, ...], val: Mapping[str, Value]) -> tuple[tuple, list[str] | None]:
        """(state key, the joint order that makes (m, val) its representative, or None without symmetry)."""
        if not model.symmetric:
            return (m, tuple([val[x] for x in model.remembered])), None
        return model.canonical(m, val)

    def representative(
        m: tuple[int, ...], val: Mapping[str, Value], order: list[str] | None
    ) -> tuple[tuple[int, ...], dict[str, Value]]:
        """The state's marking and remembered signals, joints sorted by local vector (only for the states
        a key is new for: most successors reach a known state)."""
        mem = {x: val[x] for x in model.remembered}
        return (m, mem) if order is None else model.permute(m, mem, order)

    s0 = full({x: model.signal[x].initial for x in model.chosen})
    _, ready0 = ready_for(s0)
    m_init = tuple(p.initial for p in net.places)
    m0, _ = step_ready(net, ready0, m_init)
    val0 = {**s0, **_update_monitors(model, m0, s0, {})}
    k0, order0 = key_of(m0, val0)
    rm0, rmem0 = representative(m0, val0, order0)
    ids = {k0: 0}
    markings = [rm0]
    memory = [rmem0]
    parent = [-1]
    parent_choice: list[dict[str, Value] | None] = [None]
    depth = [0]
    edges: list[tuple[int, int, tuple[int, ...]]] = []
    edge_signals: list[tuple[Value, ...]] = []
    livelocks: list[tuple[int, dict[str, Value], str]] = []
    queue = deque([0])
    while queue:
        sid = queue.popleft()
        m, mem = markings[sid], memory[sid]
        current = full({**{x: model.signal[x].initial for x in model.chosen}, **mem})
        step_cache: dict[tuple, tuple[tuple[int, ...], tuple[int, ...]] | str] = {}
        locked: set[tuple] = set()
        for n_choice, val in enumerate(_choices(model, m, current), 1):
            if n_choice % 1024 == 0 and deadline is not None and time.perf_counter() > deadline:
                raise BudgetExceeded(
                    f"time budget of {time_budget_s:g} s exhausted after {len(markings)} "
                    f"sampled states, in the middle of {n_choice:,} signal valuations of "
                    "one",
                    hint="raise the budget, or check fewer signals or joints",
                )
            gvt, ready = ready_for(full(val))
            res = step_cache.get(gvt)
            if res is None:
                try:
                    res = step_ready(net, ready, m)
                except LivelockError as exc:
                    res = exc.message
                step_cache[gvt] = res
            if isinstance(res, str):
                if gvt not in locked:  # one finding per state and distinct guard vector
                    locked.add(gvt)
                    livelocks.append((sid, dict(val), res))
                continue
            m2, fired = res
            val2 = {**val, **_update_monitors(model, m2, full(val), mem)}
            k, order = key_of(m2, val2)
            did = ids.get(k)
            if did is None:
                did = len(markings)
                if did >= max_states:
                    raise BudgetExceeded(
                        f"sampled state space exceeds {max_states} states (BFS depth {depth[sid] + 1}, "
                        f"{len(edges)} edges so far)",
                        hint="raise --max-states, or check fewer joints",
                    )
                ids[k] = did
                rm, rmem = representative(m2, val2, order)
                markings.append(rm)
                memory.append(rmem)
                parent.append(sid)
                parent_choice.append(dict(val))
                depth.append(depth[sid] + 1)
                queue.append(did)
            edges.append((sid, did, fired))
            edge_signals.append(tuple(val[x] for x in chosen))
        if deadline is not None or progress is not None:
            now = time.perf_counter()
            if progress is not None and now >= next_progress:
                next_progress = now + _PROGRESS_S
                progress(len(markings), depth[sid])
            if deadline is not None and now > deadline:
                raise BudgetExceeded(
                    f"time budget of {time_budget_s:g} s exhausted after {len(markings)} sampled states",
                    hint="raise the budget, or check fewer joints",
                )
    return SampledSpace(
        net,
        tuple(markings),
        tuple(tuple(mm[x] for x in model.remembered) for mm in memory),
        model.remembered,
        tuple(edges),
        tuple(edge_signals),
        model.chosen,
        tuple(parent),
        tuple(parent_choice),
        tuple(depth),
        tuple(livelocks),
        use_sym,
        time.perf_counter() - start,
        monitors,
    )


# ---------------------------------------------------------------------------------------------------
# Witnesses and properties
# ---------------------------------------------------------------------------------------------------
def replay(
    space: SampledSpace, state: int, extra: Mapping[str, Value] | None = None
) -> tuple[tuple[WitnessSample, ...], tuple[int, ...]]:
    """A concrete sample sequence from the initial state to (an image under joint permutation of)
    ``state``, replayable with ``model.semantics.step``; then optionally one more sample ``extra``
    (given for the representative of ``state``). Returns the samples and the concrete marking."""
    chain = []
    s = state
    while s > 0:
        chain.append(s)
        s = space.parent[s]
    chain.reverse()
    choices = [space.parent_choice[c] for c in chain] + ([dict(extra)] if extra is not None else [])
    return replay_choices(space, choices)


def replay_choices(
    space: SampledSpace, choices: Sequence[Mapping[str, Value] | None]
) -> tuple[tuple[WitnessSample, ...], tuple[int, ...]]:
    """Replay concretely, from the initial state, one sample per valuation of ``choices``, each given for
    the representative state it leaves (as on the edges and in ``parent_choice``): any path of the
    explored graph, not only the BFS tree's. Returns the samples and the concrete marking."""
    from petrigrasp.model.semantics import step

    net = space.net
    model = _Model(net, space.symmetric, space.monitors)
    fixed = model.fixed
    s0 = {**fixed, **{x: model.signal[x].initial for x in model.chosen}}
    m = step(net, Marking(tuple(p.initial for p in net.places)), s0).marking.counts
    s0 = {**s0, **_update_monitors(model, m, s0, {})}
    mem = {x: s0[x] for x in model.remembered}
    samples: list[WitnessSample] = []
    for choice in choices:
        val = dict(choice or {})
        if space.symmetric:
            # the concrete state is a joint permutation of the representative: map the choice through it
            _, order = model.canonical(m, {**s0, **mem})
            perm = {model.joints[i]: order[i] for i in range(len(order))}
            val = {rename_joints(x, perm): v for x, v in val.items()}
        full_val = {**fixed, **val}
        res = step(net, Marking(m), full_val)
        samples.append(
            WitnessSample(
                {x: full_val[x] for x in model.chosen}, tuple(net.transitions[i].name for i in res.fired)
            )
        )
        m = res.marking.counts
        full_val = {**full_val, **_update_monitors(model, m, full_val, mem)}
        mem = {x: full_val[x] for x in model.remembered}
    return tuple(samples), m


def predecessors(space: SampledSpace) -> list[list[int]]:
    """For each state, the sources of its incoming edges (built once per space)."""
    pred = space.__dict__.get("_predecessors")
    if pred is None:
        pred = [[] for _ in range(space.n_states)]
        for a, b, _ in space.edges:
            pred[b].append(a)
        space.__dict__["_predecessors"] = pred
    return pred


def backward_closure(space: SampledSpace, targets: Iterable[int]) -> set[int]:
    """The states from which some state of ``targets`` is reachable (the targets included)."""
    pred = predecessors(space)
    seen = set(targets)
    todo = list(seen)
    while todo:
        for y in pred[todo.pop()]:
            if y not in seen:
                seen.add(y)
                todo.append(y)
    return seen


def analyse_sampled(space: SampledSpace) -> SampledProperties:
    net = space.net
    n = space.n_states
    names = [t.name for t in net.transitions]
    succ: list[list[int]] = [[] for _ in range(n)]
    fired_any: set[int] = set()
    for a, b, fired in space.edges:
        succ[a].append(b)
        fired_any.update(fired)
    # terminal (the generalised deadlock): no state with a different marking is reachable
    moving = backward_closure(
        space, (a for a in range(n) if any(space.markings[b] != space.markings[a] for b in succ[a]))
    )
    terminal_states = [a for a in range(n) if a not in moving]
    seen_markings: dict[tuple[int, ...], int] = {}
    for a in terminal_states:  # BFS order: the first state of each marking has the shortest witness
        seen_markings.setdefault(space.markings[a], a)
    witnesses: dict[int, SampledWitness] = {}

    def witness_of(a: int) -> SampledWitness:
        if a not in witnesses:
            samples, concrete = replay(space, a)
            witnesses[a] = SampledWitness(net.marking_dict(Marking(concrete)), samples)
        return witnesses[a]

    term = [witness_of(a) for _mk, a in sorted(seen_markings.items(), key=lambda kv: kv[1])]

    # orbits of transitions under symmetry: fired on an edge of some representative
    def orbit(i: int) -> str:
        return template_name(names[i], net.joints) if space.symmetric else names[i]

    fired_orbits = {orbit(i) for i in fired_any}
    dead = tuple(nm for i, nm in enumerate(names) if orbit(i) not in fired_orbits)
    # liveness: every bottom SCC fires the transition (orbit)
    comp = _sccs(succ)
    n_comp = max(comp) + 1 if comp else 0
    bottom = [True] * n_comp
    comp_fired: list[set[str]] = [set() for _ in range(n_comp)]
    for a, b, fired in space.edges:
        if comp[a] != comp[b]:
            bottom[comp[a]] = False
        else:
            comp_fired[comp[a]].update(orbit(i) for i in fired)
    # for each orbit that is not live: the first state (BFS order: a shortest witness) of a bottom SCC
    # in which it never fires
    first_of = [n] * n_comp
    for a in range(n - 1, -1, -1):
        first_of[comp[a]] = a
    stuck_at: dict[str, int] = {}
    all_orbits = {orbit(i) for i in range(len(names))}
    for c in sorted((c for c in range(n_comp) if bottom[c]), key=first_of.__getitem__):
        for o in all_orbits - comp_fired[c]:
            stuck_at.setdefault(o, first_of[c])
    non_live = {nm: witness_of(stuck_at[orbit(i)]) for i, nm in enumerate(names) if orbit(i) in stuck_at}
    local = space.symmetric and any(template_name(nm, net.joints) != nm for nm in names)
    live: bool | None = not non_live if not local or non_live else None
    back_home = backward_closure(space, (0,)) if n else set()
    away = next((a for a in range(n) if a not in back_home), None)
    bounds = [max((mk[p] for mk in space.markings), default=0) for p in range(len(net.places))]
    unsafe = next((a for a in range(n) if max(space.markings[a], default=0) > 1), None)
    unsafe_w = None if unsafe is None else witness_of(unsafe)
    locks = []
    for sid, val, msg in space.livelocks[:20]:
        samples, concrete = replay(space, sid)
        locks.append(LivelockFinding(net.marking_dict(Marking(concrete)), samples, val, msg))
    return SampledProperties(
        net=net.name,
        states=n,
        edges=space.n_edges,
        symmetric=space.symmetric,
        terminal=bool(terminal_states),
        terminal_markings=tuple(term),
        terminal_states=tuple(terminal_states),
        quasi_live=not dead,
        dead_transitions=dead,
        live=live,
        non_live=non_live,
        one_safe=max(bounds, default=0) <= 1,
        unsafe_witness=unsafe_w,
        reversible=away is None,
        irreversible_witness=None if away is None else witness_of(away),
        place_bounds={p.name: b for p, b in zip(net.places, bounds, strict=True)},
        max_tokens_place=max(bounds, default=0),
        max_tokens_marking=max((sum(mk) for mk in space.markings), default=0),
        livelocks=tuple(locks),
    )


def _sccs(succ: list[list[int]]) -> list[int]:
    """Tarjan's algorithm (``properties.tarjan``); component ids in the order components are completed."""
    from petrigrasp.analysis.properties import tarjan

    indptr, dst = [0], []
    for targets in succ:
        dst.extend(targets)
        indptr.append(len(dst))
    return tarjan(len(succ), indptr, dst)[1].tolist()


def describe_samples(samples: Sequence[object]) -> tuple[str, ...]:
    """One line per sample of a sampled witness: the true signals (and other values), then what fired."""
    out = []
    for s in samples:
        signals = s.signals  # type: ignore[attr-defined]
        on = sorted(n for n, v in signals.items() if v is True)
        other = sorted(f"{n}={v}" for n, v in signals.items() if not isinstance(v, bool))
        fired = " ".join(s.fired) if s.fired else "nothing fires"  # type: ignore[attr-defined]
        out.append(f"signals {{{', '.join(on + other)}}}: {fired}")
    return tuple(out)


def sampled_witness(space: SampledSpace, state: int) -> Witness:
    """A replayable witness to ``state`` of a sampled space (concrete, also under joint symmetry)."""
    samples, concrete = replay(space, state)
    return Witness(space.net.marking_dict(Marking(concrete)), describe_samples(samples))
