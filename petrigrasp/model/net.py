"""The immutable place/transition net: places, transitions with all arc kinds, signals, environment.

A ``Net`` is a frozen value: two nets built from the same declarations are equal. Integer matrices for
the analysis are derived once on first use (``pre``, ``post``, ``incidence``, ...) and are read-only.
Arc kinds:

- normal input/output arcs with positive integer weights; duplicates between one pair add up;
- read (test) arcs: enabled iff ``m(p) >= w``, nothing consumed;
- inhibitor arcs: enabled iff ``m(p) < w`` (Tina's semantics, the weight is honoured);
- reset arcs: firing empties ``p`` after consumption and before production.

Place capacities are strong: a transition whose firing would put more than ``capacity`` tokens in a place
is not enabled. Priorities: a transition is enabled only if no transition of strictly higher priority is
enabled (prioritised nets, as in Tina); all zero means no effect.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Required, TypedDict

import numpy as np

from petrigrasp.errors import BudgetExceeded, ModelError, Span
from petrigrasp.limits import MAX_MATRIX_CELLS

if TYPE_CHECKING:  # pragma: no cover - annotations only: reading a P/T net needs no expressions
    from petrigrasp.model.expr import Expr, Value
    from petrigrasp.model.formula import Query


_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\[[A-Za-z0-9_, ]+\])?\Z")


def quote(name: str) -> str:
    """A place, transition or signal name as reports and messages print it: as is when it reads as one
    name (an identifier, a template instance ``grasp[thumb]``), else in double quotes as the net language
    writes it, so that ``p 1 + 2*2x`` or a transition ``go back`` in a sequence cannot be misread."""
    if _NAME.match(name):
        return name
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


@dataclass(frozen=True)
class Place:
    name: str
    initial: int = 0
    capacity: int | None = None
    span: Span | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Transition:
    """Arcs are ``(place index, weight)`` pairs. Whatever order and repetitions they are given in, a
    transition holds them sorted by place, one per place and kind: duplicate arcs add up (their weights
    summed), duplicate resets are one reset. Weights are positive integers; ``Net`` checks the indices."""

    name: str
    inputs: tuple[tuple[int, int], ...] = ()
    outputs: tuple[tuple[int, int], ...] = ()
    reads: tuple[tuple[int, int], ...] = ()
    inhibitors: tuple[tuple[int, int], ...] = ()
    resets: tuple[int, ...] = ()
    guard: Expr | None = None
    priority: int = 0
    span: Span | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        for kind in ("inputs", "outputs", "reads", "inhibitors"):
            object.__setattr__(self, kind, _merge_arcs(getattr(self, kind), kind[:-1], self.name))
        for p in self.resets:
            if isinstance(p, bool) or not isinstance(p, int | np.integer):
                raise ModelError(f"transition '{self.name}': reset arc to a non-integer place index {p!r}")
        object.__setattr__(self, "resets", tuple(sorted({int(p) for p in self.resets})))
        if isinstance(self.priority, bool) or not isinstance(self.priority, int | np.integer):
            raise ModelError(f"transition '{self.name}': priority must be an integer, got {self.priority!r}")


@dataclass(frozen=True)
class Signal:
    """An external input: ``kind`` is ``bool``, ``int`` (with a finite ``domain``) or ``real``."""

    name: str
    kind: str = "bool"
    domain: tuple[int, int] | None = None
    initial: Value = False
    family: str | None = None
    span: Span | None = field(default=None, compare=False, repr=False)

    def values(self) -> tuple[Value, ...]:
        """The finite set of values an environment may choose, for analysis."""
        if self.kind == "bool":
            return (False, True)
        if self.kind == "int" and self.domain is not None:
            return tuple(range(self.domain[0], self.domain[1] + 1))
        raise ModelError(f"signal '{self.name}' of kind {self.kind} has no finite domain to explore")


@dataclass(frozen=True)
class SignalRule:
    """An environment constraint: signal ``name`` may become true (``rise``) or false (``fall``) only
    where ``when`` holds in the marking before the sample. Unconstrained directions are free."""

    signal: str
    rise: Expr | None = None
    fall: Expr | None = None
    span: Span | None = field(default=None, compare=False, repr=False)


ArcSpec = Mapping[str, int] | Iterable[tuple[str, int]]


class TransitionSpec(TypedDict, total=False):
    """A transition for ``Net.build``, by place names."""

    name: Required[str]
    inputs: ArcSpec
    outputs: ArcSpec
    reads: ArcSpec
    inhibitors: ArcSpec
    resets: Iterable[str]
    guard: Expr | None
    priority: int


def _merge_arcs(arcs: Iterable[tuple[int, int]], what: str, tname: str) -> tuple[tuple[int, int], ...]:
    """Arcs sorted by place, duplicates summed; a weight that is not a positive integer is an error."""
    total: dict[int, int] = {}
    for arc in arcs:
        try:
            p, w = arc
        except (TypeError, ValueError):
            raise ModelError(
                f"transition '{tname}': {what} arc {arc!r} is not a (place index, weight) pair"
            ) from None
        for v in (p, w):
            if isinstance(v, bool) or not isinstance(v, int | np.integer):
                raise ModelError(
                    f"transition '{tname}': {what} arc {arc!r}: place indices and weights are integers"
                )
        if w <= 0:
            raise ModelError(f"transition '{tname}': {what} arc weight must be positive, got {w}")
        total[int(p)] = total.get(int(p), 0) + int(w)
    return tuple(sorted(total.items()))


@dataclass(frozen=True)
class Net:
    name: str
    places: tuple[Place, ...]
    transitions: tuple[Transition, ...]
    signals: tuple[Signal, ...] = ()
    environment: tuple[SignalRule, ...] = ()
    joints: tuple[str, ...] = ()
    final: Expr | None = None
    source: str | None = field(default=None, compare=False, repr=False)
    properties: tuple[Query, ...] = ()  # required temporal properties (``property`` statements)

    def __post_init__(self) -> None:
        names = [p.name for p in self.places]
        if len(set(names)) != len(names):
            raise ModelError(f"net '{self.name}': duplicate place names")
        tnames = [t.name for t in self.transitions]
        if len(set(tnames)) != len(tnames):
            raise ModelError(f"net '{self.name}': duplicate transition names")
        n = len(self.places)
        for p in self.places:
            if p.initial < 0:
                raise ModelError(f"place '{p.name}': negative initial marking {p.initial}")
            if p.capacity is not None and not 0 <= p.initial <= p.capacity:
                raise ModelError(
                    f"place '{p.name}': initial marking {p.initial} exceeds capacity {p.capacity}"
                )
        for t in self.transitions:
            for arcs in (t.inputs, t.outputs, t.reads, t.inhibitors):
                for i, _ in arcs:
                    if not 0 <= i < n:
                        raise ModelError(f"transition '{t.name}': arc to unknown place index {i}")
            for i in t.resets:
                if not 0 <= i < n:
                    raise ModelError(f"transition '{t.name}': reset arc to unknown place index {i}")
        known = {s.name for s in self.signals}
        for t in self.transitions:
            if t.guard is not None:
                missing = t.guard.signals() - known
                if missing:
                    raise ModelError(f"transition '{t.name}': guard reads undeclared {sorted(missing)}")

    # -- construction -------------------------------------------------------------------------
    @staticmethod
    def build(
        name: str,
        places: Iterable[Place | tuple[str, int] | str],
        transitions: Iterable[TransitionSpec],
        *,
        signals: tuple[Signal, ...] = (),
        environment: tuple[SignalRule, ...] = (),
        joints: tuple[str, ...] = (),
        final: Expr | None = None,
        source: str | None = None,
    ) -> Net:
        """Build a net by place names; a convenience for code and tests.

        Each transition is a mapping with ``name`` and any of ``inputs``, ``outputs``, ``reads``,
        ``inhibitors`` (each a mapping or pair list ``place name -> weight``), ``resets`` (names),
        ``guard``, ``priority``. Duplicate arcs between one pair add up.
        """
        plist = [
            p if isinstance(p, Place) else Place(p) if isinstance(p, str) else Place(p[0], p[1])
            for p in places
        ]
        index = {p.name: i for i, p in enumerate(plist)}

        def place(tname: str, pname: str) -> int:
            if pname not in index:
                raise ModelError(f"transition '{tname}': unknown place '{pname}'")
            return index[pname]

        def arcs(spec: ArcSpec | None, tname: str) -> tuple[tuple[int, int], ...]:
            if spec is None:
                return ()
            pairs = spec.items() if isinstance(spec, Mapping) else spec
            return tuple((place(tname, pname), int(w)) for pname, w in pairs)

        tlist = []
        for spec in transitions:
            tname = str(spec["name"])
            tlist.append(
                Transition(
                    name=tname,
                    inputs=arcs(spec.get("inputs"), tname),
                    outputs=arcs(spec.get("outputs"), tname),
                    reads=arcs(spec.get("reads"), tname),
                    inhibitors=arcs(spec.get("inhibitors"), tname),
                    resets=tuple(place(tname, str(r)) for r in spec.get("resets", ())),
                    guard=spec.get("guard"),
                    priority=int(spec.get("priority", 0)),
                )
            )
        return Net(name, tuple(plist), tuple(tlist), signals, environment, joints, final, source)

    # -- lookup -------------------------------------------------------------------------------
    @cached_property
    def place_index(self) -> dict[str, int]:
        return {p.name: i for i, p in enumerate(self.places)}

    @cached_property
    def transition_index(self) -> dict[str, int]:
        return {t.name: i for i, t in enumerate(self.transitions)}

    @cached_property
    def signal_index(self) -> dict[str, Signal]:
        return {s.name: s for s in self.signals}

    def place(self, name: str) -> int:
        return self.place_index[name]

    def transition(self, name: str) -> int:
        return self.transition_index[name]

    @property
    def initial_marking(self) -> Marking:
        return Marking(tuple(p.initial for p in self.places))

    def marking(self, counts: Mapping[str, int] | None = None) -> Marking:
        """A marking from ``{place name: count}``; places not named hold 0 tokens."""
        values = [0] * len(self.places)
        for name, c in (counts or {}).items():
            if name not in self.place_index:
                raise ModelError(f"net '{self.name}': unknown place '{name}'")
            if c < 0:
                raise ModelError(f"place '{name}': negative count {c}")
            values[self.place_index[name]] = int(c)
        return Marking(tuple(values))

    def format_marking(self, m: Marking) -> str:
        parts = [
            f"{p.name}" + (f"*{c}" if c != 1 else "") for p, c in zip(self.places, m.counts, strict=True) if c
        ]
        return "{" + ", ".join(parts) + "}"

    def marking_dict(self, m: Marking) -> dict[str, int]:
        return {p.name: c for p, c in zip(self.places, m.counts, strict=True) if c}

    # -- structure ----------------------------------------------------------------------------
    @property
    def has_signals(self) -> bool:
        return any(t.guard is not None for t in self.transitions)

    @cached_property
    def arc_count(self) -> int:
        """Arcs as PNML counts them: one per (place, transition, direction, kind)."""
        return sum(
            len(t.inputs) + len(t.outputs) + len(t.reads) + len(t.inhibitors) + len(t.resets)
            for t in self.transitions
        )

    def _dense(self) -> tuple[int, int]:
        """The shape of the dense arc matrices; ``BudgetExceeded`` beyond ``MAX_MATRIX_CELLS`` entries (a
        20,000-place net with as many transitions would take 3.2 GB a matrix before any analysis)."""
        shape = (len(self.transitions), len(self.places))
        if shape[0] * shape[1] > MAX_MATRIX_CELLS:
            raise BudgetExceeded(
                f"net '{self.name}': its {shape[0]:,} transitions x {shape[1]:,} places "
                f"are more than the {MAX_MATRIX_CELLS:,} entries of the arc matrices the "
                "analysis builds"
            )
        return shape

    def _matrix(self, attr: str) -> np.ndarray:
        m = np.zeros(self._dense(), dtype=np.int64)
        for i, t in enumerate(self.transitions):
            for p, w in getattr(t, attr):
                m[i, p] = w
        m.setflags(write=False)
        return m

    @cached_property
    def pre(self) -> np.ndarray:
        """Consumption, transitions x places."""
        return self._matrix("inputs")

    @cached_property
    def post(self) -> np.ndarray:
        """Production, transitions x places."""
        return self._matrix("outputs")

    @cached_property
    def read(self) -> np.ndarray:
        """Read-arc thresholds, transitions x places (0: none)."""
        return self._matrix("reads")

    @cached_property
    def reset(self) -> np.ndarray:
        """Reset arcs, transitions x places, boolean."""
        m = np.zeros(self._dense(), dtype=bool)
        for i, t in enumerate(self.transitions):
            m[i, list(t.resets)] = True
        m.setflags(write=False)
        return m

    @cached_property
    def incidence(self) -> np.ndarray:
        """The incidence matrix C = post - pre, places x transitions (reset arcs not included)."""
        c = (self.post - self.pre).T.copy()
        c.setflags(write=False)
        return c

    @cached_property
    def capacity(self) -> np.ndarray:
        """Capacities per place; -1 where unbounded."""
        c = np.array([-1 if p.capacity is None else p.capacity for p in self.places], dtype=np.int64)
        c.setflags(write=False)
        return c

    @property
    def is_plain_pt(self) -> bool:
        """Only weighted normal arcs: no read, inhibitor, reset arcs, capacities, priorities, guards."""
        return not any(
            t.reads or t.inhibitors or t.resets or t.guard is not None or t.priority for t in self.transitions
        ) and all(p.capacity is None for p in self.places)

    @property
    def is_monotone(self) -> bool:
        """Firing stays enabled under more tokens: the condition for Karp-Miller coverability."""
        return not any(
            t.inhibitors or t.resets or t.guard is not None or t.priority for t in self.transitions
        ) and all(p.capacity is None for p in self.places)


@dataclass(frozen=True, order=True)
class Marking:
    """Token counts in place order. Immutable, hashable, value-equal."""

    counts: tuple[int, ...]

    def __post_init__(self) -> None:
        if self.counts and min(self.counts) < 0:
            raise ModelError(f"negative token count in marking {self.counts}")

    def __getitem__(self, i: int) -> int:
        return self.counts[i]

    def __len__(self) -> int:
        return len(self.counts)

    def total(self) -> int:
        return sum(self.counts)
