"""PNML export: what P/T readers understand, exact round trips through our reader, safe ids, and the
lossy-export policy."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from petrigrasp.errors import InterchangeError
from petrigrasp.io.pnml import INHIBITOR_TYPE, PTNET_TYPE, parse_pnml, read_pnml, to_pnml, write_pnml
from petrigrasp.model.expr import SignalRef
from petrigrasp.model.net import Net, Place, Signal
from tests.strategies import names, nets

NS = "{http://www.pnml.org/version-2009/grammar/pnml}"
NCNAME = re.compile(r"[A-Za-z_][A-Za-z0-9._-]*")


def arcs_of(text: str) -> list[tuple[str | None, str | None, int, str]]:
    """(source label, target label, weight, kind) of every <arc>, read as a plain P/T reader would."""
    root = ET.fromstring(text)
    label = {
        el.get("id"): el.findtext(f"{NS}name/{NS}text")
        for el in root.iter()
        if el.tag in (f"{NS}place", f"{NS}transition")
    }
    out = []
    for a in root.iter(f"{NS}arc"):
        weight = int(a.findtext(f"{NS}inscription/{NS}text") or 1)
        kind = a.findtext(f"{NS}arctype/{NS}text") or "normal"
        assert (a.get("type") or "normal") == kind, "TAPAAL's spelling and pm4py's agree"
        out.append((label[a.get("source")], label[a.get("target")], weight, kind))
    return sorted(out)


def test_read_arcs_are_input_and_output_arcs() -> None:
    # On p: consume 1, read 2, produce 3. A P/T reader must see "needs 2, takes 2, gives back 4".
    net = Net.build(
        "r",
        [("p", 3), "q"],
        [{"name": "t", "inputs": {"p": 1}, "reads": {"p": 2, "q": 1}, "outputs": {"p": 3}}],
    )
    text = to_pnml(net)
    assert arcs_of(text) == [
        ("p", "t", 2, "normal"),
        ("q", "t", 1, "normal"),
        ("t", "p", 4, "normal"),
        ("t", "q", 1, "normal"),
    ]
    element = ET.fromstring(text).find(f"{NS}net")
    assert element is not None
    assert element.get("type") == PTNET_TYPE
    assert parse_pnml(text) == net, "our note gives the read arcs back"


def test_inhibitor_arcs_of_weight_one_under_the_extension_type() -> None:
    net = Net.build(
        "z", [("p", 1), "q"], [{"name": "t", "inputs": {"p": 1}, "inhibitors": {"q": 1}, "outputs": {"q": 1}}]
    )
    text = to_pnml(net)
    element = ET.fromstring(text).find(f"{NS}net")
    assert element is not None
    assert element.get("type") == INHIBITOR_TYPE
    assert arcs_of(text) == [("p", "t", 1, "normal"), ("q", "t", 1, "inhibitor"), ("t", "q", 1, "normal")]
    assert parse_pnml(text) == net


LOSSY = [
    (
        Net.build("cap", [Place("p", 0, capacity=2)], [{"name": "t", "outputs": {"p": 1}}]),
        "place capacities (on 'p')",
    ),
    (Net.build("reset", ["p"], [{"name": "t", "resets": ["p"]}]), "reset arcs (on 't'; TAPAAL has none)"),
    (Net.build("heavy", ["p"], [{"name": "t", "inhibitors": {"p": 3}}]), "inhibitor arcs of weight above 1"),
    (Net.build("prio", ["p"], [{"name": "t", "priority": 1}]), "priorities (on 't')"),
    (
        Net.build("g", ["p"], [{"name": "t", "guard": SignalRef("c")}], signals=(Signal("c"),)),
        "guards (on 't'); signals ('c')",
    ),
]


@pytest.mark.parametrize(("net", "phrase"), LOSSY, ids=[n.name for n, _ in LOSSY])
def test_what_p_t_readers_would_misread_is_refused(net: Net, phrase: str) -> None:
    with pytest.raises(InterchangeError) as info:
        to_pnml(net)
    message = info.value.message
    assert phrase in message
    assert "Pass --allow-lossy" in message, "the flag, not the argument"
    assert "allow_lossy" not in message, "the flag, not the argument"


def test_lossy_export_drops_what_readers_cannot_hold_and_keeps_inhibitor_weights() -> None:
    net = Net.build(
        "all",
        [Place("p", 1, capacity=4), "q"],
        [
            {
                "name": "t",
                "inputs": {"p": 1},
                "resets": ["q"],
                "inhibitors": {"q": 3},
                "outputs": {"q": 1},
                "priority": 2,
                "guard": SignalRef("c"),
            }
        ],
        signals=(Signal("c"),),
    )
    again = parse_pnml(to_pnml(net, allow_lossy=True))
    assert again == Net.build(
        "all",
        [("p", 1), "q"],
        [{"name": "t", "inputs": {"p": 1}, "inhibitors": {"q": 3}, "outputs": {"q": 1}}],
    )


@pytest.mark.parametrize(
    "names",
    [
        ["p[thumb]", "2x", "a b", "x:y", "caf\xe9", "", "-", "p[thumb] "],
        ["a", "a_2", "_a", "page0", "n"],  # names that look like generated ids
    ],
)
def test_ids_are_ncnames_and_names_come_back(names: list[str]) -> None:
    # every name is a place's and a transition's
    net = Net.build(
        "n",
        [Place(n, 1) for n in names],
        [{"name": n, "inputs": {n: 1}, "outputs": {names[0]: 1}} for n in names],
    )
    text = to_pnml(net)
    root = ET.fromstring(text)
    ids = [i for el in root.iter() if (i := el.get("id")) is not None]
    assert all(NCNAME.fullmatch(i) for i in ids)
    assert len(ids) == len(set(ids))
    labels = [el.findtext(f"{NS}name/{NS}text") for el in root.iter(f"{NS}place")]
    assert labels == names, "the original name stays in <name>"
    assert parse_pnml(text) == net


def test_identifier_names_are_their_own_ids() -> None:
    net = Net.build("n", ["idle", "busy"], [{"name": "go", "inputs": {"idle": 1}, "outputs": {"busy": 1}}])
    root = ET.fromstring(to_pnml(net))
    assert [el.get("id") for el in root.iter() if el.tag in (f"{NS}place", f"{NS}transition")] == [
        "idle",
        "busy",
        "go",
    ]
    assert not list(root.iter(f"{NS}toolspecific")), "no note where the id is the name"


def test_joints_travel() -> None:
    net = Net.build("j", ["p[thumb]", "p[index]"], [], joints=("thumb", "index"))
    assert parse_pnml(to_pnml(net)).joints == ("thumb", "index")


def test_write_names_the_file(tmp_path) -> None:
    bad = Net.build("cap", [Place("p", 0, capacity=1)], [])
    with pytest.raises(InterchangeError, match=r"out\.pnml: net 'cap'"):
        write_pnml(bad, tmp_path / "out.pnml")
    assert not (tmp_path / "out.pnml").exists()


def test_unrepresentable_character() -> None:
    with pytest.raises(InterchangeError, match="XML cannot represent"):
        to_pnml(Net.build("n", ["a\x01"], []))


def test_edited_read_arcs_are_noticed() -> None:
    net = Net.build("r", [("p", 2)], [{"name": "t", "reads": {"p": 2}}])
    edited = to_pnml(net).replace("<inscription><text>2</text></inscription>", "")  # another tool's edit
    with pytest.raises(InterchangeError, match="do not fit its read arc note"):
        parse_pnml(edited, "edited.pnml")


def test_file_round_trip(tmp_path) -> None:
    net = Net.build(
        "f",
        [("p", 2), "q"],
        [{"name": "t", "inputs": {"p": 2}, "reads": {"q": 1}, "inhibitors": {"q": 1}, "outputs": {"q": 1}}],
    )
    write_pnml(net, tmp_path / "f.pnml")
    assert read_pnml(tmp_path / "f.pnml") == net


# What PNML carries exactly: weights, read arcs, inhibitor arcs of weight 1, any names (any text XML 1.0
# can hold: no control characters, no surrogates); transitions may share names with places. The net
# name travels in <name><text>, read with surrounding whitespace stripped.
_names = names(exclude_categories=("Cs", "Cc"), max_size=8)
PNML_NETS = nets(
    places=(1, 5),
    transitions=(0, 5),
    names=_names,
    net_name=_names.filter(lambda n: n == n.strip() and n != ""),
    tokens=st.integers(0, 4),
    weights=st.integers(1, 5),
    inputs=(0, 3),
    outputs=3,
    reads=3,
    inhibitors=3,
    inhibitor_weights=st.just(1),
)


@settings(max_examples=80, deadline=None)
@given(PNML_NETS)
def test_round_trip_any_net(net: Net) -> None:
    assert parse_pnml(to_pnml(net)) == net
