"""The state space as the query evaluator reads it: arrays in CSR form, the transpose, a sparse matrix,
and the searches over them (``analysis.query`` builds the temporal operators on these).

Both kinds of state space look alike here (``Graph``): states ``0..n-1`` in BFS order (0 initial),
``indptr``/``dst`` edges, and the atoms' columns. ``PTGraph`` reads a P/T reachability graph (one edge
per firing), ``SampledGraph`` the sampled space of a net with signals (one edge per controller sample;
``fireable`` means some sample fires the transition). Witness paths are edge lists, turned into firing
sequences or replayed samples by ``witness``.

**Searches.** Every search is breadth-first and vectorised, one pass per level, and direction-optimising
(measured on Kanban-5, 24 million edges): a level whose edges are more than ``PULL_SHARE`` of all edges
is one sparse matrix-vector product over all of them (in C, several times faster than numpy's gather
and segment reduction), a smaller one gathers its own edges; sets of more than ``DENSE_SHARE`` of the
states are handled as masks, not index lists.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from petrigrasp.analysis.result import Witness
from petrigrasp.errors import ModelError

if TYPE_CHECKING:  # pragma: no cover
    from petrigrasp.analysis.sampled import SampledSpace
    from petrigrasp.analysis.statespace import StateSpace

PULL_SHARE = 1 / 16
DENSE_SHARE = 1 / 16


# ---------------------------------------------------------------------------------------------------
# The graph the evaluator reads
# ---------------------------------------------------------------------------------------------------
class Graph:
    """A state space as arrays: states ``0..n-1`` (0 initial, BFS order: ids grow with the distance from
    it), edges in CSR form (``indptr``, ``dst``), and what the atoms read."""

    def __init__(self, n: int, indptr: np.ndarray, dst: np.ndarray) -> None:
        self.n = n
        self.indptr = indptr
        self.dst = dst
        self.out_degree = np.diff(indptr)
        self.dead = self.out_degree == 0
        self._nonempty = np.flatnonzero(~self.dead)
        self._reverse: tuple[np.ndarray, np.ndarray] | None = None
        self._one_scc: bool | None = None

    # -- what atoms read (per subclass) -----------------------------------------------------------
    def column(self, name: str) -> np.ndarray:
        raise NotImplementedError  # pragma: no cover

    def column_max(self, name: str) -> int:
        """An upper bound of ``column(name)``."""
        col = self.column(name)
        return int(col.max()) if col.size else 0

    def fireable(self, names: tuple[str, ...]) -> np.ndarray:
        """Per state: one of the transitions ``names`` can fire."""
        raise NotImplementedError  # pragma: no cover

    def deadlock(self) -> np.ndarray:
        """The ``deadlock`` atom; ``dead`` (no edges: a maximal path ends) is what the temporal operators
        read, the same on the P/T path."""
        return self.dead

    def witness(self, edges: Sequence[int]) -> Witness:
        """The path from the initial state along ``edges``, as a replayable witness."""
        raise NotImplementedError  # pragma: no cover

    def tree_path(self, state: int) -> list[int]:
        """The edges of a shortest path from the initial state to ``state`` (the BFS tree)."""
        raise NotImplementedError  # pragma: no cover

    # -- structure ----------------------------------------------------------------------------------
    @cached_property
    def matrix(self):  # -> scipy.sparse.csr_matrix
        """The graph as a sparse matrix, one entry per edge (so ``matrix @ x`` sums over edges)."""
        from scipy.sparse import csr_matrix

        small = self.dst.size < 2**31 - 1  # int32 indices: no conversion of the edge array
        ip = self.indptr.astype(np.int32) if small else self.indptr
        top = int(self.out_degree.max()) if self.n else 0
        dt = np.uint8 if top <= np.iinfo(np.uint8).max else np.int32  # a count never wraps around
        return csr_matrix((np.ones(self.dst.size, dtype=dt), self.dst, ip), shape=(self.n, self.n))

    def count_into(self, mask: np.ndarray) -> np.ndarray:
        """Per state: how many of its edges go into ``mask`` (one sparse matrix-vector product in C,
        several times faster on large graphs than numpy's gather and segment reduction)."""
        m = self.matrix
        return m @ np.ascontiguousarray(mask).astype(m.dtype, copy=False)

    @property
    def reverse(self) -> tuple[np.ndarray, np.ndarray]:
        """The transpose in CSR form: ``(rindptr, rsrc)``, the sources of the edges into each state."""
        if self._reverse is None:
            t = self.matrix.tocsc()
            self._reverse = (t.indptr.astype(np.int64), t.indices)
        return self._reverse

    @cached_property
    def in_degree(self) -> np.ndarray:
        return np.diff(self.reverse[0])

    @property
    def one_scc(self) -> bool:
        """Every state reaches every other (the initial state is reachable from every state)."""
        if self._one_scc is None:
            start = np.zeros(self.n, dtype=bool)
            start[0] = True
            self._one_scc = bool(backward(self, start, None).all())
        return self._one_scc

    def row_any(self, edge_mask: np.ndarray) -> np.ndarray:
        """Per state: some of its edges is set in ``edge_mask``."""
        out = np.zeros(self.n, dtype=bool)
        if self._nonempty.size:
            out[self._nonempty] = np.logical_or.reduceat(edge_mask, self.indptr[self._nonempty])
        return out

    def edge_source(self, e: int) -> int:
        return int(np.searchsorted(self.indptr, e, side="right")) - 1


def ranges(indptr: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """The concatenated index ranges ``indptr[r]:indptr[r+1]`` of ``rows``."""
    starts = indptr[rows]
    lens = indptr[rows + 1] - starts
    total = int(lens.sum())
    if total == 0:
        return np.empty(0, dtype=np.int64)
    ends = np.cumsum(lens)
    return np.arange(total, dtype=np.int64) + np.repeat(starts - (ends - lens), lens)


def preds(g: Graph, frontier: np.ndarray) -> np.ndarray:
    """The sources of the edges into the states ``frontier``, one per edge. A large frontier selects its
    edges of the transpose with one sequential mask pass instead of gathering index ranges."""
    rindptr, rsrc = g.reverse
    if frontier.size > g.n * DENSE_SHARE:
        return rsrc[np.repeat(mask(g.n, frontier), g.in_degree)]
    return rsrc[ranges(rindptr, frontier)]


def distinct(idx: np.ndarray, n: int) -> np.ndarray:
    """The distinct values of ``idx`` (states), sorted."""
    if idx.size > n * DENSE_SHARE:
        flag = np.zeros(n, dtype=bool)
        flag[idx] = True
        return np.flatnonzero(flag)
    return np.unique(idx)


def pull(g: Graph, frontier: np.ndarray) -> bool:
    """Whether a level is cheaper as one pass over all edges (a matrix-vector product) than by gathering
    the edges into ``frontier`` (direction-optimising search: only large levels are pulled)."""
    return int(g.in_degree[frontier].sum()) > g.dst.size * PULL_SHARE


def mask(n: int, idx: np.ndarray) -> np.ndarray:
    out = np.zeros(n, dtype=bool)
    out[idx] = True
    return out


class _Open:
    """The states that may still join a search, with the number of their out-edges, kept as a mask and
    materialised as an index list only when a level pulls from them."""

    def __init__(self, g: Graph, mask_: np.ndarray) -> None:
        self.g = g
        self.mask = mask_
        self.edges = int(g.out_degree[mask_].sum())
        self._idx: np.ndarray | None = None

    def close(self, states: np.ndarray) -> None:
        self.mask[states] = False
        self.edges -= int(self.g.out_degree[states].sum())

    def idx(self) -> np.ndarray:
        self._idx = np.flatnonzero(self.mask) if self._idx is None else self._idx[self.mask[self._idx]]
        return self._idx


def _level(g: Graph, frontier: np.ndarray, open_: _Open) -> str:
    """How to do a level (direction-optimising): gather the edges into the ``frontier`` ("push"), or
    those out of the open states ("open"), whichever are fewer, or when both are many one sparse
    matrix-vector product over all edges ("all")."""
    into = int(g.in_degree[frontier].sum())
    if min(into, open_.edges) > g.dst.size * PULL_SHARE:
        return "all"
    return "open" if open_.edges < into else "push"


def rows_into(g: Graph, rows: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Per state of ``rows``: how many of its edges go into ``target`` (the rows' edges only)."""
    hit = target[g.dst[ranges(g.indptr, rows)]]
    ends = np.cumsum(g.out_degree[rows])
    sums = np.concatenate([[0], np.cumsum(hit, dtype=np.int64)])
    return sums[ends] - sums[ends - g.out_degree[rows]]


def backward(g: Graph, target: np.ndarray, through: np.ndarray | None) -> np.ndarray:
    """States with a path to a ``target`` state whose states before it are all ``through`` (None: any):
    ``E[through U target]``, one breadth-first level per pass. An open state never has an edge into the
    set but from its newest level, so a level that pulls may test the edges into the whole set."""
    out = target.copy()
    open_ = _Open(g, ~out if through is None else through & ~out)
    frontier = np.flatnonzero(target)
    while frontier.size and open_.edges:
        how = _level(g, frontier, open_)
        if how == "all":
            frontier = np.flatnonzero(open_.mask & (g.count_into(out) > 0))
        elif how == "open":
            rows = open_.idx()
            frontier = rows[rows_into(g, rows, out) > 0]
        else:
            pred = preds(g, frontier)
            frontier = distinct(pred[open_.mask[pred]], g.n)
        open_.close(frontier)
        out[frontier] = True
    return out


def always_until(g: Graph, hold: np.ndarray | None, goal: np.ndarray) -> np.ndarray:
    """``A[hold U goal]`` (None: true) over maximal paths: the least set containing ``goal`` and every
    ``hold`` state that is not dead and whose successors are all in the set. Each open state counts its
    edges out of the set; a level adds the states whose count reached zero, by decrementing the counts
    of the predecessors of the last level, or by counting again (the open states' edges, or all)."""
    out = goal.copy()
    keep = ~out & ~g.dead
    if hold is not None:
        keep &= hold
    open_ = _Open(g, keep)
    left = g.out_degree.astype(np.int32)
    frontier = np.flatnonzero(goal)
    while frontier.size and open_.edges:
        how = _level(g, frontier, open_)
        if how == "all":
            left = (g.out_degree - g.count_into(out)).astype(np.int32)
            frontier = np.flatnonzero(open_.mask & (left == 0))
        elif how == "open":
            rows = open_.idx()
            left[rows] = g.out_degree[rows] - rows_into(g, rows, out)
            frontier = rows[left[rows] == 0]
        else:
            pred = preds(g, frontier)
            pred = pred[open_.mask[pred]]  # only the states that may still join need their counts
            touched, hits = np.unique(pred, return_counts=True)
            left[touched] -= hits.astype(left.dtype)
            frontier = touched[left[touched] == 0]
        open_.close(frontier)
        out[frontier] = True
    return out


# ---------------------------------------------------------------------------------------------------
# The two kinds of state space
# ---------------------------------------------------------------------------------------------------
class PTGraph(Graph):
    """The reachability graph of a P/T net (one edge per firing)."""

    def __init__(self, space: StateSpace) -> None:
        super().__init__(space.n_states, space.indptr, space.dst)
        self.space = space
        self.index = space.net.place_index
        self._enabled_cache: dict[int, np.ndarray] = {}

    def column(self, name: str) -> np.ndarray:
        if name not in self.index:
            raise ModelError(f"'{name}' is not a place of net '{self.space.net.name}'")
        return self._columns[self.index[name]]

    def column_max(self, name: str) -> int:
        return int(self.space.place_bounds[self.index[name]])

    @cached_property
    def _columns(self) -> np.ndarray:
        """Places x states: a place's counts contiguous, so an atom reads one row."""
        return np.ascontiguousarray(self.space.markings.T)

    def fireable(self, names: tuple[str, ...]) -> np.ndarray:
        out = np.zeros(self.n, dtype=bool)
        for t in {self.space.net.transition_index[t] for t in names}:
            out |= self._enabled(t)
        return out

    def _enabled(self, t: int) -> np.ndarray:
        """Where transition ``t`` is enabled: from the markings for plain P/T nets (a few column passes),
        else from the edges, which are the enabled transitions by construction (priorities included)."""
        hit = self._enabled_cache.get(t)
        if hit is None:
            net = self.space.net
            if net.is_plain_pt:
                hit = np.ones(self.n, dtype=bool)
                for p, w in net.transitions[t].inputs:
                    hit &= self._columns[p] >= w
            else:
                hit = mask(self.n, self.space.src[self.space.transition == t])
            self._enabled_cache[t] = hit
        return hit

    def witness(self, edges: Sequence[int]) -> Witness:
        net = self.space.net
        state = int(self.dst[edges[-1]]) if len(edges) else 0
        names = tuple(net.transitions[int(self.space.transition[e])].name for e in edges)
        return Witness(net.marking_dict(self.space.marking(state)), names)

    def tree_path(self, state: int) -> list[int]:
        path = []
        s = int(state)
        parent, ptrans = self.space.parent, self.space.parent_transition
        while s != 0:
            u = int(parent[s])
            lo, hi = int(self.indptr[u]), int(self.indptr[u + 1])
            row = np.flatnonzero((self.dst[lo:hi] == s) & (self.space.transition[lo:hi] == ptrans[s]))
            path.append(lo + int(row[0]))
            s = u
        path.reverse()
        return path


class SampledGraph(Graph):
    """The sampled state space of a net with signals (one edge per controller sample)."""

    def __init__(self, space: SampledSpace) -> None:
        src = np.fromiter((e[0] for e in space.edges), dtype=np.int64, count=space.n_edges)
        dst = np.fromiter((e[1] for e in space.edges), dtype=np.int32, count=space.n_edges)
        order = np.argsort(src, kind="stable")  # edges are produced source by source; to be sure
        indptr = np.zeros(space.n_states + 1, dtype=np.int64)
        np.cumsum(np.bincount(src, minlength=space.n_states), out=indptr[1:])
        super().__init__(space.n_states, indptr, dst[order])
        self.order = order
        self.space = space
        n_p = len(space.net.places)
        self.markings = np.array(space.markings, dtype=np.int64).reshape(space.n_states, n_p)
        self.index = space.net.place_index
        self.memory = {name: i for i, name in enumerate(space.remembered)}
        fired = [space.edges[int(e)][2] for e in order]
        self.fired = fired
        # the atom: no sample fires anything (the state still has its samples: paths go on)
        self._nothing_fires = ~self.row_any(np.array([bool(f) for f in fired], dtype=bool))

    def column(self, name: str) -> np.ndarray:
        if name in self.index:
            return self.markings[:, self.index[name]]
        if name in self.memory:
            i = self.memory[name]
            return np.array([m[i] for m in self.space.memory])
        raise ModelError(
            f"signal '{name}' is not part of the sampled state: the environment chooses it "
            "afresh in every sample (only signals with env rules, or read by them, are kept)"
        )

    def fireable(self, names: tuple[str, ...]) -> np.ndarray:
        ti = self.space.net.transition_index
        want = {ti[t] for t in names}
        return self.row_any(np.array([any(i in want for i in f) for f in self.fired], dtype=bool))

    def deadlock(self) -> np.ndarray:
        return self._nothing_fires

    def witness(self, edges: Sequence[int]) -> Witness:
        from petrigrasp.analysis.sampled import describe_samples, replay_choices
        from petrigrasp.model.net import Marking

        space = self.space
        choices = [
            dict(zip(space.signal_names, space.edge_signals[int(self.order[e])], strict=True)) for e in edges
        ]
        samples, concrete = replay_choices(space, choices)
        return Witness(space.net.marking_dict(Marking(concrete)), describe_samples(samples))

    def tree_path(self, state: int) -> list[int]:
        path = []
        s = int(state)
        space = self.space
        while s != 0:
            u = space.parent[s]
            lo, hi = int(self.indptr[u]), int(self.indptr[u + 1])
            want = space.parent_choice[s] or {}
            for e in range(lo, hi):
                if int(self.dst[e]) != s:
                    continue
                vals = dict(zip(space.signal_names, space.edge_signals[int(self.order[e])], strict=True))
                if all(vals.get(k) == v for k, v in want.items()):
                    path.append(e)
                    break
            else:  # pragma: no cover - the BFS tree edge is an edge of the graph
                raise ModelError(f"no edge {u} -> {s} with the tree's valuation")
            s = u
        path.reverse()
        return path


def forward_path(
    g: Graph, goal: np.ndarray, through: np.ndarray | None, start: int = 0, *, nonempty: bool = False
) -> list[int]:
    """The edges of a shortest path from ``start`` to a ``goal`` state whose states before the goal are
    all ``through`` (None: any), of one edge at least if ``nonempty`` (a cycle back to ``start``);
    breadth-first, one level per pass. The goal is reachable (the callers know)."""
    if goal[start] and not nonempty:
        return []
    parent_edge = np.full(g.n, -1, dtype=np.int64)
    seen = np.zeros(g.n, dtype=bool)
    seen[start] = not nonempty
    frontier = np.array([start], dtype=np.int64)
    while frontier.size:
        edges = ranges(g.indptr, frontier)
        v = g.dst[edges].astype(np.int64)
        keep = ~seen[v]
        if through is not None:
            keep &= through[v] | goal[v]
        edges, v = edges[keep], v[keep]
        v, first = np.unique(v, return_index=True)
        parent_edge[v] = edges[first]
        seen[v] = True
        hit = v[goal[v]]
        if hit.size:
            path = []
            s = int(hit[0])
            while True:
                e = int(parent_edge[s])
                path.append(e)
                s = g.edge_source(e)
                if s == start:
                    break
            path.reverse()
            return path
        frontier = v if through is None else v[through[v]]
    raise ModelError("no path to the goal")  # pragma: no cover - callers check reachability first


def forward_reach(g: Graph, inside: np.ndarray) -> np.ndarray:
    seen = np.zeros(g.n, dtype=bool)
    if not inside[0]:
        return seen
    seen[0] = True
    frontier = np.array([0], dtype=np.int64)
    while frontier.size:
        v = g.dst[ranges(g.indptr, frontier)]
        v = distinct(v[inside[v] & ~seen[v]], g.n)
        seen[v] = True
        frontier = v
    return seen


def single(n: int, s: int) -> np.ndarray:
    out = np.zeros(n, dtype=bool)
    out[s] = True
    return out


def graph_of(space: StateSpace | SampledSpace) -> Graph:
    from petrigrasp.analysis.statespace import StateSpace

    return PTGraph(space) if isinstance(space, StateSpace) else SampledGraph(space)
