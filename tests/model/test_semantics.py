"""Firing rules on small nets whose outcomes are computed by hand from the textbook definitions."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from petrigrasp.errors import LivelockError, ModelError, NotEnabledError
from petrigrasp.model import (
    Marking,
    Net,
    Place,
    SignalRef,
    Transition,
    enabled,
    enabled_transitions,
    fire,
    step,
)
from petrigrasp.model.expr import Not, Scope
from petrigrasp.model.net import Signal
from petrigrasp.model.semantics import fast_transitions, step_ready


def net_of(places, transitions, **kw) -> Net:
    return Net.build("n", places, transitions, **kw)


def test_weighted_arcs_consume_and_produce() -> None:
    n = net_of([("a", 3), "b"], [{"name": "t", "inputs": {"a": 2}, "outputs": {"b": 3}}])
    m = fire(n, n.initial_marking, "t")
    assert m == Marking((1, 3))  # 3 - 2 = 1 in a, 0 + 3 = 3 in b
    with pytest.raises(NotEnabledError, match="'t' is not enabled"):
        fire(n, m, "t")  # a holds 1 < 2


def test_read_arc_tests_without_consuming() -> None:
    n = net_of([("a", 2), "b"], [{"name": "t", "reads": {"a": 2}, "outputs": {"b": 1}}])
    assert fire(n, n.initial_marking, "t") == Marking((2, 1))
    assert not enabled(n, n.marking({"a": 1}), "t")


def test_inhibitor_arc_honours_its_weight() -> None:
    # enabled iff m(a) < 2 (Tina's semantics)
    n = net_of(["a", "b"], [{"name": "t", "inhibitors": {"a": 2}, "outputs": {"b": 1}}])
    assert enabled(n, n.marking({"a": 1}), "t")
    assert not enabled(n, n.marking({"a": 2}), "t")


def test_reset_arc_empties_after_consumption_before_production() -> None:
    n = net_of(
        [("a", 4), ("b", 1)], [{"name": "t", "inputs": {"b": 1}, "resets": ["a", "b"], "outputs": {"b": 1}}]
    )
    assert fire(n, n.initial_marking, "t") == Marking((0, 1))


def test_capacity_disables_overflowing_firing() -> None:
    n = net_of(
        [Place("a", 1), Place("b", 1, capacity=1)], [{"name": "t", "inputs": {"a": 1}, "outputs": {"b": 1}}]
    )
    assert not enabled(n, n.initial_marking, "t")


def test_priority_masks_lower_transitions() -> None:
    n = net_of(
        [("a", 1), "b", "c"],
        [
            {"name": "low", "inputs": {"a": 1}, "outputs": {"b": 1}},
            {"name": "high", "inputs": {"a": 1}, "outputs": {"c": 1}, "priority": 1},
        ],
    )
    assert enabled_transitions(n, n.initial_marking) == [1]


def test_markings_are_values_and_never_negative() -> None:
    assert Marking((1, 2)) == Marking((1, 2))
    assert hash(Marking((1, 2))) == hash(Marking((1, 2)))
    with pytest.raises(ModelError):
        Marking((0, -1))


def test_nets_are_value_equal() -> None:
    spec = [{"name": "t", "inputs": {"a": 1}, "outputs": {"b": 1}}]
    assert net_of([("a", 1), "b"], spec) == net_of([("a", 1), "b"], spec)
    assert net_of([("a", 1), "b"], spec) != net_of([("a", 2), "b"], spec)


def test_incidence_matrix_is_post_minus_pre() -> None:
    n = net_of(
        [("a", 1), "b"],
        [
            {"name": "t", "inputs": {"a": 1}, "outputs": {"b": 2}},
            {"name": "u", "inputs": {"b": 1}, "outputs": {"a": 1}},
        ],
    )
    assert n.incidence.tolist() == [[-1, 1], [2, -1]]


def test_step_fires_until_stable_in_priority_then_declaration_order() -> None:
    n = net_of(
        [("a", 1), "b", "c", "d"],
        [
            {"name": "t1", "inputs": {"a": 1}, "outputs": {"b": 1}},
            {"name": "t2", "inputs": {"b": 1}, "outputs": {"c": 1}},
            {"name": "t0", "inputs": {"a": 1}, "outputs": {"d": 1}},
        ],
    )
    r = step(n, n.initial_marking)
    assert [n.transitions[i].name for i in r.fired] == ["t1", "t2"]
    assert r.marking == n.marking({"c": 1})


def test_step_reports_a_cycle_as_livelock() -> None:
    n = net_of(
        [("a", 1), "b"],
        [
            {"name": "go", "inputs": {"a": 1}, "outputs": {"b": 1}},
            {"name": "back", "inputs": {"b": 1}, "outputs": {"a": 1}},
        ],
    )
    with pytest.raises(LivelockError, match="go -> back"):
        step(n, n.initial_marking)


def test_step_reports_unbounded_firing_as_livelock() -> None:
    n = net_of(["a"], [{"name": "gen", "outputs": {"a": 1}}])
    with pytest.raises(LivelockError, match="gen"):
        step(n, n.initial_marking, max_firings=100)


def test_guard_needs_signal_values() -> None:
    n = net_of(
        [("a", 1), "b"],
        [{"name": "t", "inputs": {"a": 1}, "outputs": {"b": 1}, "guard": SignalRef("C")}],
        signals=(Signal("C"),),
    )
    assert enabled(n, n.initial_marking, "t", {"C": True})
    assert not enabled(n, n.initial_marking, "t", {"C": False})
    with pytest.raises(ModelError, match="signal values are needed"):
        enabled(n, n.initial_marking, "t")
    with pytest.raises(ModelError, match="no value"):
        enabled(n, n.initial_marking, "t", {"D": True})


def test_model_package_names_resolve_lazily() -> None:
    """``petrigrasp.model`` loads its names on first use; every exported name must resolve, to the object
    of the module that defines it, and ``dir()`` must list them."""
    import importlib

    import petrigrasp.model as model

    assert sorted(model.__all__) == sorted(model._WHERE)
    for name in model.__all__:
        owner = importlib.import_module(f"petrigrasp.model.{model._WHERE[name]}")
        assert getattr(model, name) is getattr(owner, name)
    assert set(model.__all__) <= set(dir(model))


def test_a_transition_holds_one_arc_per_place_and_kind() -> None:
    # duplicate arcs add up in the model itself, so firing and exploring see the same weight
    from petrigrasp.analysis.statespace import explore

    t = Transition("t", inputs=((0, 1), (0, 1)), outputs=((1, 1),), resets=(2, 2))
    assert t.inputs == ((0, 2),)
    assert t.resets == (2,)
    net = Net("dup", (Place("a", 3), Place("b"), Place("c")), (t,))
    assert fire(net, net.initial_marking, "t").counts == (1, 1, 0)
    space = explore(net)
    assert space.n_states == 2  # {a*3} -> {a, b}: a needs 2 tokens, so the second firing is not enabled
    assert [space.marking(s).counts for s in range(2)] == [(3, 0, 0), (1, 1, 0)]


@pytest.mark.parametrize(
    ("transition", "message"),
    [
        (Transition("t", resets=(5,)), "reset arc to unknown place index 5"),
        (Transition("t", inputs=((7, 1),)), "arc to unknown place index 7"),
    ],
)
def test_the_net_checks_every_arc_index(transition: Transition, message: str) -> None:
    with pytest.raises(ModelError, match=message):
        Net("bad", (Place("a"),), (transition,))


@pytest.mark.parametrize("arcs", [((0, 0),), ((0, -1),), ((0, 1.5),), ((0, True),), ((0,),)])
def test_arc_weights_are_positive_integers(arcs: tuple) -> None:
    with pytest.raises(ModelError, match="transition 't'"):
        Transition("t", inputs=arcs)


C = SignalRef("C")


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_fast_step_matches_model_step(data) -> None:
    """The fast step of the explorer and the coordinator is ``step`` (same order, result and livelocks)."""
    n_p = data.draw(st.integers(1, 4))
    places = tuple(
        Place(f"p{i}", data.draw(st.integers(0, 2)), data.draw(st.one_of(st.none(), st.integers(2, 3))))
        for i in range(n_p)
    )
    places = tuple(Place(p.name, min(p.initial, p.capacity or 9), p.capacity) for p in places)
    arcs = st.dictionaries(st.integers(0, n_p - 1), st.integers(1, 2), max_size=2)
    trans = []
    for j in range(data.draw(st.integers(1, 4))):
        trans.append(
            Transition(
                f"t{j}",
                tuple(sorted(data.draw(arcs).items())),
                tuple(sorted(data.draw(arcs).items())),
                inhibitors=tuple(
                    sorted(
                        data.draw(
                            st.dictionaries(st.integers(0, n_p - 1), st.integers(1, 3), max_size=1)
                        ).items()
                    )
                ),
                guard=data.draw(st.sampled_from([None, C, Not(C)])),
                priority=data.draw(st.sampled_from([0, 0, 1])),
            )
        )
    net = Net("r", places, tuple(trans), signals=(Signal("C"),))
    ordered = fast_transitions(net)
    for c in (False, True):
        ready = [t for t in ordered if t.guard is None or t.guard.evaluate(Scope({"C": c}))]
        try:
            want = step(net, net.initial_marking, {"C": c}, max_firings=50)
        except LivelockError:
            with pytest.raises(LivelockError):
                step_ready(net, ready, net.initial_marking.counts, max_firings=50)
            continue
        assert step_ready(net, ready, net.initial_marking.counts, max_firings=50) == (
            want.marking.counts,
            want.fired,
        )
