"""Wide BFS levels are expanded in blocks of sources (``_BLOCK_STATES``) so that their temporaries stay
bounded; the graph must be the one a level expanded whole gives, array for array (same ids, parents,
edge order). Tiny blocks force every level of a few states through the blocked path, including levels
where a digit overflows in a later block (the level is rolled back and redone) and multi-word keys."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from petrigrasp.analysis.statespace import explore, explorer, memory
from petrigrasp.errors import BudgetExceeded
from petrigrasp.io.pnml import read_pnml
from petrigrasp.model.net import Net, TransitionSpec
from tests.analysis.explorer_reference import explore_reference
from tests.paths import MCC

FIELDS = (
    "keys",
    "dst",
    "transition",
    "indptr",
    "parent",
    "parent_transition",
    "level_offsets",
    "firing_counts",
)


def _walkers(n: int = 70) -> Net:
    """Two tokens walking a chain of 70 places: keys of 3 words, fields that widen during the run."""
    places = [(f"p{i}", 2 if i == 0 else 0) for i in range(n)]
    trans: list[TransitionSpec] = [
        {"name": f"t{i}", "inputs": {f"p{i}": 1}, "outputs": {f"p{i + 1}": 1}} for i in range(n - 1)
    ]
    return Net.build("walkers", places, trans)


def _resets() -> Net:
    """Reset arcs and a read arc among growing places (successor keys subtract the reset digits)."""
    return Net.build(
        "resets",
        [("a", 6), "b", "c"],
        [
            {"name": "ab", "inputs": {"a": 1}, "outputs": {"b": 1}},
            {"name": "bc", "inputs": {"b": 1}, "outputs": {"c": 2}},
            {"name": "clear", "inputs": {"c": 3}, "outputs": {"a": 1}, "resets": ["b"]},
        ],
    )


NETS = {
    "BridgeAndVehicles": lambda: read_pnml(MCC / "BridgeAndVehicles-PT-V04P05N02.pnml"),  # 12 layouts
    "SharedMemory": lambda: read_pnml(MCC / "SharedMemory-PT-000005.pnml"),
    "walkers": _walkers,
    "resets": _resets,
}


@pytest.mark.parametrize("name", list(NETS))
def test_blocked_levels_give_the_unblocked_graph(monkeypatch, name: str) -> None:
    net = NETS[name]()
    monkeypatch.setattr(explorer, "_SCALAR_WORK", 0)  # every level on the array path
    whole = explore(net)
    assert int(np.diff(whole.level_offsets).max()) < explorer._BLOCK_STATES  # one block per level
    calls: Counter = Counter()
    relayout = explorer._Explorer._relayout

    def counted(self, overflow):
        calls["blocked relayout" if self.hi - self.lo > explorer._BLOCK_STATES else "relayout"] += 1
        return relayout(self, overflow)

    monkeypatch.setattr(explorer._Explorer, "_relayout", counted)
    for size in (1, 2, 7):
        monkeypatch.setattr(explorer, "_BLOCK_STATES", size)
        blocked = explore(net)
        for field in FIELDS:
            assert np.array_equal(getattr(blocked, field), getattr(whole, field)), (size, field)
    if name in ("BridgeAndVehicles", "walkers"):  # their digits grow on levels of several states
        assert calls["blocked relayout"], calls


def test_blocked_levels_against_the_reference(monkeypatch) -> None:
    """Independently of the unblocked path: the state set and edge count of the reference explorer."""
    net = _walkers(30)
    ref = explore_reference(net, 100_000)
    assert ref is not None
    monkeypatch.setattr(explorer, "_SCALAR_WORK", 0)
    monkeypatch.setattr(explorer, "_BLOCK_STATES", 3)
    space = explore(net)
    assert {tuple(int(c) for c in r) for r in space.markings} == ref.states
    assert space.n_edges == len(ref.edges)
    assert space.depth.tolist() == [ref.dist[tuple(int(c) for c in r)] for r in space.markings]


def test_budget_is_exact_on_blocked_levels(monkeypatch) -> None:
    """``max_states`` counts the distinct new states of the whole level, not of one block: a budget that
    ends at a level of several blocks passes exactly, one state less stops there."""
    net = _walkers(30)
    monkeypatch.setattr(explorer, "_SCALAR_WORK", 0)
    offsets = explore(net).level_offsets
    d = int(np.argmax(np.diff(offsets)))  # the widest level: its frontier (level d - 1) is wide too
    assert offsets[d] - offsets[d - 1] > 4
    n = int(offsets[d + 1])  # the states up to and including level d
    monkeypatch.setattr(explorer, "_BLOCK_STATES", 2)
    with pytest.raises(BudgetExceeded, match=f"more than {n - 1} states \\(found {n} by BFS depth {d},"):
        explore(net, max_states=n - 1)
    with pytest.raises(BudgetExceeded, match=f"found {int(offsets[d + 2])} by BFS depth {d + 1},"):
        explore(net, max_states=n)


@pytest.mark.parametrize("width", [None, 3])
def test_mapped_buffers_grow_keep_their_rows_and_trim(monkeypatch, width: int | None) -> None:
    """Buffers above ``_MMAP_ABOVE`` bytes are maps grown by ``mremap``; a view still held while one
    grows makes it copy into a new map instead. The rows written are what comes out, either way."""
    monkeypatch.setattr(memory, "_MMAP_ABOVE", 1 << 12)
    buf = memory.Buffer(np.int32, width, cap=16)
    shape = (lambda k: (k,)) if width is None else (lambda k: (k, width))
    expected = np.arange(50_000 * (width or 1), dtype=np.int32).reshape(shape(50_000))
    held = None
    for lo in range(0, 50_000, 1_000):
        buf.extend(expected[lo : lo + 1_000])
        if lo == 20_000:
            held = buf.view()[:10]  # a caller's view across the next growths
    assert buf._map is not None
    assert held is not None
    assert np.array_equal(held, expected[:10])
    out = buf.final()
    assert out.shape == expected.shape
    assert np.array_equal(out, expected)
    empty = memory.Buffer(np.int64, width)
    assert empty.final().shape == shape(0)


def test_explore_through_mapped_buffers(monkeypatch) -> None:
    """The same graph when every buffer of the exploration is a map from its first growth on."""
    net = NETS["SharedMemory"]()
    plain = explore(net)
    monkeypatch.setattr(memory, "_MMAP_ABOVE", 1 << 10)
    mapped = explore(net)
    for field in FIELDS:
        assert np.array_equal(getattr(mapped, field), getattr(plain, field)), field
