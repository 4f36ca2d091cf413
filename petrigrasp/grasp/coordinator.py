"""The low-level finger coordination of Fig. 1: contact C[k] -> grasp phase (net) -> modified references.

At each sample k (counted from 1, as in the paper; row k - 1 of the plan arrays):

1. read the contact vector C[k] of the participating joints (and, if given, measurements such as M_z);
2. compute the signals the rules define (``release``, ``timeout``) from the plan, the parameters, the
   markers of earlier samples and the marking before the step; a signal that reads an undefined marker
   is false;
3. step the net (sampled semantics: fire until stable, ``model.semantics.step``);
4. update the markers: event markers (k_RC, k_SP3, k_SP5) take k the first time their condition holds on
   the new marking and signals; plan markers (k_PC, k_PDE at the start, k_EQ once k_RC is known) search
   the plan;
5. evaluate the rule of each participating joint's phase: phi_s[k], M_s[k] (Table I). Joints that do not
   participate keep their reference phi_r[k], M_r[k].

Everything is recorded in a ``RunTrace``; marking the net's failure place emits the paper's "phase 3 not
reached" feedback as an event, as does a run that ends without all joints having been in phase 3.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from petrigrasp.analysis.result import CheckResult
from petrigrasp.errors import EXIT_VIOLATED, InputError, ModelError, PetrigraspError
from petrigrasp.grasp.trace import PHASE3_NOT_REACHED, Event, RunTrace, SampleRecord
from petrigrasp.grasp.values import ArrayValue
from petrigrasp.model.compiled import Compiler, Fn
from petrigrasp.model.expr import Expr, UnboundValue, Value, walk
from petrigrasp.model.net import Marking, Net
from petrigrasp.model.rules import (
    Context,
    Defined,
    Marker,
    MarkerRef,
    Measured,
    Now,
    OutOfPlan,
    PhaseRule,
    RuleEvaluationError,
    Rules,
    Traj,
    Undefined,
    Var,
    marker_requirements,
)
from petrigrasp.model.semantics import FastTransition, fast_transitions, step_ready


class CoordinationRefused(PetrigraspError):
    """The net failed its checks and the coordinator was not forced to run it (exit code 1); ``check`` is
    the failed check, for the front end to report."""

    exit_code = EXIT_VIOLATED

    def __init__(self, message: str, check: CheckResult | None = None) -> None:
        super().__init__(message)
        self.check = check


@dataclass(frozen=True, eq=False)
class References(ArrayValue):
    """The output of one sample: modified references for every joint of the plan (Fig. 1, w_s)."""

    k: int
    phi_s: np.ndarray  # rad, all joints
    M_s: np.ndarray  # Nm, all joints
    phases: tuple[int, ...]  # participating joints


class _Stepped(NamedTuple):
    """One net step's outcome, as every sample that repeats its marking and signals reuses it."""

    marking: Marking
    fired: tuple[str, ...]  # transition names in firing order
    places: dict[str, int]  # the new marking by place name (read by rules and markers; never written)
    phases: tuple[int, ...]  # each joint's phase (index into the rules' phases)


class Coordinator:
    """Net + rules + plan -> modified references, one sample at a time.

    ``plan_phi_r`` and ``plan_M_r`` are (k_max, len(joints)) arrays: row k - 1 holds phi_r[k], M_r[k].
    ``participating`` names the plan joints the net coordinates, in the order of the net's joints
    (default: the net's joint names, which must be plan joints). ``params`` overrides rule parameters
    (SI units). ``check`` is the net's ``petrigrasp check`` (with its rules): a net that failed it is
    refused unless ``force``.
    """

    def __init__(
        self,
        net: Net,
        rules: Rules,
        plan_phi_r: np.ndarray,
        plan_M_r: np.ndarray,
        joints: Sequence[str],
        t_a_s: float,
        params: Mapping[str, float] | None = None,
        *,
        participating: Sequence[str] | None = None,
        contact_signal: str = "C",
        failure_place: str = "failed",
        check: CheckResult | None = None,
        force: bool = False,
    ) -> None:
        if check is not None and check.exit_code != 0 and not force:
            raise CoordinationRefused(
                f"net '{net.name}' failed its checks; refusing to coordinate with it "
                "(--force runs it anyway)",
                check,
            )
        if rules.net != net.name:
            raise InputError(f"rules '{rules.name}' are for net '{rules.net}', not '{net.name}'")
        self.net, self.rules = net, rules
        self.joints = tuple(joints)
        self.t_a_s = float(t_a_s)
        if not self.t_a_s > 0:
            raise InputError(f"sample time t_a must be positive, got {t_a_s}")
        phi = np.array(plan_phi_r, dtype=float)
        M = np.array(plan_M_r, dtype=float)
        if phi.ndim != 2 or phi.shape != M.shape or phi.shape[1] != len(self.joints) or phi.shape[0] < 1:
            raise InputError(
                f"plan arrays must both be (k_max, {len(self.joints)}) for joints "
                f"{self.joints}; got {phi.shape} and {M.shape}"
            )
        if not (np.isfinite(phi).all() and np.isfinite(M).all()):
            raise InputError("plan arrays contain NaN or infinite values")
        phi.setflags(write=False)
        M.setflags(write=False)
        self.phi_r, self.M_r = phi, M
        self.k_max = phi.shape[0]
        self.net_joints = net.joints
        if not self.net_joints:
            raise InputError(f"net '{net.name}' is not a template over joints; it cannot coordinate")
        part = tuple(participating) if participating is not None else self.net_joints
        if len(part) != len(self.net_joints):
            raise InputError(f"{len(part)} participating joints for a net over {len(self.net_joints)}")
        missing = [p for p in part if p not in self.joints]
        if missing:
            raise InputError(
                f"participating joint(s) {', '.join(missing)} are not joints of the plan "
                f"({', '.join(self.joints)})"
            )
        self.participating = part
        self._cols = np.array([self.joints.index(p) for p in part], dtype=np.int64)
        self._plan = {"phi_r": phi[:, self._cols], "M_r": M[:, self._cols]}
        self.params = rules.param_values(params)
        self.contact_signal = contact_signal
        self._check_net()
        self.failure_place = failure_place if failure_place in net.place_index else None
        self._phase_cells = [
            [net.place_index[f"{p.family}[{nj}]"] for p in rules.phases] for nj in self.net_joints
        ]
        self._compile()
        self.reset()

    def _compile(self) -> None:
        """Everything evaluated every sample, prepared once: rule expressions and guards compiled to Python
        functions (``model.compiled``: parameters folded in, the plan as nested lists), the net's
        transitions for the fast step."""
        plan_rows = {name: a.tolist() for name, a in self._plan.items()}
        compiler = Compiler(
            params=self.params, joints=self.net_joints, plan=plan_rows, k_max=self.k_max, t_a_s=self.t_a_s
        )
        self._signal_fns = [(s, compiler.compile(s.value)) for s in self.rules.signals]
        self._marker_fns = {m.name: compiler.compile(m.condition) for m in self.rules.markers}
        self._phase_fns = [(compiler.compile(p.phi), compiler.compile(p.M)) for p in self.rules.phases]
        self._transitions = fast_transitions(self.net)
        self._guards: dict[int, Fn | None] = {
            ft.index: None if ft.guard is None else compiler.compile(ft.guard) for ft in self._transitions
        }
        self._place_names = tuple(p.name for p in self.net.places)
        self._transition_names = tuple(t.name for t in self.net.transitions)
        self._phi_rows, self._M_rows = self.phi_r.tolist(), self.M_r.tolist()
        self._col_list = [int(c) for c in self._cols]
        self._signal_names = tuple(s.name for s in self.net.signals)
        # A net whose guards read only the sample's signals and marking steps the same way whenever those
        # repeat (most samples of a grasp): its steps are remembered by (marking, signal values).
        self._step_memo: dict[tuple[tuple[int, ...], tuple[Value, ...]], _Stepped] | None
        self._step_memo = (
            {} if all(t.guard is None or _reads_sample_only(t.guard) for t in self._transitions) else None
        )

    # -- set-up ------------------------------------------------------------------------------------
    def _check_net(self) -> None:
        net, rules = self.net, self.rules
        for p in rules.phases:
            for nj in self.net_joints:
                if f"{p.family}[{nj}]" not in net.place_index:
                    raise InputError(
                        f"rules '{rules.name}': phase '{p.family}' has no place for joint '{nj}'"
                    )
        computed = {s.name for s in rules.signals}
        self._contact_names = [f"{self.contact_signal}[{nj}]" for nj in self.net_joints]
        for s in net.signals:
            source = s.family if s.family is not None else s.name
            if source in computed or s.name in self._contact_names:
                continue
            raise InputError(
                f"net signal '{s.name}' has no source: it is not the contact "
                f"'{self.contact_signal}[j]' and rules '{rules.name}' do not compute it "
                f"(add 'signal {source} = ...')"
            )
        for name in self._contact_names:
            if name not in net.signal_index:
                raise InputError(
                    f"net '{net.name}' declares no contact signal '{name}' "
                    f"('signal {self.contact_signal}[j in J]: bool')"
                )

    def reset(self) -> None:
        """Back to k = 0: the initial marking, only the plan markers known."""
        n = len(self.net_joints)
        self._k = 0
        self._marking: Marking = self.net.initial_marking
        self._places_now: dict[str, int] = dict(zip(self._place_names, self._marking.counts, strict=True))
        self._records: list[SampleRecord] = []
        self._events: list[Event] = []
        self._failed_marked = False
        self.joint_markers: dict[str, list[int | None]] = {
            m.name: [None] * n for m in self.rules.markers if m.scope == "joint"
        }
        self.global_markers: dict[str, int | None] = {
            m.name: None for m in self.rules.markers if m.scope == "global"
        }
        self._searched: dict[str, list[bool]] = {
            m.name: [False] * (n if m.scope == "joint" else 1) for m in self.rules.markers if m.kind == "plan"
        }
        self._pending: list[tuple[Marker, int | None]] = [  # markers still to define, dependency order
            (m, j) for m in self.rules.markers for j in (range(n) if m.scope == "joint" else [None])
        ]
        self._ctx = ctx = self._context(0, {}, None)
        self._update_markers(ctx, 0, [])
        needed = set().union(*marker_requirements(self.rules).values())
        for m in self.rules.markers:
            if m.kind == "plan" and m.name in needed and all(self._searched[m.name]):
                values = self.joint_markers[m.name] if m.scope == "joint" else [self.global_markers[m.name]]
                for i, v in enumerate(values):
                    if v is None:
                        who = f" for joint '{self.participating[i]}'" if m.scope == "joint" else ""
                        raise InputError(
                            f"the plan defines no {m.name}{who}: no k in 1..{self.k_max} with "
                            f"{m.condition}; a joint whose plan lacks it cannot participate"
                        )

    def _context(
        self,
        k: int,
        signals: Mapping[str, Value],
        places: Mapping[str, int] | None,
        measured: Mapping[str, np.ndarray] | None = None,
    ) -> Context:
        return Context(
            k,
            None,
            self.net_joints,
            self._plan,
            self.k_max,
            self.t_a_s,
            self.params,
            self.joint_markers,
            self.global_markers,
            signals,
            places,
            measured or {},
            {},
        )

    # -- one sample ----------------------------------------------------------------------------------
    @property
    def k(self) -> int:
        """The last sample stepped (0 before the first)."""
        return self._k

    @property
    def marking(self) -> Marking:
        return self._marking

    def step(
        self,
        contact: Sequence[bool] | np.ndarray,
        measured: Mapping[str, Sequence[float] | np.ndarray] | None = None,
        t_s: float | None = None,
        plant_sample: object = None,
    ) -> References:
        """Sample k = previous + 1. ``contact`` holds C[k] for the participating joints (or for every
        plan joint; the participating ones are taken). ``measured`` likewise, e.g. ``{"M_z": ...}``."""
        k = self._k + 1
        if k > self.k_max:
            raise InputError(f"sample {k} is beyond the plan (k_max = {self.k_max})")
        c: list[bool] = self._select(contact, "contact", bool).tolist()
        meas = {name: self._select(v, name, float).tolist() for name, v in (measured or {}).items()}
        signals: dict[str, Value] = dict(zip(self._contact_names, c, strict=True))
        counts = self._marking.counts
        ctx = self._ctx
        ctx.k, ctx.joint, ctx.vars = k, None, {}
        ctx.signals, ctx.measured = signals, meas
        ctx.places = self._places_now
        for s, fn in self._signal_fns:  # computed signals, in declaration order
            if s.scope == "joint":
                for j, nj in enumerate(self.net_joints):
                    ctx.joint = j
                    signals[f"{s.name}[{nj}]"] = _signal_value(fn, ctx)
                ctx.joint = None
            else:
                signals[s.name] = _signal_value(fn, ctx)
        memo = self._step_memo
        key = (counts, tuple(signals.values()))
        stepped = memo.get(key) if memo is not None else None
        if stepped is None:
            stepped = self._step_net(k, counts, ctx)
            if memo is not None and len(memo) < _STEP_MEMO_SIZE:
                memo[key] = stepped
        self._marking, fired, ctx.places, phase_idx = stepped
        after = self._marking.counts
        self._places_now = ctx.places
        defined: list[tuple[str, str | None, int]] = []
        if self._pending:
            self._update_markers(ctx, k, defined)
        phi_s = self._phi_rows[k - 1].copy()  # every plan joint: the ones not participating keep phi_r
        M_s = self._M_rows[k - 1].copy()
        phases = self.rules.phases
        numbers = []
        for j, pi in enumerate(phase_idx):
            phi_fn, M_fn = self._phase_fns[pi]
            ctx.joint = j
            col = self._col_list[j]
            phi_s[col] = self._output(phi_fn, ctx, phases[pi], "phi", j, k)
            M_s[col] = self._output(M_fn, ctx, phases[pi], "M", j, k)
            numbers.append(phases[pi].number)
        self._k = k
        self._note_failure(k, fired)
        record = SampleRecord(
            k=k,
            t_s=float(t_s) if t_s is not None else k * self.t_a_s,
            contact=tuple(c),
            signals=tuple([signals.get(name, False) for name in self._signal_names]),
            phases=tuple(numbers),
            phase_places=tuple([phases[pi].family for pi in phase_idx]),
            fired=fired,
            marking=after,
            phi_s=tuple(phi_s),
            M_s=tuple(M_s),
            defined=tuple(defined),
            plant=plant_sample,
        )
        self._records.append(record)
        refs = np.array([phi_s, M_s])  # one read-only array; phi_s and M_s are its rows (read-only views)
        refs.setflags(write=False)
        return References(k, refs[0], refs[1], record.phases)

    def _step_net(self, k: int, counts: tuple[int, ...], ctx: Context) -> _Stepped:
        """The net's sampled step from ``counts`` under the sample's signals in ``ctx``."""
        guard_of, decided = self._guards, dict[int, bool]()

        def allowed(ft: FastTransition) -> bool:  # a guard is evaluated only where the arcs are enabled
            ok = decided.get(ft.index)
            if ok is None:
                guard = guard_of[ft.index]
                try:
                    ok = decided[ft.index] = guard is None or bool(guard(ctx))
                except UnboundValue as exc:
                    raise ModelError(
                        f"sample {k}: transition '{self.net.transitions[ft.index].name}': {exc.message}"
                    ) from None
            return ok

        after, fired = step_ready(self.net, self._transitions, counts, allowed=allowed)
        return _Stepped(
            Marking(after),
            tuple(self._transition_names[i] for i in fired),
            dict(zip(self._place_names, after, strict=True)),
            self._phase_of_joints(k, after),
        )

    def _select(
        self, values: Sequence[float] | Sequence[bool] | np.ndarray, what: str, dtype: type
    ) -> np.ndarray:
        a: np.ndarray = np.asarray(values, dtype=dtype)
        if a.shape == (len(self.participating),):
            return a
        if a.shape == (len(self.joints),):
            return a[self._cols]
        raise InputError(
            f"{what}: expected {len(self.participating)} values (participating joints) or "
            f"{len(self.joints)} (all joints), got shape {a.shape}"
        )

    def _update_markers(self, ctx: Context, k: int, defined: list[tuple[str, str | None, int]]) -> None:
        pending: list[tuple[Marker, int | None]] = []
        for m, j in self._pending:  # dependency order: a marker defined here is seen by the later ones
            ctx.joint = j
            if m.kind == "event":
                if k == 0:
                    pending.append((m, j))
                    continue
                ctx.vars = {m.var: k}
                try:
                    hit: int | None = k if self._marker_fns[m.name](ctx) else None
                except (Undefined, OutOfPlan):
                    hit = None
                if hit is None:
                    pending.append((m, j))
                    continue
            else:
                if not self._inputs_defined(m.depends, j):
                    pending.append((m, j))
                    continue
                hit, complete = self._search(self._marker_fns[m.name], m.var, ctx)
                self._searched[m.name][0 if j is None else j] = complete
                if hit is None:
                    if not complete:  # it reads a marker not yet defined: search again later
                        pending.append((m, j))
                    continue
            if j is None:
                self.global_markers[m.name] = hit
            else:
                self.joint_markers[m.name][j] = hit
            defined.append((m.name, None if j is None else self.net_joints[j], hit))
        self._pending = pending
        ctx.joint, ctx.vars = None, {}

    def _inputs_defined(self, markers: frozenset[str], j: int | None) -> bool:
        for d in markers:
            if d in self.global_markers:
                if self.global_markers[d] is None:
                    return False
            elif j is None:
                if any(v is None for v in self.joint_markers[d]):
                    return False
            elif self.joint_markers[d][j] is None:
                return False
        return True

    def _search(self, cond: Fn, var: str, ctx: Context) -> tuple[int | None, bool]:
        """first var in 1..k_max where cond (a plan marker); (None, False) while a marker it reads is
        undefined, (None, True) if the plan has no such sample."""
        for kk in range(1, self.k_max + 1):
            ctx.vars = {var: kk}
            try:
                if cond(ctx):
                    return kk, True
            except OutOfPlan:
                continue
            except Undefined:
                return None, False
        return None, True

    def _phase_of_joints(self, k: int, counts: tuple[int, ...]) -> tuple[int, ...]:
        """Each joint's phase (index into the rules' phases): the one phase place holding its token."""
        out = []
        for j, cells in enumerate(self._phase_cells):
            marked = [i for i, p in enumerate(cells) if counts[p]]
            if len(marked) != 1:
                where = ", ".join(self.rules.phases[i].family for i in marked) or "no phase"
                raise ModelError(
                    f"sample {k}: joint '{self.net_joints[j]}' is in {len(marked)} phases "
                    f"({where}) of net '{self.net.name}'; each joint must be in exactly one"
                )
            out.append(marked[0])
        return tuple(out)

    def _output(self, fn: Fn, ctx: Context, rule: PhaseRule, target: str, j: int, k: int) -> float:
        try:
            return float(fn(ctx))
        except Undefined as exc:
            raise RuleEvaluationError(
                f"sample {k}: the rule of phase '{rule.family}' for joint '{self.net_joints[j]}' reads "
                f"marker '{exc.marker}', which is not defined on the path the run took",
                rule.span,
                source=self.rules.source,
            ) from None
        except OutOfPlan as exc:
            raise RuleEvaluationError(
                f"sample {k}: the rule of phase '{rule.family}' ({target}) for joint '{self.net_joints[j]}' "
                f"reads {exc.name}[{exc.index}], outside 1..{exc.k_max}; clamp(...) the index",
                rule.span,
                source=self.rules.source,
            ) from None

    def _note_failure(self, k: int, fired: tuple[str, ...]) -> None:
        if self.failure_place is None or self._failed_marked:
            return
        if self._marking.counts[self.net.place_index[self.failure_place]] > 0:
            self._failed_marked = True
            why = ", ".join(fired) or "initial marking"
            self._events.append(
                Event(k, PHASE3_NOT_REACHED, f"place '{self.failure_place}' marked at sample {k} ({why})")
            )

    # -- the run -------------------------------------------------------------------------------------
    def trace(self, final_plant: object = None) -> RunTrace:
        """The run so far as a frozen ``RunTrace``."""
        markers: dict[str, int | tuple[int | None, ...] | None] = dict(self.global_markers)
        markers.update({n: tuple(v) for n, v in self.joint_markers.items()})
        return RunTrace(
            self.joints,
            self.participating,
            self.net_joints,
            tuple(s.name for s in self.net.signals),
            tuple(p.name for p in self.net.places),
            tuple(self._records),
            tuple(self._events),
            markers,
            self.phi_r,
            self.M_r,
            self.t_a_s,
            final_plant,
        )

    def finish(self, final_plant: object = None) -> RunTrace:
        """End of the run: if phase 3 was never reached by all joints together and no failure was
        reported, report it now; return the trace."""
        grasp_numbers = {3}
        reached = any(all(n in grasp_numbers for n in r.phases) for r in self._records)
        if not reached and not any(e.kind == PHASE3_NOT_REACHED for e in self._events):
            self._events.append(
                Event(
                    self._k,
                    PHASE3_NOT_REACHED,
                    f"the run ended at sample {self._k} without all joints in phase 3",
                )
            )
        return self.trace(final_plant)


_STEP_MEMO_SIZE = 4096  # distinct (marking, signals) pairs remembered; numeric signals could vary forever
_SAMPLE_BOUND = (Now, Var, MarkerRef, Defined, Traj, Measured)  # what a guard may read beside the sample


def _reads_sample_only(e: Expr) -> bool:
    """Whether ``e`` reads nothing but the sample's signals and marking (and constants)."""
    return not any(isinstance(node, _SAMPLE_BOUND) for node in walk(e))


def _signal_value(fn: Fn, ctx: Context) -> Value:
    """A computed signal; one that reads an undefined marker or outside the plan is false."""
    try:
        v = fn(ctx)
    except (Undefined, OutOfPlan):
        return False
    return bool(v) if isinstance(v, bool | np.bool_) else v
