"""The result: the reachability graph as arrays (``StateSpace``), and the BFS tree's paths.

**Order.** New states get ids level by level, so state 0 is the initial marking and ids grow with BFS
distance; ``parent``/``parent_transition`` form a BFS tree, which makes every ``path_to`` shortest.
Edges are produced source-major (sorted by source id, then transition index), so ``indptr`` is the CSR
row pointer of the graph for free. One edge per firing: two transitions to the same successor are two
edges, as the Model Checking Contest counts them.

The markings are not stored: they are decoded from the packed keys (``keys.KeyLayout``) when asked for, a
block of ``STAT_ROWS`` states at a time, and the source of each edge is derived from ``indptr``. Why a
module: this is what every analysis reads (properties, queries, graphs, reports); how it was built
(``explorer``) is none of their business.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from petrigrasp.errors import ModelError
from petrigrasp.model.net import Marking, Net

if TYPE_CHECKING:  # pragma: no cover
    import networkx

    from petrigrasp.analysis.statespace.keys import KeyLayout

NETWORKX_LIMIT = 100_000
STAT_ROWS = 1 << 18  # rows of markings per block of the per-place statistics (and re-encodings)


@dataclass(frozen=True, eq=False)
class StateSpace:
    """The reachability graph as arrays. State ids are BFS order (0 is the initial marking).

    ``markings`` is states x places, decoded on first use from ``keys`` (states x words, the packed
    markings the exploration keeps anyway, 8 bytes a state where MAPK's 22 places take 22), so a check
    that reads a few markings never holds them all. ``dst``/``transition`` hold one entry per firing,
    sorted by source (then transition index): the edges of state s are ``indptr[s]:indptr[s+1]``
    (CSR), and ``src`` is derived on demand. ``level_offsets[d]`` is the first state at BFS distance
    ``d``; ``firing_counts[t]`` the number of edges labelled ``t``.
    """

    net: Net
    keys: np.ndarray
    key_layout: KeyLayout
    dst: np.ndarray
    transition: np.ndarray
    indptr: np.ndarray
    parent: np.ndarray
    parent_transition: np.ndarray
    level_offsets: np.ndarray
    firing_counts: np.ndarray
    elapsed_s: float = 0.0
    complete: bool = True  # False: a ``stop`` hook ended the exploration (see ``explore``)

    @property
    def n_states(self) -> int:
        return int(self.keys.shape[0])

    @property
    def n_edges(self) -> int:
        return int(self.dst.shape[0])

    @property
    def max_depth(self) -> int:
        """The largest BFS distance of a state from the initial marking."""
        return len(self.level_offsets) - 2

    @cached_property
    def markings(self) -> np.ndarray:
        """States x places: the marking of each state (the smallest unsigned dtype that holds them)."""
        out: np.ndarray = np.empty((self.n_states, len(self.net.places)), dtype=self.key_layout.dtype)
        for lo, block in self._marking_blocks():
            out[lo : lo + block.shape[0]] = block
        out.setflags(write=False)
        return out

    def markings_of(self, states: Sequence[int] | np.ndarray) -> np.ndarray:
        """The markings of some states (len(states) x places), without decoding the others."""
        ids = np.asarray(states, dtype=np.int64)
        return self.key_layout.decode(self.keys[ids].T).T

    def _marking_blocks(self) -> Iterator[tuple[int, np.ndarray]]:
        """(first state, markings) in blocks of ``STAT_ROWS`` states, from the cache when it exists."""
        cached = self.__dict__.get("markings")
        for lo in range(0, self.n_states, STAT_ROWS):
            if cached is not None:
                yield lo, cached[lo : lo + STAT_ROWS]
            else:
                yield lo, self.key_layout.decode(self.keys[lo : lo + STAT_ROWS].T).T

    @cached_property
    def depth(self) -> np.ndarray:
        """BFS distance of each state from the initial marking."""
        return np.repeat(np.arange(len(self.level_offsets) - 1, dtype=np.int32), np.diff(self.level_offsets))

    @cached_property
    def src(self) -> np.ndarray:
        """Source state of each edge (derived from ``indptr``; not stored during exploration)."""
        return np.repeat(np.arange(self.n_states, dtype=np.int32), self.out_degree)

    @cached_property
    def place_bounds(self) -> np.ndarray:
        """Per place, the largest count in any reachable marking."""
        return self._stats[0]

    @cached_property
    def place_min(self) -> np.ndarray:
        """Per place, the smallest count in any reachable marking."""
        return self._stats[1]

    @cached_property
    def max_tokens_marking(self) -> int:
        """Max over reachable markings of the token total (MCC ``MaxTokenPerMarking``)."""
        return self._stats[2]

    @cached_property
    def _stats(self) -> tuple[np.ndarray, np.ndarray, int]:
        # one pass over the markings, a block at a time: no temporaries of their size
        n_p = len(self.net.places)
        top, low, tokens = np.zeros(n_p, dtype=np.int64), np.full(n_p, np.iinfo(np.int64).max), 0
        for _, block in self._marking_blocks():
            np.maximum(top, block.max(axis=0), out=top)
            np.minimum(low, block.min(axis=0), out=low)
            tokens = max(tokens, int(block.sum(axis=1, dtype=np.int64).max()))
        return top, low, tokens

    @property
    def max_tokens_place(self) -> int:
        """Max over reachable markings and places (MCC ``MaxTokenInPlace``)."""
        return int(self.place_bounds.max()) if self.place_bounds.size else 0

    def first_state_where(self, place: int, above: int) -> int | None:
        """The smallest state id (least BFS distance) with more than ``above`` tokens in ``place``."""
        if self.place_bounds[place] <= above:
            return None
        layout = self.key_layout
        for lo in range(0, self.n_states, STAT_ROWS):  # ids grow with the distance: hits come early
            hit = np.flatnonzero(layout.field(self.keys[lo : lo + STAT_ROWS].T, place) > above)
            if hit.size:
                return lo + int(hit[0])
        return None  # pragma: no cover - place_bounds says there is one

    @cached_property
    def out_degree(self) -> np.ndarray:
        return np.diff(self.indptr)

    @cached_property
    def dead_states(self) -> np.ndarray:
        """The states that enable nothing, in id order (the first is a deadlock at least distance)."""
        return np.flatnonzero(self.indptr[1:] == self.indptr[:-1])

    def marking(self, state: int) -> Marking:
        return Marking(tuple(int(c) for c in self.markings_of([state])[0]))

    def path_to(self, state: int) -> list[int]:
        """Transition indices of a shortest firing sequence from the initial marking to ``state``."""
        if not 0 <= state < self.n_states:
            raise IndexError(f"state {state} out of range 0..{self.n_states - 1}")
        return tree_path(self.parent.data, self.parent_transition.data, int(state))  # memoryviews: fast

    def path_names(self, state: int) -> list[str]:
        names = [t.name for t in self.net.transitions]
        return list(map(names.__getitem__, self.path_to(state)))

    def find(self, marking: Marking | tuple[int, ...]) -> int | None:
        """The id of a reachable marking, or None."""
        counts = marking.counts if isinstance(marking, Marking) else tuple(marking)
        layout = self.key_layout
        if len(counts) != len(layout.radix) or any(
            not 0 <= c < r for c, r in zip(counts, layout.radix, strict=True)
        ):
            return None  # outside the digits: no reachable marking has these counts
        key = layout.encode(np.array(counts, dtype=np.int64).reshape(-1, 1))[:, 0]
        hits = np.flatnonzero((self.keys == key).all(axis=1))
        return int(hits[0]) if hits.size else None

    @cached_property
    def csr(self):  # -> scipy.sparse.csr_matrix
        """The graph as a scipy CSR matrix (states x states, one stored entry per edge)."""
        from scipy.sparse import csr_matrix

        n = self.n_states
        data = np.ones(self.n_edges, dtype=np.int8)
        return csr_matrix((data, self.dst, self.indptr), shape=(n, n))

    def to_networkx(self, limit: int = NETWORKX_LIMIT) -> networkx.MultiDiGraph:
        """A networkx multigraph (node = state id with ``marking``; edge key = transition name)."""
        if self.n_states > limit:
            raise ModelError(
                f"the reachability graph has {self.n_states} states; networkx views are built "
                f"only up to {limit} (use the arrays, or pass limit=...)"
            )
        import networkx as nx

        g = nx.MultiDiGraph()
        names = [t.name for t in self.net.transitions]
        markings = self.markings
        for s in range(self.n_states):
            g.add_node(s, marking=markings[s].tolist(), depth=int(self.depth[s]))
        for u, v, t in zip(self.src.tolist(), self.dst.tolist(), self.transition.tolist(), strict=True):
            g.add_edge(u, v, key=names[t], transition=names[t])
        return g


def tree_path(parent: memoryview, via: memoryview, state: int) -> list[int]:
    """The transitions from the root (state 0) to ``state`` along the BFS tree ``parent``/``via``."""
    path: list[int] = []
    s = state
    while s != 0:
        path.append(via[s])
        s = parent[s]
    path.reverse()
    return path
