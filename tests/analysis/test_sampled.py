"""The sampled semantics of nets with signals, on small nets whose state spaces are counted by hand."""

from __future__ import annotations

from pathlib import Path

import pytest

from petrigrasp.analysis.sampled import (
    _Model,
    analyse_sampled,
    explore_sampled,
    symmetry_check,
)
from petrigrasp.errors import LivelockError, ModelError
from petrigrasp.model.expr import Aggregate, BoolOp, Const, Not, PlaceRef, SignalRef
from petrigrasp.model.net import Marking, Net, Place, Signal, SignalRule, Transition
from petrigrasp.model.semantics import step

C = SignalRef("C")


def one_joint(rule: SignalRule | None) -> Net:
    """approach -> wait when C; wait -> grasp when not C (contact first made, then let go)."""
    return Net.build(
        "one",
        [("approach", 1), "wait", "grasp"],
        [
            {"name": "touch", "inputs": {"approach": 1}, "outputs": {"wait": 1}, "guard": C},
            {"name": "grip", "inputs": {"wait": 1}, "outputs": {"grasp": 1}, "guard": Not(C)},
        ],
        signals=(Signal("C"),),
        environment=(rule,) if rule else (),
    )


def test_free_contact_by_hand() -> None:
    """C free (no rule), so C is not remembered: a state is a marking.

    s0: C = false, step(approach) fires nothing: m0 = approach.
    approach: C=F -> approach; C=T -> touch fires, grip needs not C -> wait.
    wait:     C=F -> grip -> grasp;   C=T -> wait.
    grasp:    C=F, C=T -> grasp.
    3 states, 6 edges; the only terminal marking is grasp, reached in 2 samples.
    """
    space = explore_sampled(one_joint(None))
    assert space.n_states == 3
    assert space.n_edges == 6
    assert space.remembered == ()
    props = analyse_sampled(space)
    assert [w.marking for w in props.terminal_markings] == [{"grasp": 1}]
    assert [s.signals for s in props.terminal_markings[0].samples] == [{"C": True}, {"C": False}]
    assert props.quasi_live
    assert props.one_safe
    assert props.live is False


def test_persistent_contact_by_hand() -> None:
    """Contact persists once made (fall never allowed): C is remembered, a state is (marking, C).

    (approach, F): C'=F -> (approach, F); C'=T -> touch -> (wait, T).
    (wait, T): C cannot fall, C'=T -> (wait, T).
    2 states, 3 edges; the terminal marking is wait: grip is dead, grasp unreachable.
    """
    space = explore_sampled(one_joint(SignalRule("C", rise=None, fall=Const(False))))
    assert space.n_states == 2
    assert space.n_edges == 3
    props = analyse_sampled(space)
    assert [w.marking for w in props.terminal_markings] == [{"wait": 1}]
    assert props.dead_transitions == ("grip",)
    assert props.quasi_live is False


def test_contact_rules_by_hand() -> None:
    """C rises only while approaching and falls only while waiting.

    (approach, F): C'=F -> (approach, F); C'=T (rise: approach marked) -> touch -> (wait, T).
    (wait, T): C'=T -> (wait, T); C'=F (fall: wait marked) -> grip -> (grasp, F).
    (grasp, F): rise needs approach: C'=F -> (grasp, F).
    3 states, 5 edges; terminal marking grasp.
    """
    rule = SignalRule("C", rise=PlaceRef("approach"), fall=PlaceRef("wait"))
    space = explore_sampled(one_joint(rule))
    assert space.n_states == 3
    assert space.n_edges == 5
    assert sorted(zip(space.markings, space.memory, strict=True)) == [
        ((0, 0, 1), (False,)),
        ((0, 1, 0), (True,)),
        ((1, 0, 0), (False,)),
    ]
    props = analyse_sampled(space)
    assert [w.marking for w in props.terminal_markings] == [{"grasp": 1}]
    _replays(space.net, props.terminal_markings[0])


def _replays(net: Net, w) -> None:
    """A witness is a sequence of samples that model.semantics.step replays to the claimed marking."""
    m = step(net, net.initial_marking, {s.name: s.initial for s in net.signals}).marking
    for sample in w.samples:
        res = step(net, m, {**{s.name: s.initial for s in net.signals}, **sample.signals})
        assert tuple(net.transitions[i].name for i in res.fired) == sample.fired
        m = res.marking
    assert net.marking_dict(m) == w.marking


def test_livelock_is_a_finding() -> None:
    """a <-> b while C holds: any sample with C true cycles; the analysis reports it with the path."""
    net = Net.build(
        "loop",
        [("a", 1), "b", "c"],
        [
            {"name": "go", "inputs": {"a": 1}, "outputs": {"b": 1}, "guard": C},
            {"name": "back", "inputs": {"b": 1}, "outputs": {"a": 1}, "guard": C},
        ],
        signals=(Signal("C"),),
    )
    space = explore_sampled(net)
    assert space.n_states == 1
    props = analyse_sampled(space)
    assert len(props.livelocks) == 1
    lock = props.livelocks[0]
    assert lock.signals == {"C": True}
    assert "go -> back" in lock.message
    with pytest.raises(LivelockError):
        step(net, Marking((1, 0, 0)), lock.signals)


def _two_joint_grasp(n: int) -> Net:
    joints = tuple(f"j{i}" for i in range(n))
    places, trans = [], []
    for j in joints:
        places += [Place(f"approach[{j}]", 1), Place(f"wait[{j}]"), Place(f"grasp[{j}]")]
    index = {p.name: i for i, p in enumerate(places)}
    allc = Aggregate("all", "C", tuple(SignalRef(f"C[{j}]") for j in joints))
    for j in joints:
        cj = SignalRef(f"C[{j}]")
        trans.append(
            Transition(
                f"early[{j}]",
                ((index[f"approach[{j}]"], 1),),
                ((index[f"wait[{j}]"], 1),),
                guard=BoolOp("and", (cj, Not(allc))),
            )
        )
        trans.append(
            Transition(
                f"close[{j}]", ((index[f"approach[{j}]"], 1),), ((index[f"grasp[{j}]"], 1),), guard=allc
            )
        )
        trans.append(
            Transition(f"join[{j}]", ((index[f"wait[{j}]"], 1),), ((index[f"grasp[{j}]"], 1),), guard=allc)
        )
    signals = tuple(Signal(f"C[{j}]", family="C") for j in joints)
    env = tuple(
        SignalRule(
            f"C[{j}]",
            rise=BoolOp("or", (PlaceRef(f"approach[{j}]"), PlaceRef(f"wait[{j}]"))),
            fall=PlaceRef(f"wait[{j}]"),
        )
        for j in joints
    )
    return Net("grasp", tuple(places), tuple(trans), signals=signals, environment=env, joints=joints)


def test_two_joints_by_hand() -> None:
    """Two joints; C[j] rises while approaching or waiting and falls only while waiting.

    A joint's local state is (phase, C): A0, W0, W1, G1 (A1 is never stable: early or close fires;
    in grasp C can neither rise nor fall, and grasp is entered with all(C), so only G1). A state never
    has both C true unless both joints are in grasp (else join/close would fire).
    A0A0: (F,F) -> A0A0, (T,F) -> W1A0, (F,T) -> A0W1, (T,T) -> close both -> G1G1.
    W1A0: the waiter's C stays or falls, the other's stays or rises:
          (T,F) -> W1A0, (F,F) -> W0A0, (F,T) -> W0W1 (early), (T,T) -> G1G1.
    W0A0: (F,F) -> W0A0, (T,F) -> W1A0, (F,T) -> W0W1, (T,T) -> G1G1.
    W0W1: (F,T) -> W0W1, (F,F) -> W0W0, (T,F) -> W1W0, (T,T) -> G1G1.
    W0W0: (F,F) -> W0W0, (T,F) -> W1W0, (F,T) -> W0W1, (T,T) -> G1G1.
    G1G1: only (T,T) -> G1G1.
    With the mirror images A0W1, A0W0, W1W0: 9 states, 8 * 4 + 1 = 33 edges; up to joint
    permutation 6 orbits {A0A0}, {W1A0, A0W1}, {W0A0, A0W0}, {W0W1, W1W0}, {W0W0}, {G1G1}.
    The only terminal marking has both joints in grasp.
    """
    net = _two_joint_grasp(2)
    space = explore_sampled(net, symmetry=False)
    states = {(m, mem) for m, mem in zip(space.markings, space.memory, strict=True)}
    phase = {0: "A", 1: "W", 2: "G"}

    def local(m, mem, k):
        ph = phase[[m[3 * k], m[3 * k + 1], m[3 * k + 2]].index(1)]
        return ph + ("1" if mem[k] else "0")

    names = sorted(local(m, mem, 0) + local(m, mem, 1) for m, mem in states)
    assert names == sorted(["A0A0", "W1A0", "A0W1", "W0A0", "A0W0", "W0W1", "W1W0", "W0W0", "G1G1"])
    assert space.n_edges == 33
    props = analyse_sampled(space)
    assert [w.marking for w in props.terminal_markings] == [{"grasp[j0]": 1, "grasp[j1]": 1}]
    sym = explore_sampled(net, symmetry=True)
    assert sym.symmetric
    assert sym.n_states == 6
    _replays(net, analyse_sampled(sym).terminal_markings[0])


@pytest.mark.parametrize("joints", [2, 3, 4])
def test_symmetry_counts_orbits(joints: int) -> None:
    """The symmetric exploration finds exactly the joint-permutation orbits of the full state space."""
    net = _two_joint_grasp(joints)
    full = explore_sampled(net, symmetry=False)
    sym = explore_sampled(net, symmetry=True)
    model = _Model(net, True)

    def orbits(space):
        return {
            model.canonical(m, dict(zip(space.remembered, mem, strict=True)))[0]
            for m, mem in zip(space.markings, space.memory, strict=True)
        }

    assert orbits(full) == orbits(sym)
    assert sym.n_states == len(orbits(full))
    p_full, p_sym = analyse_sampled(full), analyse_sampled(sym)
    blank = dict.fromkeys(full.remembered, False)

    def marking_orbit(w):
        key = model.canonical(net.marking(w.marking).counts, blank)[0]
        return key[0], tuple(sorted(v[0] for v in key[2]))

    assert {marking_orbit(w) for w in p_full.terminal_markings} == {
        marking_orbit(w) for w in p_sym.terminal_markings
    }
    for w in p_sym.terminal_markings:
        _replays(net, w)


def test_symmetry_refused_when_the_order_matters() -> None:
    """Two joints race for one shared token in the same sample: which one wins depends on the
    declaration order, so permuting joints is not a symmetry of the sampled semantics."""
    joints = ("a", "b")
    places = (Place("token", 1), Place("got[a]"), Place("got[b]"))
    trans = (
        Transition("take[a]", ((0, 1),), ((1, 1),), guard=SignalRef("go")),
        Transition("take[b]", ((0, 1),), ((2, 1),), guard=SignalRef("go")),
    )
    net = Net("race", places, trans, signals=(Signal("go"),), joints=joints)
    assert symmetry_check(net) is None  # structurally symmetric
    with pytest.raises(ModelError, match="order"):
        explore_sampled(net, symmetry=True)
    space = explore_sampled(net, symmetry="auto")  # falls back to the exact exploration
    assert not space.symmetric
    assert space.n_states == 2


def test_asymmetric_net_detected() -> None:
    net = _two_joint_grasp(2)
    places = list(net.places)
    places[0] = Place(places[0].name, 2)
    assert (
        symmetry_check(Net("x", tuple(places), net.transitions, net.signals, net.environment, net.joints))
        is not None
    )


GRASP = Path(__file__).resolve().parents[2] / "nets" / "grasp.pn"


@pytest.mark.skipif(not GRASP.exists(), reason="nets/grasp.pn not present")
@pytest.mark.parametrize("joints", [2, 3])
def test_shipped_grasp_net(joints: int) -> None:
    from petrigrasp.dsl import load

    net = load(GRASP, joints=joints)
    full = explore_sampled(net, symmetry=False)
    sym = explore_sampled(net, symmetry=True)
    props = analyse_sampled(full)
    assert props.one_safe
    assert props.quasi_live
    assert not props.livelocks
    finals = [w.marking for w in props.terminal_markings]
    assert all(all(m.get(f"disengage[{j}]") == 1 for j in net.joints) for m in finals)
    for w in props.terminal_markings + analyse_sampled(sym).terminal_markings:
        _replays(net, w)
    model = _Model(net, True)
    assert sym.n_states == len(
        {
            model.canonical(m, dict(zip(full.remembered, mem, strict=True)))[0]
            for m, mem in zip(full.markings, full.memory, strict=True)
        }
    )
