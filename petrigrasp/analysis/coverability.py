"""Karp-Miller coverability for monotone nets: a finite answer for unbounded nets, with omega.

The coverability graph is built breadth first from the initial marking. A node's successor under an
enabled transition is *accelerated* against the node's ancestors on its tree path (the path from the
initial marking, the node itself included): whenever an ancestor's marking is strictly covered by the
successor (``<=`` everywhere, ``<`` somewhere), every place where the successor has more tokens becomes
omega; this repeats until no ancestor adds an omega (the generalised acceleration). A successor whose
(accelerated) marking is already a node becomes an edge to that node and is not expanded again. By
monotonicity this keeps the classic guarantees:

- every reachable marking is covered by some node, and every node is a limit of reachable markings
  (for each node and each ``k`` some reachable marking equals it on the finite places and holds at
  least ``k`` on the omega places);
- so a place is unbounded iff some node holds omega in it, and the largest finite count of a bounded
  place over the nodes is its exact bound;
- a bounded net never accelerates (a strictly covered ancestor means a repeatable sequence that
  strictly increases a place), and the nodes are then exactly the reachable markings.

Only monotone nets qualify (``Net.is_monotone``): more tokens never disable a transition. Read arcs are
fine; inhibitor and reset arcs, capacities, priorities and guards break monotonicity and with it the
soundness of the acceleration, so such nets are refused with an ``InputError``.

PumpingWitness: the search is breadth first, so the first acceleration happens on a path of finite markings.
For it (and for every later acceleration on a finite path that pumps a place not pumped before) the
result records the firing sequence ``prefix`` from the initial marking to the covered ancestor and the
``repeat`` sequence from that ancestor to the successor. Replaying ``prefix`` and then ``repeat`` any
number of times is possible (monotonicity) and strictly increases the ``pumped`` places each time.
A place that becomes omega only after another omega (it is fed by a transition that needs the omega
place) may have no such direct witness; it is still named in ``unbounded_places``.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from petrigrasp.errors import BudgetExceeded, InputError
from petrigrasp.model.net import Marking, Net

OMEGA = -1  # how omega is written in the public ``markings`` array
_BIG = 2**62  # how omega is held inside the search: larger than any count, so ``<=`` just works
DEFAULT_MAX_NODES = 200_000


@dataclass(frozen=True)
class PumpingWitness:
    """``prefix`` fires from the initial marking to ``m1``; ``repeat`` fires from ``m1`` to some
    ``m2 >= m1`` with ``m2 > m1`` exactly on the ``pumped`` places, so it can be repeated forever."""

    prefix: tuple[str, ...]
    repeat: tuple[str, ...]
    pumped: tuple[str, ...]

    def sequence(self, times: int = 1) -> tuple[str, ...]:
        """The prefix followed by ``times`` copies of the repeat sequence."""
        return self.prefix + self.repeat * times


@dataclass(frozen=True, eq=False)
class Coverability:
    """The Karp-Miller coverability graph of a net and what it says about boundedness.

    ``markings`` is nodes x places with ``OMEGA`` (-1) for omega; node 0 is the initial marking.
    ``parent`` and ``via`` give the spanning tree (-1 at the root); ``edges`` is the graph, one row
    ``(source node, transition index, target node)`` per firing.
    """

    net_name: str
    places: tuple[str, ...]
    transitions: tuple[str, ...]
    markings: np.ndarray
    parent: np.ndarray
    via: np.ndarray
    edges: np.ndarray
    witness: PumpingWitness | None
    witnesses: Mapping[str, PumpingWitness]
    bounded: bool = field(init=False)
    unbounded_places: tuple[str, ...] = field(init=False)
    place_bounds: dict[str, int | None] = field(init=False)
    nodes: int = field(init=False)

    def __post_init__(self) -> None:
        omega = (self.markings == OMEGA).any(axis=0) if len(self.markings) else np.zeros(0, dtype=bool)
        finite = np.where(self.markings == OMEGA, 0, self.markings)
        top = finite.max(axis=0) if len(self.markings) else np.zeros(len(self.places), dtype=np.int64)
        bounds: dict[str, int | None] = {
            p: (None if omega[i] else int(top[i])) for i, p in enumerate(self.places)
        }
        object.__setattr__(self, "place_bounds", bounds)
        object.__setattr__(self, "unbounded_places", tuple(p for i, p in enumerate(self.places) if omega[i]))
        object.__setattr__(self, "bounded", not bool(omega.any()))
        object.__setattr__(self, "nodes", len(self.markings))

    @property
    def max_tokens_in_place(self) -> int | None:
        """The largest bound over the places; None if some place is unbounded."""
        if not self.bounded:
            return None
        return max(self.place_bounds.values(), default=0)  # type: ignore[type-var]

    @property
    def max_tokens_per_marking(self) -> int | None:
        """The largest token total of a node (for a bounded net: of a reachable marking)."""
        if not self.bounded:
            return None
        return int(self.markings.sum(axis=1).max()) if len(self.markings) else 0

    def marking_dict(self, node: int) -> dict[str, int | None]:
        """A node's marking by place name (non-zero entries only), None for omega."""
        row = self.markings[node]
        return {p: (None if v == OMEGA else int(v)) for p, v in zip(self.places, row, strict=True) if v}

    def path_to(self, node: int) -> tuple[str, ...]:
        """The firing sequence along the tree from the initial marking to ``node``."""
        seq: list[str] = []
        while self.parent[node] >= 0:
            seq.append(self.transitions[int(self.via[node])])
            node = int(self.parent[node])
        return tuple(reversed(seq))

    def covers(self, marking: Marking | Sequence[int] | Mapping[str, int]) -> bool:
        """Is ``marking`` coverable: some reachable marking has at least these counts everywhere?"""
        if isinstance(marking, Marking):
            want = np.array(marking.counts, dtype=np.int64)
        elif isinstance(marking, Mapping):
            index = {p: i for i, p in enumerate(self.places)}
            want = np.zeros(len(self.places), dtype=np.int64)
            for name, c in marking.items():
                want[index[name]] = c
        else:
            want = np.array(list(marking), dtype=np.int64)
        held = np.where(self.markings == OMEGA, _BIG, self.markings)
        return bool((held >= want).all(axis=1).any())


class CoverabilityBudgetExceeded(BudgetExceeded):
    """The Karp-Miller search ran out of nodes or time. What it had found is attached: places already
    known to be unbounded (omega in some node; that is definite) and a witness for one of them."""

    def __init__(
        self, message: str, *, nodes: int, unbounded_places: tuple[str, ...], witness: PumpingWitness | None
    ) -> None:
        super().__init__(message)
        self.nodes = nodes
        self.unbounded_places = unbounded_places
        self.witness = witness


def non_monotone_reasons(net: Net) -> list[str]:
    """Why Karp-Miller would be unsound on ``net`` (empty for a monotone net)."""
    reasons = []
    for kind, test in (
        ("inhibitor arcs", lambda t: t.inhibitors),
        ("reset arcs", lambda t: t.resets),
        ("guards", lambda t: t.guard is not None),
        ("priorities", lambda t: t.priority),
    ):
        names = [t.name for t in net.transitions if test(t)]
        if names:
            shown = ", ".join(names[:5]) + (", ..." if len(names) > 5 else "")
            reasons.append(f"{kind} ({shown})")
    caps = [p.name for p in net.places if p.capacity is not None]
    if caps:
        reasons.append("place capacities (" + ", ".join(caps[:5]) + (", ..." if len(caps) > 5 else "") + ")")
    return reasons


def karp_miller(
    net: Net, *, max_nodes: int = DEFAULT_MAX_NODES, time_budget_s: float | None = None
) -> Coverability:
    """The Karp-Miller coverability graph of a monotone net (see the module doc).

    Raises ``InputError`` for a net that is not monotone, and ``CoverabilityBudgetExceeded`` (a
    ``BudgetExceeded``) when more than ``max_nodes`` nodes or ``time_budget_s`` seconds would be needed.
    """
    reasons = non_monotone_reasons(net)
    if reasons:
        raise InputError(
            f"net '{net.name}': Karp-Miller coverability is only sound for monotone nets (more tokens never "
            f"disable a transition), and this net has {'; '.join(reasons)}",
            hint="read arcs are fine; remove the other features, or bound the exploration with a budget",
        )
    n, nt = len(net.places), len(net.transitions)
    pnames = tuple(p.name for p in net.places)
    tnames = tuple(t.name for t in net.transitions)
    need = np.maximum(np.asarray(net.pre), np.asarray(net.read)).astype(np.int64)  # nt x n
    delta = (np.asarray(net.post) - np.asarray(net.pre)).astype(np.int64)  # nt x n
    m0 = np.array(net.initial_marking.counts, dtype=np.int64)
    top = int(np.abs(delta).max()) if delta.size else 0
    if (top + 1) * (max_nodes + 1) + (int(m0.max()) if n else 0) >= _BIG // 4:
        raise InputError(f"net '{net.name}': arc weights or markings too large for the Karp-Miller search")

    cap = 1024
    marks = np.empty((cap, n), dtype=np.int64)
    marks[0] = m0
    parent: list[int] = [-1]
    via: list[int] = [-1]
    index: dict[bytes, int] = {m0.tobytes(): 0}
    src: list[int] = []
    trs: list[int] = []
    dst: list[int] = []
    witnesses: dict[str, PumpingWitness] = {}
    first: PumpingWitness | None = None
    omega_seen = np.zeros(n, dtype=bool)
    queue: deque[int] = deque([0])
    start = time.monotonic()
    expanded = 0

    def path_of(x: int) -> list[int]:
        path = []
        while x >= 0:
            path.append(x)
            x = parent[x]
        path.reverse()
        return path

    def seq(path: list[int], lo: int, hi: int) -> tuple[str, ...]:
        """Transitions fired from path[lo] to path[hi]."""
        return tuple(tnames[via[path[k]]] for k in range(lo + 1, hi + 1))

    def budget(what: str) -> CoverabilityBudgetExceeded:
        found = tuple(p for i, p in enumerate(pnames) if omega_seen[i])
        known = (
            f"; places already known to be unbounded: {', '.join(found)}"
            if found
            else "; no unbounded place found so far"
        )
        return CoverabilityBudgetExceeded(
            f"net '{net.name}': the Karp-Miller search exceeded its {what} with {len(parent)} nodes, "
            f"{expanded} expanded and {len(queue)} waiting, at depth {len(path_of(len(parent) - 1)) - 1}"
            f"{known}",
            nodes=len(parent),
            unbounded_places=found,
            witness=first,
        )

    while queue:
        x = queue.popleft()
        expanded += 1
        if time_budget_s is not None and expanded % 128 == 0 and time.monotonic() - start > time_budget_s:
            raise budget(f"time budget of {time_budget_s:g} s")
        mx = marks[x]
        if nt == 0:
            continue
        en = np.flatnonzero((mx >= need).all(axis=1))
        if len(en) == 0:
            continue
        succ = mx + delta[en]
        is_omega = mx == _BIG
        succ[:, is_omega] = _BIG
        path = path_of(x)
        anc = marks[path]  # depth+1 x n, root first
        le = (anc[None, :, :] <= succ[:, None, :]).all(axis=2)
        lt = le & (anc[None, :, :] < succ[:, None, :]).any(axis=2)
        finite_path = not is_omega.any()
        accelerate = lt.any(axis=1).tolist()
        for k, t in enumerate(en.tolist()):
            s = succ[k]
            if accelerate[k]:
                s = s.copy()
                if finite_path:
                    # Witnesses from the real (finite) successor, shortest repeat first.
                    for a in np.flatnonzero(lt[k])[::-1]:
                        grow = np.flatnonzero(s > anc[a])
                        new = [pnames[i] for i in grow if pnames[i] not in witnesses]
                        if new:
                            w = PumpingWitness(
                                prefix=seq(path, 0, int(a)),
                                repeat=(*seq(path, int(a), len(path) - 1), tnames[t]),
                                pumped=tuple(pnames[i] for i in grow),
                            )
                            for p in new:
                                witnesses[p] = w
                            if first is None:
                                first = w
                while True:
                    cov = (anc <= s).all(axis=1) & (anc < s).any(axis=1)
                    if not cov.any():
                        break
                    grow = (anc[cov] < s).any(axis=0) & (s != _BIG)
                    if not grow.any():
                        break
                    s[grow] = _BIG
                omega_seen |= s == _BIG
            key = s.tobytes()
            y = index.get(key)
            if y is None:
                y = len(parent)
                if y >= max_nodes:
                    raise budget(f"budget of {max_nodes} nodes")
                if y >= cap:
                    cap *= 2
                    grown = np.empty((cap, n), dtype=np.int64)
                    grown[:y] = marks[:y]
                    marks = grown
                marks[y] = s
                parent.append(x)
                via.append(t)
                index[key] = y
                queue.append(y)
            src.append(x)
            trs.append(t)
            dst.append(y)

    count = len(parent)
    out = marks[:count].copy()
    out[out == _BIG] = OMEGA
    out.setflags(write=False)
    edges = np.array([src, trs, dst], dtype=np.int64).T.reshape(-1, 3).copy()
    edges.setflags(write=False)
    par = np.array(parent, dtype=np.int64)
    par.setflags(write=False)
    vi = np.array(via, dtype=np.int64)
    vi.setflags(write=False)
    return Coverability(
        net_name=net.name,
        places=pnames,
        transitions=tnames,
        markings=out,
        parent=par,
        via=vi,
        edges=edges,
        witness=first,
        witnesses=dict(witnesses),
    )
