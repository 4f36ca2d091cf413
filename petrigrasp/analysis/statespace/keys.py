"""Keys: a marking packed into 63-bit words as a mixed-radix number, and a level's keys deduplicated.

Place p is a digit of radix ``radix[p]`` (``KeyLayout``); digits never straddle words, so a key is one
word for most nets and several, the same code with W rows, for nets whose digits need more. The
encoding is linear: the key of a successor is the key of its source plus a per-transition constant
(``key_deltas``), and a reset arc subtracts the digit it clears. The explorer detects a digit that
would overflow before it happens (only output places grow), widens the radices by at least half and
redoes the level: rare, and early, when few states are stored. Radices instead of bit fields keep
keys short (Kanban: 6**16 is 42 bits, 3-bit fields 48), which lets ``dedupe`` pack key and candidate
index into one int64 more often.

**Deduplication** of a level's successors is one sort (``dedupe``): key and candidate index packed
into one int64 when they fit (usual), else an argsort. Its distinct keys come out sorted, which is
what the visited sets (``visited``) look them up by.

Why a module: the layout is the one place that knows how counts become keys and back; the result
(``space``) decodes with it and the explorer encodes with it, so neither spells out the arithmetic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from petrigrasp.errors import BudgetExceeded

SMALL_LEVEL = 1 << 16  # places (or arcs) x frontier up to which a level is done in whole-array passes
WORD_BITS = 63  # fields live in the low 63 bits, so keys are non-negative int64


@dataclass(frozen=True)
class KeyLayout:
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
    def make(radix: list[int]) -> KeyLayout:
        word, mult = [], []
        w, prod = 0, 1
        limit = 1 << WORD_BITS
        for r in radix:
            if r > limit:
                raise BudgetExceeded(
                    f"a place needs more than {WORD_BITS} bits of tokens: the net is practically unbounded",
                    hint="try the coverability analysis",
                )
            if prod * r > limit:
                w, prod = w + 1, 1
            word.append(w)
            mult.append(prod)
            prod *= r
        first = 1
        for r, wd in zip(radix, word, strict=True):
            if wd == 0:
                first *= r
        return KeyLayout(
            tuple(radix),
            np.array(word, dtype=np.int64),
            np.array(mult, dtype=np.int64),
            w + 1,
            (first - 1).bit_length(),
        )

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
        if len(self.radix) * keys.shape[1] <= SMALL_LEVEL:  # one broadcast pass: call overhead rules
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


def dedupe(cand: np.ndarray, key_bits: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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
    if cand.shape[0] == 1 and key_bits + idx_bits <= WORD_BITS:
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


def key_deltas(change: np.ndarray, layout: KeyLayout, shifts: list[int]) -> tuple[np.ndarray, list[int]]:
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
