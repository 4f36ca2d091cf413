"""The explorer: one breadth-first exploration, level by level, into a ``StateSpace``.

``explore`` runs an ``_Explorer``, which holds the buffers (``memory.Buffer``) every level appends to
(keys, edge targets and transitions, out-degrees, the BFS tree) and the visited set, and takes each
level by one of three paths that build the same graph, id for id:

- **array levels** (``_array_level``, ``_single_block``): a level in whole-array numpy passes:
  decode the frontier's keys (``keys.KeyLayout``), test every transition on it (``arcs.enabled_matrix``),
  add each firing's key delta to its source's key, ``keys.dedupe`` the successors and look them up in
  the visited set; the new states take their ids straight from the sort;
- **blocked wide levels** (``_array_level``): a level wider than ``_BLOCK_STATES`` sources is expanded
  a block at a time, so its temporaries are bounded whatever its width; its new successors get
  provisional numbers, patched once the whole level is known;
- **scalar levels** (``_scalar_levels``, ``_ray_levels``): runs of narrow levels in plain Python, and
  chains of one-state levels merged into batches of array passes.

A digit that would overflow (``arcs.digit_overflow``) widens the layout and redoes the level
(``_relayout``). Exploration stops with ``BudgetExceeded`` (exit code 3) beyond ``max_states`` or
``time_budget_s``, and with ``UnboundedNet`` when a monotone net can fire a transition forever.

Why a module: this is the loop and its state; the structures it drives each live in a module of their
own, and what it leaves behind is the ``StateSpace`` of ``space``.
"""

from __future__ import annotations

import operator
import time
from collections.abc import Callable, Sequence

import numpy as np

from petrigrasp.analysis.statespace.arcs import (
    MANY_TRANSITIONS,
    compile_net,
    digit_overflow,
    enabled_matrix,
    pad_rows,
)
from petrigrasp.analysis.statespace.keys import WORD_BITS, KeyLayout, dedupe, key_deltas
from petrigrasp.analysis.statespace.memory import Buffer, trim_heap, tune_allocator
from petrigrasp.analysis.statespace.space import STAT_ROWS, StateSpace, tree_path
from petrigrasp.analysis.statespace.visited import SortedSet, visited_set
from petrigrasp.errors import BudgetExceeded
from petrigrasp.model.net import Net

DEFAULT_MAX_STATES = 5_000_000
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
_PACKED_KEY_BITS = 42  # pack with the index of 2**21 candidates (Kanban's largest level: 1.03M) (dedupe)


class UnboundedNet(BudgetExceeded):
    """A monotone net fired a transition that only adds tokens: it can fire forever, so the exploration
    stops. ``prefix`` (transition indices) leads from the initial marking to a marking that enables
    ``transition``; every firing of it from there adds tokens to the ``pumped`` places."""

    def __init__(
        self, message: str, *, prefix: tuple[int, ...], transition: int, pumped: tuple[int, ...]
    ) -> None:
        super().__init__(message, hint="the net is unbounded; nothing else was explored")
        self.prefix = prefix
        self.transition = transition
        self.pumped = pumped


def explore(
    net: Net,
    *,
    max_states: int = DEFAULT_MAX_STATES,
    time_budget_s: float | None = None,
    progress: Callable[[int, int], None] | None = None,
    bounds: Sequence[int | None] | None = None,
    stop: Callable[[int, np.ndarray], bool] | None = None,
) -> StateSpace:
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


def _int_type(top: int, signed: bool) -> type:
    """The smallest integer dtype that holds 0..top (and -1 when ``signed``)."""
    for dt in (np.int8, np.int16, np.int32) if signed else (np.uint8, np.uint16, np.uint32):
        if top <= np.iinfo(dt).max:
            return dt
    return np.int64


# a block of sources expanded (``_Explorer._expand``): en, e_src, e_tr, then ``dedupe``'s four arrays
_Block = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


class _Explorer:
    """One exploration: the buffers both level paths append to, and the two paths.

    - The **array path** (``_array_level``) does one BFS level in whole-array numpy passes.
    - The **scalar path** (``_scalar_levels``) does consecutive narrow levels in plain Python: keys are
      Python integers (a multi-word key packs its words with word 0 most significant, so integer order
      is the array path's key order), the markings of the frontier are lists, the visited states are a
      dict, and nothing is converted to numpy until the run of narrow levels ends. A numpy level has a
      fixed cost whatever its size, which a deep, narrow state space (a chain of 50,000 one-state
      levels) pays 50,000 times; a Python state costs little more than its transition tests
      (benchmarks/README.md has the figures).

    Both number the new states of a level in key order and give each the first of its candidates
    (least source id, then least transition) as BFS parent, so they build the same graph with the same
    ids; a level takes the scalar path when frontier x (transitions + ``_SCALAR_STATE``) is at most
    ``_SCALAR_WORK``.
    """

    def __init__(
        self,
        net: Net,
        max_states: int,
        time_budget_s: float | None,
        progress: Callable[[int, int], None] | None,
        bounds: Sequence[int | None] | None,
        stop: Callable[[int, np.ndarray], bool] | None = None,
    ) -> None:
        self.t_start = time.perf_counter()
        self.deadline = None if time_budget_s is None else self.t_start + time_budget_s
        self.time_budget_s = time_budget_s
        self.max_states = max_states
        self.progress = progress
        self.stop = stop
        self.complete = True  # False once ``stop`` ended the exploration
        self.net = net
        comp = self.comp = compile_net(net)
        n_p, n_t = self.n_p, self.n_t = len(net.places), len(net.transitions)
        init = np.array([p.initial for p in net.places], dtype=np.int64).reshape(n_p, 1)
        radix = [max(int(p.initial), 1) + 1 if p.capacity is None else p.capacity + 1 for p in net.places]
        layout = KeyLayout.make(radix)
        if bounds is not None:
            hinted = [
                r if b is None or pl.capacity is not None or not 0 <= b < _MAX_HINT else max(r, int(b) + 1)
                for r, b, pl in zip(radix, bounds, net.places, strict=True)
            ]
            wide = KeyLayout.make(hinted)
            # as many words, and keys short enough that a level's sort still packs key and index
            if wide.n_words <= layout.n_words and wide.key_bits <= max(layout.key_bits, _PACKED_KEY_BITS):
                layout = wide
        self.t_dtype = _int_type(n_t, signed=True)  # -1 marks the root's parent transition
        self.t_rows = pad_rows(n_t)  # rows of the enabled matrix
        self.t_shift = self.t_rows.bit_length() - 1
        self.keys = Buffer(np.int64, layout.n_words)  # states x words, in id order
        self.keys.extend(layout.encode(init).T)
        self.table = visited_set(self.keys)
        self.dst = Buffer(np.int32)
        self.trans = Buffer(self.t_dtype)
        self.degree = Buffer(_int_type(n_t, signed=False))
        self.parent = Buffer(np.int32)
        self.ptrans = Buffer(self.t_dtype)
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
        for t, p, inc, r in zip(
            comp.growth_t.tolist(),
            comp.growth_p.tolist(),
            comp.growth_inc.tolist(),
            comp.growth_reset.tolist(),
            strict=True,
        ):
            growth[t].append((p, inc, r))
        self.py_growth = [tuple(g) for g in growth]
        levels = set(comp.priorities.tolist())
        self.py_prio = comp.priorities.tolist() if len(levels) > 1 else None
        self.py_gens = frozenset(self.generators.tolist())
        self._set_layout(layout)

    def _set_layout(self, layout: KeyLayout) -> None:
        self.layout = layout
        w = layout.n_words
        self.shifts = [WORD_BITS * (w - 1 - i) for i in range(w)]  # word 0 most significant
        self.deltas, self.py_delta = key_deltas(self.comp.change, layout, self.shifts)
        self.py_mult = [
            int(m) << self.shifts[int(wd)] for m, wd in zip(layout.mult, layout.word, strict=True)
        ]
        self.py_fmax = [r - 1 for r in layout.radix]

    # -- keys as Python integers ----------------------------------------------------------------------
    def _pack(self, words: np.ndarray) -> list[int]:
        """Keys (words x n) as Python integers."""
        out = words[0].tolist()
        for w in range(1, words.shape[0]):
            out = [(a << WORD_BITS) | b for a, b in zip(out, words[w].tolist(), strict=True)]
        return out

    def _unpack(self, packed: list[int]) -> np.ndarray:
        """Python integer keys as words x n."""
        if len(self.shifts) == 1:
            return np.array(packed, dtype=np.int64).reshape(1, len(packed))
        mask = (1 << WORD_BITS) - 1
        return np.array([[(k >> s) & mask for k in packed] for s in self.shifts], dtype=np.int64)

    # -- the loop -------------------------------------------------------------------------------------
    def run(self) -> StateSpace:
        cost = self.n_t + _SCALAR_STATE
        while self.lo < self.hi:
            if self.ray is not None:
                t, self.ray = self.ray, None
                self._ray_levels(t)
            elif self.stop is None and (self.hi - self.lo) * cost <= _SCALAR_WORK and self._scalar_levels():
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
                f"{self.depth}",
                hint="raise the time budget or --max-states, or check a smaller instance",
            )

    def _too_many(self, found: int, depth: int, edges: int) -> BudgetExceeded:
        return BudgetExceeded(
            f"state-space budget exhausted: more than {self.max_states} states (found {found} by BFS depth "
            f"{depth}, {edges} edges so far)",
            hint="raise --max-states, or check a smaller instance",
        )

    def _unbounded(self, state: int, t: int) -> UnboundedNet:
        path = tree_path(self.parent.view().data, self.ptrans.view().data, state)
        names = self.net.transitions
        pumped = tuple(int(p) for p in np.flatnonzero(self.comp.change[t] > 0))
        places = ", ".join(self.net.places[p].name for p in pumped)
        return UnboundedNet(
            f"the net is unbounded: after {len(path)} firings '{names[t].name}' is enabled, and each firing "
            f"of it adds tokens to {places} and takes none, so it can fire forever",
            prefix=tuple(path),
            transition=t,
            pumped=pumped,
        )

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
            uniq, order, counts, first = dedupe(cand, self.layout.key_bits)  # first: the earliest block's
            del cand
            n_new = uniq.shape[1]
            if hi + n_new > self.max_states:
                raise self._too_many(hi + n_new, self.depth + 1, self.dst.n)
            final = np.empty(pending, dtype=np.int32)
            final[order] = np.repeat(np.arange(hi, hi + n_new, dtype=np.int32), counts)
            del order
            edges = self.dst.data[marks[0] : self.dst.n]
            for e0 in range(0, edges.size, _PATCH_EDGES):
                part = edges[e0 : e0 + _PATCH_EDGES]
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

    def _count_firings(
        self, en: np.ndarray, e_src: np.ndarray, e_tr: np.ndarray, f: int, fired: np.ndarray
    ) -> None:
        """The out-degree of each source into ``degree``, the firings per transition into ``fired``."""
        if self.n_t > MANY_TRANSITIONS:  # per firing, not per transition and state
            self.degree.extend(np.bincount(e_src, minlength=f))
            fired += np.bincount(e_tr.astype(np.intp), minlength=self.n_t)
        else:
            self.degree.extend(en.sum(axis=0))
            fired += en[: self.n_t].sum(axis=1)

    def _expand(self, b0: int, b1: int, check_only: bool) -> _Block | np.ndarray | None:
        """The successors of states ``b0..b1-1``: ``(en, e_src, e_tr, uniq, order, counts, first)``
        (``enabled_matrix``; per edge, source (local) and transition, source-major; then ``dedupe`` of
        the successor keys). Instead: per place the largest value it must hold if a digit would
        overflow (``check_only``: that or None, nothing else done), or None when ``stop`` ended the
        exploration here. Raises ``UnboundedNet`` when a generator is enabled."""
        comp, layout, n_t = self.comp, self.layout, self.n_t
        fkeys = self.keys.view()[b0:b1].T  # words x block
        cols = layout.decode(fkeys)
        en = enabled_matrix(comp, cols)
        if n_t > MANY_TRANSITIONS:  # sparse rows: no transposed copy of transitions x frontier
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
        overflow = digit_overflow(comp, layout, cols, colmax, en, e_src, e_tr)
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
        uniq, order, counts, first = dedupe(succ, layout.key_bits)
        return en, e_src, e_tr, uniq, order, counts, first

    def _relayout(self, overflow: list[int]) -> None:
        """Widen the fields that would overflow and re-encode every stored key (the level is redone)."""
        # grow by half at least, so a place that keeps growing re-encodes O(log bound) times
        radix = [
            max(r + r // 2, v + 1) if v >= r else r for r, v in zip(self.layout.radix, overflow, strict=True)
        ]
        layout = KeyLayout.make(radix)
        old, n = self.keys.view(), self.keys.n
        self.keys = Buffer(np.int64, layout.n_words, cap=max(4096, n))
        for lo in range(0, n, STAT_ROWS):  # a block at a time: all markings as int64 were 176 B a state
            self.keys.extend(layout.encode(self.layout.decode(old[lo : lo + STAT_ROWS].T, dtype=np.int64)).T)
        del old
        self.table = visited_set(self.keys)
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
                    src = o_deg[len(o_deg) - len(fmarks) :]  # which frontier state made edge j
                    counted, i = base, 0
                    while counted + src[i] <= j:
                        counted, i = counted + src[i], i + 1
                    unbounded = (lo + i, o_tr[j])
                del o_dst[base:], o_tr[base:], o_deg[len(o_deg) - len(fmarks) :]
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
            en = enabled_matrix(self.comp, cols)
            only_t = en[t] & (en[:n_t].sum(axis=0) == 1)  # the step from j to j + 1 is the one edge
            keys = key + self.deltas[:, t : t + 1] * steps[1:]  # words x batch: m + j C[t], j = 1..batch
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
        if isinstance(table, SortedSet):
            k, i = table.items()
            return dict(zip(k.tolist(), i.tolist(), strict=True))
        return dict(zip(self._pack(self.keys.view()[: table.count].T), range(table.count), strict=True))

    def _flush(
        self,
        o_keys: list[int],
        o_dst: list[int],
        o_tr: list[int],
        o_deg: list[int],
        o_par: list[int],
        o_ptr: list[int],
        sizes: list[int],
        first_new: int,
    ) -> None:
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
        out = dict(
            keys=keys,
            dst=self.dst.final(),
            transition=self.trans.final(),
            indptr=indptr,
            parent=self.parent.final(),
            parent_transition=self.ptrans.final(),
            level_offsets=np.cumsum([0, *self.level_sizes]).astype(np.int64),
            firing_counts=self.fired,
        )
        for a in out.values():
            a.setflags(write=False)
        trim_heap()  # the levels' freed temporaries back to the system before the analysis
        return StateSpace(
            net=self.net,
            key_layout=self.layout,
            elapsed_s=time.perf_counter() - self.t_start,
            complete=self.complete,
            **out,
        )
