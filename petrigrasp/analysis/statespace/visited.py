"""The visited set: which keys are states already, and their ids.

The distinct successor keys of a level (``keys.dedupe``) are looked up, sorted, in one of two sets:
for one-word keys a sorted key array with the id of each (``SortedSet``: ``searchsorted`` with sorted
needles, then one merge pass for the new ones, into a second buffer reused level after level); for
multi-word keys a vectorised open-addressing hash table over state ids (``HashTable``), which reads
the keys themselves from the exploration's key buffer (``memory.Buffer``). ``visited_set`` builds the
one that fits the keys stored so far (the explorer builds it anew after a change of key layout).

Why a module: both answer the same calls (``lookup`` of sorted distinct keys, ``find`` of keys in any
order, ``add``, ``count``), so the explorer never asks which one it holds except to copy a small one
into its scalar path's dict (``SortedSet.items``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from petrigrasp.analysis.statespace.memory import mapped

if TYPE_CHECKING:  # pragma: no cover
    from petrigrasp.analysis.statespace.memory import Buffer

_HASH_MULT = np.array(
    [
        0x9E3779B97F4A7C15,
        0xC2B2AE3D27D4EB4F,
        0x165667B19E3779F9,
        0xD6E8FEB86659FD93,
        0xFF51AFD7ED558CCD,
        0xC4CEB9FE1A85EC53,
        0x94D049BB133111EB,
        0xBF58476D1CE4E5B9,
    ],
    dtype=np.uint64,
)


class HashTable:
    """The visited set: open addressing with linear probing over state ids, at most half full.

    A slot holds ``id + 1`` (0 is empty, so the table comes from ``np.zeros``, whose pages the kernel
    zeroes lazily) and the keys themselves stay in the exploration's key buffer, so a slot is 4 bytes:
    a small table matters more than saving the second (dependent) gather of a probe, because fresh
    memory is what costs most on small VMs. Only distinct keys are ever looked up or inserted (a
    level's successors are deduplicated by sorting first).
    """

    def __init__(self, keys: Buffer, log_size: int = 12) -> None:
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
        """``insert`` after making room (``fresh`` is for the interface of ``SortedSet``)."""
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


class SortedSet:
    """The visited set for one-word keys: the keys sorted, with the state id of each.

    A level's distinct successors arrive sorted, so looking them up is one ``searchsorted`` with sorted
    needles, and the new ones merge in with one pass over the array (into a second buffer, so memory is
    reused level after level instead of freshly touched). This beats the hash table here: no growth by
    re-insertion, 12 bytes per state and buffer, sequential access. The buffers grow by a quarter, and
    the one merged into is allocated afresh rather than copied (its content is stale anyway).
    """

    def __init__(self, keys: Buffer) -> None:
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
                with mapped(cap * np.dtype(dt).itemsize):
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


def visited_set(keys: Buffer) -> HashTable | SortedSet:
    """The visited set for the stored keys: sorted arrays for one-word keys, else a hash table."""
    if keys.width == 1:
        return SortedSet(keys)
    table = HashTable(keys)
    table.grow_for(keys.n)
    table.insert(keys.view().T, np.arange(keys.n))
    return table
