"""PNML export: exact round trips, and the lossy-export policy."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from petrigrasp.errors import InterchangeError
from petrigrasp.io.pnml import PTNET_TYPE, parse_pnml, read_pnml, to_pnml, write_pnml
from petrigrasp.model.expr import SignalRef
from petrigrasp.model.net import Net, Place, Signal, Transition


def every_kind() -> Net:
    """Weights, read, inhibitor and reset arcs, capacities, and names XML must escape."""
    return Net.build(
        "every & <kind>",
        [Place("p", 3, capacity=5), Place('q "quoted"'), Place("r[thumb]", 1), Place("s<&>", 0, capacity=0),
         Place("caf\xe9 \u2192 \U0001f91d", 2)],
        [
            {"name": "t1", "inputs": {"p": 2}, "outputs": {'q "quoted"': 3}, "reads": {"r[thumb]": 1}},
            {"name": "t&2", "inputs": {'q "quoted"': 1}, "inhibitors": {"p": 4, "r[thumb]": 1},
             "resets": ["s<&>", "p"], "outputs": {"p": 1, "caf\xe9 \u2192 \U0001f91d": 7}},
            {"name": "idle"},
            {"name": "loop", "inputs": {"p": 1}, "outputs": {"p": 1}, "reads": {"p": 2},
             "inhibitors": {"p": 9}},
        ],
        joints=("thumb", "forefinger"),
    )


def test_round_trip_every_kind(tmp_path) -> None:
    net = every_kind()
    path = tmp_path / "every.pnml"
    write_pnml(net, path)
    again = read_pnml(path)
    assert again == net
    assert again.arc_count == net.arc_count == 14


def test_export_is_valid_ptnet_with_one_page() -> None:
    root = ET.fromstring(to_pnml(every_kind()))
    ns = {"p": "http://www.pnml.org/version-2009/grammar/pnml"}
    nets = root.findall("p:net", ns)
    assert len(nets) == 1 and nets[0].get("type") == PTNET_TYPE
    assert len(nets[0].findall("p:page", ns)) == 1
    ids = [e.get("id") for e in root.iter() if e.get("id") is not None]
    assert len(ids) == len(set(ids)), "ids are unique over the whole document"
    kinds = sorted(t.get("value") for t in root.iter(f"{{{ns['p']}}}type"))
    assert kinds == ["inhibitor"] * 3 + ["read"] * 2 + ["reset"] * 2


@pytest.mark.filterwarnings("ignore:the Petri net has been imported without a specified final marking")
def test_pm4py_reads_our_inhibitor_and_reset_arcs(tmp_path) -> None:
    pm4py = pytest.importorskip("pm4py")
    net = Net.build("n", [("p", 2), "q"], [{"name": "t", "inputs": {"p": 2}, "inhibitors": {"q": 3},
                                            "resets": ["q"], "outputs": {"q": 4}}])
    write_pnml(net, tmp_path / "n.pnml")
    pn, im, _ = pm4py.read_pnml(str(tmp_path / "n.pnml"))
    arcs = sorted((a.source.name, a.target.name, a.weight, type(a).__name__) for a in pn.arcs)
    assert arcs == [("p", "t", 2, "Arc"), ("q", "t", 1, "ResetArc"), ("q", "t", 3, "InhibitorArc"),
                    ("t", "q", 4, "Arc")]
    assert {p.name: c for p, c in im.items()} == {"p": 2}


def test_generated_ids_avoid_names() -> None:
    net = Net.build("a1", ["a1", "a2", "page0"], [{"name": "n", "inputs": {"a1": 1}, "outputs": {"a2": 1}},
                                                {"name": "a3", "inputs": {"page0": 1}}])
    assert parse_pnml(to_pnml(net)) == net


def guarded() -> Net:
    return Net.build("g", [("p", 1), "q"],
                     [{"name": "t", "inputs": {"p": 1}, "outputs": {"q": 1}, "guard": SignalRef("c")},
                      {"name": "u", "inputs": {"q": 1}, "priority": 1}],
                     signals=(Signal("c"),))


def test_guards_are_not_written_silently() -> None:
    with pytest.raises(InterchangeError) as info:
        to_pnml(guarded())
    msg = info.value.message
    assert "guards (on 't')" in msg and "signals ('c')" in msg and "priorities (on 'u')" in msg
    assert "allow_lossy=True" in msg


def test_write_names_the_file(tmp_path) -> None:
    with pytest.raises(InterchangeError, match=r"out\.pnml"):
        write_pnml(guarded(), tmp_path / "out.pnml")
    assert not (tmp_path / "out.pnml").exists()


def test_lossy_export_drops_guards_signals_and_priorities() -> None:
    again = parse_pnml(to_pnml(guarded(), allow_lossy=True))
    expected = Net.build("g", [("p", 1), "q"],
                         [{"name": "t", "inputs": {"p": 1}, "outputs": {"q": 1}},
                          {"name": "u", "inputs": {"q": 1}}])
    assert again == expected


def test_place_and_transition_sharing_a_name() -> None:
    net = Net.build("s", ["x"], [{"name": "x", "inputs": {"x": 1}}])
    with pytest.raises(InterchangeError, match="shared by a place and a transition"):
        to_pnml(net)
    again = parse_pnml(to_pnml(net, allow_lossy=True))
    assert [p.name for p in again.places] == ["x"] and again.transitions[0].name == "x__t1"
    assert again.transitions[0].inputs == ((0, 1),)


def test_unrepresentable_character() -> None:
    with pytest.raises(InterchangeError, match="XML cannot represent"):
        to_pnml(Net.build("n", ["a\x01"], []))


# Names: any text XML 1.0 can hold (no control characters, no surrogates).
_names = st.text(st.characters(blacklist_categories=("Cs", "Cc")), min_size=1, max_size=8)
_weights = st.integers(1, 5)


@st.composite
def nets(draw: st.DrawFn) -> Net:
    pnames = draw(st.lists(_names, min_size=1, max_size=5, unique=True))
    tnames = draw(st.lists(_names.filter(lambda n: n not in pnames), max_size=5, unique=True))
    places = [Place(n, draw(st.integers(0, 4))) for n in pnames]
    places = [Place(p.name, p.initial, draw(st.none() | st.integers(p.initial, 6))) for p in places]
    idx = st.integers(0, len(pnames) - 1)

    def arcs() -> tuple[tuple[int, int], ...]:
        return tuple(sorted(draw(st.dictionaries(idx, _weights, max_size=3)).items()))

    transitions = [Transition(n, arcs(), arcs(), arcs(), arcs(),
                              tuple(sorted(draw(st.sets(idx, max_size=2))))) for n in tnames]
    # The net name travels in <name><text>, read with surrounding whitespace stripped.
    return Net(draw(_names.filter(lambda n: n == n.strip())), tuple(places), tuple(transitions))


@settings(max_examples=60, deadline=None)
@given(nets())
def test_round_trip_any_net(net: Net) -> None:
    assert parse_pnml(to_pnml(net)) == net
