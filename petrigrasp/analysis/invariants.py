"""P- and T-semiflows: the minimal-support non-negative integer solutions of ``y C = 0`` and ``C x = 0``.

``C`` is the incidence matrix (places x transitions, ``post - pre``). A P-semiflow ``y`` gives the linear
invariant ``y . m = y . m0`` over every reachable marking ``m``; a T-semiflow ``x`` is a multiset of firings
whose total effect is zero (firing it, in some order, returns to the marking it started from).

Algorithm: Farkas' algorithm as Martinez and Silva (1982) use it, i.e. Fourier-Motzkin elimination on the
table ``[C | I]``: column by column of ``C``, pairs of rows with opposite signs in the column are
combined so that the column becomes zero, and rows that are non-zero in it are dropped. Rows are kept
minimal-support throughout, so the rows after step ``k`` are exactly the extreme rays of the cone
``{y >= 0 : y C[:, eliminated] = 0}`` (its minimal-support elements, each unique up to a factor) and at
the end the minimal-support semiflows, each divided by the gcd of its entries. The pruning is done
before combining, by the combinatorial adjacency test of the double description method: the
combination of two rows is a minimal-support row of the next table iff no other current row has its
support inside the union of theirs (a combination that failed it would have a support strictly
containing another row's and be dropped afterwards anyway; testing first never builds it). A cheaper
necessary condition filters first: the union has at most ``rank + 2`` places, ``rank`` being the rank
of the columns eliminated so far. The column to eliminate next is the one that generates the fewest
rows (``pos * neg - pos - neg``; Colom and Silva, 1991), which keeps the table small in practice.

Arithmetic is exact: ``int64`` while a combination provably stays below ``2**62`` and Python integers
(``object`` arrays) from the first step where it might not. A table that would grow past ``max_rows``,
or a computation that would run past ``time_budget_s``, raises :class:`SemiflowBudgetExceeded` (a
:class:`~petrigrasp.errors.BudgetExceeded`) with the rows it had and the time it took: the number of
minimal semiflows can be exponential in the size of the net. Columns that every row of the table is
zero in drop out as soon as they are (once the eliminated columns span the incidence matrix, all of
them: TokenRing's P-semiflows need 110 of its 1,111 steps).

Arc kinds. Read and inhibitor arcs, capacities, priorities and guards do not change the effect of a
firing, so they do not change the semiflows: a P-semiflow of ``C`` is an invariant of such a net, and a
T-semiflow still has zero effect (whether it can be fired is a behavioural question, as for plain
nets). Reset arcs do change it: the effect of a resetting transition on the place it resets depends on
the marking. By default the semiflows are therefore those that are exact for the net *with* its resets:

- P-semiflows whose support avoids every place some transition resets (for such a ``y`` the reset does
  not touch the weighted sum, and the rest of the firing acts as ``C`` says). These are exactly the
  minimal-support semiflows of ``C`` that avoid those places.
- T-semiflows whose support avoids every transition with a reset arc.

``ignore_resets=True`` instead gives the semiflows of the net with its reset arcs deleted, which hold for
that net only; the caller must say so when reporting them.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping, Sequence
from itertools import compress
from math import gcd

import numpy as np

from petrigrasp.errors import BudgetExceeded, ModelError
from petrigrasp.model.net import Marking, Net

DEFAULT_MAX_ROWS = 20_000
_SAFE = 2**62  # int64 arithmetic is exact while every intermediate stays below this
_SLICED_ABOVE = 200_000  # rows x pairs beyond which the bit-sliced adjacency test is faster
_MAX_CELLS = 50_000_000  # entries of the table, or words of the pairs' supports: about 400 MB

Semiflow = dict[str, int]


class SemiflowBudgetExceeded(BudgetExceeded):
    """The computation was cut: ``rows`` rows in the table after ``elapsed_s`` seconds; ``reason`` says
    which budget (rows, candidate pairs or time) ran out."""

    def __init__(self, message: str, *, rows: int, elapsed_s: float, reason: str) -> None:
        super().__init__(message)
        self.rows = rows
        self.elapsed_s = elapsed_s
        self.reason = reason


class _OutOfTime(Exception):
    """Raised inside a step when the deadline passes; ``minimal_semiflows`` reports it."""


# -- the Farkas / Fourier-Motzkin engine -------------------------------------------------------------
def _normalise_rows(table: np.ndarray) -> np.ndarray:
    g = np.gcd.reduce(table, axis=1)
    g[g == 0] = 1
    return table // g[:, None]


def _pack(supp: np.ndarray) -> np.ndarray:
    """Boolean rows -> rows of uint64 bit words (little-endian bit order)."""
    rows, n = supp.shape
    words = max(1, (n + 63) // 64)
    packed = np.packbits(supp, axis=1, bitorder="little")
    out = np.zeros((rows, words * 8), dtype=np.uint8)
    out[:, : packed.shape[1]] = packed
    return out.view(np.uint64)


def _popcount(words: np.ndarray) -> np.ndarray:
    """Bits set per row of a uint64 word matrix."""
    return np.unpackbits(words.view(np.uint8), axis=1).sum(axis=1)


def _past(deadline: float | None) -> bool:
    return deadline is not None and time.perf_counter() > deadline


def _check_time(deadline: float | None) -> None:
    if _past(deadline):
        raise _OutOfTime


def _adjacent(old: np.ndarray, union: np.ndarray, deadline: float | None = None) -> np.ndarray:
    """Combinatorial adjacency test of the double description method.

    ``old`` holds the packed supports of the current rows (the extreme rays of the current cone, with
    pairwise distinct supports) and ``union`` the union of the supports of each candidate pair. The
    pair is adjacent iff no current row other than the pair itself has its support inside the union,
    i.e. iff exactly two current supports lie inside it.
    """
    if old.shape[0] * union.shape[0] > _SLICED_ABOVE:
        return _adjacent_sliced(old, union, deadline)
    out = np.zeros(union.shape[0], dtype=bool)
    chunk = max(1, 2_000_000 // max(1, old.shape[0] * old.shape[1]))
    for lo in range(0, union.shape[0], chunk):
        _check_time(deadline)
        u = union[lo : lo + chunk]
        inside = ((old[None, :, :] & ~u[:, None, :]) == 0).all(axis=2)
        out[lo : lo + chunk] = inside.sum(axis=1) == 2
    return out


def _adjacent_sliced(old: np.ndarray, union: np.ndarray, deadline: float | None = None) -> np.ndarray:
    """``_adjacent`` with the pairs as bits: for each support bit, one bit vector of the pairs whose
    union has it. A row lies inside the unions where all of its bits' vectors are set (a few ANDs of
    pairs/64 words), and three saturating bit counters tell which pairs hold a third row.

    Why: the direct test touches rows x pairs x words elements (18 million for the last step of
    BridgeAndVehicles' T-semiflows, 485 rows x 36,960 pairs, 30-58 ms here depending on the load); this
    one rows x bits x pairs / 64, a quarter to a third of the time (8-14 ms).
    """
    n_pairs = union.shape[0]
    n_words = (n_pairs + 63) // 64
    n_bits = union.shape[1] * 64
    sliced = np.zeros((n_bits + 1, n_words * 8), dtype=np.uint8)
    block = max(64, (1 << 22) // n_bits // 64 * 64)  # pairs per transposition: 4 MB of unpacked bits
    for lo in range(0, n_pairs, block):  # lo is a multiple of 64, so of 8: whole bytes of ``sliced``
        _check_time(deadline)  # the transposition of many pairs takes long too
        pair_bits = np.unpackbits(union[lo : lo + block].view(np.uint8), axis=1, bitorder="little")
        packed = np.packbits(pair_bits.T, axis=1, bitorder="little")  # support bits x pairs/8
        sliced[:n_bits, lo // 8 : lo // 8 + packed.shape[1]] = packed
    sliced[n_bits] = 0xFF  # every pair: pads the bit lists of rows with fewer bits
    sliced = sliced.view(np.uint64)
    row_bits = np.unpackbits(old.view(np.uint8), axis=1, bitorder="little").astype(bool)
    k = row_bits.sum(axis=1)
    bits = np.full((old.shape[0], max(1, int(k.max()))), n_bits, dtype=np.int64)
    rows_i, bits_i = np.nonzero(row_bits)
    bits[rows_i, np.arange(rows_i.size) - np.repeat(np.cumsum(k) - k, k)] = bits_i
    one, two, three = (np.zeros(n_words, dtype=np.uint64) for _ in range(3))  # pairs holding >= 1, 2, 3
    step = max(1, 4096 // (n_words * bits.shape[1]))  # small blocks: fresh memory costs more than ops
    for lo in range(0, old.shape[0], step):
        if not lo % (64 * step):
            _check_time(deadline)
        for inside in np.bitwise_and.reduce(sliced[bits[lo : lo + step]], axis=1):
            three |= two & inside
            two |= one & inside
            one |= inside
    return ~np.unpackbits(three.view(np.uint8), bitorder="little")[:n_pairs].astype(bool)


def minimal_semiflows(
    matrix: np.ndarray,
    *,
    max_rows: int = DEFAULT_MAX_ROWS,
    what: str = "semiflows",
    time_budget_s: float | None = None,
) -> list[tuple[int, ...]]:
    """The minimal-support non-negative integer ``y`` with ``y @ matrix == 0``, each with gcd 1.

    ``matrix`` is ``n x m`` with integer entries; the result is sorted by support (lexicographically on
    the sorted support indices). Raises ``SemiflowBudgetExceeded`` when the table would exceed
    ``max_rows`` rows, when more than ``50 * max_rows`` candidate pairs would have to be tested in one
    step, or when ``time_budget_s`` seconds pass.

    Each step keeps the rows that are zero in the eliminated column and adds the combination of every
    *adjacent* pair of rows of opposite signs (the double description method's combinatorial test,
    which is the minimal-support pruning done before the combination rather than after it). A pair
    whose support union exceeds ``rank + 2`` (rank of the columns eliminated so far) cannot be adjacent
    and is dropped first.
    """
    started = time.perf_counter()
    deadline = None if time_budget_s is None else started + time_budget_s
    mat = np.asarray(matrix)
    n, m = mat.shape
    if n == 0:
        return []
    if n * (n + m) > _MAX_CELLS:  # the table [C | I] alone: 20,000 places would take 3.2 GB
        reason = f"the table would have {n * (n + m):,} entries, budget {_MAX_CELLS:,}"
        raise SemiflowBudgetExceeded(f"{what}: not started ({reason})", rows=0, elapsed_s=0.0, reason=reason)
    big = bool(mat.size) and int(np.abs(mat).max()) >= _SAFE
    dtype = object if big else np.int64
    table = np.concatenate([mat.astype(dtype), np.eye(n, dtype=np.int64).astype(dtype)], axis=1)
    cols_int = mat.T.tolist()
    basis: list[tuple[int, list[int]]] = []  # echelon basis of the eliminated columns
    alive = np.ones(m, dtype=bool)  # columns neither eliminated nor zero in every row
    step = 0

    def cut(reason: str, rows: int) -> SemiflowBudgetExceeded:
        elapsed = time.perf_counter() - started
        return SemiflowBudgetExceeded(
            f"{what}: {rows} rows after {elapsed:.2f} s at column elimination {step} of {m} ({reason}); the "
            "net may have very many minimal semiflows",
            rows=rows,
            elapsed_s=elapsed,
            reason=reason,
        )

    def out_of_time() -> SemiflowBudgetExceeded:
        return cut(f"time budget {time_budget_s:.3g} s", table.shape[0])

    while table.shape[0]:
        if _past(deadline):
            raise out_of_time()
        col = table[:, :m]
        npos = (col > 0).sum(axis=0)
        nneg = (col < 0).sum(axis=0)
        # a column every row is zero in holds for all the rows to come (combinations of these): done
        alive &= (npos + nneg) > 0
        if not alive.any():
            break
        # Colom & Silva: eliminate the column that generates the fewest rows.
        cost = np.where(alive, npos * nneg - npos - nneg, np.iinfo(np.int64).max)
        j = int(np.argmin(cost))
        alive[j] = False
        step += 1
        c = table[:, j]
        pos = np.flatnonzero(c > 0)
        neg = np.flatnonzero(c < 0)
        zero = c == 0
        rank = len(basis)
        _add_to_basis(basis, cols_int[j])
        if len(pos) == 0 or len(neg) == 0:
            table = table[zero]
            continue
        n_pairs = len(pos) * len(neg)
        if n_pairs > 50 * max_rows:
            raise cut(f"{n_pairs} candidate pairs in one step, budget {50 * max_rows}", table.shape[0])
        if n_pairs * (n // 64 + 1) > _MAX_CELLS:  # the support words of the candidate pairs
            raise cut(
                f"{n_pairs:,} candidate pairs of {n:,} columns, budget {_MAX_CELLS:,} words", table.shape[0]
            )
        if _past(deadline):  # the basis update above may have run past it
            raise out_of_time()
        supp = _pack(table[:, m:] != 0)
        pa = np.repeat(pos, len(neg))
        nb = np.tile(neg, len(pos))
        union = supp[pa] | supp[nb]
        ok = _popcount(union) <= rank + 2
        pa, nb, union = pa[ok], nb[ok], union[ok]
        try:
            ok = _adjacent(supp, union, deadline)
        except _OutOfTime:
            raise out_of_time() from None
        pa, nb = pa[ok], nb[ok]
        n_rows = int(zero.sum()) + len(pa)
        if n_rows > max_rows:
            raise cut(f"it would grow to {n_rows} rows, budget {max_rows}", table.shape[0])
        if table.dtype != object and len(pa):
            bound = int(np.abs(table).max()) * int(np.abs(c).max())
            if 2 * bound >= _SAFE:
                table = table.astype(object)
                c = table[:, j]
        a = c[pa]  # > 0
        b = -c[nb]  # > 0
        g = np.gcd(a, b)
        combo = (b // g)[:, None] * table[pa] + (a // g)[:, None] * table[nb]
        if len(pa):
            combo = _normalise_rows(combo)
            # Distinct adjacent pairs give distinct rays; dropping equal supports anyway keeps the
            # adjacency test (which counts supports) safe.
            _, first = np.unique(_pack(combo[:, m:] != 0), axis=0, return_index=True)
            combo = combo[np.sort(first)]
        table = np.concatenate([table[zero], combo], axis=0)
    # Columns left over are all zero in every row (no row survives otherwise): nothing to do.
    result = [tuple(y) for y in _normalise_rows(table[:, m:]).tolist()]
    positions = range(n)
    result.sort(key=lambda y: list(compress(positions, y)))  # by support, as the sorted index lists
    return result


def _add_to_basis(basis: list[tuple[int, list[int]]], vec: list[int]) -> None:
    """Reduce ``vec`` against an echelon basis (fraction-free) and add it if independent."""
    v = list(vec)
    for piv, b in basis:
        f = v[piv]
        if f:
            v = [b[piv] * x - f * y for x, y in zip(v, b, strict=True)]
            g = 0
            for x in v:
                g = gcd(g, x)
            if g > 1:
                v = [x // g for x in v]
    lead = next((i for i, x in enumerate(v) if x), None)
    if lead is not None:
        basis.append((lead, v))


# -- resets -------------------------------------------------------------------------------------------
def reset_places(net: Net) -> frozenset[int]:
    """Indices of the places some transition resets."""
    return frozenset(p for t in net.transitions for p in t.resets)


def reset_transitions(net: Net) -> frozenset[int]:
    """Indices of the transitions with a reset arc."""
    return frozenset(i for i, t in enumerate(net.transitions) if t.resets)


# -- public API ---------------------------------------------------------------------------------------
def p_semiflows(
    net: Net,
    *,
    max_rows: int = DEFAULT_MAX_ROWS,
    ignore_resets: bool = False,
    time_budget_s: float | None = None,
) -> list[Semiflow]:
    """The minimal-support P-semiflows of ``net`` as ``{place name: weight}`` (support only, gcd 1).

    Each gives the invariant ``sum(w * m(p)) == sum(w * m0(p))`` over all reachable markings. With reset
    arcs, only semiflows avoiding the reset places are returned (they hold for the net with its resets);
    ``ignore_resets=True`` gives those of the net with its reset arcs deleted (see the module doc).
    """
    resets = frozenset() if ignore_resets else reset_places(net)
    rows = [i for i in range(len(net.places)) if i not in resets]
    c = np.asarray(net.incidence)[rows, :]
    found = minimal_semiflows(
        c, max_rows=max_rows, what=f"P-semiflows of '{net.name}'", time_budget_s=time_budget_s
    )
    return _named(found, [net.places[i].name for i in rows])


def t_semiflows(
    net: Net,
    *,
    max_rows: int = DEFAULT_MAX_ROWS,
    ignore_resets: bool = False,
    time_budget_s: float | None = None,
) -> list[Semiflow]:
    """The minimal-support T-semiflows of ``net`` as ``{transition name: count}`` (support only, gcd 1).

    Each is a multiset of firings with zero total effect. With reset arcs, only semiflows avoiding the
    resetting transitions are returned; ``ignore_resets=True`` gives those of the net without its resets.
    """
    resets = frozenset() if ignore_resets else reset_transitions(net)
    cols = [i for i in range(len(net.transitions)) if i not in resets]
    c = np.asarray(net.incidence)[:, cols].T
    found = minimal_semiflows(
        c, max_rows=max_rows, what=f"T-semiflows of '{net.name}'", time_budget_s=time_budget_s
    )
    return _named(found, [net.transitions[i].name for i in cols])


def _named(found: list[tuple[int, ...]], names: list[str]) -> list[Semiflow]:
    """Each vector as ``{name: entry}`` over its support, in name order (C-level iteration: a net
    with hundreds of semiflows over tens of nodes spends milliseconds here otherwise)."""
    return [dict(zip(compress(names, y), filter(None, y), strict=True)) for y in found]


def _as_vector(vec: Mapping[str, int], index: Mapping[str, int], size: int, what: str) -> list[int]:
    out = [0] * size
    for name, w in vec.items():
        if name not in index:
            raise ModelError(f"{what}: unknown name '{name}'")
        out[index[name]] = int(w)
    return out


def _marking_array(markings: np.ndarray | Iterable[Marking | Sequence[int]], n: int) -> np.ndarray:
    if isinstance(markings, np.ndarray):
        return markings.reshape(-1, n)
    rows = [m.counts if isinstance(m, Marking) else tuple(m) for m in markings]
    return np.array(rows, dtype=np.int64).reshape(-1, n)


def _first_violation(y: list[int], marks: np.ndarray, total0: int) -> tuple[int, int] | None:
    """Index and weighted sum of the first marking whose ``y``-sum differs from ``total0``."""
    if not len(marks):
        return None
    top = int(np.abs(marks).max()) if marks.size else 0
    if top * sum(y) < _SAFE and marks.dtype != object:
        sums = marks.astype(np.int64, copy=False) @ np.array(y, dtype=np.int64)
        bad = np.flatnonzero(sums != total0)
        return (int(bad[0]), int(sums[bad[0]])) if len(bad) else None
    for k, row in enumerate(marks):
        total = sum(w * int(c) for w, c in zip(y, row, strict=True))
        if total != total0:
            return k, total
    return None


def verify(
    net: Net,
    vectors: Iterable[Mapping[str, int]],
    *,
    kind: str = "p",
    markings: np.ndarray | Iterable[Marking | Sequence[int]] | None = None,
    ignore_resets: bool = False,
) -> list[str]:
    """Check semiflows against the net; the list of problems found (empty: all hold).

    ``kind="p"``: each ``y`` is non-negative and non-zero, ``y C == 0``, it avoids reset places (unless
    ``ignore_resets``), and ``y . m == y . m0`` for every marking of ``markings`` (e.g. the reachable
    markings of a state space, an array states x places). ``kind="t"``: each ``x`` is non-negative and
    non-zero, ``C x == 0``, and it avoids resetting transitions (unless ``ignore_resets``). Exact: the
    sums are Python integers.
    """
    if kind not in ("p", "t"):
        raise ValueError(f"kind must be 'p' or 't', not {kind!r}")
    cmat = [[int(v) for v in row] for row in np.asarray(net.incidence)]
    n, m = len(net.places), len(net.transitions)
    problems: list[str] = []
    marks = _marking_array(markings, n) if markings is not None else np.zeros((0, n), dtype=np.int64)
    m0 = net.initial_marking.counts
    for k, vec in enumerate(vectors):
        label = f"{kind.upper()}-semiflow #{k} {dict(vec)}"
        if kind == "p":
            y = _as_vector(vec, net.place_index, n, label)
            forbidden = set() if ignore_resets else reset_places(net)
        else:
            y = _as_vector(vec, net.transition_index, m, label)
            forbidden = set() if ignore_resets else reset_transitions(net)
        if any(v < 0 for v in y):
            problems.append(f"{label}: negative entry")
            continue
        if not any(y):
            problems.append(f"{label}: zero vector")
            continue
        bad = sorted(i for i in forbidden if y[i])
        if bad:
            names = [(net.places if kind == "p" else net.transitions)[i].name for i in bad]
            problems.append(
                f"{label}: support includes reset {'places' if kind == 'p' else 'transitions'} "
                f"{names}; not an invariant of the net with its resets"
            )
        if kind == "p":
            effect = [sum(y[p] * cmat[p][t] for p in range(n)) for t in range(m)]
            nonzero = [net.transitions[t].name for t in range(m) if effect[t]]
            if nonzero:
                problems.append(f"{label}: y.C != 0 at transitions {nonzero}")
            total0 = sum(w * c for w, c in zip(y, m0, strict=True))
            hit = _first_violation(y, marks, total0)
            if hit is not None:
                row = tuple(int(v) for v in marks[hit[0]])
                problems.append(
                    f"{label}: weighted sum {hit[1]} in marking {row} differs from "
                    f"{total0} in the initial marking"
                )
        else:
            effect = [sum(cmat[p][t] * y[t] for t in range(m)) for p in range(n)]
            nonzero = [net.places[p].name for p in range(n) if effect[p]]
            if nonzero:
                problems.append(f"{label}: C.x != 0 at places {nonzero}")
    return problems


def covered_by_p_semiflows(
    net: Net, semiflows: Iterable[Mapping[str, int]] | None = None, *, max_rows: int = DEFAULT_MAX_ROWS
) -> bool:
    """Every place lies in the support of some P-semiflow: then the net is structurally bounded
    (bounded from every initial marking); the sum of the semiflows is a strictly positive invariant."""
    flows = p_semiflows(net, max_rows=max_rows) if semiflows is None else semiflows
    covered: set[str] = set()
    for y in flows:
        covered.update(p for p, w in y.items() if w)
    return all(p.name in covered for p in net.places)


def conservative(net: Net, *, max_rows: int = DEFAULT_MAX_ROWS) -> bool:
    """Conservative in the weighted sense: some strictly positive ``y`` has ``y C = 0`` (for a net with
    resets: ``y`` must also be zero on the reset places, so such a net is never conservative)."""
    return covered_by_p_semiflows(net, max_rows=max_rows)


def strictly_conservative(net: Net) -> bool:
    """Every firing preserves the total number of tokens (``1 C = 0``) and no place is reset."""
    return not reset_places(net) and not np.asarray(net.incidence).sum(axis=0).any()


def semiflow_bounds(
    net: Net, semiflows: Iterable[Mapping[str, int]] | None = None, *, max_rows: int = DEFAULT_MAX_ROWS
) -> dict[str, int | None]:
    """Structural upper bounds from P-semiflows: ``m(p) <= floor(y . m0 / y(p))`` for every ``y`` with
    ``p`` in its support; None for a place no semiflow covers (not structurally bounded by them)."""
    flows = p_semiflows(net, max_rows=max_rows) if semiflows is None else list(semiflows)
    m0 = {p.name: p.initial for p in net.places}
    bounds: dict[str, int | None] = {p.name: None for p in net.places}
    for y in flows:
        total = sum(w * m0[p] for p, w in y.items())
        for p, w in y.items():
            if w:
                b = total // w
                old = bounds[p]
                bounds[p] = b if old is None else min(old, b)
    return bounds


def semiflow_lower_bounds(
    net: Net, semiflows: Iterable[Mapping[str, int]] | None = None, *, max_rows: int = DEFAULT_MAX_ROWS
) -> dict[str, int]:
    """Structural lower bounds from P-semiflows: for every ``y`` with ``p`` in its support and every other
    place of the support bounded (``semiflow_bounds``), ``y(p) m(p) = y . m0 - sum_q y(q) m(q)
    >= y . m0 - sum_q y(q) ub(q)`` in every reachable marking; 0 where no semiflow gives more."""
    flows = p_semiflows(net, max_rows=max_rows) if semiflows is None else list(semiflows)
    upper = semiflow_bounds(net, flows)
    m0 = {p.name: p.initial for p in net.places}
    lower = {p.name: 0 for p in net.places}
    for y in flows:
        total = sum(w * m0[p] for p, w in y.items())
        for p, w in y.items():
            others = [(v, upper[q]) for q, v in y.items() if v and q != p]
            caps = [v * b for v, b in others if b is not None]
            if not w or len(caps) != len(others):
                continue
            rest = total - sum(caps)
            if rest > 0:
                lower[p] = max(lower[p], -(-rest // w))  # ceil: m(p) is an integer
    return lower
