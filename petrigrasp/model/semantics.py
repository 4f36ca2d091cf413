"""Pure firing semantics: ``enabled``, ``fire`` and the sampled ``step`` (docs/design.md).

``signals`` maps concrete signal names to values. A transition with a guard needs them; a guard that
reads a signal missing from the mapping is a ``ModelError``, never a silent False.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from petrigrasp.errors import LivelockError, ModelError, NotEnabledError
from petrigrasp.model.expr import Expr, Scope, UnboundValue, Value
from petrigrasp.model.net import Marking, Net, Transition

DEFAULT_MAX_FIRINGS_PER_SAMPLE = 10_000


def _arcs_allow(t: Transition, counts: Sequence[int], capacity: Sequence[int | None]) -> bool:
    for p, w in t.inputs:
        if counts[p] < w:
            return False
    for p, w in t.reads:
        if counts[p] < w:
            return False
    for p, w in t.inhibitors:
        if counts[p] >= w:
            return False
    if any(c is not None for c in capacity):
        after = _successor(t, counts)
        for p, c in enumerate(capacity):
            if c is not None and after[p] > c:
                return False
    return True


def _guard_allows(net: Net, t: Transition, signals: Mapping[str, Value] | None) -> bool:
    if t.guard is None:
        return True
    if signals is None:
        raise ModelError(f"transition '{t.name}' has a guard; signal values are needed to decide it")
    try:
        return bool(t.guard.evaluate(Scope(signals)))
    except UnboundValue as exc:
        raise ModelError(f"transition '{t.name}': {exc.message}") from None


def _successor(t: Transition, counts: Sequence[int]) -> list[int]:
    after = list(counts)
    for p, w in t.inputs:
        after[p] -= w
    for p in t.resets:
        after[p] = 0
    for p, w in t.outputs:
        after[p] += w
    return after


def _capacities(net: Net) -> list[int | None]:
    return [p.capacity for p in net.places]


def enabled_transitions(net: Net, marking: Marking, signals: Mapping[str, Value] | None = None) -> list[int]:
    """Indices of the transitions enabled in ``marking``, priorities applied, in declaration order."""
    caps = _capacities(net)
    candidates = [
        i
        for i, t in enumerate(net.transitions)
        if _arcs_allow(t, marking.counts, caps) and _guard_allows(net, t, signals)
    ]
    if not candidates:
        return candidates
    top = max(net.transitions[i].priority for i in candidates)
    return [i for i in candidates if net.transitions[i].priority == top]


def enabled(
    net: Net, marking: Marking, transition: int | str, signals: Mapping[str, Value] | None = None
) -> bool:
    i = net.transition(transition) if isinstance(transition, str) else transition
    return i in enabled_transitions(net, marking, signals)


def fire(
    net: Net, marking: Marking, transition: int | str, signals: Mapping[str, Value] | None = None
) -> Marking:
    """The marking after firing; raises ``NotEnabledError`` if the transition is not enabled."""
    i = net.transition(transition) if isinstance(transition, str) else transition
    if i not in enabled_transitions(net, marking, signals):
        t = net.transitions[i]
        raise NotEnabledError(f"transition '{t.name}' is not enabled in {net.format_marking(marking)}")
    return Marking(tuple(_successor(net.transitions[i], marking.counts)))


def fire_sequence(
    net: Net, marking: Marking, sequence: Sequence[int | str], signals: Mapping[str, Value] | None = None
) -> Marking:
    """Replay a firing sequence (a witness, say); raises on the first transition not enabled."""
    for t in sequence:
        marking = fire(net, marking, t, signals)
    return marking


@dataclass(frozen=True)
class StepResult:
    marking: Marking
    fired: tuple[int, ...]


def step(
    net: Net,
    marking: Marking,
    signals: Mapping[str, Value] | None = None,
    max_firings: int = DEFAULT_MAX_FIRINGS_PER_SAMPLE,
) -> StepResult:
    """One sample: fire enabled transitions until none is enabled.

    The order is deterministic: the enabled transition of highest priority, then the first declared.
    Because the choice depends only on the marking, a marking seen twice inside one sample means the
    sample never ends; that is a ``LivelockError`` naming the cycle. So is a sample that fires more
    than ``max_firings`` times without repeating a marking (tokens produced without end).
    """
    seen: dict[Marking, int] = {marking: 0}
    fired: list[int] = []
    while True:
        ready = enabled_transitions(net, marking, signals)
        if not ready:
            return StepResult(marking, tuple(fired))
        chosen = min(ready, key=lambda i: (-net.transitions[i].priority, i))
        marking = Marking(tuple(_successor(net.transitions[chosen], marking.counts)))
        fired.append(chosen)
        if marking in seen:
            cycle = [net.transitions[i].name for i in fired[seen[marking] :]]
            raise LivelockError(
                f"net '{net.name}' does not stabilise within one sample: the cycle "
                f"{' -> '.join(cycle)} repeats from {net.format_marking(marking)}"
            )
        if len(fired) >= max_firings:
            names = ", ".join(sorted({net.transitions[i].name for i in fired[-50:]}))
            raise LivelockError(
                f"net '{net.name}' fired {len(fired)} times within one sample without stabilising "
                f"(still firing: {names})"
            )
        seen[marking] = len(fired)


@dataclass(frozen=True)
class FastTransition:
    """A transition prepared for ``step_ready``: its arcs, the capacities it must respect, its guard."""

    index: int
    inputs: tuple[tuple[int, int], ...]
    reads: tuple[tuple[int, int], ...]
    inhibitors: tuple[tuple[int, int], ...]
    resets: tuple[int, ...]
    outputs: tuple[tuple[int, int], ...]
    caps: tuple[tuple[int, int], ...]  # (place, capacity) of capacity-limited places
    guard: Expr | None
    guard_signals: tuple[str, ...]


def fast_transitions(net: Net) -> list[FastTransition]:
    """The net's transitions in firing order (priority, then declaration), prepared for ``step_ready``."""
    caps = tuple((i, p.capacity) for i, p in enumerate(net.places) if p.capacity is not None)
    order = sorted(range(len(net.transitions)), key=lambda i: (-net.transitions[i].priority, i))
    out = []
    for i in order:
        t = net.transitions[i]
        out.append(
            FastTransition(
                i,
                t.inputs,
                t.reads,
                t.inhibitors,
                t.resets,
                t.outputs,
                caps,
                t.guard,
                tuple(sorted(t.guard.signals())) if t.guard is not None else (),
            )
        )
    return out


def _enabled_by_arcs(t: FastTransition, m: list[int]) -> bool:
    for p, w in t.inputs:
        if m[p] < w:
            return False
    for p, w in t.reads:
        if m[p] < w:
            return False
    for p, w in t.inhibitors:  # noqa: SIM110 - a loop costs less than all() on this hot path
        if m[p] >= w:
            return False
    return True


def _apply(t: FastTransition, m: list[int]) -> bool:
    """Fire ``t`` on ``m`` in place, unless that would overflow a capacity (then ``m`` is unchanged)."""
    if t.caps:
        after = m.copy()
        for p, w in t.inputs:
            after[p] -= w
        for p in t.resets:
            after[p] = 0
        for p, w in t.outputs:
            after[p] += w
        if any(after[p] > c for p, c in t.caps):
            return False
        m[:] = after
        return True
    for p, w in t.inputs:
        m[p] -= w
    for p in t.resets:
        m[p] = 0
    for p, w in t.outputs:
        m[p] += w
    return True


Fired = tuple[int, ...]  # transition indices in firing order


def step_ready(
    net: Net,
    ready: list[FastTransition],
    marking: tuple[int, ...],
    max_firings: int = DEFAULT_MAX_FIRINGS_PER_SAMPLE,
    allowed: Callable[[FastTransition], bool] | None = None,
) -> tuple[tuple[int, ...], Fired]:
    """``step`` on a marking as a tuple, over ``ready`` (transitions in firing order whose guards hold,
    or, with ``allowed``, whose guards ``allowed`` decides when their arcs are enabled): the hot path of
    the sampled exploration and of the coordinator. Same order (priority, then declaration) and the same
    livelock rules as ``step``; tested equal to it.
    """
    m = list(marking)
    seen = {marking: 0}
    fired: list[int] = []
    while True:
        for t in ready:
            if _enabled_by_arcs(t, m) and (allowed is None or allowed(t)) and _apply(t, m):
                fired.append(t.index)
                break
        else:
            return tuple(m), tuple(fired)
        key = tuple(m)
        if key in seen:
            cycle = [net.transitions[i].name for i in fired[seen[key] :]]
            raise LivelockError(
                f"net '{net.name}' does not stabilise within one sample: the cycle "
                f"{' -> '.join(cycle)} repeats from {net.format_marking(Marking(key))}"
            )
        if len(fired) >= max_firings:
            names = ", ".join(sorted({net.transitions[i].name for i in fired[-50:]}))
            raise LivelockError(
                f"net '{net.name}' fired {len(fired)} times within one sample without "
                f"stabilising (still firing: {names})"
            )
        seen[key] = len(fired)
