"""Hypothesis strategies the tests share: random Petri nets, drawn to each test's bounds.

One generator, :func:`nets`, with a parameter for each way the tests' nets differ: how many places and
transitions, how they are named (``p0``/``t0``, letters, or any text that is not an identifier, in one
namespace or two), initial tokens, capacities, arc weights, how many input/output/read/inhibitor arcs and
resets a transition has, priorities. Each test file passes its own bounds, so what its examples cover is
stated where it draws them. :func:`reference_nets` is the explorer's differential tests' family, drawn
from several files.
"""

from __future__ import annotations

import dataclasses
import string
from collections.abc import Callable

from hypothesis import strategies as st
from hypothesis.internal.charmap import CategoriesTuple

from petrigrasp.model.net import Net, Place, Transition

NameOf = Callable[[str, int], str]
_TOKENS = st.integers(0, 3)
_WEIGHTS = st.integers(1, 3)


def index_names(kind: str, i: int) -> str:
    """``p0``, ``p1``, ... and ``t0``, ``t1``, ...: ``kind`` is ``"p"`` or ``"t"``."""
    return f"{kind}{i}"


def letter_names(kind: str, i: int) -> str:
    """``pa``, ``pb``, ...: names without digits (at most 26 of a kind)."""
    return kind + string.ascii_lowercase[i]


def names(
    *,
    exclude_categories: CategoriesTuple = ("Cs", "Cc"),
    exclude_characters: str = "",
    min_size: int = 0,
    max_size: int = 8,
) -> st.SearchStrategy[str]:
    """Names of any text, identifiers or not; by default any XML 1.0 can hold (no surrogates, no
    control characters)."""
    return st.text(
        st.characters(blacklist_categories=exclude_categories, blacklist_characters=exclude_characters),
        min_size=min_size,
        max_size=max_size,
    )


@st.composite
def nets(
    draw: st.DrawFn,
    *,
    places: tuple[int, int] = (1, 4),
    transitions: tuple[int, int] = (1, 5),
    names: st.SearchStrategy[str] | None = None,
    name_of: NameOf = index_names,
    one_namespace: bool = False,
    max_nodes: int | None = None,
    net_name: str | st.SearchStrategy[str] = "random",
    tokens: st.SearchStrategy[int] = _TOKENS,
    max_capacity: int | None = None,
    weights: st.SearchStrategy[int] = _WEIGHTS,
    inputs: tuple[int, int] = (0, 2),
    sources: bool = False,
    outputs: int = 2,
    nonincreasing: bool = False,
    reads: int = 0,
    inhibitors: int = 0,
    inhibitor_weights: st.SearchStrategy[int] | None = None,
    resets: int = 0,
    priorities: st.SearchStrategy[int] | None = None,
    dense_priorities: bool = False,
) -> Net:
    """A random net of ``places`` and ``transitions`` (inclusive ranges of how many).

    Names: ``name_of(kind, index)`` unless ``names`` is given; then unique names drawn from it, places
    and transitions apart (they may share a name) or, with ``one_namespace``, all distinct, at most
    ``max_nodes`` together. Places: ``tokens`` initially; with ``max_capacity``, no capacity or one
    from the initial tokens (at least 1) to ``max_capacity``. Arcs, weights from ``weights``: between
    ``inputs`` (min, max) input places, with ``sources`` one transition in four without any; up to
    ``outputs`` output places, with ``nonincreasing`` only as many as the inputs' tokens pay for (every
    net bounded); up to ``reads`` read arcs, ``inhibitors`` inhibitor arcs (weights from
    ``inhibitor_weights`` if given) and ``resets`` reset places. Priorities from ``priorities`` (all 0
    without); ``dense_priorities`` renumbers the levels used to 0..k.
    """
    if names is None:
        pnames = [name_of("p", i) for i in range(draw(st.integers(*places)))]
        tnames = [name_of("t", j) for j in range(draw(st.integers(*transitions)))]
    elif one_namespace:
        most = places[1] + transitions[1] if max_nodes is None else max_nodes
        every = draw(st.lists(names, min_size=places[0] + transitions[0], max_size=most, unique=True))
        cut = draw(
            st.integers(
                max(places[0], len(every) - transitions[1]), min(places[1], len(every) - transitions[0])
            )
        )
        pnames, tnames = every[:cut], every[cut:]
    else:
        pnames = draw(st.lists(names, min_size=places[0], max_size=places[1], unique=True))
        tnames = draw(st.lists(names, min_size=transitions[0], max_size=transitions[1], unique=True))
    n_p = len(pnames)
    plist = []
    for pname in pnames:
        initial = draw(tokens)
        capacity = (
            None if max_capacity is None else draw(st.none() | st.integers(max(initial, 1), max_capacity))
        )
        plist.append(Place(pname, initial, capacity))
    idx = st.integers(0, n_p - 1)

    def arcs(
        most: int, least: int = 0, w: st.SearchStrategy[int] = weights
    ) -> st.SearchStrategy[dict[int, int]]:
        return st.dictionaries(idx, w, min_size=least, max_size=min(most, n_p))

    def pairs(arcs: dict[int, int]) -> tuple[tuple[int, int], ...]:
        return tuple(sorted(arcs.items()))

    in_arcs = arcs(inputs[1], inputs[0])
    tlist = []
    for tname in tnames:
        ins = draw(st.one_of(in_arcs, in_arcs, in_arcs, st.just({})) if sources else in_arcs)
        outs = draw(arcs(outputs)) if outputs else {}
        if nonincreasing:
            budget = sum(ins.values())
            outs = {p: w for p, w in outs.items() if (budget := budget - w) >= 0}
        rds = draw(arcs(reads)) if reads else {}
        inh_weights = weights if inhibitor_weights is None else inhibitor_weights
        inh = draw(arcs(inhibitors, w=inh_weights)) if inhibitors else {}
        rst = tuple(sorted(draw(st.sets(idx, max_size=min(resets, n_p))))) if resets else ()
        prio = 0 if priorities is None else draw(priorities)
        tlist.append(Transition(tname, pairs(ins), pairs(outs), pairs(rds), pairs(inh), rst, priority=prio))
    if dense_priorities:
        dense = {v: i for i, v in enumerate(sorted({t.priority for t in tlist}))}
        tlist = [dataclasses.replace(t, priority=dense[t.priority]) for t in tlist]
    name = net_name if isinstance(net_name, str) else draw(net_name)
    return Net(name, tuple(plist), tuple(tlist))


def reference_nets(
    *, plain: bool = False, max_places: int = 4, max_transitions: int = 5
) -> st.SearchStrategy[Net]:
    """The explorer's differential tests' nets: weights mostly 1, one transition in four a source; unless
    ``plain``, capacities up to 4 and at most one read arc, inhibitor arc and reset per transition, and
    priorities 0..2 (mostly 0)."""
    return nets(
        places=(1, max_places),
        transitions=(1, max_transitions),
        tokens=st.sampled_from([0, 1, 1, 2, 3]),
        max_capacity=None if plain else 4,
        weights=st.sampled_from([1, 1, 1, 2, 3]),
        inputs=(1, 2),
        sources=True,
        outputs=2,
        reads=0 if plain else 1,
        inhibitors=0 if plain else 1,
        resets=0 if plain else 1,
        priorities=None if plain else st.sampled_from([0, 0, 0, 1, 2]),
    )
