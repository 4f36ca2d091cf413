"""``check``: explore, analyse, and decide which required properties are violated.

Two paths fill one ``CheckResult``:

- **P/T nets** (no guards): the reachability graph within ``max_states``. If that budget runs out on a
  monotone net that no P-semiflow bounds, Karp-Miller decides boundedness (an unbounded net is a
  violation with a pumping witness, exit 1); otherwise the answer is "budget exhausted" (exit 3) with
  how far the exploration got.
- **Nets with signals**, or any net checked with extensions: the sampled state space the coordinator
  executes (``analysis.sampled``). Extensions (``CheckExtension``) add their own findings over that
  space; the grasp application plugs its coordination checks in this way, so the library never imports
  the application.

One table, ``REQUIREMENT_CHECKS``, turns the answers of either path into violations of the required
properties (``--require``). A required property that a path could not decide makes the check
incomplete (exit 3), never a silent pass.

Queries (``analysis.query``) are answered over the same state space: the net's own ``property``
statements, which are required like the properties above (a false one is a violation with its witness
or counterexample), and the options' ``formulas`` (``--formulas``), which are answered only.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Protocol

from petrigrasp.analysis.result import (
    OUT_OF_TIME,
    REQUIREMENTS,
    CheckOptions,
    CheckResult,
    Deadlock,
    ExtensionReport,
    FormulaAnswer,
    Pumping,
    SampledSummary,
    Semiflows,
    StateSpaceSummary,
    Violation,
    Witness,
)
from petrigrasp.errors import BudgetExceeded
from petrigrasp.model.net import Net, quote

if TYPE_CHECKING:  # pragma: no cover - annotations only: a P/T check never imports the sampled path
    from petrigrasp.analysis.coverability import Coverability
    from petrigrasp.analysis.properties import Properties
    from petrigrasp.analysis.sampled import SampledSpace, SampledWitness
    from petrigrasp.analysis.statespace import StateSpace, UnboundedNet
    from petrigrasp.model.expr import Expr
    from petrigrasp.model.formula import Query

KARP_MILLER_MAX_NODES = 200_000
KARP_MILLER_TIME_S = 30.0
# after the exploration found an unbounded place: the search that completes the list of them
KARP_MILLER_AFTER_WITNESS_NODES = 20_000
KARP_MILLER_AFTER_WITNESS_S = 2.0
# Before the exploration of a small monotone net: Karp-Miller within a budget that a bounded net of this
# size rarely needs, so an unbounded one is answered at once instead of after the whole state budget.
EARLY_KARP_MILLER_PLACES = 32
EARLY_KARP_MILLER_NODES = 2_000
EARLY_KARP_MILLER_TIME_S = 0.2


class CheckExtension(Protocol):
    """Checks a client adds to the sampled path (the grasp application's coordination checks).

    ``implies`` are requirements always enforced with the extension; ``monitors`` are observer bits the
    exploration keeps (name -> predicate over signals and places, sticky once true); ``check`` returns
    the extension's findings and the violations it finds.
    """

    @property
    def name(self) -> str: ...

    @property
    def implies(self) -> frozenset[str]: ...

    def monitors(self) -> Mapping[str, Expr]: ...

    def check(
        self, space: SampledSpace, terminal: Sequence[int], witness: Callable[[int], Witness]
    ) -> tuple[ExtensionReport, list[Violation]]: ...


# -- the one table of requirements -------------------------------------------------------------------
def _bounded(r: CheckResult) -> Violation | None:
    if r.bounded is not False:
        return None
    message = f"unbounded places: {', '.join(map(quote, r.unbounded_places))}"
    w = r.pumping
    if w is None:
        return Violation("bounded", message)
    message += (
        f"; after {' '.join(map(quote, w.prefix)) or '(nothing)'}, repeating "
        f"{' '.join(map(quote, w.repeat))} adds tokens to {', '.join(map(quote, w.pumped))} "
        "each time"
    )
    sequence = (*w.prefix, *w.repeat)
    return Violation("bounded", message, Witness(_reached(r.net, sequence), sequence))


def _reached(net: Net, sequence: Sequence[str]) -> dict[str, int]:
    """The marking ``sequence`` (transition names, fireable in order from the initial marking) reaches."""
    from petrigrasp.model.semantics import fire

    m = net.initial_marking
    for name in sequence:
        m = fire(net, m, name)
    return net.marking_dict(m)


def _deadlock_free(r: CheckResult) -> Violation | None:
    d = r.deadlock
    if d is None or not d.found:
        return None
    what = "markings outside the declared final ones" if r.net.final is not None else "markings"
    if r.semantics == "sampled":
        stuck = _count(d.unexpected, "terminal", what)
        return Violation(
            "deadlock-free", f"{stuck}: the controller is stuck whatever the environment does", d.witness
        )
    return Violation("deadlock-free", f"{_count(d.unexpected, 'reachable dead', what)}", d.witness)


def _count(n: int, adjective: str, what: str) -> str:
    """'1 terminal marking', '2 terminal markings outside the declared final ones'."""
    if n == 1:
        what = what.replace("markings", "marking", 1)
    return f"{n} {adjective} {what}"


def _live(r: CheckResult) -> Violation | None:
    if r.live is not False:
        return None
    name, w = next(iter(r.non_live.items()))
    return Violation(
        "live",
        f"{len(r.non_live)} transitions are not live; {quote(name)} can never fire again after the witness",
        w,
    )


def _quasi_live(r: CheckResult) -> Violation | None:
    if r.quasi_live is not False:
        return None
    return Violation("quasi-live", "dead transitions: " + ", ".join(map(quote, r.dead_transitions)))


def _safe(r: CheckResult) -> Violation | None:
    if r.one_safe is not False:
        return None
    return Violation("safe", "a reachable marking puts more than one token in a place", r.unsafe_witness)


def _reversible(r: CheckResult) -> Violation | None:
    if r.reversible is not False:
        return None
    return Violation(
        "reversible", "the initial marking cannot be reached again from the witness", r.irreversible_witness
    )


_Rule = tuple[Callable[[CheckResult], Violation | None], Callable[[CheckResult], object]]
# name -> (the violation or None; the answer it reads, None when undecided)
REQUIREMENT_CHECKS: dict[str, _Rule] = {
    "bounded": (_bounded, lambda r: r.bounded),
    "deadlock-free": (_deadlock_free, lambda r: r.deadlock),
    "live": (_live, lambda r: r.live),
    "quasi-live": (_quasi_live, lambda r: r.quasi_live),
    "safe": (_safe, lambda r: r.one_safe),
    "reversible": (_reversible, lambda r: r.reversible),
}
assert tuple(REQUIREMENT_CHECKS) == REQUIREMENTS


def _decide(r: CheckResult, extra: Sequence[Violation] = ()) -> CheckResult:
    """The result with its violations (required properties, the net's own properties, then the
    extensions') and, when a required property is undecided while nothing else ran out, the message
    that makes the check incomplete."""
    violations: list[Violation] = []
    undecided: list[str] = []
    for name in REQUIREMENTS:
        if name not in r.required:
            continue
        violation, answer = REQUIREMENT_CHECKS[name]
        v = violation(r)
        if v is not None:
            violations.append(v)
        elif answer(r) is None:
            undecided.append(name)
    for a in r.properties:
        if a.value is False:
            violations.append(_property_violation(a))
        elif a.value is None:
            undecided.append(f"property {a.id}")
    reasons: dict[str, str] = {}
    if r.budget_message is None:  # what a budget left open is said by the budget's message
        for name in undecided:
            reasons[name] = _why_undecided(r, name)
    return replace(r, violations=(*violations, *extra), undecided=reasons)


def _why_undecided(r: CheckResult, name: str) -> str:
    if name == "live" and r.sampled is not None and r.sampled.symmetric:
        return "transitions of one joint are explored up to joint symmetry"
    if r.bounded is False and r.state_space is None:
        return (
            "the net is unbounded, so its reachable markings are infinitely many, and neither its "
            "structure nor its P-semiflows settle it"
        )
    return "the analysis did not answer it"


def _property_violation(a: FormulaAnswer) -> Violation:
    message = f"{a.formula} does not hold"
    if a.loop is not None:
        sep = " | " if any(" " in x for x in a.loop) else " "  # samples of a signal net are sentences
        message += f"; the counterexample then repeats forever: {sep.join(a.loop)}"
    elif a.note:
        message += f" ({a.note})"
    return Violation(f"property {a.id}", message, a.witness)


# -- queries: the net's properties and --formulas ------------------------------------------------------
def _queries(net: Net, options: CheckOptions) -> tuple[Query, ...]:
    return (*net.properties, *options.formulas)


def _answer_queries(r: CheckResult, time_left_s: float | None) -> CheckResult:
    """The answers to the net's properties and the options' formulas, over the explored space. When the
    P/T exploration ran out of budget, the reachability queries get a second exploration that decides
    them on the fly where their witness lies within the budget; the rest stay undecided."""
    queries = _queries(r.net, r.options)
    if not queries:
        return r
    from petrigrasp.analysis import query as Q

    _begin(r.options, "formulas")
    if r.space is not None:
        tell = r.options.formula_progress
        n = len(queries)
        deadline = None if time_left_s is None else time.perf_counter() + time_left_s
        answers = list(
            Q.evaluate(r.space, queries, None if tell is None else lambda done: tell(done, n), deadline)
        )
    else:
        why = r.budget_message or "the state space was not explored"
        answers = [FormulaAnswer(q.name, str(q.formula), None, note=f"not decided: {why}") for q in queries]
        reach = [i for i, q in enumerate(queries) if Q.on_the_fly(r.net, (q,))]
        if reach and r.semantics == "pt" and (time_left_s is None or time_left_s > 0):
            found, _ = Q.answer(
                r.net,
                [queries[i] for i in reach],
                max_states=r.options.max_states,
                time_budget_s=time_left_s,
            )
            for i, a in zip(reach, found, strict=True):
                if a.value is not None:
                    answers[i] = a
    k = len(r.net.properties)
    r = replace(r, properties=tuple(answers[:k]), formulas=tuple(answers[k:]))
    late = sum(1 for a in answers if a.value is None and OUT_OF_TIME in (a.note or ""))
    if late and r.budget_message is None:  # the budget bounds the whole check: its running out is exit 3
        r = replace(
            r,
            budget_message=f"time budget exhausted ({r.options.time_budget_s:g} s) while answering the "
            f"formulas: {late} of {len(answers)} not decided",
        )
    return r


# -- semiflows ----------------------------------------------------------------------------------------
_Found = tuple[tuple[Mapping[str, int], ...] | None, str | None]  # the semiflows, or None and why not


def semiflows_of(net: Net, kind: str, rows: int, time_s: float | None) -> _Found:
    """``kind`` "P" or "T": the minimal semiflows within ``rows`` rows and ``time_s`` seconds, or None
    and the note that says how far the computation got ("not computed: N rows after T s")."""
    from petrigrasp.analysis.invariants import SemiflowBudgetExceeded, p_semiflows, t_semiflows

    if time_s is not None and time_s <= 0:
        return None, f"{kind}-semiflows not computed: 0 rows after 0 s (no time left of the check's budget)"
    compute = p_semiflows if kind == "P" else t_semiflows
    try:
        return tuple(compute(net, max_rows=rows, time_budget_s=time_s)), None
    except SemiflowBudgetExceeded as exc:
        return None, (
            f"{kind}-semiflows not computed: {exc.rows:,} rows after {exc.elapsed_s:.2f} s ({exc.reason})"
        )


_T_SHARE_MIN_S = 0.25  # the T-semiflows' budget is never cut below this by the share rule


def semiflows(
    net: Net,
    options: CheckOptions,
    p: _Found | None = None,
    time_left_s: float | None = None,
    spent_s: float | None = None,
) -> Semiflows:
    """The semiflows of a check: the P-semiflows ``p`` (computed here when not given), then the
    T-semiflows within ``options.semiflow_time_s``, ``time_left_s`` (what is left of the check's
    time budget) and, given ``spent_s`` (what the rest of the check took), at most that much again
    (at least ``_T_SHARE_MIN_S``): they answer no requirement, so they never take the larger part of
    a check. The note says what was cut or skipped."""
    if p is None:  # within what is left of the check's budget too
        started = time.perf_counter()
        p = semiflows_of(net, "P", options.semiflow_rows, _least(options.semiflow_time_s, time_left_s))
        if time_left_s is not None:
            time_left_s -= time.perf_counter() - started
    budget = _least(options.semiflow_time_s, time_left_s)
    if spent_s is not None:
        budget = _least(budget, max(_T_SHARE_MIN_S, spent_s))
    _begin(options, "T-semiflows")
    t = semiflows_of(net, "T", options.semiflow_rows, budget)
    notes = [n for n in (p[1], t[1]) if n]
    if any(tr.resets for tr in net.transitions):
        notes.append("semiflows avoid reset places and resetting transitions, so they hold with the resets")
    return Semiflows(p[0], t[0], "; ".join(notes) or None)


def _begin(options: CheckOptions, phase: str) -> None:
    """Say that ``phase`` (one of ``PHASES``) begins."""
    if options.phase is not None:
        options.phase(phase)


def _least(a: float | None, b: float | None) -> float | None:
    """The smaller of two time budgets (None: no budget)."""
    return b if a is None else a if b is None else min(a, b)


def _time_left(options: CheckOptions, started: float) -> float | None:
    return None if options.time_budget_s is None else options.time_budget_s - (time.perf_counter() - started)


# -- the P/T path -------------------------------------------------------------------------------------
def _pt_witness(space: StateSpace, state: int) -> Witness:
    from petrigrasp.analysis.properties import witness

    w = witness(space, state)
    return Witness(w.marking, w.sequence)


def _unexpected_dead_states(net: Net, space: StateSpace) -> list[int]:
    """Dead states that the net's ``final`` predicate does not declare final."""
    dead = space.dead_states
    if net.final is None:
        return [int(s) for s in dead]
    from petrigrasp.model.expr import Scope

    names = [p.name for p in net.places]
    final = net.final
    return [
        int(s)
        for s, m in zip(dead, space.markings_of(dead).tolist(), strict=True)
        if not final.evaluate(Scope({}, dict(zip(names, m, strict=True))))
    ]


def _pt_result(
    net: Net, options: CheckOptions, space: StateSpace, props: Properties, flows: Semiflows
) -> CheckResult:
    unexpected = _unexpected_dead_states(net, space)

    def conv(w: object) -> Witness | None:
        return None if w is None else Witness(w.marking, w.sequence)  # type: ignore[attr-defined]

    return CheckResult(
        net,
        options,
        0.0,
        "pt",
        space=space,
        state_space=StateSpaceSummary(
            props.states, props.edges, props.max_tokens_place, props.max_tokens_marking
        ),
        bounded=True,
        deadlock=Deadlock(
            bool(unexpected),
            props.dead_markings or 0,
            len(unexpected),
            _pt_witness(space, unexpected[0]) if unexpected else None,
        ),
        quasi_live=props.quasi_live,
        dead_transitions=tuple(props.dead_transitions or ()),
        live=props.live,
        non_live={t: conv(w) for t, w in (props.non_live or {}).items()},
        one_safe=props.one_safe,
        unsafe_witness=conv(props.unsafe_witness),
        stable_marking=props.stable_marking,
        stable_places=tuple(props.stable_places or ()),
        reversible=props.reversible,
        irreversible_witness=conv(props.irreversible_witness),
        home_state=props.home_state,
        place_bounds=dict(props.place_bounds or {}),
        semiflows=flows,
        required=options.require,
    )


def never_dead(net: Net, flows: Semiflows | None = None) -> Deadlock | None:
    """No reachable marking is dead when a monotone net has, in every reachable marking, an enabled
    transition: one without input and read arcs; one whose every input and read place holds at least
    the arc's weight by the P-semiflows' lower bounds (``invariants.semiflow_lower_bounds``); or one of a
    P-semiflow's places, when the semiflow's token count is positive (so some place of its support is
    marked) and every place of its support has a transition that needs one token of that place and
    nothing else. None when that does not settle it."""
    if not net.is_monotone:
        return None
    if any(not t.inputs and not t.reads for t in net.transitions):
        return Deadlock(False, 0, 0)
    if flows is None or not flows.p:
        return None
    from petrigrasp.analysis.invariants import semiflow_lower_bounds

    lower = semiflow_lower_bounds(net, flows.p)
    names = [p.name for p in net.places]
    for t in net.transitions:
        if all(lower[names[p]] >= w for p, w in (*t.inputs, *t.reads)):
            return Deadlock(False, 0, 0)
    alone = set()  # places with a transition that needs one token there and nothing else
    for t in net.transitions:
        needs = (*t.inputs, *t.reads)
        if len({p for p, _ in needs}) == 1 and all(w == 1 for _, w in needs):
            alone.add(names[needs[0][0]])
    initial = {p.name: p.initial for p in net.places}
    for y in flows.p:
        support = [p for p, w in y.items() if w]
        if sum(w * initial[p] for p, w in y.items()) > 0 and all(p in alone for p in support):
            return Deadlock(False, 0, 0)
    return None


def _pt_base(net: Net, options: CheckOptions, flows: Semiflows) -> CheckResult:
    """The P/T result before any state is known: the semiflows, and the deadlock answer if the net's
    structure gives it."""
    return CheckResult(
        net, options, 0.0, "pt", semiflows=flows, required=options.require, deadlock=never_dead(net, flows)
    )


def _unbounded(
    net: Net, exc: BudgetExceeded, options: CheckOptions, flows: Semiflows, time_left_s: float | None
) -> CheckResult:
    """The exploration stopped before the end: decide boundedness where that can be done soundly, within
    what is left of the check's time budget (``time_left_s``, None: no budget)."""
    from petrigrasp.analysis.coverability import CoverabilityBudgetExceeded, karp_miller
    from petrigrasp.analysis.invariants import covered_by_p_semiflows
    from petrigrasp.analysis.statespace import UnboundedNet

    base = _pt_base(net, options, flows)
    if isinstance(exc, UnboundedNet):  # a transition that only adds tokens can fire forever: definite
        return _generator_pumps(net, exc, base, time_left_s)
    if not net.is_monotone:
        return replace(
            base,
            budget_message=f"{exc.message} (the net is not monotone, so Karp-Miller cannot "
            "decide boundedness)",
        )
    if flows.p is not None and covered_by_p_semiflows(net, flows.p):
        return replace(
            base,
            bounded=True,
            budget_message=f"{exc.message} (the net is structurally bounded: P-semiflows cover every place)",
        )
    km_budget = _least(KARP_MILLER_TIME_S, time_left_s)
    if km_budget is not None and km_budget <= 0:
        return replace(
            base, budget_message=f"{exc.message}; no time was left of the check's budget for Karp-Miller"
        )
    _begin(options, "Karp-Miller coverability")
    try:
        cov = karp_miller(net, max_nodes=KARP_MILLER_MAX_NODES, time_budget_s=km_budget)
    except CoverabilityBudgetExceeded as km:
        if km.unbounded_places:  # omega already in some node: definite
            return replace(
                base,
                bounded=False,
                unbounded_places=km.unbounded_places,
                pumping=_pumping(km.witness),
                budget_message=exc.message,
            )
        return replace(
            base, budget_message=f"{exc.message}; Karp-Miller coverability also ran out: {km.message}"
        )
    if cov.bounded:
        return replace(
            base,
            bounded=True,
            place_bounds=_bounds(cov),
            budget_message=f"{exc.message} (Karp-Miller: the net is bounded, but larger than the budget)",
        )
    return _coverability_unbounded(base, cov)


def _generator_pumps(
    net: Net, exc: UnboundedNet, base: CheckResult, time_left_s: float | None
) -> CheckResult:
    """Unbounded by the exploration's witness: ``exc.prefix`` and then ``exc.transition`` forever. The
    places that witness pumps are unbounded; Karp-Miller, within a small budget, finds all of them."""
    from petrigrasp.analysis.coverability import CoverabilityBudgetExceeded, karp_miller

    names = [t.name for t in net.transitions]
    pumped = tuple(net.places[p].name for p in exc.pumped)
    result = replace(
        base,
        bounded=False,
        unbounded_places=pumped,
        pumping=Pumping(tuple(names[t] for t in exc.prefix), (names[exc.transition],), pumped),
    )
    budget = _least(KARP_MILLER_AFTER_WITNESS_S, time_left_s)
    if budget is not None and budget <= 0:
        return replace(
            result, budget_message=f"{exc.message}; other places may be unbounded too (no time was left)"
        )
    try:
        cov = karp_miller(net, max_nodes=KARP_MILLER_AFTER_WITNESS_NODES, time_budget_s=budget)
    except CoverabilityBudgetExceeded as km:
        known = set(pumped) | set(km.unbounded_places)
        return replace(
            result,
            unbounded_places=tuple(p.name for p in net.places if p.name in known),
            budget_message=f"{exc.message}; other places may be unbounded too: {km.message}",
        )
    return replace(result, unbounded_places=tuple(cov.unbounded_places), place_bounds=_bounds(cov))


def _unbounded_early(net: Net, options: CheckOptions, flows: Semiflows) -> CheckResult | None:
    """A small monotone net shown unbounded by a Karp-Miller search within a small budget before the
    exploration, which would spend its whole budget on it. None: not shown (the exploration decides,
    stopping at once where a transition enabled in a reached marking only adds tokens, and Karp-Miller
    after it if need be)."""
    from petrigrasp.analysis.coverability import CoverabilityBudgetExceeded, karp_miller
    from petrigrasp.analysis.invariants import covered_by_p_semiflows

    if not net.is_monotone or len(net.places) > EARLY_KARP_MILLER_PLACES:
        return None
    if flows.p is not None and covered_by_p_semiflows(net, flows.p):
        return None
    base = _pt_base(net, options, flows)
    try:
        cov = karp_miller(net, max_nodes=EARLY_KARP_MILLER_NODES, time_budget_s=EARLY_KARP_MILLER_TIME_S)
    except CoverabilityBudgetExceeded as km:
        if not km.unbounded_places:
            return None
        return replace(
            base, bounded=False, unbounded_places=km.unbounded_places, pumping=_pumping(km.witness)
        )
    return None if cov.bounded else _coverability_unbounded(base, cov)


def _bounds(cov: Coverability) -> dict[str, int | None]:
    """Karp-Miller's bound of each place (None: unbounded)."""
    return {p: (None if b is None else int(b)) for p, b in cov.place_bounds.items()}


def _coverability_unbounded(base: CheckResult, cov: Coverability) -> CheckResult:
    """Unbounded by a complete Karp-Miller graph: its unbounded places, bounds and pumping witness."""
    return replace(
        base,
        bounded=False,
        unbounded_places=tuple(cov.unbounded_places),
        place_bounds=_bounds(cov),
        pumping=_pumping(cov.witness),
    )


def _pumping(w: object) -> Pumping | None:
    if w is None:
        return None
    return Pumping(tuple(w.prefix), tuple(w.repeat), tuple(w.pumped))  # type: ignore[attr-defined]


def _check_pt(net: Net, options: CheckOptions) -> CheckResult:
    """P-semiflows first (their bounds size the state keys), the exploration, the properties, then the
    T-semiflows with what is left of the time budget."""
    from petrigrasp.analysis.invariants import semiflow_bounds
    from petrigrasp.analysis.properties import analyse
    from petrigrasp.analysis.statespace import explore

    started = time.perf_counter()
    _begin(options, "P-semiflows")
    p = semiflows_of(net, "P", options.semiflow_rows, _least(options.semiflow_time_s, options.time_budget_s))
    early = _unbounded_early(net, options, Semiflows(p[0], None, p[1]))
    if early is not None:
        return replace(early, semiflows=semiflows(net, options, p, _time_left(options, started)))
    bounds = None
    if p[0] is not None:
        by_name = semiflow_bounds(net, [dict(f) for f in p[0]])
        bounds = [by_name[pl.name] for pl in net.places]
    _begin(options, "exploration")
    try:
        space = explore(
            net,
            max_states=options.max_states,
            time_budget_s=_time_left(options, started),
            progress=options.progress,
            bounds=bounds,
        )
    except BudgetExceeded as exc:
        flows = semiflows(net, options, p, _time_left(options, started))
        return _unbounded(net, exc, options, flows, _time_left(options, started))
    _begin(options, "properties")
    props = analyse(net, space)
    flows = semiflows(net, options, p, _time_left(options, started), time.perf_counter() - started)
    return _pt_result(net, options, space, props, flows)


# -- the sampled path ---------------------------------------------------------------------------------
def _check_sampled(
    net: Net, options: CheckOptions, extensions: Sequence[CheckExtension]
) -> tuple[CheckResult, list[Violation]]:
    from petrigrasp.analysis.sampled import (
        analyse_sampled,
        describe_samples,
        explore_sampled,
        sampled_witness,
    )
    from petrigrasp.model.expr import Scope

    required = options.require.union(*(e.implies for e in extensions))
    monitors: dict[str, Expr] = {}
    for e in extensions:
        monitors.update(e.monitors())
    started = time.perf_counter()
    # liveness of one joint's transitions is not decided up to joint symmetry, nor a query that names
    # one joint: explore exactly then
    from petrigrasp.analysis.query import symmetric

    exact = "live" in required or not symmetric(net, _queries(net, options))
    symmetry: bool | str = False if exact else "auto"
    try:
        space = explore_sampled(
            net,
            max_states=options.max_states,
            time_budget_s=options.time_budget_s,
            monitors=monitors or None,
            symmetry=symmetry,
            progress=options.progress,
        )
    except BudgetExceeded as exc:
        return CheckResult(
            net,
            options,
            0.0,
            "sampled",
            required=required,
            budget_message=exc.message,
            semiflows=semiflows(net, options, time_left_s=_time_left(options, started)),
        ), []
    props = analyse_sampled(space)
    flows = semiflows(net, options, time_left_s=_time_left(options, started))

    def conv(w: SampledWitness | None) -> Witness | None:
        return None if w is None else Witness(w.marking, describe_samples(w.samples))

    def is_final(s: int) -> bool:
        counts = {p.name: c for p, c in zip(net.places, space.markings[s], strict=True)}
        return net.final is not None and bool(net.final.evaluate(Scope({}, counts)))

    terminal = list(props.terminal_states)
    unexpected = [s for s in terminal if not is_final(s)]
    result = CheckResult(
        net,
        options,
        0.0,
        "sampled",
        space=space,
        state_space=StateSpaceSummary(
            props.states, props.edges, props.max_tokens_place, props.max_tokens_marking
        ),
        bounded=True,
        deadlock=Deadlock(
            bool(unexpected),
            len({space.markings[s] for s in terminal}),
            len({space.markings[s] for s in unexpected}),
            sampled_witness(space, unexpected[0]) if unexpected else None,
        ),
        quasi_live=props.quasi_live,
        dead_transitions=tuple(props.dead_transitions),
        live=props.live,
        non_live={t: conv(w) for t, w in props.non_live.items()},
        one_safe=props.one_safe,
        unsafe_witness=conv(props.unsafe_witness),
        reversible=props.reversible,
        irreversible_witness=conv(props.irreversible_witness),
        place_bounds=dict(props.place_bounds),
        semiflows=flows,
        sampled=SampledSummary(
            space.symmetric,
            net.joints,
            tuple(filter(None, map(conv, props.terminal_markings))),
            len(props.livelocks),
        ),
        required=required,
    )
    extra: list[Violation] = []
    for lock in props.livelocks[:1]:
        values = sorted(
            n if v is True else f"not {n}" if v is False else f"{n}={v}" for n, v in lock.signals.items()
        )
        trigger = f"; it cycles in a sample that reads {', '.join(values)}"
        extra.append(
            Violation(
                "livelock", lock.message + trigger, Witness(lock.marking, describe_samples(lock.samples))
            )
        )
    reports = []
    for e in extensions:
        report, found = e.check(space, terminal, lambda s: sampled_witness(space, s))
        reports.append(report)
        extra.extend(found)
    return replace(result, extensions=tuple(reports)), extra


def run_check(
    net: Net, options: CheckOptions | None = None, extensions: Sequence[CheckExtension] = ()
) -> CheckResult:
    """Check ``net``: the sampled path for nets with signals or with ``extensions``, else the P/T path."""
    options = options or CheckOptions()
    started = time.perf_counter()
    if net.has_signals or extensions:
        result, extra = _check_sampled(net, options, extensions)
    else:
        result, extra = _check_pt(net, options), []
    result = _answer_queries(result, _time_left(options, started))
    return replace(_decide(result, extra), elapsed_s=time.perf_counter() - started)
