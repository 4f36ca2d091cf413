"""The reachability graph of a net without guards, explored breadth-first with whole-level array operations.

Why this shape: a plain Python BFS over tuples spends its time creating one object per state and per
edge (about 30 s for the 2.5-million-state Kanban net). Here a BFS level is a handful of numpy passes:

- **Frontier** markings are columns (places x states) of the smallest unsigned dtype that holds them, so a
  transition's enabling test reads only its own arc columns (inputs and read arcs as lower bounds,
  inhibitor arcs and capacities as upper bounds). Priorities mask a transition where one of strictly
  higher priority is enabled, exactly as ``model.semantics.enabled_transitions``.
- **Keys.** A marking packs into 63-bit words as a mixed-radix number (place p is a digit of radix
  ``radix[p]``; digits never straddle words), so the key of a successor is the key of its source plus
  a per-transition constant: the encoding is linear. Reset arcs subtract the digit they clear. A digit
  that would overflow is detected before it happens (only output places grow); the radices grow (by at
  least half) and the level is redone: rare, and early, when few states are stored. Radices instead of
  bit fields keep keys short (Kanban: 6**16 is 42 bits, 3-bit fields 48). Nets whose digits need more
  than one word use several words per key; the same code, W rows.
- **Deduplication** of a level's successors is one sort: key and candidate index packed into one int64
  when they fit (usual), else an argsort. Then the distinct successor keys are looked up, sorted, in the
  **visited set**: for one-word keys a sorted key array with the id of each (``searchsorted`` with
  sorted needles, then one merge pass for the new ones, into a second buffer reused level after
  level); for multi-word keys a vectorised open-addressing hash table over state ids.
- **Memory** is written once: edges and keys go into buffers that grow in place (large ones are maps
  grown by ``mremap``, ``_Buffer``) and are never concatenated; the markings are decoded from the keys
  when asked for, and the source of each edge is not stored (it is implied by ``indptr``). A wide level
  is expanded in blocks of sources, so its temporaries are bounded whatever its width (the graph is
  the same, id for id). Fresh pages are what costs most on small VMs.
- **Order.** New states get ids level by level, so state 0 is the initial marking and ids grow with BFS
  distance; ``parent``/``parent_transition`` form a BFS tree, which makes every ``path_to`` shortest.
  Edges are produced source-major (sorted by source id, then transition index), so ``indptr`` is the CSR
  row pointer of the graph for free. One edge per firing: two transitions to the same successor are two
  edges, as the Model Checking Contest counts them.

Exploration stops with ``BudgetExceeded`` (exit code 3) beyond ``max_states`` or ``time_budget_s``.
"""

from __future__ import annotations

import contextlib
import mmap
import operator
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from petrigrasp.errors import BudgetExceeded, ModelError
from petrigrasp.model.net import Marking, Net

if TYPE_CHECKING:  # pragma: no cover
    import networkx

DEFAULT_MAX_STATES = 5_000_000
NETWORKX_LIMIT = 100_000
_SMALL_LEVEL = 1 << 16  # places (or arcs) x frontier up to which a level is done in whole-array passes
_MANY_TRANSITIONS = 64  # above this, levels test all arcs at once and take edges transition-major
_STAT_ROWS = 1 << 18  # rows of markings per block of the per-place statistics (and re-encodings)
_SCALAR_WORK = 600  # frontier x (transitions + _SCALAR_STATE) up to which a level runs in plain Python
_SCALAR_STATE = 8  # a state's fixed cost on the scalar path, in transition tests
_SEEN_SEED = 1 << 12  # visited sets up to this size are copied into the scalar path's dict
_SEEN_MAX = 1 << 20  # states the scalar path keeps in its dict before merging them into the visited set
_RAY_AFTER = 8  # one-state levels along one transition after which the scalar path merges levels
_RAY_MIN, _RAY_MAX = 64, 1 << 16  # levels merged in one batch: the first, and at most
_BLOCK_STATES = 1 << 17  # sources per block of a wide level (bounded temporaries: _array_level)
_PATCH_EDGES = 1 << 20  # edges per pass when a blocked level's provisional targets are patched
_PROGRESS_S = 0.1  # the scalar path calls progress at most this often
_MAX_HINT = 1 << 31  # larger place bounds are not worth a digit of their own up front
_PACKED_KEY_BITS = 42  # pack with the index of 2**21 candidates (Kanban's largest level: 1.03M) (_dedupe)
_WORD_BITS = 63  # fields live in the low 63 bits, so keys are non-negative int64
_HASH_MULT = np.array([0x9E3779B97F4A7C15, 0xC2B2AE3D27D4EB4F, 0x165667B19E3779F9, 0xD6E8FEB86659FD93,
                       0xFF51AFD7ED558CCD, 0xC4CEB9FE1A85EC53, 0x94D049BB133111EB, 0xBF58476D1CE4E5B9],
                      dtype=np.uint64)


# ---------------------------------------------------------------------------------------------------
# The result
# ---------------------------------------------------------------------------------------------------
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
    key_layout: _Layout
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
            out[lo:lo + block.shape[0]] = block
        out.setflags(write=False)
        return out

    def markings_of(self, states: Sequence[int] | np.ndarray) -> np.ndarray:
        """The markings of some states (len(states) x places), without decoding the others."""
        ids = np.asarray(states, dtype=np.int64)
        return self.key_layout.decode(self.keys[ids].T).T

    def _marking_blocks(self) -> Iterator[tuple[int, np.ndarray]]:
        """(first state, markings) in blocks of ``_STAT_ROWS`` states, from the cache when it exists."""
        cached = self.__dict__.get("markings")
        for lo in range(0, self.n_states, _STAT_ROWS):
            if cached is not None:
                yield lo, cached[lo:lo + _STAT_ROWS]
            else:
                yield lo, self.key_layout.decode(self.keys[lo:lo + _STAT_ROWS].T).T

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
        for lo in range(0, self.n_states, _STAT_ROWS):  # ids grow with the distance: hits come early
            hit = np.flatnonzero(layout.field(self.keys[lo:lo + _STAT_ROWS].T, place) > above)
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
        return _tree_path(self.parent.data, self.parent_transition.data, int(state))  # memoryviews: fast

    def path_names(self, state: int) -> list[str]:
        names = [t.name for t in self.net.transitions]
        return list(map(names.__getitem__, self.path_to(state)))

    def find(self, marking: Marking | tuple[int, ...]) -> int | None:
        """The id of a reachable marking, or None."""
        counts = marking.counts if isinstance(marking, Marking) else tuple(marking)
        layout = self.key_layout
        if len(counts) != len(layout.radix) or any(not 0 <= c < r for c, r in zip(counts, layout.radix,
                                                                                   strict=True)):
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
            raise ModelError(f"the reachability graph has {self.n_states} states; networkx views are built "
                             f"only up to {limit} (use the arrays, or pass limit=...)")
        import networkx as nx

        g = nx.MultiDiGraph()
        names = [t.name for t in self.net.transitions]
        markings = self.markings
        for s in range(self.n_states):
            g.add_node(s, marking=markings[s].tolist(), depth=int(self.depth[s]))
        for u, v, t in zip(self.src.tolist(), self.dst.tolist(), self.transition.tolist(), strict=True):
            g.add_edge(u, v, key=names[t], transition=names[t])
        return g


# ---------------------------------------------------------------------------------------------------
# Key layout
# ---------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Layout:
    """Mixed-radix fields: place p holds 0..radix[p]-1 and weighs ``mult[p]`` in key word ``word[p]``.

    Radices (not bit widths) keep the key as short as the counts allow (6**16 needs 42 bits where
    3-bit fields need 48), which lets a level's sort pack key and index into one word more often.
    """

    radix: tuple[int, ...]
    word: np.ndarray
    mult: np.ndarray
    n_words: int
    key_bits: int  # bits of the largest key of word 0

    @staticmethod
    def make(radix: list[int]) -> _Layout:
        word, mult = [], []
        w, prod = 0, 1
        limit = 1 << _WORD_BITS
        for r in radix:
            if r > limit:
                raise BudgetExceeded(f"a place needs more than {_WORD_BITS} bits of tokens: the net is "
                                     "practically unbounded", hint="try the coverability analysis")
            if prod * r > limit:
                w, prod = w + 1, 1
            word.append(w)
            mult.append(prod)
            prod *= r
        first = 1
        for r, wd in zip(radix, word, strict=True):
            if wd == 0:
                first *= r
        return _Layout(tuple(radix), np.array(word, dtype=np.int64), np.array(mult, dtype=np.int64),
                       w + 1, (first - 1).bit_length())

    @property
    def field_max(self) -> np.ndarray:
        return np.array(self.radix, dtype=np.int64) - 1

    @property
    def dtype(self) -> type:
        top = max(self.radix, default=2) - 1
        for dt in (np.uint8, np.uint16, np.uint32):
            if top <= np.iinfo(dt).max:
                return dt
        return np.uint64

    def encode(self, cols: np.ndarray) -> np.ndarray:
        """Columns (places x n) to keys (words x n)."""
        keys = np.zeros((self.n_words, cols.shape[1]), dtype=np.int64)
        for p in range(cols.shape[0]):
            keys[self.word[p]] += cols[p].astype(np.int64) * self.mult[p]
        return keys

    def field(self, keys: np.ndarray, p: int) -> np.ndarray:
        """The count of place ``p`` in each of ``keys`` (words x n)."""
        col = keys[self.word[p]]
        if self.mult[p] != 1:
            col = col // self.mult[p]
        return col % self.radix[p] if self.radix[p] != 1 else col * 0

    def decode(self, keys: np.ndarray, dtype: type | None = None) -> np.ndarray:
        """Keys (words x n) to columns (places x n): one unsigned division per field, remainders by
        multiply-subtract (numpy's ``%`` is several times slower than ``//`` by a scalar)."""
        if len(self.radix) * keys.shape[1] <= _SMALL_LEVEL:  # one broadcast pass: call overhead rules
            radix = np.array(self.radix, dtype=np.int64)[:, None]
            return ((keys[self.word] // self.mult[:, None]) % radix).astype(dtype or self.dtype)
        cols: np.ndarray = np.empty((len(self.radix), keys.shape[1]), dtype=dtype or self.dtype)
        by_word: list[list[int]] = [[] for _ in range(self.n_words)]
        for p, w in enumerate(self.word.tolist()):  # one pass: a scan per word is quadratic in places
            by_word[w].append(p)
        for w, mine in enumerate(by_word):
            rest = keys[w].view(np.uint64)
            for k, p in enumerate(mine):
                if k == len(mine) - 1:
                    cols[p] = rest
                    break
                r = np.uint64(self.radix[p])
                q = rest // r
                cols[p] = rest - q * r
                rest = q
        return cols


# ---------------------------------------------------------------------------------------------------
# The visited set: a vectorised open-addressing hash table
# ---------------------------------------------------------------------------------------------------
class _Table:
    """The visited set: open addressing with linear probing over state ids, at most half full.

    A slot holds ``id + 1`` (0 is empty, so the table comes from ``np.zeros``, whose pages the kernel
    zeroes lazily) and the keys themselves stay in the exploration's key buffer, so a slot is 4 bytes:
    a small table matters more than saving the second (dependent) gather of a probe, because fresh
    memory is what costs most on small VMs. Only distinct keys are ever looked up or inserted (a
    level's successors are deduplicated by sorting first).
    """

    def __init__(self, keys: _Buffer, log_size: int = 12) -> None:
        self.keys = keys  # states x words, row = state id
        self.n_words = keys.width or 1
        self._alloc(log_size)

    def _alloc(self, log_size: int) -> None:
        self.log_size = log_size
        self.mask = (1 << log_size) - 1
        self.slots = np.zeros(1 << log_size, dtype=np.int32)
        self.count = 0

    def _hash(self, keys: np.ndarray) -> np.ndarray:
        # fold high bits down before the multiply: reachable markings are very regular, and plain
        # Fibonacci hashing clusters keys that differ only in high fields
        h = keys[0].view(np.uint64)
        for w in range(1, keys.shape[0]):
            h = (h * _HASH_MULT[1]) ^ keys[w].view(np.uint64)
        h = (h ^ (h >> np.uint64(29))) * _HASH_MULT[0]
        return (h >> np.uint64(64 - self.log_size)).astype(np.int64)

    def grow_for(self, extra: int) -> None:
        """Keep at most half load after ``extra`` more keys; on growth re-insert every stored key."""
        if 2 * (self.count + extra) <= (1 << self.log_size):
            return
        log_size = self.log_size
        while (1 << log_size) < 2 * (self.count + extra):
            log_size += 1
        if log_size < 20:  # small tables grow by one more doubling, so growth stays rare
            log_size += 1
        n = self.count
        self._alloc(log_size)
        self.insert(self.keys.view()[:n].T, np.arange(n))

    def lookup(self, keys: np.ndarray) -> np.ndarray:
        """State id of each of the distinct ``keys`` (words x n); -1 where absent."""
        n = keys.shape[1]
        out = np.full(n, -1, dtype=np.int64)
        h = self._hash(keys)
        stored = self.keys.data
        pending = np.arange(n)
        hp = h
        while pending.size:
            cand = self.slots[hp].astype(np.int64) - 1
            full = cand >= 0
            pending, cand, hp = pending[full], cand[full], hp[full]
            eq = stored[:, 0][cand] == keys[0][pending]
            for w in range(1, self.n_words):
                eq &= stored[:, w][cand] == keys[w][pending]
            out[pending[eq]] = cand[eq]
            miss = ~eq
            pending = pending[miss]
            hp = (hp[miss] + 1) & self.mask
        return out

    def find(self, keys: np.ndarray) -> np.ndarray:
        """``lookup`` for keys in any order (the scalar path's misses)."""
        return self.lookup(keys)

    def add(self, keys: np.ndarray, ids: np.ndarray, fresh: np.ndarray | None = None) -> None:
        """``insert`` after making room (``fresh`` is for the interface of ``_SortedSet``)."""
        self.grow_for(keys.shape[1])
        self.insert(keys, ids)

    def insert(self, keys: np.ndarray, ids: np.ndarray) -> None:
        """Insert distinct keys (words x n) known to be absent, with their state ids.

        Keys go in by ascending home slot, so the scatter walks the table once instead of at random.
        """
        n = keys.shape[1]
        h = self._hash(keys)
        by_slot = np.argsort(h)
        h = h[by_slot]
        tag = (np.asarray(ids, dtype=np.int64)[by_slot] + 1).astype(np.int32)
        pending = np.arange(n)
        while pending.size:
            hp = h[pending]
            free = self.slots[hp] == 0
            fi, slots = pending[free], hp[free]
            self.slots[slots] = tag[fi]
            won = self.slots[slots] == tag[fi]  # distinct keys may race for a slot
            retry = np.concatenate([pending[~free], fi[~won]])
            retry.sort()
            h[retry] = (h[retry] + 1) & self.mask
            pending = retry
        self.count += n


class _SortedSet:
    """The visited set for one-word keys: the keys sorted, with the state id of each.

    A level's distinct successors arrive sorted, so looking them up is one ``searchsorted`` with sorted
    needles, and the new ones merge in with one pass over the array (into a second buffer, so memory is
    reused level after level instead of freshly touched). This beats the hash table here: no growth by
    re-insertion, 12 bytes per state and buffer, sequential access. The buffers grow by a quarter, and
    the one merged into is allocated afresh rather than copied (its content is stale anyway).
    """

    def __init__(self, keys: _Buffer) -> None:
        k = keys.view()[:, 0]
        order = np.argsort(k, kind="stable")
        n = k.size
        self.n = n
        self._k = [np.empty(max(n, 4096), dtype=np.int64), np.empty(max(n, 4096), dtype=np.int64)]
        self._i = [np.empty(max(n, 4096), dtype=np.int32), np.empty(max(n, 4096), dtype=np.int32)]
        self.cur = 0
        self._k[0][:n] = k[order]
        self._i[0][:n] = order
        self._pos = np.empty(0, dtype=np.int64)

    @property
    def count(self) -> int:
        return self.n

    def items(self) -> tuple[np.ndarray, np.ndarray]:
        """The stored keys (sorted) and their ids."""
        return self._k[self.cur][: self.n], self._i[self.cur][: self.n]

    def lookup(self, keys: np.ndarray) -> np.ndarray:
        """State id of each of the sorted distinct ``keys`` (1 x u); -1 where absent."""
        q = keys[0]
        k = self._k[self.cur][: self.n]
        pos = np.searchsorted(k, q)
        self._pos = pos
        if self.n == 0:
            return np.full(q.size, -1, dtype=np.int64)
        at = np.minimum(pos, self.n - 1)
        return np.where(k[at] == q, self._i[self.cur][at], -1).astype(np.int64)

    def find(self, keys: np.ndarray) -> np.ndarray:
        """``lookup`` for keys in any order, leaving the positions ``add`` reuses alone."""
        saved = self._pos
        out = self.lookup(keys)
        self._pos = saved
        return out

    def add(self, keys: np.ndarray, ids: np.ndarray, fresh: np.ndarray | None = None) -> None:
        """Merge in the sorted, absent ``keys`` (1 x m) with their ``ids``; ``fresh`` are their indices
        among the needles of the last ``lookup`` (whose positions then spare a search)."""
        m = keys.shape[1]
        n = self.n
        nxt = 1 - self.cur
        if self._k[nxt].size < n + m:
            cap = max(self._k[nxt].size + self._k[nxt].size // 4, n + m)
            for arrs, dt in ((self._k, np.int64), (self._i, np.int32)):
                arrs[nxt] = np.empty(0, dtype=dt)  # freed before the new one is taken
                with _mapped(cap * np.dtype(dt).itemsize):
                    arrs[nxt] = np.empty(cap, dtype=dt)
        pos = self._pos[fresh] if fresh is not None else np.searchsorted(self._k[self.cur][:n], keys[0])
        ins = pos + np.arange(m)
        keep = np.ones(n + m, dtype=bool)
        keep[ins] = False
        k2, i2 = self._k[nxt][: n + m], self._i[nxt][: n + m]
        k2[keep] = self._k[self.cur][:n]
        k2[ins] = keys[0]
        i2[keep] = self._i[self.cur][:n]
        i2[ins] = ids
        self.cur, self.n = nxt, n + m


def _dedupe(cand: np.ndarray, key_bits: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Distinct keys of ``cand`` (words x n) by sorting: ``(uniq, order, counts, first)``.

    ``uniq`` (words x u) is sorted; ``order`` sorts ``cand``, so candidate ``order[i]`` holds the key
    of group ``g`` for ``i`` in the ``g``-th run of ``counts``; ``first`` is one candidate per group.
    When key and candidate index fit one 63-bit word, a single ``np.sort`` of packed pairs replaces the
    slower stable ``argsort``; either way ``first`` is the smallest index of its group (candidates are
    source-major, so the BFS parent with the smallest id).
    """
    n = cand.shape[1]
    if n == 0:
        empty = np.empty(0, dtype=np.int64)
        return cand, empty, empty, empty
    idx_bits = max(1, (n - 1).bit_length())
    if cand.shape[0] == 1 and key_bits + idx_bits <= _WORD_BITS:
        packed = cand[0] << np.int64(idx_bits)
        packed |= np.arange(n, dtype=np.int64)
        packed.sort()
        order = packed & np.int64((1 << idx_bits) - 1)
        packed >>= np.int64(idx_bits)
        sk = packed.reshape(1, n)
    else:
        # stable, so that ``first`` is the smallest index here too
        order = np.argsort(cand[0], kind="stable") if cand.shape[0] == 1 else np.lexsort(cand[::-1])
        sk = cand[:, order]
    first = np.empty(n, dtype=bool)
    first[0] = True
    np.not_equal(sk[0, 1:], sk[0, :-1], out=first[1:])
    for w in range(1, sk.shape[0]):
        first[1:] |= sk[w, 1:] != sk[w, :-1]
    starts = np.flatnonzero(first)
    counts = np.diff(starts, append=n)
    return sk[:, starts], order, counts, order[starts]


# ---------------------------------------------------------------------------------------------------
# Transition structure
# ---------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Compiled:
    lower: tuple[tuple[tuple[int, int], ...], ...]  # per t: (place, need) with m >= need
    upper: tuple[tuple[tuple[int, int], ...], ...]  # per t: (place, bound) with m < bound
    never: np.ndarray  # per t: statically disabled
    change: np.ndarray  # T x P: post - pre (reset places: post)
    reset_mask: tuple[tuple[int, ...], ...]  # per t: reset places
    priorities: np.ndarray
    max_growth: np.ndarray  # per place: the largest increment (or value after a reset) of any t
    lower_arcs: _Arcs  # ``lower`` and ``upper`` flattened, for whole-frontier tests of small levels
    upper_arcs: _Arcs
    growth_t: np.ndarray  # per growth arc (a place a transition adds to, or resets to post > 0): t,
    growth_p: np.ndarray  # the place,
    growth_inc: np.ndarray  # the increment (after a reset: the value it is reset to),
    growth_reset: np.ndarray  # whether it is a reset


@dataclass(frozen=True)
class _Arcs:
    """Per-transition (place, value) tests, grouped by how many tests a transition has: in group ``g``,
    ``ts[g]`` are the transitions and ``place[g]``, ``value[g]`` their tests (transitions x tests).

    Why groups: a transition's tests then combine with one ``&`` per test position over the whole group,
    instead of a ``logical_and.reduceat`` over the rows of all tests (several times slower on the 2,222
    input arcs of TokenRing's 1,111 transitions).
    """

    ts: tuple[np.ndarray, ...]
    place: tuple[np.ndarray, ...]
    value: tuple[np.ndarray, ...]

    @staticmethod
    def make(per_t: tuple[tuple[tuple[int, int], ...], ...]) -> _Arcs:
        sizes = sorted({len(arcs) for arcs in per_t if arcs})
        ts, place, value = [], [], []
        for k in sizes:
            group = [t for t, arcs in enumerate(per_t) if len(arcs) == k]
            ts.append(np.array(group, dtype=np.int64))
            place.append(np.array([[p for p, _ in per_t[t]] for t in group], dtype=np.int64))
            value.append(np.array([[v for _, v in per_t[t]] for t in group], dtype=np.int64))
        return _Arcs(tuple(ts), tuple(place), tuple(value))

    @property
    def size(self) -> int:
        """The number of tests."""
        return sum(p.size for p in self.place)

    def apply(self, m: np.ndarray, cols: np.ndarray, test: Callable[..., np.ndarray]) -> None:
        """``m[t] &= every test of t holds`` (``test(count, value)``) for each transition with tests."""
        for ts, place, value in zip(self.ts, self.place, self.value, strict=True):
            ok = test(cols[place[:, 0]], value[:, 0, None])
            for j in range(1, place.shape[1]):
                ok &= test(cols[place[:, j]], value[:, j, None])
            m[ts] &= ok


def _compile(net: Net) -> _Compiled:
    pre, post, read, reset = net.pre, net.post, net.read, net.reset
    cap = net.capacity
    lower, upper, growth, resets = [], [], [], []  # growth: (t, place, increment, is_reset) per arc
    never = np.zeros(len(net.transitions), dtype=bool)
    change = (post - pre).astype(np.int64)
    capped = np.flatnonzero(cap >= 0).tolist()
    for i, t in enumerate(net.transitions):
        need = np.maximum(pre[i], read[i])
        lo = tuple((int(p), int(need[p])) for p in np.flatnonzero(need))
        bounds: dict[int, int] = {int(p): int(w) for p, w in t.inhibitors}
        for p in capped:
            if reset[i, p]:
                if post[i, p] > cap[p]:
                    never[i] = True
            elif post[i, p] > pre[i, p]:
                # after = m - pre + post <= cap  <=>  m < cap - post + pre + 1
                b = int(cap[p] - post[i, p] + pre[i, p] + 1)
                bounds[p] = min(bounds.get(p, b), b)
        for p, b in bounds.items():
            need_p = int(need[p])
            if b <= need_p:  # m >= need and m < b cannot both hold
                never[i] = True
        if t.guard is not None:
            raise ModelError(f"transition '{t.name}' has a guard: explore the sampled semantics "
                             "(petrigrasp.analysis.sampled) for nets with signals")
        for p in t.resets:
            change[i, p] = post[i, p]
        growth += [(i, p, int(change[i, p]), bool(reset[i, p]))
                   for p in np.flatnonzero((change[i] > 0) | (reset[i] & (post[i] > 0))).tolist()]
        lower.append(lo)
        upper.append(tuple(sorted(bounds.items())))
        resets.append(tuple(int(p) for p in t.resets))
    prio = np.array([t.priority for t in net.transitions], dtype=np.int64)
    g_t, g_p, g_inc, g_reset = (np.array([g[i] for g in growth], dtype=dt)
                                for i, dt in enumerate((np.int64, np.int64, np.int64, bool)))
    max_growth = np.zeros(len(net.places), dtype=np.int64)
    np.maximum.at(max_growth, g_p, g_inc)
    return _Compiled(tuple(lower), tuple(upper), never, change, tuple(resets), prio, max_growth,
                     _Arcs.make(tuple(lower)), _Arcs.make(tuple(upper)), g_t, g_p, g_inc, g_reset)


def _pad_rows(n_t: int) -> int:
    return 1 << max(0, (n_t - 1).bit_length())


def _enabled_matrix(comp: _Compiled, cols: np.ndarray) -> np.ndarray:
    """Transitions x frontier boolean matrix of enabled transitions, priorities applied.

    The rows are padded with False up to a power of two, so that a flat index of the transposed matrix
    splits into (source, transition) with a shift and a mask instead of a division.
    """
    n_t = len(comp.lower)
    f = cols.shape[1]
    m = np.zeros((_pad_rows(n_t), f), dtype=bool)
    n_arcs = comp.lower_arcs.size + comp.upper_arcs.size
    if f * n_arcs <= _SMALL_LEVEL or n_t > _MANY_TRANSITIONS:
        # a few whole-array passes instead of a few per arc: small levels, and every level of a net with
        # many transitions (TokenRing: 1,111), are all call overhead; in blocks of the frontier that
        # keep the transitions x block temporaries small
        block = max(1, _SMALL_LEVEL * 16 // max(1, n_t))
        for lo in range(0, f, block):
            part, sub = cols[:, lo:lo + block], m[:n_t, lo:lo + block]
            sub[:] = True
            comp.lower_arcs.apply(sub, part, np.greater_equal)
            comp.upper_arcs.apply(sub, part, np.less)
        m[:n_t][comp.never] = False
        return _apply_priorities(comp, m, f)
    tmp = np.empty(f, dtype=bool)
    for t in range(n_t):
        row = m[t]
        if comp.never[t]:
            row[:] = False
            continue
        first = True
        for p, need in comp.lower[t]:
            if first:
                np.greater_equal(cols[p], need, out=row)
                first = False
            else:
                np.greater_equal(cols[p], need, out=tmp)
                row &= tmp
        for p, bound in comp.upper[t]:
            if first:
                np.less(cols[p], bound, out=row)
                first = False
            else:
                np.less(cols[p], bound, out=tmp)
                row &= tmp
        if first:
            row[:] = True
    return _apply_priorities(comp, m, f)


def _apply_priorities(comp: _Compiled, m: np.ndarray, f: int) -> np.ndarray:
    levels = sorted(set(comp.priorities.tolist()))  # (np.unique would import numpy.ma: 20 ms)
    if len(levels) > 1:
        higher = np.zeros(f, dtype=bool)
        for level in levels[::-1]:
            members = np.flatnonzero(comp.priorities == level)
            now = m[members].any(axis=0)
            m[members] &= ~higher
            higher |= now
    return m


# ---------------------------------------------------------------------------------------------------
# Exploration
# ---------------------------------------------------------------------------------------------------
class _Buffer:
    """Rows appended to an array that grows in place (``width`` None: a 1-D array).

    Small buffers are numpy arrays grown by ``ndarray.resize``. From ``_MMAP_ABOVE`` bytes on, a buffer
    is a private anonymous ``mmap`` of its own, grown by ``mmap.resize`` (``mremap``): the pages move,
    nothing is copied, and the capacity not yet written is not resident (``ndarray.resize`` would
    zero it, i.e. touch it: on MAPK's 79 million edges the last doubling of the edge targets alone made
    256 MB resident at once). ``final()`` trims the map to the rows written, again without a copy. So
    the edge arrays are written once and never copied.
    """

    def __init__(self, dtype: type, width: int | None = None, cap: int = 4096) -> None:
        self.width = width
        self.dtype = np.dtype(dtype)
        self.data: np.ndarray = np.empty(self._shape(cap), dtype=dtype)
        self.n = 0
        self._map: mmap.mmap | None = None

    def _shape(self, rows: int) -> tuple[int, ...]:
        return (rows,) if self.width is None else (rows, self.width)

    def _row_bytes(self) -> int:
        return self.dtype.itemsize * (self.width or 1)

    def extend(self, block: np.ndarray) -> None:
        k = block.shape[0]
        if self.n + k > self.data.shape[0]:
            self._grow(max(2 * self.data.shape[0], self.n + k))
        self.data[self.n : self.n + k] = block
        self.n += k

    def _grow(self, rows: int) -> None:
        nbytes = rows * self._row_bytes()
        if self._map is None and nbytes < _MMAP_ABOVE:
            self.data.resize(self._shape(rows), refcheck=False)
            return
        old = self.data
        if self._map is not None:
            self.data = np.empty(self._shape(0), dtype=self.dtype)
            del old  # the map can only be resized once no array exports it
            try:
                self._map.resize(nbytes)
                self.data = self._view(rows)
                return
            except BufferError:  # a caller still holds a view of the rows: a new map, one copy
                old = self._view(len(self._map) // self._row_bytes())
        fresh = mmap.mmap(-1, nbytes, flags=mmap.MAP_PRIVATE)
        self._map, self.data = fresh, self._view(rows, fresh)
        self.data[: self.n] = old[: self.n]

    def _view(self, rows: int, m: mmap.mmap | None = None) -> np.ndarray:
        buf = self._map if m is None else m
        assert buf is not None
        return np.frombuffer(buf, dtype=self.dtype, count=rows * (self.width or 1)).reshape(self._shape(rows))

    def view(self) -> np.ndarray:
        return self.data[: self.n]

    def final(self) -> np.ndarray:
        if self._map is None:
            self.data.resize(self._shape(self.n), refcheck=False)
            out = self.data
        elif self.n == 0:  # (a map cannot shrink to nothing)
            out = np.empty(self._shape(0), dtype=self.dtype)
        else:
            self.data = np.empty(self._shape(0), dtype=self.dtype)
            with contextlib.suppress(BufferError):  # a view is still held: the capacity stays mapped
                self._map.resize(self.n * self._row_bytes())
            out = self._view(self.n)
        self.data, self._map = np.empty(self._shape(0), dtype=self.dtype), None
        return out


_ALLOCATOR_TUNED = False
_LIBC = None  # glibc, once ``tune_allocator`` has turned mmap off
_M_MMAP_MAX = -4
_MMAP_ABOVE = 32 << 20  # glibc's largest mmap threshold; blocks from here on are mapped (_mapped)


def tune_allocator() -> None:
    """Let glibc keep freed memory for reuse instead of unmapping it (once per process; no-op elsewhere).

    Why: on small VMs the first touch of a fresh page is what costs most (about 3 ms per MB here, more
    than the arithmetic), and by default glibc serves every large numpy array with a fresh ``mmap`` and
    returns it on free, so each BFS level and each analysis pass pays the page faults again. With mmap
    off and trimming raised, large blocks come from the heap and are reused: about 0.3 s off the
    2.5-million-state Kanban check. The cost is that the process keeps its peak heap until it exits,
    the right trade for a command-line run (``trim_heap`` hands it back between phases). The
    explorer's own large buffers are maps anyway (``_Buffer``, ``_SortedSet``): they grow, and are kept.
    """
    global _ALLOCATOR_TUNED, _LIBC
    if _ALLOCATOR_TUNED:
        return
    _ALLOCATOR_TUNED = True
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6")
        m_trim_threshold, m_top_pad, m_mmap_threshold = -1, -2, -3
        libc.mallopt(_M_MMAP_MAX, 0)
        libc.mallopt(m_trim_threshold, 1 << 30)
        libc.mallopt(m_top_pad, 64 << 20)
        libc.mallopt(m_mmap_threshold, _MMAP_ABOVE)
        _LIBC = libc
    except (OSError, AttributeError):  # not glibc
        pass


def trim_heap() -> None:
    """Return the heap's free memory to the system (``malloc_trim``), once ``tune_allocator`` has made
    glibc keep it: between phases whose temporaries the next phase would not reuse."""
    if _LIBC is not None:
        _LIBC.malloc_trim(0)


@contextmanager
def _mapped(nbytes: int) -> Iterator[None]:
    """Around one allocation or ``realloc`` of ``nbytes``: let glibc map it (the default for large blocks,
    which ``tune_allocator`` turned off), so that it grows by ``mremap`` and is unmapped when freed."""
    if _LIBC is None or nbytes < _MMAP_ABOVE:
        yield
        return
    _LIBC.mallopt(_M_MMAP_MAX, 1 << 16)
    try:
        yield
    finally:
        _LIBC.mallopt(_M_MMAP_MAX, 0)


class UnboundedNet(BudgetExceeded):
    """A monotone net fired a transition that only adds tokens: it can fire forever, so the exploration
    stops. ``prefix`` (transition indices) leads from the initial marking to a marking that enables
    ``transition``; every firing of it from there adds tokens to the ``pumped`` places."""

    def __init__(self, message: str, *, prefix: tuple[int, ...], transition: int,
                 pumped: tuple[int, ...]) -> None:
        super().__init__(message, hint="the net is unbounded; nothing else was explored")
        self.prefix = prefix
        self.transition = transition
        self.pumped = pumped


def explore(net: Net, *, max_states: int = DEFAULT_MAX_STATES, time_budget_s: float | None = None,
            progress: Callable[[int, int], None] | None = None,
            bounds: Sequence[int | None] | None = None,
            stop: Callable[[int, np.ndarray], bool] | None = None) -> StateSpace:
    """Breadth-first reachability graph of ``net`` (no guards) under the interleaving semantics.

    Raises ``BudgetExceeded`` when more than ``max_states`` states are found or ``time_budget_s``
    seconds pass, and its subclass ``UnboundedNet`` as soon as a monotone net (``Net.is_monotone``)
    fires a transition whose effect adds tokens and takes none: it can fire forever from there.
    ``progress(states, depth)`` is called after every level of the array path and at most every 0.1 s
    on the scalar path. ``bounds`` (per place, or None) are known upper bounds of the counts, e.g.
    from P-semiflows: the key digits start that wide, which spares the re-encodings of a growing place
    (BridgeAndVehicles: 12 layouts -> 1). They are taken only if the keys keep their number of words
    and stay short enough for the packed sort, never for a place with a capacity (its digit is exact
    already), and overflow is still detected, so a wrong hint costs time, never an answer. The graph is
    the same with or without them; with keys of several words the states of one BFS level may be
    numbered in another order (the key order).

    ``stop(first_id, columns)`` sees each BFS level's markings (places x states, ids from ``first_id``)
    before it is expanded; when it returns True the exploration ends there and the result is not
    ``complete``: that level's states are stored, with their shortest paths, but have no edges. With
    ``stop`` every level takes the array path, which is where the level's markings are columns, and an
    unbounded net is explored until ``stop`` or a budget ends it (no ``UnboundedNet``).
    """
    return _Explorer(net, max_states, time_budget_s, progress, bounds, stop).run()


def _tree_path(parent: memoryview, via: memoryview, state: int) -> list[int]:
    """The transitions from the root (state 0) to ``state`` along the BFS tree ``parent``/``via``."""
    path: list[int] = []
    s = state
    while s != 0:
        path.append(via[s])
        s = parent[s]
    path.reverse()
    return path


def _int_type(top: int, signed: bool) -> type:
    """The smallest integer dtype that holds 0..top (and -1 when ``signed``)."""
    for dt in ((np.int8, np.int16, np.int32) if signed else (np.uint8, np.uint16, np.uint32)):
        if top <= np.iinfo(dt).max:
            return dt
    return np.int64


# a block of sources expanded (``_Explorer._expand``): en, e_src, e_tr, then ``_dedupe``'s four arrays
_Block = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


class _Explorer:
    """One exploration: the buffers both level paths append to, and the two paths.

    - The **array path** (``_array_level``) does one BFS level in whole-array numpy passes.
    - The **scalar path** (``_scalar_levels``) does consecutive narrow levels in plain Python: keys are
      Python integers (a multi-word key packs its words with word 0 most significant, so integer order
      is the array path's key order), the markings of the frontier are lists, the visited states are a
      dict, and nothing is converted to numpy until the run of narrow levels ends. A numpy level costs
      about 0.2 ms whatever its size, which a deep, narrow state space (a chain of 50,000 one-state
      levels) pays 50,000 times; a Python state costs about a microsecond plus a fraction of one per
      transition tested.

    Both number the new states of a level in key order and give each the first of its candidates
    (least source id, then least transition) as BFS parent, so they build the same graph with the same
    ids; a level takes the scalar path when frontier x (transitions + ``_SCALAR_STATE``) is at most
    ``_SCALAR_WORK``.
    """

    def __init__(self, net: Net, max_states: int, time_budget_s: float | None,
                 progress: Callable[[int, int], None] | None, bounds: Sequence[int | None] | None,
                 stop: Callable[[int, np.ndarray], bool] | None = None) -> None:
        self.t_start = time.perf_counter()
        self.deadline = None if time_budget_s is None else self.t_start + time_budget_s
        self.time_budget_s = time_budget_s
        self.max_states = max_states
        self.progress = progress
        self.stop = stop
        self.complete = True  # False once ``stop`` ended the exploration
        self.net = net
        comp = self.comp = _compile(net)
        n_p, n_t = self.n_p, self.n_t = len(net.places), len(net.transitions)
        init = np.array([p.initial for p in net.places], dtype=np.int64).reshape(n_p, 1)
        radix = [max(int(p.initial), 1) + 1 if p.capacity is None else p.capacity + 1 for p in net.places]
        layout = _Layout.make(radix)
        if bounds is not None:
            hinted = [r if b is None or pl.capacity is not None or not 0 <= b < _MAX_HINT
                      else max(r, int(b) + 1) for r, b, pl in zip(radix, bounds, net.places, strict=True)]
            wide = _Layout.make(hinted)
            # as many words, and keys short enough that a level's sort still packs key and index
            if wide.n_words <= layout.n_words and wide.key_bits <= max(layout.key_bits, _PACKED_KEY_BITS):
                layout = wide
        self.t_dtype = _int_type(n_t, signed=True)  # -1 marks the root's parent transition
        self.t_rows = _pad_rows(n_t)  # rows of the enabled matrix
        self.t_shift = self.t_rows.bit_length() - 1
        self.keys = _Buffer(np.int64, layout.n_words)  # states x words, in id order
        self.keys.extend(layout.encode(init).T)
        self.table = _fresh_table(self.keys)
        self.dst = _Buffer(np.int32)
        self.trans = _Buffer(self.t_dtype)
        self.degree = _Buffer(_int_type(n_t, signed=False))
        self.parent = _Buffer(np.int32)
        self.ptrans = _Buffer(self.t_dtype)
        self.parent.extend(np.zeros(1, dtype=np.int32))
        self.ptrans.extend(np.full(1, -1, dtype=self.t_dtype))
        self.level_sizes = [1]
        self.fired = np.zeros(n_t, dtype=np.int64)
        self.reset_t = np.array([bool(r) for r in comp.reset_mask], dtype=bool)
        self.reset_ts = [t for t in range(n_t) if comp.reset_mask[t]]
        change = comp.change
        generator = (change >= 0).all(axis=1) & (change > 0).any(axis=1) & ~comp.never
        # with ``stop`` the caller looks for a level, not for the whole space: an unbounded net goes on
        generator = generator if net.is_monotone and stop is None else np.zeros(n_t, dtype=bool)
        self.generators = np.flatnonzero(generator)
        self.lo, self.hi, self.depth = 0, 1, 0  # the frontier is states lo..hi-1
        self.carry: tuple[list[int], list[list[int]]] | None = None  # frontier as Python lists, if made so
        self.ray: int | None = None  # the transition of a chain the scalar path hands over to _ray_levels
        self.next_progress = self.t_start + _PROGRESS_S
        # what the scalar path reads, per transition (transitions never enabled are left out of tests)
        self.py_tests = [(t, comp.lower[t], comp.upper[t]) for t in range(n_t) if not comp.never[t]]
        self.py_change = [tuple(row) for row in change.tolist()]
        self.py_resets = comp.reset_mask
        growth: list[list[tuple[int, int, bool]]] = [[] for _ in range(n_t)]
        for t, p, inc, r in zip(comp.growth_t.tolist(), comp.growth_p.tolist(), comp.growth_inc.tolist(),
                                comp.growth_reset.tolist(), strict=True):
            growth[t].append((p, inc, r))
        self.py_growth = [tuple(g) for g in growth]
        levels = set(comp.priorities.tolist())
        self.py_prio = comp.priorities.tolist() if len(levels) > 1 else None
        self.py_gens = frozenset(self.generators.tolist())
        self._set_layout(layout)

    def _set_layout(self, layout: _Layout) -> None:
        self.layout = layout
        w = layout.n_words
        self.shifts = [_WORD_BITS * (w - 1 - i) for i in range(w)]  # word 0 most significant
        self.deltas, self.py_delta = _key_deltas(self.comp.change, layout, self.shifts)
        self.py_mult = [int(m) << self.shifts[int(wd)]
                        for m, wd in zip(layout.mult, layout.word, strict=True)]
        self.py_fmax = [r - 1 for r in layout.radix]

    # -- keys as Python integers ----------------------------------------------------------------------
    def _pack(self, words: np.ndarray) -> list[int]:
        """Keys (words x n) as Python integers."""
        out = words[0].tolist()
        for w in range(1, words.shape[0]):
            out = [(a << _WORD_BITS) | b for a, b in zip(out, words[w].tolist(), strict=True)]
        return out

    def _unpack(self, packed: list[int]) -> np.ndarray:
        """Python integer keys as words x n."""
        if len(self.shifts) == 1:
            return np.array(packed, dtype=np.int64).reshape(1, len(packed))
        mask = (1 << _WORD_BITS) - 1
        return np.array([[(k >> s) & mask for k in packed] for s in self.shifts], dtype=np.int64)

    # -- the loop -------------------------------------------------------------------------------------
    def run(self) -> StateSpace:
        cost = self.n_t + _SCALAR_STATE
        while self.lo < self.hi:
            if self.ray is not None:
                t, self.ray = self.ray, None
                self._ray_levels(t)
            elif (self.stop is None and (self.hi - self.lo) * cost <= _SCALAR_WORK
                  and self._scalar_levels()):
                continue
            else:
                self._array_level()
        return self._finish()

    def _after_level(self, now: float) -> None:
        if now >= self.next_progress or self.lo == self.hi:
            self.next_progress = now + _PROGRESS_S
            if self.progress is not None:
                self.progress(self.hi, self.depth)
        if self.deadline is not None and self.lo < self.hi and now > self.deadline:
            raise BudgetExceeded(
                f"time budget of {self.time_budget_s:g} s exhausted after {self.hi} states at BFS depth "
                f"{self.depth}", hint="raise the time budget or --max-states, or check a smaller instance")

    def _too_many(self, found: int, depth: int, edges: int) -> BudgetExceeded:
        return BudgetExceeded(
            f"state-space budget exhausted: more than {self.max_states} states (found {found} by BFS depth "
            f"{depth}, {edges} edges so far)",
            hint="raise --max-states, or check a smaller instance")

    def _unbounded(self, state: int, t: int) -> UnboundedNet:
        path = _tree_path(self.parent.view().data, self.ptrans.view().data, state)
        names = self.net.transitions
        pumped = tuple(int(p) for p in np.flatnonzero(self.comp.change[t] > 0))
        places = ", ".join(self.net.places[p].name for p in pumped)
        return UnboundedNet(
            f"the net is unbounded: after {len(path)} firings '{names[t].name}' is enabled, and each firing "
            f"of it adds tokens to {places} and takes none, so it can fire forever",
            prefix=tuple(path), transition=t, pumped=pumped)

    # -- the array path -------------------------------------------------------------------------------
    def _array_level(self) -> None:
        """One BFS level in whole-array passes, in blocks of at most ``_BLOCK_STATES`` sources: the
        temporaries of a block (candidate keys, their sort, the edge arrays) stay bounded however wide
        the level. A level of one block takes its ids straight from its sort; a level of several gives
        the successors new to the visited set provisional numbers (negative in ``dst``), then sorts the
        distinct new keys of all blocks, numbers them in key order and patches the level's edges: the
        graph is the one a single block gives, id for id."""
        lo, hi = self.lo, self.hi
        n_t = self.n_t
        # ``stop`` sees the level's markings whole (before any of it is expanded): one block then
        step = hi - lo if self.stop is not None else max(1, _BLOCK_STATES)
        if hi - lo <= step:
            self._single_block()
            return
        marks = (self.dst.n, self.trans.n, self.degree.n)
        fired = np.zeros(n_t, dtype=np.int64)
        p_keys: list[np.ndarray] = []  # per block, its distinct successors new to the visited set
        p_par: list[np.ndarray] = []  # and for each, the first candidate's source and transition
        p_ptr: list[np.ndarray] = []
        pending = 0
        needed: np.ndarray | None = None  # per place, the largest value a digit must hold (overflow)
        for b0 in range(lo, hi, step):
            b1 = min(b0 + step, hi)
            block = self._expand(b0, b1, check_only=needed is not None)
            if isinstance(block, np.ndarray):  # a digit overflows: look at the rest of the level only
                needed = block if needed is None else np.maximum(needed, block)
                continue
            if needed is not None or block is None:
                continue
            en, e_src, e_tr, uniq, order, counts, first = block
            uid = self.table.lookup(uniq)
            fresh = np.flatnonzero(uid < 0)
            m = int(fresh.size)
            uid[fresh] = -1 - np.arange(pending, pending + m)  # provisional: patched below
            pending += m
            ids = np.empty(e_src.size, dtype=np.int32)
            ids[order] = np.repeat(uid.astype(np.int32), counts)
            del order
            self.dst.extend(ids)
            self.trans.extend(e_tr)
            self._count_firings(en, e_src, e_tr, b1 - b0, fired)
            if m:
                p_keys.append(uniq[:, fresh])
                rep = first[fresh]
                p_par.append((e_src[rep] + b0).astype(np.int32))
                p_ptr.append(e_tr[rep])
        if needed is not None:
            self.dst.n, self.trans.n, self.degree.n = marks
            self._relayout(needed.tolist())
            return
        self.fired += fired
        n_new = 0
        if pending:
            cand = np.concatenate(p_keys, axis=1)
            del p_keys
            uniq, order, counts, first = _dedupe(cand, self.layout.key_bits)  # first: the earliest block's
            del cand
            n_new = uniq.shape[1]
            if hi + n_new > self.max_states:
                raise self._too_many(hi + n_new, self.depth + 1, self.dst.n)
            final = np.empty(pending, dtype=np.int32)
            final[order] = np.repeat(np.arange(hi, hi + n_new, dtype=np.int32), counts)
            del order
            edges = self.dst.data[marks[0]:self.dst.n]
            for e0 in range(0, edges.size, _PATCH_EDGES):
                part = edges[e0:e0 + _PATCH_EDGES]
                prov = np.flatnonzero(part < 0)
                part[prov] = final[-1 - part[prov]]
                del part
            del edges  # no view of the edge buffer outlives the level (it grows by mremap)
            new_ids = np.arange(hi, hi + n_new)
            self.keys.extend(uniq.T)
            self.table.add(uniq, new_ids)
            self.parent.extend(np.concatenate(p_par)[first])
            self.ptrans.extend(np.concatenate(p_ptr)[first])
            self.level_sizes.append(n_new)
        self._next_level(hi + n_new)

    def _single_block(self) -> None:
        """A level expanded in one block: the ids of new states come straight from its sort."""
        lo, hi = self.lo, self.hi
        block = self._expand(lo, hi, check_only=False)
        if isinstance(block, np.ndarray):
            self._relayout(block.tolist())
            return
        if block is None:  # ``stop`` ended the exploration at this level
            return
        en, e_src, e_tr, uniq, order, counts, first = block
        n_e = e_src.size
        uid = self.table.lookup(uniq)
        fresh = np.flatnonzero(uid < 0)
        n_new = int(fresh.size)
        if hi + n_new > self.max_states:
            raise self._too_many(hi + n_new, self.depth + 1, self.dst.n + n_e)
        new_ids = np.arange(hi, hi + n_new)
        uid[fresh] = new_ids
        ids = np.empty(n_e, dtype=np.int32)
        ids[order] = np.repeat(uid.astype(np.int32), counts)
        del order
        self.dst.extend(ids)
        self.trans.extend(e_tr)
        self._count_firings(en, e_src, e_tr, hi - lo, self.fired)
        if n_new:
            new_keys = uniq[:, fresh]
            self.keys.extend(new_keys.T)
            self.table.add(new_keys, new_ids, fresh)
            rep = first[fresh]
            self.parent.extend((e_src[rep] + lo).astype(np.int32))
            self.ptrans.extend(e_tr[rep])
            self.level_sizes.append(n_new)
        self._next_level(hi + n_new)

    def _next_level(self, end: int) -> None:
        self.lo, self.hi = self.hi, end
        self.depth += 1
        self.carry = None
        self._after_level(time.perf_counter())

    def _count_firings(self, en: np.ndarray, e_src: np.ndarray, e_tr: np.ndarray, f: int,
                       fired: np.ndarray) -> None:
        """The out-degree of each source into ``degree``, the firings per transition into ``fired``."""
        if self.n_t > _MANY_TRANSITIONS:  # per firing, not per transition and state
            self.degree.extend(np.bincount(e_src, minlength=f))
            fired += np.bincount(e_tr.astype(np.intp), minlength=self.n_t)
        else:
            self.degree.extend(en.sum(axis=0))
            fired += en[:self.n_t].sum(axis=1)

    def _expand(self, b0: int, b1: int, check_only: bool) -> _Block | np.ndarray | None:
        """The successors of states ``b0..b1-1``: ``(en, e_src, e_tr, uniq, order, counts, first)``
        (``_enabled_matrix``; per edge, source (local) and transition, source-major; then ``_dedupe`` of
        the successor keys). Instead: per place the largest value it must hold if a digit would
        overflow (``check_only``: that or None, nothing else done), or None when ``stop`` ended the
        exploration here. Raises ``UnboundedNet`` when a generator is enabled."""
        comp, layout, n_t = self.comp, self.layout, self.n_t
        fkeys = self.keys.view()[b0:b1].T  # words x block
        cols = layout.decode(fkeys)
        en = _enabled_matrix(comp, cols)
        if n_t > _MANY_TRANSITIONS:  # sparse rows: no transposed copy of transitions x frontier
            flat = np.flatnonzero(en[:n_t])  # transition-major
            e_tr, e_src = np.divmod(flat, b1 - b0)
            order = np.argsort(e_src, kind="stable")  # source-major: (local source, transition)
            e_src = e_src[order]
            e_tr = e_tr[order].astype(self.t_dtype)
            del order, flat
        else:
            flat = np.flatnonzero(en.T)  # source-major: (local source, transition)
            e_src = flat >> self.t_shift
            e_tr = (flat & (self.t_rows - 1)).astype(self.t_dtype)
            del flat
        if e_src.size > 100_000:  # a large exploration: keep freed memory for reuse (small ones skip ctypes)
            tune_allocator()
        colmax = cols.max(axis=1).astype(np.int64) if self.n_p else np.zeros(0, dtype=np.int64)
        overflow = _overflow(comp, layout, cols, colmax, en, e_src, e_tr)
        if overflow is not None:
            return np.array(overflow, dtype=np.int64)
        if check_only:
            return None
        if self.stop is not None and self.stop(b0, cols):  # on-the-fly queries: the level, unexpanded
            self.degree.extend(np.zeros(b1 - b0, dtype=self.degree.data.dtype))
            self.complete = False
            self.lo = self.hi
            return None
        if self.generators.size:
            gen_en = en[self.generators]
            if gen_en.any():
                src = int(np.argmax(gen_en.any(axis=0)))
                raise self._unbounded(b0 + src, int(self.generators[np.argmax(gen_en[:, src])]))
        del cols
        succ = fkeys[:, e_src]
        succ += self.deltas[:, e_tr]
        if self.reset_ts and self.reset_t[e_tr].any():
            for t in self.reset_ts:  # a reset field becomes post: subtract what the source held there
                sel = np.flatnonzero(e_tr == t)
                if sel.size:
                    src_keys = fkeys[:, e_src[sel]]
                    for p in comp.reset_mask[t]:
                        succ[layout.word[p], sel] -= layout.field(src_keys, p) * layout.mult[p]
        uniq, order, counts, first = _dedupe(succ, layout.key_bits)
        return en, e_src, e_tr, uniq, order, counts, first

    def _relayout(self, overflow: list[int]) -> None:
        """Widen the fields that would overflow and re-encode every stored key (the level is redone)."""
        # grow by half at least, so a place that keeps growing re-encodes O(log bound) times
        radix = [max(r + r // 2, v + 1) if v >= r else r
                 for r, v in zip(self.layout.radix, overflow, strict=True)]
        layout = _Layout.make(radix)
        old, n = self.keys.view(), self.keys.n
        self.keys = _Buffer(np.int64, layout.n_words, cap=max(4096, n))
        for lo in range(0, n, _STAT_ROWS):  # a block at a time: all markings as int64 were 176 B a state
            self.keys.extend(layout.encode(self.layout.decode(old[lo:lo + _STAT_ROWS].T, dtype=np.int64)).T)
        del old
        self.table = _fresh_table(self.keys)
        self.carry = None
        self._set_layout(layout)

    # -- the scalar path ------------------------------------------------------------------------------
    def _scalar_levels(self) -> bool:
        """Narrow levels in plain Python until one is wide, would overflow a digit, or the dict is full;
        False if not even the first level could be done so (it would overflow).

        Each candidate is looked up as it is made; a key seen for the first time in the level gets a
        provisional number (its order of discovery), and once the level is complete its new keys are
        sorted and the provisional numbers in its edges replaced by ids.
        """
        tests, growth, fmax = self.py_tests, self.py_growth, self.py_fmax
        delta, mult, resets, change = self.py_delta, self.py_mult, self.py_resets, self.py_change
        prio, gens = self.py_prio, self.py_gens
        add = operator.add
        cost = self.n_t + _SCALAR_STATE
        lo, hi, depth = self.lo, self.hi, self.depth
        if self.carry is not None:
            fkeys, fmarks = self.carry
        else:
            words = self.keys.view()[lo:hi].T
            fkeys, fmarks = self._pack(words), self.layout.decode(words).T.tolist()
        table = self.table
        complete = table.count <= _SEEN_SEED  # the dict then holds every state: no table lookups
        seen = self._table_dict() if complete else {}
        first_new = hi
        o_keys: list[int] = []  # keys of the new states, in id order
        o_dst: list[int] = []
        o_tr: list[int] = []
        o_deg: list[int] = []
        o_par: list[int] = []
        o_ptr: list[int] = []
        sizes: list[int] = []
        edges0 = self.dst.n
        unbounded: tuple[int, int] | None = None
        overflow = False
        streak, streak_t = 0, -1
        while lo < hi and (hi - lo) * cost <= _SCALAR_WORK and len(seen) <= _SEEN_MAX:
            base = len(o_dst)
            fresh: dict[int, int] = {}  # key -> provisional number, for keys first seen in this level
            origin: list[tuple[int, int]] = []  # per provisional number: (frontier index, transition)
            patch: list[int] = []  # positions in o_dst that hold a provisional number
            for i, m in enumerate(fmarks):
                k = fkeys[i]
                en = []
                for t, low, up in tests:
                    for p, w in low:
                        if m[p] < w:
                            break
                    else:
                        for p, b in up:
                            if m[p] >= b:
                                break
                        else:
                            en.append(t)
                if prio is not None and len(en) > 1:
                    top = max(prio[t] for t in en)
                    en = [t for t in en if prio[t] == top]
                for t in en:
                    for p, inc, r in growth[t]:
                        if (inc if r else m[p] + inc) > fmax[p]:
                            overflow = True
                    succ = k + delta[t]
                    for p in resets[t]:
                        succ -= m[p] * mult[p]
                    v = seen.get(succ)
                    if v is None:
                        v = fresh.get(succ)
                        if v is None:
                            v = fresh[succ] = len(origin)
                            origin.append((i, t))
                        patch.append(len(o_dst))
                    o_dst.append(v)
                    o_tr.append(t)
                o_deg.append(len(en))
            if overflow or (gens and not gens.isdisjoint(o_tr[base:])):
                if not overflow:
                    j = next(j for j in range(base, len(o_tr)) if o_tr[j] in gens)
                    src = o_deg[len(o_deg) - len(fmarks):]  # which frontier state made edge j
                    counted, i = base, 0
                    while counted + src[i] <= j:
                        counted, i = counted + src[i], i + 1
                    unbounded = (lo + i, o_tr[j])
                del o_dst[base:], o_tr[base:], o_deg[len(o_deg) - len(fmarks):]
                break
            n_fresh = len(origin)
            known: list[int] | None = None
            if n_fresh and not complete:  # a provisional key may be a state of the table
                known = table.find(self._unpack(list(fresh))).tolist()
            if known is not None and max(known) >= 0:
                new = sorted(key for key, v in zip(fresh, known, strict=True) if v < 0)
            else:
                known = None
                new = sorted(fresh) if n_fresh > 1 else list(fresh)
            n_new = len(new)
            if hi + n_new > self.max_states:
                raise self._too_many(hi + n_new, depth + 1, edges0 + len(o_dst))
            final = [0] * n_fresh  # provisional number -> id
            if known is not None:
                for key, v in zip(fresh, known, strict=True):
                    final[fresh[key]] = v
            new_marks: list[list[int]] = []
            for x, key in enumerate(new):
                v = hi + x
                seen[key] = v
                p_num = fresh[key]
                final[p_num] = v
                i, t = origin[p_num]
                o_par.append(lo + i)
                o_ptr.append(t)
                nm = list(map(add, fmarks[i], change[t]))
                for p in resets[t]:
                    nm[p] = change[t][p]
                new_marks.append(nm)
            for pos in patch:
                o_dst[pos] = final[o_dst[pos]]
            o_keys += new
            if n_new:
                sizes.append(n_new)
            f = hi - lo
            fkeys, fmarks = new, new_marks
            lo, hi, depth = hi, hi + n_new, depth + 1
            if n_new == 1 and f == 1 and len(o_dst) - base == 1:  # a step along a chain
                t = o_tr[-1]
                streak, streak_t = (streak + 1 if t == streak_t else 1), t
                if streak >= _RAY_AFTER and not resets[t]:
                    self.ray = t
                    break
            else:
                streak = 0
            if not depth & 63:
                now = time.perf_counter()
                if now >= self.next_progress or (self.deadline is not None and now > self.deadline):
                    self.lo, self.hi, self.depth = lo, hi, depth  # what progress and budget messages say
                    self._after_level(now)
        if depth == self.depth and not o_deg:  # nothing done
            if unbounded is not None:
                raise self._unbounded(*unbounded)
            return False
        self._flush(o_keys, o_dst, o_tr, o_deg, o_par, o_ptr, sizes, first_new)
        self.lo, self.hi, self.depth = lo, hi, depth
        self.carry = (fkeys, fmarks)
        if unbounded is not None:
            raise self._unbounded(*unbounded)
        self._after_level(time.perf_counter())
        return True

    def _ray_levels(self, t: int) -> None:
        """Levels merged along a chain: from a frontier of one state, the states ``m + j * C[t]`` for
        j = 1, 2, ... as long as each one before enables only ``t`` and each is new and fits the layout.
        One batch of whole-array passes stands for up to ``batch`` one-state levels; batches double while
        they are used up. Stops at once if the frontier itself enables more than ``t``."""
        step, n_t = self.comp.change[t], self.n_t
        batch = _RAY_MIN
        while self.hi - self.lo == 1:
            lo, hi = self.lo, self.hi
            steps = np.arange(batch + 1)
            key = self.keys.view()[lo].reshape(-1, 1)
            cols = self.layout.decode(key).astype(np.int64) + step[:, None] * steps
            fits = ((cols >= 0) & (cols <= self.layout.field_max[:, None])).all(axis=0)
            en = _enabled_matrix(self.comp, cols)
            only_t = en[t] & (en[:n_t].sum(axis=0) == 1)  # the step from j to j + 1 is the one edge
            keys = key + self.deltas[:, t:t + 1] * steps[1:]  # words x batch: m + j C[t], j = 1..batch
            good = only_t[:batch] & fits[1:]
            good &= self.table.find(keys) < 0
            n = batch if good.all() else int(np.argmin(good))
            if not n:
                return
            if hi + n > self.max_states:  # the level that brings the state after the last allowed one
                j = self.max_states - hi + 1
                raise self._too_many(self.max_states + 1, self.depth + j, self.dst.n + j)
            ids = np.arange(hi, hi + n)
            self.dst.extend(ids)
            self.trans.extend(np.full(n, t))
            self.degree.extend(np.ones(n, dtype=np.int64))
            self.fired[t] += n
            self.parent.extend(np.concatenate([[lo], ids[:-1]]))
            self.ptrans.extend(np.full(n, t))
            new = keys[:, :n]
            self.keys.extend(new.T)
            order = np.lexsort(new[::-1])
            self.table.add(new[:, order], ids[order])
            self.level_sizes += [1] * n
            self.lo, self.hi, self.depth = hi + n - 1, hi + n, self.depth + n
            self.carry = None
            self._after_level(time.perf_counter())
            if n < batch:
                return
            batch = min(2 * batch, _RAY_MAX)

    def _table_dict(self) -> dict[int, int]:
        """Every stored state as ``{key: id}`` (small tables only)."""
        table = self.table
        if isinstance(table, _SortedSet):
            k, i = table.items()
            return dict(zip(k.tolist(), i.tolist(), strict=True))
        return dict(zip(self._pack(self.keys.view()[:table.count].T), range(table.count), strict=True))

    def _flush(self, o_keys: list[int], o_dst: list[int], o_tr: list[int], o_deg: list[int],
               o_par: list[int], o_ptr: list[int], sizes: list[int], first_new: int) -> None:
        """What a run of scalar levels found, into the buffers and the visited set."""
        self.dst.extend(np.array(o_dst, dtype=np.int32))
        tr: np.ndarray = np.array(o_tr, dtype=self.t_dtype)
        self.trans.extend(tr)
        self.fired += np.bincount(tr.astype(np.int64), minlength=self.n_t)
        self.degree.extend(np.array(o_deg, dtype=np.int64))
        self.level_sizes += sizes
        if not o_keys:
            return
        words = self._unpack(o_keys)
        self.keys.extend(words.T)
        self.parent.extend(np.array(o_par, dtype=np.int32))
        self.ptrans.extend(np.array(o_ptr, dtype=self.t_dtype))
        order = np.argsort(np.array(o_keys, dtype=object)) if words.shape[0] > 1 else np.argsort(words[0])
        self.table.add(words[:, order], order + first_new)

    def _finish(self) -> StateSpace:
        del self.table
        n_states = self.hi
        keys = self.keys.final()
        del self.keys
        n_edges = self.dst.n
        indptr = np.zeros(n_states + 1, dtype=np.int32 if n_edges < 2**31 else np.int64)
        np.cumsum(self.degree.view(), out=indptr[1:])
        del self.degree
        out = dict(keys=keys, dst=self.dst.final(), transition=self.trans.final(), indptr=indptr,
                   parent=self.parent.final(), parent_transition=self.ptrans.final(),
                   level_offsets=np.cumsum([0, *self.level_sizes]).astype(np.int64), firing_counts=self.fired)
        for a in out.values():
            a.setflags(write=False)
        trim_heap()  # the levels' freed temporaries back to the system before the analysis
        return StateSpace(net=self.net, key_layout=self.layout, elapsed_s=time.perf_counter() - self.t_start,
                          complete=self.complete, **out)


def _fresh_table(keys: _Buffer) -> _Table | _SortedSet:
    """The visited set for the stored keys: sorted arrays for one-word keys, else a hash table."""
    if keys.width == 1:
        return _SortedSet(keys)
    table = _Table(keys)
    table.grow_for(keys.n)
    table.insert(keys.view().T, np.arange(keys.n))
    return table


def _key_deltas(change: np.ndarray, layout: _Layout, shifts: list[int]) -> tuple[np.ndarray, list[int]]:
    """The key increment of each transition (reset places: + post) as words x transitions of int64 (each
    word's sum taken modulo 2**64, exact once added to a key the firing leaves in range) and as Python
    integers of the packed key (``shifts``: each word's place in it)."""
    n_t, n_w = change.shape[0], layout.n_words
    exact = [[0] * n_t for _ in range(n_w)]
    rows, places = np.nonzero(change)
    word, mult = layout.word.tolist(), layout.mult.tolist()
    for t, p, v in zip(rows.tolist(), places.tolist(), change[rows, places].tolist(), strict=True):
        exact[word[p]][t] += v * mult[p]
    wrapped = [[((x + (1 << 63)) % (1 << 64)) - (1 << 63) for x in row] for row in exact]  # two's complement
    packed = [sum(exact[w][t] << shifts[w] for w in range(n_w)) for t in range(n_t)]
    return np.array(wrapped, dtype=np.int64).reshape(n_w, n_t), packed


def _overflow(comp: _Compiled, layout: _Layout, cols: np.ndarray, colmax: np.ndarray, en: np.ndarray,
              e_src: np.ndarray, e_tr: np.ndarray) -> list[int] | None:
    """None if no enabled firing overflows a digit; else per place the largest value it must hold.

    First one comparison per place: the largest count in the frontier plus the largest increment any
    transition makes there still fits. Where it does not (on every level once a place sits at the top of
    its digit, which layouts sized by bounds make usual), only the growth arcs that could overflow are
    looked at: per firing (``e_src``, ``e_tr``), the arcs of its transition, or per arc, the sources
    where its transition is enabled, whichever touches fewer elements (few firings per state among many
    transitions, TokenRing, or many firings among few arcs at the top of their digit, Kanban).
    """
    fmax = layout.field_max
    if not (colmax + comp.max_growth > fmax).any():
        return None
    gp, inc, is_reset = comp.growth_p, comp.growth_inc, comp.growth_reset
    cand = np.flatnonzero(is_reset | (colmax[gp] + inc > fmax[gp]))
    if not cand.size:
        return None
    gt, gp, inc, is_reset = comp.growth_t[cand], gp[cand], inc[cand], is_reset[cand]
    f = cols.shape[1]
    per_firing = np.bincount(gt, minlength=len(comp.lower))[e_tr]  # candidate arcs of each firing
    total = int(per_firing.sum())
    if not total:
        return None
    if 16 * total <= cand.size * f:  # a firing's arc costs several gathers, an arc's source a byte
        first = np.searchsorted(gt, e_tr)  # the firing's first candidate arc (arcs are by transition)
        arc = np.repeat(first - (np.cumsum(per_firing) - per_firing), per_firing) + np.arange(total)
        src = np.repeat(e_src, per_firing)
        p, i = gp[arc], inc[arc]
        value = np.where(is_reset[arc], i, cols[p, src].astype(np.int64) + i)
        bad = value > fmax[p]
        if not bad.any():
            return None
        needed_f = np.zeros(cols.shape[0], dtype=np.int64)
        np.maximum.at(needed_f, p[bad], value[bad])
        return needed_f.tolist()
    if cand.size * f > _SMALL_LEVEL:  # large levels: one arc at a time, no arcs x frontier copy
        needed = [0] * cols.shape[0]
        top = fmax.tolist()
        for t, q, j, r in zip(gt.tolist(), gp.tolist(), inc.tolist(), is_reset.tolist(), strict=True):
            row = en[t]
            if row.any():
                v = j if r else int(cols[q][row].max()) + j
                if v > top[q]:
                    needed[q] = max(needed[q], v)
        return needed if any(needed) else None
    enabled = en[gt]  # candidate arcs x frontier
    fires = enabled.any(axis=1)
    top_a = np.where(enabled, cols[gp], 0).max(axis=1).astype(np.int64)  # largest source count where it fires
    value = np.where(is_reset, inc, top_a + inc)
    bad = fires & (value > fmax[gp])
    if not bad.any():
        return None
    needed_a = np.zeros(cols.shape[0], dtype=np.int64)
    np.maximum.at(needed_a, gp[bad], value[bad])
    return needed_a.tolist()
