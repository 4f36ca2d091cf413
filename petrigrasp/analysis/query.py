"""Answers to temporal queries over an explored state space: CTL, reachability, bounds and LTL.

**Semantics** (the Model Checking Contest's): a formula holds of the net when it holds in the initial
state. Paths are *maximal*: a path that reaches a dead state (nothing can fire) ends there; every other
path is infinite. So at a dead state ``d``: ``EF p``, ``AF p``, ``EG p``, ``AG p``, ``E[p U q]`` and
``A[p U q]`` are decided by ``d`` alone (``p`` or ``q`` at ``d``), ``EX p`` is false (no successor) and
``AX p`` is true (no successor violates ``p``). The contest's LTL reads a finite path as if its dead
state repeated forever instead, which changes only a next step at a dead state (``Query.logic``;
``analysis.query_ltl``). These are the readings under which every formula of the contest's oracle
(``tests/data/mcc/formula_oracle.csv``) is answered as the oracle says; a vacuous next for LTL, or a
failing or repeating one for CTL, answers some of the deadlocking nets' formulas wrongly. The README
works a three-state example by hand (``tests/analysis/test_query.py``).

**Evaluation.** Every subformula is evaluated over all states at once, as a boolean array (integers for
token sums): atoms are numpy passes over the markings array (``fireable`` over the transitions' enabling
columns, or the edges), and the temporal operators vectorised fixpoints over the CSR graph and its
transpose, each level of a search either gathering its own edges or, when it is large, one sparse
matrix-vector product over all of them (``analysis.query_graph``):

- ``EX``/``AX``: the predecessors of a set, or one product;
- ``E[p U q]`` (and ``EF``): a backward breadth-first search from ``q`` through ``p``;
- ``A[p U q]`` (and ``AF``, and ``EG p`` as ``not AF not p``): a backward search that counts, per state,
  the successor edges not yet known to satisfy the formula, and adds a ``p`` state when none is left;
- each operator first looks for a constant operand, and the graph is tested once for being one strongly
  connected component (a backward search from the initial state): in a reversible net such as Kanban
  every ``EF q`` is then "some state has q" and every ``AG q`` "every state has q", everywhere.

Formulas share the graph, its transpose, its sparse matrix and that test; answers to subformulas are
kept per evaluator, so a subformula repeated across formulas is computed once. LTL formulas go to
``analysis.query_ltl`` (automata, and the components of their product with the graph).

**Witnesses.** For the top-level operator: a shortest path to a state for ``EF`` (true) and ``AG``
(false, a counterexample), a path through ``p`` states to ``q`` for ``E[p U q]``; for ``EG`` (true) and
``AF``/``A[p U q]`` (false) a *lasso*, a path and a cycle that repeats forever, or a path that ends in a
dead state; one step for ``EX``/``AX``. The sequences fire transition by transition on the P/T path and
replay sample by sample on nets with signals.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from petrigrasp.analysis.query_graph import (
    Graph,
    PTGraph,
    SampledGraph,
    always_until,
    backward,
    forward_path,
    forward_reach,
    graph_of,
    mask,
    preds,
    pull,
    single,
)
from petrigrasp.analysis.result import OUT_OF_TIME, FormulaAnswer, Witness
from petrigrasp.analysis.symmetry import generators, invariant, template_name
from petrigrasp.errors import ModelError
from petrigrasp.model.expr import (
    Aggregate,
    Arith,
    BoolOp,
    Compare,
    Const,
    Expr,
    Neg,
    Not,
    PlaceRef,
    SignalRef,
)
from petrigrasp.model.formula import (
    Bound,
    DeadlockAtom,
    Finally,
    Fireable,
    Globally,
    Implies,
    Next,
    PathQuantifier,
    Query,
    TokenSum,
    Until,
    is_predicate,
    is_state_formula,
    walk,
)

if TYPE_CHECKING:  # pragma: no cover
    from petrigrasp.analysis.sampled import SampledSpace
    from petrigrasp.analysis.statespace import StateSpace
    from petrigrasp.model.net import Net


class Unsupported(Exception):
    """A formula this evaluator does not answer (said per formula, never answered wrongly)."""


# ---------------------------------------------------------------------------------------------------
# Evaluation
# ---------------------------------------------------------------------------------------------------
class Evaluator:
    """Evaluates formulas over one graph; subformula answers are shared across formulas."""

    def __init__(self, graph: Graph, deadline: float | None = None) -> None:
        self.g = graph
        self.deadline = deadline  # a time.perf_counter() value past which an LTL product is abandoned
        self._memo: dict[Expr, np.ndarray] = {}

    # -- predicates and values --------------------------------------------------------------------
    def values(self, e: Expr) -> np.ndarray:
        """``e`` in every state: booleans for formulas, integers for counts (scalars broadcast)."""
        hit = self._memo.get(e)
        if hit is None:
            hit = np.broadcast_to(np.asarray(self._compute(e)), (self.g.n,))
            self._memo[e] = hit
        return hit

    def sat(self, e: Expr) -> np.ndarray:
        """The states where formula ``e`` holds."""
        return _truth(self.values(e))

    def _compute(self, e: Expr) -> np.ndarray | bool | int | float:
        g = self.g
        if isinstance(e, Const):
            return e.value
        if isinstance(e, PlaceRef | SignalRef):
            return g.column(e.name)
        if isinstance(e, TokenSum):
            return self._token_sum(tuple(sorted(e.names)))
        if isinstance(e, Neg):
            return -self.values(e.operand).astype(np.int64)
        if isinstance(e, Arith):
            a, b = self.values(e.left).astype(np.int64), self.values(e.right).astype(np.int64)
            return {"+": np.add, "-": np.subtract, "*": np.multiply}[e.op](a, b)
        if isinstance(e, Compare):
            return _COMPARE[e.op](*_same_width(self.values(e.left), self.values(e.right)))
        if isinstance(e, BoolOp):
            parts = [self.sat(o) for o in e.operands]
            fold = np.logical_and if e.op == "and" else np.logical_or
            out = parts[0].copy()
            for p in parts[1:]:
                fold(out, p, out=out)
            return out
        if isinstance(e, Not):
            return ~self.sat(e.operand)
        if isinstance(e, Implies):
            return ~self.sat(e.left) | self.sat(e.right)
        if isinstance(e, Aggregate):
            table = np.array([self.sat(o) for o in e.operands]).reshape(len(e.operands), g.n)
            if e.func == "all":
                return np.asarray(table.all(axis=0))
            if e.func == "any":
                return np.asarray(table.any(axis=0))
            return table.sum(axis=0, dtype=np.int64)
        if isinstance(e, Fireable):
            if not e.names:
                return False
            return g.fireable(e.names)
        if isinstance(e, DeadlockAtom):
            return g.deadlock()
        if isinstance(e, PathQuantifier):
            return self._quantified(e)
        if isinstance(e, Bound):
            raise Unsupported(f"'{e}' is a query of its own, not part of a formula")
        raise Unsupported(f"'{e}' is not a state formula (a path operator needs A or E right above it)")

    def _token_sum(self, names: tuple[str, ...]) -> np.ndarray:
        """Tokens of ``names`` together, in the narrowest unsigned type their bounds allow: on a small VM
        the memory an atom touches is most of its cost (Kanban: 2.5 million states, one byte each)."""
        key = TokenSum(names)
        hit = self._memo.get(key)
        if hit is not None:
            return hit
        g = self.g
        if not names:
            return np.zeros(g.n, dtype=np.uint8)
        top = sum(g.column_max(n) for n in names)
        dt = next((t for t in (np.uint8, np.uint16, np.uint32) if top <= np.iinfo(t).max), np.int64)
        total = g.column(names[0]).astype(dt)
        for name in names[1:]:
            np.add(total, g.column(name), out=total, casting="unsafe")
        self._memo[key] = total
        return total

    # -- LTL ----------------------------------------------------------------------------------------
    def ltl(self, query: Query) -> FormulaAnswer:
        """``A phi`` / ``E phi`` (the query's formula) at the initial state by the automaton route
        (``analysis.query_ltl``), whatever the shape of ``phi``: ``E phi`` holds iff some maximal path
        satisfies ``phi``; ``A phi`` iff none satisfies ``not phi``."""
        from petrigrasp.analysis import query_ltl as L

        e = query.formula
        if not isinstance(e, PathQuantifier):
            raise ModelError(f"'{e}' is not a path quantifier over a path formula")
        g = self.g
        letters = L.Letters()
        existential = e.quantifier == "E"
        try:
            aut = L.automaton(L.nnf(e.path, letters, positive=existential))
            run = L.accepting_run(
                g.n, g.indptr, g.dst, g.dead, lambda i: self.sat(letters.exprs[i - 1]), aut, self.deadline
            )
        except L.TooLarge as exc:
            return FormulaAnswer(query.name, str(e), None, note=f"not decided: {exc}")
        except (Unsupported, ModelError) as exc:
            return FormulaAnswer(query.name, str(e), None, note=f"not supported: {exc}")
        value = (run is not None) == existential
        if run is None:
            return FormulaAnswer(query.name, str(e), value)
        role = "witness" if existential else "counterexample"
        real = list(run.prefix)
        w = g.witness(real)
        if all(x < 0 for x in run.cycle):  # the path ends in a dead state
            return FormulaAnswer(
                query.name, str(e), value, w, None, role, "the path ends in a dead marking: a maximal path"
            )
        loop = g.witness([*real, *run.cycle]).sequence[len(w.sequence) :]
        return FormulaAnswer(query.name, str(e), value, w, loop, role)

    # -- CTL ----------------------------------------------------------------------------------------
    def _quantified(self, e: PathQuantifier) -> np.ndarray:
        p, q = e.path, e.quantifier
        if is_state_formula(p):
            return self.sat(p)  # A p = E p = p
        if isinstance(p, Next) and is_state_formula(p.operand):
            z = self.sat(p.operand)
            return self._ex(z) if q == "E" else self._ax(z)
        if isinstance(p, Finally) and is_state_formula(p.operand):
            z = self.sat(p.operand)
            return self._ef(z) if q == "E" else self._au(None, z)
        if isinstance(p, Globally) and is_state_formula(p.operand):
            z = self.sat(p.operand)
            return ~self._au(None, ~z) if q == "E" else ~self._ef(~z)
        if isinstance(p, Until) and is_state_formula(p.left) and is_state_formula(p.right):
            a, b = self.sat(p.left), self.sat(p.right)
            return self._eu(a, b) if q == "E" else self._au(a, b)
        raise Unsupported(f"'{e}' is not a CTL formula (LTL and CTL* path formulas are not supported)")

    # Each operator first looks for a constant operand (cheap, and frequent: in a strongly connected graph
    # every EF and AG is one), which decides it without a pass over the edges.
    def _ex(self, z: np.ndarray) -> np.ndarray:
        g = self.g
        count = int(z.sum())
        if count == 0:
            return _const(g.n, False)
        if count == g.n:
            return ~g.dead
        idx = np.flatnonzero(z)
        if pull(g, idx):
            return g.count_into(z) > 0
        return mask(g.n, preds(g, idx))

    def _ax(self, z: np.ndarray) -> np.ndarray:
        return ~self._ex(~z)  # every successor: vacuously true at a dead state (the contest's reading)

    def _ef(self, z: np.ndarray) -> np.ndarray:
        return self._eu(None, z)

    def _eu(self, a: np.ndarray | None, b: np.ndarray) -> np.ndarray:
        g = self.g
        if not b.any() or b.all():
            return b
        if a is not None and a.all():
            a = None
        if a is not None and not a.any():
            return b
        if a is None and g.one_scc:
            return _const(g.n, True)
        return backward(g, b, a)

    def _au(self, a: np.ndarray | None, b: np.ndarray) -> np.ndarray:
        g = self.g
        if not b.any() or b.all():
            return b
        if a is not None and a.all():
            a = None
        if a is not None and not a.any():
            return b
        return always_until(g, a, b)

    # -- answers at the initial state ---------------------------------------------------------------
    def holds(self, e: Expr) -> bool:
        """``e`` in the initial state; a top-level ``EF``/``AG`` of a predicate reads no edges."""
        if (
            isinstance(e, PathQuantifier)
            and isinstance(e.path, Finally | Globally)
            and is_state_formula(e.path.operand)
        ):
            z = self.sat(e.path.operand)
            if isinstance(e.path, Finally) and e.quantifier == "E":
                return bool(z.any())
            if isinstance(e.path, Globally) and e.quantifier == "A":
                return bool(z.all())
        if isinstance(e, Not):
            return not self.holds(e.operand)
        return bool(self.sat(e)[0])

    def answer(self, query: Query) -> FormulaAnswer:
        """The answer to ``query`` with a witness where the top-level operator has one."""
        e = query.formula
        if isinstance(e, PathQuantifier) and (query.logic == "ltl" or not _ctl(e)):
            return self.ltl(query)
        try:
            if isinstance(e, Bound):
                v = self.values(e.operand)
                best = int(np.argmax(v))
                return FormulaAnswer(
                    query.name, str(e), int(v[best]), self.g.witness(self.g.tree_path(best)), role="witness"
                )
            value = self.holds(e)
        except (Unsupported, ModelError) as exc:  # e.g. a signal the state does not keep
            return FormulaAnswer(query.name, str(e), None, note=f"not supported: {exc}")
        w, loop, role, note = _explain(self, e, value)
        return FormulaAnswer(query.name, str(e), value, w, loop, role, note)


_COMPARE = {
    "==": np.equal,
    "!=": np.not_equal,
    "<": np.less,
    "<=": np.less_equal,
    ">": np.greater,
    ">=": np.greater_equal,
}


def _same_width(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A constant side in the other side's integer type when it fits, so a comparison of a byte-wide
    count does not widen the whole array to 64 bits."""

    def fit(const: np.ndarray, like: np.ndarray) -> np.ndarray:
        if (
            const.strides == (0,)
            and like.strides != (0,)
            and const.dtype.kind in "ui"
            and like.dtype.kind in "ui"
            and const.size
        ):
            c = int(const[0])
            info = np.iinfo(like.dtype)
            if info.min <= c <= info.max:
                return np.broadcast_to(np.asarray(c, dtype=like.dtype), const.shape)
        return const

    return fit(a, b), fit(b, a)


def _ctl(e: PathQuantifier) -> bool:
    """A quantifier right above one path operator over state formulas (or above a state formula)."""
    p = e.path
    if isinstance(p, Next | Finally | Globally):
        return is_state_formula(p.operand)
    if isinstance(p, Until):
        return is_state_formula(p.left) and is_state_formula(p.right)
    return is_state_formula(p)


def _const(n: int, value: bool) -> np.ndarray:
    return np.broadcast_to(np.bool_(value), (n,))


def _truth(v: np.ndarray) -> np.ndarray:
    return v if v.dtype == np.bool_ else v != 0


# ---------------------------------------------------------------------------------------------------
# Witnesses
# ---------------------------------------------------------------------------------------------------
_Explained = tuple[Witness | None, tuple[str, ...] | None, str | None, str | None]  # and loop, role, note


def _explain(ev: Evaluator, e: Expr, value: bool) -> _Explained:
    """A path that shows why ``e`` has ``value`` in the initial state, for the top-level operators that
    have one (``not`` flips the question); (None, None, None, None) otherwise."""
    flipped = False
    while isinstance(e, Not):
        e, value, flipped = e.operand, not value, not flipped
    if not isinstance(e, PathQuantifier):
        return None, None, None, None
    role = "witness" if value != flipped else "counterexample"
    g, p, q = ev.g, e.path, e.quantifier
    # the existential reading that holds: E-formulas when true, the negated A-formulas when false
    if (q == "E") != value:
        return None, None, None, None  # a true A- or a false E-formula: no one path shows it
    if isinstance(p, Finally | Until) and q == "E":  # EF z / E[a U b]: a path to the first b
        goal = ev.sat(p.operand if isinstance(p, Finally) else p.right)
        through = None if isinstance(p, Finally) else ev.sat(p.left)
        return g.witness(forward_path(g, goal, through)), None, role, None
    if isinstance(p, Globally) and q == "A":  # AG z false: a path to a state without z
        return g.witness(forward_path(g, ~ev.sat(p.operand), None)), None, role, None
    if isinstance(p, Next):
        z = ev.sat(p.operand)
        bad = z if q == "E" else ~z
        lo, hi = int(g.indptr[0]), int(g.indptr[1])
        hits = np.flatnonzero(bad[g.dst[lo:hi]])  # some: EX z holds, or AX z fails (never at a dead state)
        return g.witness([lo + int(hits[0])]), None, role, None
    if isinstance(p, Globally) and q == "E":  # EG z: a lasso or a dead end inside EG z
        w, loop, note = _lasso(ev, ev.sat(e))
        return w, loop, role, note
    if isinstance(p, Finally | Until) and q == "A":
        # not A[a U b]: a path through a and not b to a state with neither, or one that avoids b forever
        b = ev.sat(p.operand if isinstance(p, Finally) else p.right)
        if isinstance(p, Until):
            a = ev.sat(p.left)
            stop = ~a & ~b
            reach = backward(g, stop, ~b)
            if reach[0]:
                return g.witness(forward_path(g, stop, ~b)), None, role, None
        w, loop, note = _lasso(ev, ~always_until(g, None, b))
        return w, loop, role, note
    return None, None, None, None


def _lasso(ev: Evaluator, inside: np.ndarray) -> tuple[Witness, tuple[str, ...] | None, str | None]:
    """A maximal path from the initial state that stays in ``inside`` (every non-dead state of which has a
    successor in it: the states of some ``EG``): to a dead state if one is reachable inside, else a
    shortest path to a state on a cycle and a shortest cycle back to it."""
    g = ev.g
    dead = inside & g.dead
    if dead.any():
        dead &= forward_reach(g, inside)
    if dead.any():
        path = forward_path(g, dead, inside)
        return g.witness(path), None, "the path ends in a dead marking: a maximal path"
    # walk inside, always to the smallest successor id (towards the initial state), until a state repeats
    seen: set[int] = set()
    s = 0
    while s not in seen:
        seen.add(s)
        succ = g.dst[int(g.indptr[s]) : int(g.indptr[s + 1])]
        s = int(succ[inside[succ]].min())
    prefix = forward_path(g, single(g.n, s), inside)
    w = g.witness(prefix)
    loop = g.witness(prefix + _cycle(g, s, inside)).sequence[len(w.sequence) :]
    return w, loop, None


def _cycle(g: Graph, s: int, inside: np.ndarray) -> list[int]:
    """The edges of a shortest cycle from ``s`` back to ``s`` through ``inside`` (``s`` lies on one)."""
    return forward_path(g, single(g.n, s), inside, start=s, nonempty=True)


# ---------------------------------------------------------------------------------------------------
# Entry points
# ---------------------------------------------------------------------------------------------------
def symmetric(net: Net, queries: Sequence[Query]) -> bool:
    """Whether the queries read the joints of ``net`` alike, so that the sampled space explored up to
    joint symmetry (``analysis.sampled``) answers them as the full one does: each query is invariant
    under renaming the joints (by a transposition and by a cycle, which generate every permutation), or
    belongs to a template ``NAME[j in J]`` whose instances together are."""
    return all(not bad for _, bad in _symmetry_groups(net, queries))


def _symmetry_groups(net: Net, queries: Sequence[Query]) -> list[tuple[list[int], bool]]:
    """The queries grouped (one alone, or the instances of one template) with "not symmetric" flags."""
    joints = net.joints
    groups: dict[str, list[int]] = {}
    for i, q in enumerate(queries):
        groups.setdefault(template_name(q.name, joints) if len(joints) > 1 else q.name, []).append(i)
    if len(joints) < 2:
        return [(idx, False) for idx in groups.values()]
    swap, cycle = generators(joints)
    out = []
    for idx in groups.values():
        lone = [i for i in idx if invariant([queries[i].formula], (swap, cycle))]
        if len(lone) == len(idx):
            out += [([i], False) for i in idx]
        else:
            out.append((idx, not invariant([queries[i].formula for i in idx], (swap, cycle))))
    return out


_OUT_OF_TIME = f"not decided: {OUT_OF_TIME} before this formula"


def evaluate(
    space: StateSpace | SampledSpace | Graph,
    queries: Sequence[Query],
    progress: Callable[[int], None] | None = None,
    deadline: float | None = None,
) -> tuple[FormulaAnswer, ...]:
    """Answer ``queries`` (in order) over one completely explored state space. Past ``deadline`` (a
    ``time.perf_counter()`` value) the formulas not yet begun, and an LTL product being built, are left
    undecided, said so."""
    if getattr(space, "complete", True) is False:
        raise ModelError("the state space was not explored completely; use answer() for on-the-fly queries")
    g = space if isinstance(space, Graph) else graph_of(space)
    ev = Evaluator(g, deadline)
    if isinstance(g, SampledGraph) and g.space.symmetric:
        answers = _evaluate_symmetric(ev, g.space.net, queries)
        if progress is not None:
            progress(len(queries))
        return answers
    out = []
    for i, q in enumerate(queries):
        if deadline is not None and time.perf_counter() > deadline:
            out.append(FormulaAnswer(q.name, str(q.formula), None, note=_OUT_OF_TIME))
        else:
            out.append(ev.answer(q))
        if progress is not None:
            progress(i + 1)
    return tuple(out)


def _evaluate_symmetric(ev: Evaluator, net: Net, queries: Sequence[Query]) -> tuple[FormulaAnswer, ...]:
    """Answers over a space explored up to joint symmetry. A query that reads the joints alike is answered
    as usual. The instances of a template ``NAME[j in J]`` that only together read the joints alike share
    one answer: the initial state is symmetric, so every instance has the value of their conjunction
    (``AG`` instances: of ``AG`` over the conjunction, whose counterexample shows one failing joint)."""
    out: list[FormulaAnswer | None] = [None] * len(queries)
    for idx, bad in _symmetry_groups(net, queries):
        if bad:
            for i in idx:
                q = queries[i]
                out[i] = FormulaAnswer(
                    q.name,
                    str(q.formula),
                    None,
                    note="not decided: it names joints "
                    "unlike each other, and the space was explored up to joint symmetry",
                )
            continue
        if len(idx) == 1:
            out[idx[0]] = ev.answer(queries[idx[0]])
            continue
        formulas = [queries[i].formula for i in idx]
        if all(_is_ag(f) for f in formulas):
            inner = BoolOp("and", tuple(f.path.operand for f in formulas))  # type: ignore[attr-defined]
            joint: Expr = PathQuantifier("A", Globally(inner))
        else:
            joint = BoolOp("and", tuple(formulas))
        a = ev.answer(Query("", joint))
        note = "answered for all joints together, up to joint symmetry" + (
            "; the path shows it for one of them" if a.witness is not None else ""
        )
        for i in idx:
            q = queries[i]
            out[i] = FormulaAnswer(
                q.name,
                str(q.formula),
                a.value,
                a.witness,
                a.loop,
                a.role,
                note if a.note is None else f"{note}; {a.note}",
            )
    return tuple(a for a in out if a is not None)


def _is_ag(e: Expr) -> bool:
    return isinstance(e, PathQuantifier) and e.quantifier == "A" and isinstance(e.path, Globally)


# ---------------------------------------------------------------------------------------------------
# On the fly: reachability queries while the state space is explored
# ---------------------------------------------------------------------------------------------------
class _Level(Graph):
    """One BFS level's markings (places x states), before its edges exist: enough for predicates over
    token counts, and on plain P/T nets for ``fireable`` and ``deadlock`` (enabling reads the marking)."""

    def __init__(self, net: Net, first: int, cols: np.ndarray) -> None:
        k = cols.shape[1]
        super().__init__(k, np.zeros(k + 1, dtype=np.int64), np.empty(0, dtype=np.int32))
        self.net, self.first, self.cols = net, first, cols

    def column(self, name: str) -> np.ndarray:
        return self.cols[self.net.place_index[name]]

    def fireable(self, names: tuple[str, ...]) -> np.ndarray:
        out = np.zeros(self.n, dtype=bool)
        for t in {self.net.transition_index[t] for t in names}:
            out |= self._enabled(t)
        return out

    def _enabled(self, t: int) -> np.ndarray:
        hit = np.ones(self.n, dtype=bool)
        for p, w in self.net.transitions[t].inputs:
            hit &= self.cols[p] >= w
        return hit

    def deadlock(self) -> np.ndarray:
        out = np.ones(self.n, dtype=bool)
        for t in range(len(self.net.transitions)):
            out &= ~self._enabled(t)
        return out


def _reachability(e: Expr) -> tuple[bool, Expr] | None:
    """``(existential, predicate)`` for ``EF p`` / ``AG p`` (under any number of ``not``): a query the
    exploration can decide as it goes; None for any other formula."""
    while isinstance(e, Not):
        e = e.operand
    if isinstance(e, PathQuantifier) and is_predicate(
        e.path.operand if isinstance(e.path, Finally | Globally) else e.path
    ):
        if isinstance(e.path, Finally) and e.quantifier == "E":
            return True, e.path.operand
        if isinstance(e.path, Globally) and e.quantifier == "A":
            return False, e.path.operand
    return None


def on_the_fly(net: Net, queries: Sequence[Query]) -> bool:
    """Whether every query is a reachability query that ``answer`` decides while exploring."""
    if net.has_signals:
        return False
    for q in queries:
        found = _reachability(q.formula)
        if found is None:
            return False
        reads_edges = any(isinstance(x, Fireable | DeadlockAtom) for x in walk(found[1]))
        if reads_edges and not net.is_plain_pt:
            return False
    return True


def answer(
    net: Net, queries: Sequence[Query], *, max_states: int = 5_000_000, time_budget_s: float | None = None
) -> tuple[tuple[FormulaAnswer, ...], StateSpace | None]:
    """Answer ``queries`` for a P/T ``net``, exploring its state space as far as needed.

    When every query is a reachability query (``on_the_fly``), each BFS level is checked as it is
    explored, and the exploration stops once every query is decided (an ``EF`` witness or an ``AG``
    counterexample found); those answers say so. Otherwise the state space is explored completely and
    ``evaluate``d. A budget that runs out leaves the undecided queries None. Returns the answers and the
    state space (None when the budget ran out before it could be used)."""
    from petrigrasp.analysis.statespace import explore
    from petrigrasp.errors import BudgetExceeded

    if not on_the_fly(net, queries):
        try:
            space = explore(net, max_states=max_states, time_budget_s=time_budget_s)
        except BudgetExceeded as exc:
            return tuple(
                FormulaAnswer(q.name, str(q.formula), None, note=f"not decided: {exc.message}")
                for q in queries
            ), None
        return evaluate(space, queries), space
    goals = [_reachability(q.formula) for q in queries]
    found: dict[int, int] = {}  # query index -> first state (BFS order) that decides it

    def stop(first: int, cols: np.ndarray) -> bool:
        ev = Evaluator(_Level(net, first, cols))
        for i, goal in enumerate(goals):
            if i in found or goal is None:
                continue
            existential, pred = goal
            hits = ev.sat(pred) if existential else ~ev.sat(pred)
            if hits.any():
                found[i] = first + int(np.argmax(hits))
        return len(found) == len(goals)

    try:
        space = explore(net, max_states=max_states, time_budget_s=time_budget_s, stop=stop)
    except BudgetExceeded as exc:
        return tuple(
            _decided(q, g, found.get(i), None, exc.message)
            for i, (q, g) in enumerate(zip(queries, goals, strict=True))
        ), None
    return tuple(
        _decided(q, g, found.get(i), space, None) for i, (q, g) in enumerate(zip(queries, goals, strict=True))
    ), space


def _decided(
    q: Query, goal: tuple[bool, Expr] | None, state: int | None, space: StateSpace | None, budget: str | None
) -> FormulaAnswer:
    """The answer to a reachability query from what the exploration found."""
    assert goal is not None
    existential = goal[0]
    flips = 0
    e = q.formula
    while isinstance(e, Not):
        e, flips = e.operand, flips + 1
    if state is None:  # nothing decides it: no witness anywhere, if every state was seen
        if budget is not None or space is None or not space.complete:
            return FormulaAnswer(q.name, str(q.formula), None, note=f"not decided: {budget}")
        value = not existential
        return FormulaAnswer(q.name, str(q.formula), value if flips % 2 == 0 else not value)
    value = existential if flips % 2 == 0 else not existential
    role = "witness" if value else "counterexample"
    if space is None:
        return FormulaAnswer(
            q.name,
            str(q.formula),
            value,
            role=role,
            note=f"decided on the fly; its path was lost when the budget ran out ({budget})",
        )
    w = PTGraph(space)
    note = (
        None
        if space.complete
        else (
            "decided on the fly: the exploration stopped after "
            f"{space.n_states:,} states (BFS depth {space.max_depth})"
        )
    )
    return FormulaAnswer(q.name, str(q.formula), value, w.witness(w.tree_path(state)), role=role, note=note)
