"""Global properties of a reachability graph, in the Model Checking Contest's vocabulary, with witnesses.

From a :class:`~petrigrasp.analysis.statespace.StateSpace` (BFS order: state ids grow with the distance
from the initial marking, and ``path_to`` follows a BFS tree), so "the state with the smallest id" in a
set is one at the least distance and its ``path_to`` is a shortest witness.

- ``deadlock``: some reachable marking enables nothing; ``dead_markings`` counts them.
- ``quasi_live``: every transition labels some edge; ``dead_transitions`` are those that label none.
- ``live`` (L4): every transition can fire again from every reachable marking. A transition ``t`` is live
  iff every *bottom* strongly connected component (one without edges leaving it) contains an edge
  labelled ``t``: from any state some bottom SCC is reachable, and inside a bottom SCC every edge stays
  in it and every state reaches every other. For a non-live ``t`` the witness is the state of least
  distance in a bottom SCC without a ``t`` edge (no state reachable from it fires ``t``).
- ``reversible``: the initial marking is reachable from every state; ``home_state``: some marking is
  reachable from every state, which holds iff there is exactly one bottom SCC (any of its states is one).
- ``one_safe``, ``stable_marking`` (some place holds the same count in every reachable marking),
  per-place bounds.

Cost: the graph-wide questions are answered as cheaply as the graph allows. A deadlock settles
liveness at once (a dead marking is a bottom SCC without edges), and then reversibility and home states
need at most one backward search from the dead marking. Without deadlocks one backward search from the
initial marking (vectorised over the transposed CSR graph) decides reversibility; a reversible graph
is one SCC, so live = quasi-live. Only the remaining case (deadlock-free, not reversible) computes SCCs
with ``scipy.sparse.csgraph``. ``properties=`` limits the work to the questions asked.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from petrigrasp.analysis.statespace import StateSpace, trim_heap
from petrigrasp.errors import ModelError

_PY_FRONTIER = 64  # backward searches do levels up to this size in plain Python
_REVERSE_BLOCK = 1 << 15  # sources per block of the transposition (temporaries: about 60 B an edge)
_COUNT_EDGES = 1 << 23  # edges per block when the transposition counts each state's predecessors
_LARGE_GRAPH = 1_000_000  # edges beyond which searches run in scipy's compiled code
# BFS levels beyond which they do too: narrow levels go in plain Python, one state at a time, and past
# this depth that costs more than importing scipy (benchmarks/README.md, the 1,000,001-state chain)
_DEEP_GRAPH = 300_000
ALL_PROPERTIES = frozenset(
    {"deadlock", "quasi_live", "live", "one_safe", "stable_marking", "reversible", "home_state", "bounds"}
)


@dataclass(frozen=True)
class StateWitness:
    """A reachable marking (place name -> count, zero counts omitted) and a shortest firing sequence."""

    state: int
    marking: dict[str, int]
    sequence: tuple[str, ...]


@dataclass(frozen=True)
class Properties:
    """Answers; a field is None when its property was not asked for."""

    net: str
    states: int
    edges: int
    max_tokens_place: int
    max_tokens_marking: int
    deadlock: bool | None = None
    dead_markings: int | None = None
    deadlock_witness: StateWitness | None = None
    quasi_live: bool | None = None
    dead_transitions: tuple[str, ...] | None = None
    live: bool | None = None
    non_live: dict[str, StateWitness] | None = None
    one_safe: bool | None = None
    unsafe_witness: StateWitness | None = None
    stable_marking: bool | None = None
    stable_places: tuple[str, ...] | None = None
    reversible: bool | None = None
    irreversible_witness: StateWitness | None = None
    home_state: bool | None = None
    home_witness: StateWitness | None = None
    bottom_sccs: int | None = None
    place_bounds: dict[str, int] | None = field(default=None)


def witness(space: StateSpace, state: int) -> StateWitness:
    """The witness of ``state``, built once per state space and state (several answers often share one,
    and on a deep space each is a walk of its whole depth)."""
    cache: dict[int, StateWitness] = space.__dict__.setdefault("_witnesses", {})
    state = int(state)
    w = cache.get(state)
    if w is None:
        marking = space.net.marking_dict(space.marking(state))
        w = cache[state] = StateWitness(state, marking, tuple(space.path_names(state)))
    return w


def analyse(
    net_or_space, space: StateSpace | None = None, *, properties: Iterable[str] = ALL_PROPERTIES
) -> Properties:
    """Compute the selected ``properties`` (names from ``ALL_PROPERTIES``) of an explored state space.

    Accepts ``analyse(space)`` or ``analyse(net, space)``.
    """
    if space is None:
        space = net_or_space
    wanted = set(properties)
    unknown = wanted - ALL_PROPERTIES
    if unknown:
        raise ModelError(f"unknown properties {sorted(unknown)}; known: {sorted(ALL_PROPERTIES)}")
    net = space.net
    names = [t.name for t in net.transitions]
    out: dict[str, object] = {}
    n = space.n_states

    dead_states = space.dead_states
    fired = space.firing_counts > 0
    if "deadlock" in wanted:
        out["deadlock"] = bool(dead_states.size)
        out["dead_markings"] = int(dead_states.size)
        out["deadlock_witness"] = witness(space, dead_states[0]) if dead_states.size else None
    if "quasi_live" in wanted:
        out["quasi_live"] = bool(fired.all())
        out["dead_transitions"] = tuple(nm for nm, f in zip(names, fired, strict=True) if not f)
    if "one_safe" in wanted:
        out["one_safe"] = space.max_tokens_place <= 1
        if not out["one_safe"]:
            firsts = [space.first_state_where(p, 1) for p in range(len(net.places))]
            out["unsafe_witness"] = witness(space, min(f for f in firsts if f is not None))
    if "stable_marking" in wanted:
        stable = space.place_min == space.place_bounds
        out["stable_marking"] = bool(stable.any())
        out["stable_places"] = tuple(p.name for p, s in zip(net.places, stable, strict=True) if s)
    if "bounds" in wanted:
        out["place_bounds"] = {p.name: int(b) for p, b in zip(net.places, space.place_bounds, strict=True)}

    if wanted & {"live", "reversible", "home_state"}:
        out.update(_graph_properties(space, dead_states, fired, wanted))

    return Properties(
        net=net.name,
        states=n,
        edges=space.n_edges,
        max_tokens_place=space.max_tokens_place,
        max_tokens_marking=space.max_tokens_marking,
        **out,  # type: ignore[arg-type]
    )


def _graph_properties(
    space: StateSpace, dead_states: np.ndarray, fired: np.ndarray, wanted: set[str]
) -> dict[str, object]:
    names = [t.name for t in space.net.transitions]
    n = space.n_states
    out: dict[str, object] = {}
    if dead_states.size:
        first_dead = int(dead_states[0])
        if "live" in wanted:
            out["live"] = not names
            w = witness(space, first_dead)
            out["non_live"] = {nm: w for nm in names}
        if wanted & {"reversible", "home_state"}:
            # a dead marking is a bottom SCC; a home state exists iff it is the only one
            single = dead_states.size == 1 and bool(reaches_all(space, first_dead))
            out["reversible"] = n == 1
            if n > 1:
                out["irreversible_witness"] = witness(space, first_dead)
            out["home_state"] = single
            out["home_witness"] = witness(space, first_dead) if single else None
            out["bottom_sccs"] = 1 if single else None  # else at least dead_states.size
        return out

    if reaches_all(space, 0):  # strongly connected: one SCC, which is bottom
        out.update(reversible=True, home_state=True, home_witness=witness(space, 0), bottom_sccs=1)
        if "live" in wanted:
            out["live"] = bool(fired.all())
            out["non_live"] = {nm: witness(space, 0) for nm, f in zip(names, fired, strict=True) if not f}
        return out

    labels, bottom, first_state = bottom_sccs(space)
    bottom_ids = np.flatnonzero(bottom)
    out["reversible"] = False
    out["irreversible_witness"] = witness(space, int(first_state[bottom_ids].min()))
    out["bottom_sccs"] = int(bottom_ids.size)
    out["home_state"] = bottom_ids.size == 1
    out["home_witness"] = witness(space, int(first_state[bottom_ids[0]])) if bottom_ids.size == 1 else None
    if "live" in wanted:
        # which (bottom SCC, transition) pairs occur: an edge from a bottom SCC stays inside it
        row = np.cumsum(bottom) - 1  # SCC -> its row among the bottom ones
        pairs = np.zeros((bottom_ids.size, len(names)), dtype=bool)
        for src, _, tr in _edge_blocks(space):
            src_label = labels[src]
            in_bottom = bottom[src_label]
            pairs[row[src_label[in_bottom]], tr[in_bottom]] = True
        missing = ~pairs  # bottom SCCs x transitions
        non_live: dict[str, object] = {}
        for t in np.flatnonzero(missing.any(axis=0)):
            lacking = bottom_ids[missing[:, t]]
            non_live[names[t]] = witness(space, int(first_state[lacking].min()))
        out["live"] = not non_live
        out["non_live"] = non_live
    return out


def reverse_csr(space: StateSpace) -> _Adjacency:
    """The transposed graph (row v lists the predecessors of v, in increasing order), cached on the state
    space.

    Large or deep graphs (whose searches import scipy anyway) are transposed by scipy's compiled CSR-to-CSC
    conversion, 4x faster than numpy on Kanban's 24 million edges (0.3 s against 1.3 s). Its data array
    costs 1 byte an edge: one all-true array serves as input and output (every value written is a true
    read from it), where the public ``transpose`` would hold two. Otherwise, or if that private
    function changes, a stable counting sort of the edges by target in numpy, a block of sources at a
    time: each block's edges are sorted by target with two stable passes on 16-bit digits (which numpy
    does by radix sort), then land at their target's next free slot; blocks come in source order, so
    every row stays sorted. (A sort of all edges at once would need an 8-byte index per edge.)
    """
    cached = space.__dict__.get("_reverse_csr")
    if cached is None and _searched_by_scipy(space):
        cached = _compiled_transpose(space)
        if cached is not None:
            space.__dict__["_reverse_csr"] = cached
    if cached is None:
        n, n_e = space.n_states, space.n_edges
        itype = _index_type(space)
        indptr: np.ndarray = np.zeros(n + 1, dtype=itype)
        counts = indptr[1:]
        for a in range(0, n_e, _COUNT_EDGES):  # bincount casts to int64: a block, not 8 B every edge
            np.add(
                counts,
                np.bincount(space.dst[a : a + _COUNT_EDGES], minlength=n),
                out=counts,
                casting="unsafe",
            )
        np.cumsum(counts, out=counts)
        del counts
        trim_heap()  # the counts' int64 blocks are freed: not resident beside the indices
        fill = indptr[:-1].copy()  # each target's next free slot
        indices = np.empty(n_e, dtype=itype)
        for src, dst, _ in _edge_blocks(space, _REVERSE_BLOCK):
            if not dst.size:
                continue
            order = np.argsort((dst & 0xFFFF).astype(np.uint16), kind="stable")
            if n > 1 << 16:
                order = order[np.argsort((dst[order] >> 16).astype(np.uint16), kind="stable")]
            d = dst[order]
            run = np.flatnonzero(np.concatenate(([True], d[1:] != d[:-1])))
            length = np.diff(np.append(run, d.size))
            rank = np.arange(d.size) - np.repeat(run, length)
            indices[fill[d] + rank] = src[order]
            fill[d[run]] += length.astype(itype)
        cached = space.__dict__["_reverse_csr"] = _Adjacency(indptr, indices)
    return cached


def _searched_by_scipy(space: StateSpace) -> bool:
    return space.n_edges > _LARGE_GRAPH or space.max_depth > _DEEP_GRAPH


def _index_type(space: StateSpace) -> type[np.signedinteger]:
    # the compiled BFS takes int32 arrays
    return np.int32 if max(space.n_states, space.n_edges) < 2**31 else np.int64


def _compiled_transpose(space: StateSpace) -> _Adjacency | None:
    """``reverse_csr`` by scipy's compiled ``csr_tocsc``; None if that private function is missing or
    refuses the arrays."""
    try:
        from scipy.sparse import _sparsetools

        n, itype = space.n_states, _index_type(space)
        indptr = np.empty(n + 1, dtype=itype)
        indices = np.empty(space.n_edges, dtype=itype)
        values = np.ones(space.n_edges, dtype=bool)
        _sparsetools.csr_tocsc(
            n,
            n,
            space.indptr.astype(itype, copy=False),
            space.dst.astype(itype, copy=False),
            values,
            indptr,
            indices,
            values,
        )
        return _Adjacency(indptr, indices)
    except Exception:  # pragma: no cover - depends on scipy internals
        return None


@dataclass(frozen=True)
class _Adjacency:
    indptr: np.ndarray
    indices: np.ndarray


def reaches_all(space: StateSpace, target: int) -> bool:
    """Whether every state can reach ``target``: one backward BFS over the transposed graph (scipy's
    compiled one on large or deep graphs)."""
    if _searched_by_scipy(space):
        count = _scipy_bfs_count(reverse_csr(space), target, space.n_states)
        if count is not None:
            return count == space.n_states
    return bool(backward_reachable(space, [target]).all())


def _scipy_bfs_count(rev: _Adjacency, start: int, n: int) -> int | None:
    """Number of states a BFS from ``start`` reaches, by scipy's compiled traversal.

    The public ``breadth_first_order`` first copies the graph with float64 weights (hundreds of MB for
    tens of millions of edges), so the compiled kernel behind it is called directly; any change of
    that private signature falls back to the numpy BFS (None).
    """
    try:
        from scipy.sparse.csgraph import _traversal

        node_list = np.empty(n, dtype=np.int32)
        predecessors = np.full(n, -9999, dtype=np.int32)
        return int(
            _traversal._breadth_first_directed(start, rev.indices, rev.indptr, node_list, predecessors)
        )
    except Exception:  # pragma: no cover - depends on scipy internals
        return None


def backward_reachable(space: StateSpace, targets: Iterable[int]) -> np.ndarray:
    """Boolean mask of the states from which some state of ``targets`` is reachable.

    Level by level over the transposed graph, each level a few whole-array passes: the predecessor
    lists of the frontier are gathered at once, and duplicates are dropped by a scatter/gather stamp
    (the last writer of a state's stamp represents it), which is cheaper than sorting. Levels of at
    most ``_PY_FRONTIER`` states are done in plain Python over lists of the graph instead: a numpy
    level costs tens of microseconds whatever its size, and a chain of 50,000 states has 50,000 of
    them. (Sweeps over the forward graph in BFS order avoid the transposition but need many rounds on
    cyclic nets such as Kanban, whose paths home go deeper first.)
    """
    rev = reverse_csr(space)
    indptr, indices = rev.indptr, rev.indices
    visited = bytearray(space.n_states)  # the Python levels' view of ``seen``
    seen = np.frombuffer(visited, dtype=bool)
    stamp = np.empty(space.n_states, dtype=np.int32)
    frontier = np.array(sorted({int(t) for t in targets}), dtype=np.int64)
    seen[frontier] = True
    lists: tuple[list[int], list[int]] | None = None
    while frontier.size:
        if frontier.size <= _PY_FRONTIER:
            if lists is None:
                lists = indptr.tolist(), indices.tolist()
            ip, ix = lists
            todo = frontier.tolist()
            while todo and len(todo) <= _PY_FRONTIER:
                nxt = []
                for v in todo:
                    for u in ix[ip[v] : ip[v + 1]]:
                        if not visited[u]:
                            visited[u] = 1
                            nxt.append(u)
                todo = nxt
            frontier = np.array(todo, dtype=np.int64)
            continue
        starts = indptr[frontier]
        lens = indptr[frontier + 1] - starts
        total = int(lens.sum())
        if total == 0:
            break
        offsets = np.repeat(starts - (np.cumsum(lens) - lens), lens)
        offsets += np.arange(total)
        preds = indices[offsets]
        preds = preds[~seen[preds]]
        if not preds.size:
            break
        seen[preds] = True
        pos = np.arange(preds.size, dtype=np.int32)
        stamp[preds] = pos
        frontier = preds[stamp[preds] == pos]
    return seen


_PY_SCC_EDGES = 100_000  # graphs up to this many edges get their SCCs in plain Python


def scc_labels(space: StateSpace) -> tuple[int, np.ndarray]:
    """``(number of SCCs, the SCC of each state)``, cached on the state space.

    Small graphs: Tarjan's algorithm in plain Python, because importing ``scipy.sparse`` alone takes
    0.3-0.5 s here, most of the check of a net of 18,000 states. Larger ones: scipy's public
    ``connected_components`` (its private kernel on the CSR arrays as they are would spare a float64
    copy of the graph, but it loops forever on parallel edges, which the contest's edge count keeps)."""
    cached = space.__dict__.get("_scc")
    if cached is None:
        if space.n_edges <= _PY_SCC_EDGES:
            cached = tarjan(space.n_states, space.indptr.tolist(), space.dst.tolist())
        else:
            from scipy.sparse.csgraph import connected_components

            n_comp, labels = connected_components(space.csr, directed=True, connection="strong")
            cached = (int(n_comp), labels)
        space.__dict__["_scc"] = cached
    return cached


def tarjan(n: int, indptr: list[int], dst: list[int]) -> tuple[int, np.ndarray]:
    """Tarjan's strongly connected components, iterative (a stack of (state, next edge) frames)."""
    index, low, label = [-1] * n, [0] * n, [-1] * n
    on_stack = [False] * n
    stack: list[int] = []
    counter = n_comp = 0
    for root in range(n):
        if index[root] >= 0:
            continue
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack[root] = True
        work = [(root, indptr[root])]
        while work:
            v, i = work[-1]
            end = indptr[v + 1]
            descended = False
            while i < end:
                w = dst[i]
                i += 1
                if index[w] < 0:
                    work[-1] = (v, i)
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack[w] = True
                    work.append((w, indptr[w]))
                    descended = True
                    break
                if on_stack[w] and index[w] < low[v]:
                    low[v] = index[w]
            if descended:
                continue
            work.pop()
            if low[v] == index[v]:  # v is the root of an SCC: pop it
                while True:
                    w = stack.pop()
                    on_stack[w] = False
                    label[w] = n_comp
                    if w == v:
                        break
                n_comp += 1
            if work:
                u = work[-1][0]
                if low[v] < low[u]:
                    low[u] = low[v]
    return n_comp, np.array(label, dtype=np.int32)


def _edge_blocks(space: StateSpace, sources: int = 1 << 18):
    """``(src, dst, transition)`` of the edges, ``sources`` states at a time: a pass over the edges
    without an array of every edge's source (316 MB for 79 million edges)."""
    indptr = space.indptr
    for lo in range(0, space.n_states, sources):
        hi = min(lo + sources, space.n_states)
        a, b = int(indptr[lo]), int(indptr[hi])
        src = np.repeat(np.arange(lo, hi, dtype=np.int32), np.diff(indptr[lo : hi + 1]))
        yield src, space.dst[a:b], space.transition[a:b]


def bottom_sccs(space: StateSpace) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(labels, bottom, first_state)``: the SCC of each state, which SCCs are bottom, and the smallest
    state id (least BFS distance) of each SCC."""
    cached = space.__dict__.get("_bottom")
    if cached is None:
        n_comp, labels = scc_labels(space)
        bottom = np.ones(n_comp, dtype=bool)
        if n_comp > 1:
            for src, dst, _ in _edge_blocks(space):
                src_label = labels[src]
                bottom[src_label[src_label != labels[dst]]] = False
        first_state = np.empty(n_comp, dtype=np.int64)
        ids = np.arange(space.n_states, dtype=np.int32)
        first_state[labels[::-1]] = ids[::-1]  # the last write wins: the smallest id
        cached = space.__dict__["_bottom"] = (labels, bottom, first_state)
    return cached
