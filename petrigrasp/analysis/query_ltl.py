"""LTL over the state space: ``A phi`` for a path formula ``phi``, by the automata-theoretic method.

``A phi`` fails iff some maximal path satisfies ``not phi``. That formula becomes a generalised Büchi
automaton (the tableau of Gerth, Peled, Vardi and Wolper, 1995: "Simple on-the-fly automatic
verification of linear temporal logic"), whose product with the state space is searched for a reachable
strongly connected component that is not trivial and meets every acceptance set (``scipy.sparse.csgraph``).
Maximal state subformulas (predicates, and CTL subformulas) are the automaton's letters, evaluated over
all states by ``analysis.query``.

**Finite paths.** A maximal path that reaches a dead state ends there; the contest's LTL reads such a
path as if its last state repeated forever (stuttering), so every dead state gets a self-loop in the
product. Its CTL reads it otherwise (``AX p`` holds vacuously at a dead state, ``analysis.query``); with
the CTL reading, or a failing next, some LTL formulas of the deadlocking nets get the answer the oracle
does not give.

Budgets: a formula whose automaton has more than ``MAX_NODES`` nodes, or whose product has more than
``MAX_PRODUCT_EDGES`` edges, is not answered (said so per formula): never a wrong answer.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from petrigrasp.analysis.result import OUT_OF_TIME
from petrigrasp.model.expr import BoolOp, Const, Expr, Not
from petrigrasp.model.formula import Finally, Globally, Implies, Next, Until, is_state_formula

MAX_NODES = 4_000
MAX_PRODUCT_EDGES = 30_000_000

# Formulas in negation normal form as tuples: ("ap", i) / ("nap", i) (letter i holds / does not),
# ("true",), ("false",), ("and", a, b), ("or", a, b), ("X", a), ("U", a, b), ("R", a, b).
F = tuple
TRUE: F = ("true",)
FALSE: F = ("false",)


class TooLarge(Exception):
    """The automaton or the product exceeds its budget."""


# ---------------------------------------------------------------------------------------------------
# Formula -> negation normal form over letters
# ---------------------------------------------------------------------------------------------------
class Letters:
    """The maximal state subformulas of a path formula, numbered from 1."""

    def __init__(self) -> None:
        self.exprs: list[Expr] = []
        self.index: dict[Expr, int] = {}

    def of(self, e: Expr) -> int:
        if e not in self.index:
            self.exprs.append(e)
            self.index[e] = len(self.exprs)
        return self.index[e]


def _and(a: F, b: F) -> F:
    if a == FALSE or b == FALSE:
        return FALSE
    if a == TRUE:
        return b
    if b == TRUE:
        return a
    return ("and", a, b)


def _or(a: F, b: F) -> F:
    if a == TRUE or b == TRUE:
        return TRUE
    if a == FALSE:
        return b
    if b == FALSE:
        return a
    return ("or", a, b)


def nnf(e: Expr, letters: Letters, positive: bool = True) -> F:
    """``e`` (``positive``) or ``not e`` in negation normal form: a state subformula is a letter, the path
    operators become X, U and R (F f = true U f, G f = false R f)."""
    if isinstance(e, Not):
        return nnf(e.operand, letters, not positive)
    if isinstance(e, Const):
        return TRUE if bool(e.value) == positive else FALSE
    if is_state_formula(e):
        i = letters.of(e)
        return ("ap", i) if positive else ("nap", i)
    if isinstance(e, Implies):
        return nnf(BoolOp("or", (Not(e.left), e.right)), letters, positive)
    if isinstance(e, BoolOp):
        parts = [nnf(o, letters, positive) for o in e.operands]
        conj = (e.op == "and") == positive
        out = parts[0]
        for p in parts[1:]:
            out = _and(out, p) if conj else _or(out, p)
        return out
    if isinstance(e, Next):  # not X f = X not f on infinite (stuttered) paths
        return ("X", nnf(e.operand, letters, positive))
    if isinstance(e, Finally):
        inner = nnf(e.operand, letters, positive)
        return ("U", TRUE, inner) if positive else ("R", FALSE, inner)
    if isinstance(e, Globally):
        inner = nnf(e.operand, letters, positive)
        return ("R", FALSE, inner) if positive else ("U", TRUE, inner)
    if isinstance(e, Until):  # not (f U g) = (not f) R (not g)
        a, b = nnf(e.left, letters, positive), nnf(e.right, letters, positive)
        return ("U", a, b) if positive else ("R", a, b)
    raise TypeError(f"not a path formula: {e}")  # pragma: no cover


# ---------------------------------------------------------------------------------------------------
# Tableau (GPVW)
# ---------------------------------------------------------------------------------------------------
@dataclass
class _Node:
    incoming: set[int]
    new: set[F]
    old: set[F] = field(default_factory=set)
    next: set[F] = field(default_factory=set)


@dataclass(frozen=True)
class Automaton:
    """A generalised Büchi automaton: node i reads a state satisfying ``labels[i]`` (letters that must
    hold, letters that must not); ``succ[i]`` are the nodes that may read the next state; ``initial`` the
    nodes that may read the first; ``accepting`` one node set per until-subformula."""

    labels: tuple[tuple[frozenset[int], frozenset[int]], ...]
    succ: tuple[tuple[int, ...], ...]
    initial: tuple[int, ...]
    accepting: tuple[frozenset[int], ...]


def _negation(lit: F) -> F:
    if lit == TRUE:
        return FALSE
    if lit == FALSE:
        return TRUE
    return ("nap" if lit[0] == "ap" else "ap", lit[1])


def automaton(f: F) -> Automaton:
    """The GPVW tableau of ``f`` (negation normal form)."""
    INIT = -1
    nodes: dict[tuple[frozenset[F], frozenset[F]], tuple[int, set[int]]] = {}
    stack = [_Node({INIT}, {f})]
    while stack:
        node = stack.pop()
        if not node.new:
            key = (frozenset(node.old), frozenset(node.next))
            if key in nodes:
                nodes[key][1].update(node.incoming)
                continue
            ident = len(nodes)
            if ident >= MAX_NODES:
                raise TooLarge(f"the formula's automaton has more than {MAX_NODES} nodes")
            nodes[key] = (ident, set(node.incoming))
            stack.append(_Node({ident}, set(node.next)))
            continue
        eta = node.new.pop()
        if eta in node.old:
            stack.append(node)
            continue
        kind = eta[0]
        if kind in ("ap", "nap", "true", "false"):
            if eta == FALSE or _negation(eta) in node.old:
                continue
            node.old.add(eta)
            stack.append(node)
        elif kind == "and":
            node.old.add(eta)
            node.new |= {eta[1], eta[2]} - node.old
            stack.append(node)
        elif kind == "X":
            node.old.add(eta)
            node.next.add(eta[1])
            stack.append(node)
        else:  # or, U, R: split
            if kind == "or":
                first, second, nxt = {eta[1]}, {eta[2]}, set()
            elif kind == "U":
                first, second, nxt = {eta[1]}, {eta[2]}, {eta}
            else:  # R: b and (a or X R)
                first, second, nxt = {eta[2]}, {eta[1], eta[2]}, {eta}
            old = node.old | {eta}
            stack.append(_Node(set(node.incoming), node.new | (first - old), set(old), node.next | nxt))
            stack.append(_Node(set(node.incoming), node.new | (second - old), set(old), set(node.next)))
    ordered = sorted(nodes.items(), key=lambda kv: kv[1][0])
    labels = []
    succ: list[list[int]] = [[] for _ in ordered]
    initial = []
    for (lits, _next), (ident, incoming) in ordered:
        labels.append(
            (frozenset(x[1] for x in lits if x[0] == "ap"), frozenset(x[1] for x in lits if x[0] == "nap"))
        )
        for src in incoming:
            if src == INIT:
                initial.append(ident)
            else:
                succ[src].append(ident)
    untils = {x for (old, _n), _ in ordered for x in old if x[0] == "U"}
    accepting = tuple(
        frozenset(ident for (old, _n), (ident, _i) in ordered if u not in old or u[2] in old)
        for u in sorted(untils, key=repr)
    )
    return _reduce(
        Automaton(tuple(labels), tuple(tuple(sorted(s)) for s in succ), tuple(sorted(initial)), accepting)
    )


def _reduce(aut: Automaton) -> Automaton:
    """Merge nodes that read the same letters, have the same successors and lie in the same acceptance
    sets (they are interchangeable in every run), until none are left: the tableau makes many."""
    labels, succ, initial, accepting = (
        list(aut.labels),
        [set(x) for x in aut.succ],
        set(aut.initial),
        [set(a) for a in aut.accepting],
    )
    alive = set(range(len(labels)))
    while True:
        seen: dict[tuple, int] = {}
        rename: dict[int, int] = {}
        for i in sorted(alive):
            key = (labels[i], frozenset(succ[i]), tuple(i in a for a in accepting))
            if key in seen:
                rename[i] = seen[key]
            else:
                seen[key] = i
        if not rename:
            break
        alive -= set(rename)
        for i in alive:
            succ[i] = {rename.get(j, j) for j in succ[i]}
        initial = {rename.get(j, j) for j in initial}
        accepting = [a - set(rename) for a in accepting]
    order = sorted(alive)
    new = {old: k for k, old in enumerate(order)}
    return Automaton(
        tuple(labels[i] for i in order),
        tuple(tuple(sorted(new[j] for j in succ[i])) for i in order),
        tuple(sorted(new[j] for j in initial)),
        tuple(frozenset(new[j] for j in a) for a in accepting),
    )


# ---------------------------------------------------------------------------------------------------
# Product and emptiness
# ---------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Lasso:
    """A path that the automaton accepts: the graph's edge ids of the prefix and of the cycle that repeats
    forever (-1: the self-loop of a dead state)."""

    prefix: tuple[int, ...]
    cycle: tuple[int, ...]


def accepting_run(
    n: int,
    indptr: np.ndarray,
    dst: np.ndarray,
    dead: np.ndarray,
    letter: Callable[[int], np.ndarray],
    aut: Automaton,
    deadline: float | None = None,
) -> Lasso | None:
    """An accepting lasso of the product of the graph (states ``0..n-1``, 0 initial, a self-loop added at
    every ``dead`` state) with ``aut``, or None when there is none: no path is in its language.

    Only the reachable part of the product is built, breadth-first from the initial pairs, one level per
    pass (a pair is a state and an automaton node that may read it). Past ``deadline`` (a
    ``time.perf_counter()`` value) the product is abandoned: :class:`TooLarge`, the formula undecided."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    from petrigrasp.analysis.query_graph import ranges

    # the graph with the self-loops of dead states; gid: the graph's edge id, -1 for an added loop
    deg = np.diff(indptr) + dead
    x_indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(deg, out=x_indptr[1:])
    x_dst = np.empty(int(x_indptr[-1]), dtype=np.int64)
    x_gid = np.empty(x_dst.size, dtype=np.int64)
    loops = x_indptr[:-1][dead]
    real = np.ones(x_dst.size, dtype=bool)
    real[loops] = False
    x_dst[real], x_gid[real] = dst, np.arange(dst.size)
    x_dst[loops], x_gid[loops] = np.flatnonzero(dead), -1
    q = len(aut.labels)
    values = {i: letter(i) for pos, neg in aut.labels for i in pos | neg}
    ok = np.ones((q, n), dtype=bool)  # node j may read state s
    for j, (pos, neg) in enumerate(aut.labels):
        for i in pos:
            ok[j] &= values[i]
        for i in neg:
            ok[j] &= ~values[i]
    a_indptr = np.zeros(q + 1, dtype=np.int64)
    np.cumsum([len(x) for x in aut.succ], out=a_indptr[1:])
    a_dst = np.array([k for x in aut.succ for k in x], dtype=np.int64)

    starts = np.array([j for j in aut.initial if ok[j][0]], dtype=np.int64)  # pairs (0, j): id j
    seen = np.zeros(n * q, dtype=bool)
    seen[starts] = True
    frontier = starts
    ps, pd, pg = [], [], []
    total = 0
    while frontier.size:
        if deadline is not None and time.perf_counter() > deadline:
            raise TooLarge(f"{OUT_OF_TIME} after {total:,} product edges")
        st, nd = frontier // q, frontier % q
        e = ranges(x_indptr, st)
        rep = np.repeat(np.arange(frontier.size), deg[st])
        s2, reader, src, ge = x_dst[e], nd[rep], frontier[rep], x_gid[e]
        ae = ranges(a_indptr, reader)
        rep2 = np.repeat(np.arange(reader.size), np.diff(a_indptr)[reader])
        node, s2 = a_dst[ae], s2[rep2]
        keep = ok[node, s2]
        new = s2[keep] * q + node[keep]
        total += new.size
        if total > MAX_PRODUCT_EDGES:
            raise TooLarge(
                f"the product with the formula's automaton has more than {MAX_PRODUCT_EDGES:,} edges"
            )
        ps.append(src[rep2][keep])
        pd.append(new)
        pg.append(ge[rep2][keep])
        frontier = np.unique(new[~seen[new]])
        seen[frontier] = True
    # the reachable product, renumbered 0..m-1, and a root m before the initial pairs
    ids = np.flatnonzero(seen)
    m = ids.size
    root = m
    if n * q <= 1 << 26:  # a dense map: a gather is several times faster than a binary search
        renumber = np.full(n * q, -1, dtype=np.int64)
        renumber[ids] = np.arange(m)

        def number(x: np.ndarray) -> np.ndarray:
            return renumber[x]
    else:

        def number(x: np.ndarray) -> np.ndarray:
            return np.searchsorted(ids, x)

    none = np.zeros(0, dtype=np.int64)
    p_src = np.concatenate([number(np.concatenate([*ps, none])), np.full(starts.size, root)])
    p_dst = np.concatenate([number(np.concatenate([*pd, none])), number(starts)])
    p_gid = np.concatenate([*pg, np.full(starts.size, -2, dtype=np.int64)])
    order = np.argsort(p_src, kind="stable")
    p_src, p_dst, p_gid = p_src[order], p_dst[order], p_gid[order]
    p_indptr = np.zeros(m + 2, dtype=np.int64)
    np.cumsum(np.bincount(p_src, minlength=m + 1), out=p_indptr[1:])
    graph = csr_matrix((np.ones(p_dst.size, dtype=np.int8), p_dst, p_indptr), shape=(m + 1, m + 1))
    _, comp = connected_components(graph, directed=True, connection="strong")
    # a component is a candidate when it has an edge inside (more than one node, or a self-loop)
    inner = comp[p_src] == comp[p_dst]
    good = np.zeros(comp.max() + 1, dtype=bool)
    good[comp[p_src[inner]]] = True
    node_of = np.concatenate([ids % q, [-1]])
    for acc in aut.accepting:
        member = np.isin(node_of, list(acc))
        hit = np.zeros_like(good)
        hit[comp[member]] = True
        good &= hit
    good_nodes = np.flatnonzero(good[comp[:m]])
    if not good_nodes.size:
        return None
    return _lasso(m + 1, p_indptr, p_dst, p_gid, comp, root, good_nodes, aut, node_of)


def _lasso(
    size: int,
    indptr: np.ndarray,
    dst: np.ndarray,
    gid: np.ndarray,
    comp: np.ndarray,
    root: int,
    good_nodes: np.ndarray,
    aut: Automaton,
    node_of: np.ndarray,
) -> Lasso:
    """A shortest path from the root into an accepting component, then a cycle in it through every
    acceptance set (breadth-first searches over the product)."""
    from petrigrasp.analysis.query_graph import Graph, forward_path

    g = Graph(size, indptr, dst.astype(np.int32))
    goal = np.zeros(size, dtype=bool)
    goal[good_nodes] = True
    prefix = forward_path(g, goal, None, start=root)
    entry = int(dst[prefix[-1]]) if prefix else root
    inside = comp == comp[entry]
    cycle: list[int] = []
    at = entry
    for acc in aut.accepting:
        target = inside & np.isin(node_of, list(acc))
        if target[at]:
            continue
        step = forward_path(g, target, inside, start=at)
        cycle += step
        at = int(dst[step[-1]])
    # back to the entry, with at least one edge
    lo, hi = int(indptr[at]), int(indptr[at + 1])
    first = next(e for e in range(lo, hi) if inside[int(dst[e])])
    cycle.append(first)
    home = np.zeros(size, dtype=bool)
    home[entry] = True
    cycle += forward_path(g, home, inside, start=int(dst[first]))
    to_graph = [int(gid[e]) for e in prefix if gid[e] != -2]
    return Lasso(tuple(to_graph), tuple(int(gid[e]) for e in cycle))
