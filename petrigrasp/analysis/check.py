"""``petrigrasp check``: explore, analyse, decide which required properties are violated.

The order of work keeps every answer finite: the reachability graph within ``max_states``; if that budget
runs out on a monotone net that no P-semiflow bounds, Karp-Miller decides boundedness (an unbounded net
is a violation with a pumping witness, exit 1); otherwise the answer is "budget exhausted" (exit 3) with
how far the exploration got. Requirements (``--require``) name what must hold for exit 0.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from petrigrasp.errors import (
    EXIT_BUDGET,
    EXIT_OK,
    EXIT_VIOLATED,
    BudgetExceeded,
    InputError,
    did_you_mean,
)
from petrigrasp.model.net import Net

REQUIREMENTS = ("bounded", "deadlock-free", "live", "quasi-live", "safe", "reversible")
DEFAULT_REQUIRE = frozenset({"bounded", "deadlock-free"})
KARP_MILLER_MAX_NODES = 200_000
KARP_MILLER_TIME_S = 30.0


@dataclass(frozen=True)
class CheckOptions:
    max_states: int = 5_000_000
    time_budget_s: float | None = None
    require: frozenset[str] = DEFAULT_REQUIRE
    progress: Callable[[int, int], None] | None = field(default=None, compare=False)
    semiflow_rows: int = 20_000

    @staticmethod
    def parse_require(text: str | None) -> frozenset[str]:
        if text is None:
            return DEFAULT_REQUIRE
        names = frozenset(n.strip() for n in text.split(",") if n.strip())
        for n in names:
            if n not in REQUIREMENTS:
                raise InputError(f"--require: unknown property '{n}'; known: {', '.join(REQUIREMENTS)}",
                                 hint=did_you_mean(n, REQUIREMENTS))
        return names


@dataclass(frozen=True)
class Violation:
    """A required property that does not hold, with a replayable witness (transition names)."""

    requirement: str
    message: str
    marking: dict[str, int] | None = None
    sequence: tuple[str, ...] | None = None


@dataclass(frozen=True, eq=False)
class CheckResult:
    net: Net
    options: CheckOptions
    elapsed_s: float
    space: object | None = None  # StateSpace
    properties: object | None = None  # Properties
    coverability: object | None = None  # Coverability, when the budget ran out on a monotone net
    p_semiflows: list[dict[str, int]] | None = None
    t_semiflows: list[dict[str, int]] | None = None
    semiflow_note: str | None = None
    unexpected_dead: int | None = None  # dead markings outside the declared final ones
    deadlock_witness: tuple[dict[str, int], tuple[str, ...]] | None = None  # to the first of those
    violations: tuple[Violation, ...] = ()
    budget_message: str | None = None
    extra: dict[str, object] = field(default_factory=dict)  # report keys of nets with signals
    report_lines: tuple[str, ...] = ()  # lines for the text report

    @property
    def exit_code(self) -> int:
        if self.violations:
            return EXIT_VIOLATED
        if self.budget_message is not None:
            return EXIT_BUDGET
        return EXIT_OK


def _semiflows(net: Net, rows: int) -> tuple[list | None, list | None, str | None]:
    from petrigrasp.analysis.invariants import p_semiflows, t_semiflows

    notes = []
    try:
        p = p_semiflows(net, max_rows=rows)
    except BudgetExceeded as exc:
        p, notes = None, [f"P-semiflows not computed: {exc.message}"]
    try:
        t = t_semiflows(net, max_rows=rows)
    except BudgetExceeded as exc:
        t = None
        notes.append(f"T-semiflows not computed: {exc.message}")
    if any(tr.resets for tr in net.transitions):
        notes.append("semiflows avoid reset places and resetting transitions, so they hold with the resets")
    return p, t, "; ".join(notes) or None


def _unbounded(net: Net, exc: BudgetExceeded, options: CheckOptions, started: float,
               p: list | None, t: list | None, note: str | None) -> CheckResult:
    """The exploration ran out of states: decide boundedness when that can be done soundly."""
    from petrigrasp.analysis.coverability import karp_miller
    from petrigrasp.analysis.invariants import covered_by_p_semiflows

    def budget(message: str, cov: object | None = None) -> CheckResult:
        return CheckResult(net, options, time.perf_counter() - started, coverability=cov, p_semiflows=p,
                           t_semiflows=t, semiflow_note=note, budget_message=message)

    if not net.is_monotone:
        return budget(f"{exc.message} (the net is not monotone, so Karp-Miller cannot decide boundedness)")
    if p is not None and covered_by_p_semiflows(net, p):
        return budget(f"{exc.message} (the net is structurally bounded: P-semiflows cover every place)")
    try:
        cov = karp_miller(net, max_nodes=KARP_MILLER_MAX_NODES, time_budget_s=KARP_MILLER_TIME_S)
    except BudgetExceeded as km:
        known = getattr(km, "unbounded_places", ())
        if known:
            return CheckResult(net, options, time.perf_counter() - started, p_semiflows=p, t_semiflows=t,
                               semiflow_note=note, violations=(Violation(
                                   "bounded", f"unbounded places: {', '.join(known)}"),),
                               budget_message=exc.message)
        return budget(f"{exc.message}; Karp-Miller coverability also ran out: {km.message}")
    if cov.bounded:
        return budget(f"{exc.message} (Karp-Miller: the net is bounded, but larger than the budget)", cov)
    w = cov.witness
    seq = None if w is None else (*w.prefix, *w.repeat)
    message = f"unbounded places: {', '.join(cov.unbounded_places)}"
    if w is not None:
        message += (f"; after {' '.join(w.prefix) or '(nothing)'}, repeating {' '.join(w.repeat)} "
                    f"adds tokens to {', '.join(w.pumped)} each time")
    return CheckResult(net, options, time.perf_counter() - started, coverability=cov, p_semiflows=p,
                       t_semiflows=t, semiflow_note=note,
                       violations=(Violation("bounded", message, None, seq),))


def _unexpected_dead_states(net: Net, space: object) -> list[int]:
    """Dead states that the net's ``final`` predicate does not declare final."""
    import numpy as np

    dead = np.flatnonzero(space.out_degree == 0)  # type: ignore[attr-defined]
    if net.final is None:
        return [int(s) for s in dead]
    from petrigrasp.model.expr import Scope

    names = [p.name for p in net.places]
    out = []
    for s in dead:
        counts = dict(zip(names, (int(c) for c in space.markings[s]), strict=True))  # type: ignore[attr-defined]
        if not net.final.evaluate(Scope({}, counts)):
            out.append(int(s))
    return out


def _violations(net: Net, space: object, props: object, unexpected: list[int],
                require: frozenset[str]) -> list[Violation]:
    from petrigrasp.analysis.properties import witness

    out: list[Violation] = []
    if "deadlock-free" in require and unexpected:
        w = witness(space, unexpected[0])  # type: ignore[arg-type]
        what = "dead markings outside the declared final ones" if net.final is not None else "dead markings"
        out.append(Violation("deadlock-free", f"{len(unexpected)} reachable {what}; shortest witness "
                             f"reaches {net.format_marking(net.marking(w.marking))}", w.marking, w.sequence))
    if "live" in require and props.live is False:  # type: ignore[attr-defined]
        name, w = next(iter(props.non_live.items()))  # type: ignore[attr-defined]
        out.append(Violation("live", f"{len(props.non_live)} transitions are not live; '{name}' can never "  # type: ignore[attr-defined]
                             "fire again after the witness", w.marking, w.sequence))
    if "quasi-live" in require and props.quasi_live is False:  # type: ignore[attr-defined]
        out.append(Violation("quasi-live", "dead transitions: " + ", ".join(props.dead_transitions)))  # type: ignore[attr-defined]
    if "safe" in require and props.one_safe is False:  # type: ignore[attr-defined]
        w = props.unsafe_witness  # type: ignore[attr-defined]
        out.append(Violation("safe", "a reachable marking puts more than one token in a place",
                             w.marking, w.sequence))
    if "reversible" in require and props.reversible is False:  # type: ignore[attr-defined]
        w = props.irreversible_witness  # type: ignore[attr-defined]
        out.append(Violation("reversible", "the initial marking cannot be reached again from the witness",
                             w.marking if w else None, w.sequence if w else None))
    return out


def run_check(net: Net, options: CheckOptions | None = None, rules: object | None = None) -> CheckResult:
    """Check ``net``; with ``rules`` (a coordination net's Table I) also the grasp checks."""
    options = options or CheckOptions()
    started = time.perf_counter()
    if net.has_signals or rules is not None:
        from dataclasses import replace

        from petrigrasp.analysis.sampled_check import run_sampled_check

        result = run_sampled_check(net, options, started, rules)  # type: ignore[arg-type]
        p, t, note = _semiflows(net, options.semiflow_rows)
        return replace(result, p_semiflows=p, t_semiflows=t, semiflow_note=note,
                       elapsed_s=time.perf_counter() - started)
    from petrigrasp.analysis.properties import analyse
    from petrigrasp.analysis.statespace import explore

    p, t, note = _semiflows(net, options.semiflow_rows)
    bounds = None
    if p is not None:
        from petrigrasp.analysis.invariants import semiflow_bounds

        by_name = semiflow_bounds(net, p)
        bounds = [by_name[pl.name] for pl in net.places]
    try:
        space = explore(net, max_states=options.max_states, time_budget_s=options.time_budget_s,
                        progress=options.progress, bounds=bounds)
    except BudgetExceeded as exc:
        return _unbounded(net, exc, options, started, p, t, note)
    props = analyse(net, space)
    unexpected = _unexpected_dead_states(net, space)
    violations = _violations(net, space, props, unexpected, options.require)
    dw = None
    if unexpected:
        from petrigrasp.analysis.properties import witness

        w = witness(space, unexpected[0])
        dw = (w.marking, w.sequence)
    return CheckResult(net, options, time.perf_counter() - started, space=space, properties=props,
                       p_semiflows=p, t_semiflows=t, semiflow_note=note, unexpected_dead=len(unexpected),
                       deadlock_witness=dw,
                       violations=tuple(violations))
