"""The net's transitions compiled for whole-frontier tests: enabling, priorities and digit overflow.

**Frontier** markings are columns (places x states) of the smallest unsigned dtype that holds them, so a
transition's enabling test reads only its own arc columns (inputs and read arcs as lower bounds,
inhibitor arcs and capacities as upper bounds). Priorities mask a transition where one of strictly
higher priority is enabled, exactly as ``model.semantics.enabled_transitions``. ``compile_net`` turns
a net into those tests once (``Compiled``, with the tests grouped by size in ``Arcs``);
``enabled_matrix`` applies them to a frontier; ``digit_overflow`` says, from the growth arcs, whether
an enabled firing would take a place past its key digit (``keys.KeyLayout``), before any key is made.

Why a module: this is all the explorer needs to know of the net's arcs, and all of it is read-only
arrays built once per exploration.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from petrigrasp.analysis.statespace.keys import SMALL_LEVEL
from petrigrasp.errors import ModelError
from petrigrasp.model.net import Net

if TYPE_CHECKING:  # pragma: no cover
    from petrigrasp.analysis.statespace.keys import KeyLayout

MANY_TRANSITIONS = 64  # above this, levels test all arcs at once and take edges transition-major


@dataclass(frozen=True)
class Compiled:
    """A net's transitions as the explorer tests and fires them (``compile_net``)."""

    lower: tuple[tuple[tuple[int, int], ...], ...]  # per t: (place, need) with m >= need
    upper: tuple[tuple[tuple[int, int], ...], ...]  # per t: (place, bound) with m < bound
    never: np.ndarray  # per t: statically disabled
    change: np.ndarray  # T x P: post - pre (reset places: post)
    reset_mask: tuple[tuple[int, ...], ...]  # per t: reset places
    priorities: np.ndarray
    max_growth: np.ndarray  # per place: the largest increment (or value after a reset) of any t
    lower_arcs: Arcs  # ``lower`` and ``upper`` flattened, for whole-frontier tests of small levels
    upper_arcs: Arcs
    growth_t: np.ndarray  # per growth arc (a place a transition adds to, or resets to post > 0): t,
    growth_p: np.ndarray  # the place,
    growth_inc: np.ndarray  # the increment (after a reset: the value it is reset to),
    growth_reset: np.ndarray  # whether it is a reset


@dataclass(frozen=True)
class Arcs:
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
    def make(per_t: tuple[tuple[tuple[int, int], ...], ...]) -> Arcs:
        sizes = sorted({len(arcs) for arcs in per_t if arcs})
        ts, place, value = [], [], []
        for k in sizes:
            group = [t for t, arcs in enumerate(per_t) if len(arcs) == k]
            ts.append(np.array(group, dtype=np.int64))
            place.append(np.array([[p for p, _ in per_t[t]] for t in group], dtype=np.int64))
            value.append(np.array([[v for _, v in per_t[t]] for t in group], dtype=np.int64))
        return Arcs(tuple(ts), tuple(place), tuple(value))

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


def compile_net(net: Net) -> Compiled:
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
            raise ModelError(
                f"transition '{t.name}' has a guard: explore the sampled semantics "
                "(petrigrasp.analysis.sampled) for nets with signals"
            )
        for p in t.resets:
            change[i, p] = post[i, p]
        growth += [
            (i, p, int(change[i, p]), bool(reset[i, p]))
            for p in np.flatnonzero((change[i] > 0) | (reset[i] & (post[i] > 0))).tolist()
        ]
        lower.append(lo)
        upper.append(tuple(sorted(bounds.items())))
        resets.append(tuple(int(p) for p in t.resets))
    prio = np.array([t.priority for t in net.transitions], dtype=np.int64)
    g_t, g_p, g_inc, g_reset = (
        np.array([g[i] for g in growth], dtype=dt)
        for i, dt in enumerate((np.int64, np.int64, np.int64, bool))
    )
    max_growth = np.zeros(len(net.places), dtype=np.int64)
    np.maximum.at(max_growth, g_p, g_inc)
    return Compiled(
        tuple(lower),
        tuple(upper),
        never,
        change,
        tuple(resets),
        prio,
        max_growth,
        Arcs.make(tuple(lower)),
        Arcs.make(tuple(upper)),
        g_t,
        g_p,
        g_inc,
        g_reset,
    )


def pad_rows(n_t: int) -> int:
    return 1 << max(0, (n_t - 1).bit_length())


def enabled_matrix(comp: Compiled, cols: np.ndarray) -> np.ndarray:
    """Transitions x frontier boolean matrix of enabled transitions, priorities applied.

    The rows are padded with False up to a power of two, so that a flat index of the transposed matrix
    splits into (source, transition) with a shift and a mask instead of a division.
    """
    n_t = len(comp.lower)
    f = cols.shape[1]
    m = np.zeros((pad_rows(n_t), f), dtype=bool)
    n_arcs = comp.lower_arcs.size + comp.upper_arcs.size
    if f * n_arcs <= SMALL_LEVEL or n_t > MANY_TRANSITIONS:
        # a few whole-array passes instead of a few per arc: small levels, and every level of a net with
        # many transitions (TokenRing: 1,111), are all call overhead; in blocks of the frontier that
        # keep the transitions x block temporaries small
        block = max(1, SMALL_LEVEL * 16 // max(1, n_t))
        for lo in range(0, f, block):
            part, sub = cols[:, lo : lo + block], m[:n_t, lo : lo + block]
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


def _apply_priorities(comp: Compiled, m: np.ndarray, f: int) -> np.ndarray:
    levels = sorted(set(comp.priorities.tolist()))  # (np.unique would import numpy.ma, slow to import)
    if len(levels) > 1:
        higher = np.zeros(f, dtype=bool)
        for level in levels[::-1]:
            members = np.flatnonzero(comp.priorities == level)
            now = m[members].any(axis=0)
            m[members] &= ~higher
            higher |= now
    return m


def digit_overflow(
    comp: Compiled,
    layout: KeyLayout,
    cols: np.ndarray,
    colmax: np.ndarray,
    en: np.ndarray,
    e_src: np.ndarray,
    e_tr: np.ndarray,
) -> list[int] | None:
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
    if cand.size * f > SMALL_LEVEL:  # large levels: one arc at a time, no arcs x frontier copy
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
