"""PNML to PNML keeps the net id, the <name> labels and the graphics; reading maps back to the names."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections import Counter
from pathlib import Path

import pytest

from petrigrasp.io.convert import convert
from petrigrasp.io.pnml import parse_pnml_document, read_pnml, read_pnml_document, to_pnml
from tests.paths import DATA, MCC

NS = "{http://www.pnml.org/version-2009/grammar/pnml}"


def positions(el: ET.Element | None) -> tuple[tuple[str, str], ...]:
    """The (x, y) of every <position> and <offset> under ``el``."""
    if el is None:
        return ()
    return tuple(
        (p.get("x", ""), p.get("y", "")) for p in el.iter() if p.tag in (f"{NS}position", f"{NS}offset")
    )


def drawing(path_or_text: Path | str) -> dict[str, object]:
    """What a drawing tool shows of a PNML file, read with ElementTree alone: per node its label (else its
    id), node position and label offset, per arc its ends (by label) and bend points, and the net id."""
    root = ET.parse(path_or_text).getroot() if isinstance(path_or_text, Path) else ET.fromstring(path_or_text)
    net = root.find(f"{NS}net")
    assert net is not None
    nodes, label = {}, {}
    for el in net.iter():
        if el.tag in (f"{NS}place", f"{NS}transition"):
            text = (el.findtext(f"{NS}name/{NS}text") or "").strip() or el.get("id")
            label[el.get("id")] = text
            nodes[(el.tag, text)] = (positions(el.find(f"{NS}graphics")), positions(el.find(f"{NS}name")))
    arcs = Counter(
        (label[a.get("source")], label[a.get("target")], positions(a.find(f"{NS}graphics")))
        for a in net.iter(f"{NS}arc")
    )
    return {"id": net.get("id"), "nodes": nodes, "arcs": arcs}


@pytest.mark.parametrize("path", sorted(MCC.glob("*.pnml")), ids=lambda p: p.stem)
def test_contest_nets_keep_their_drawing(path: Path, tmp_path: Path) -> None:
    out = tmp_path / "again.pnml"
    convert(path, out)
    assert drawing(out) == drawing(path)
    assert read_pnml(out) == read_pnml(path)


AWKWARD = DATA / "pnml" / "awkward-ids.pnml"


def test_awkward_ids_get_safe_ids_and_keep_labels_and_graphics(tmp_path: Path) -> None:
    net, layout = read_pnml_document(AWKWARD)
    assert [p.name for p in net.places] == ["p 1", "2x", "p[thumb]"]  # the ids of the file
    assert layout.places["p 1"].label == "first place"
    assert layout.net_id == "net 1"
    out = tmp_path / "again.pnml"
    convert(AWKWARD, out)
    written = out.read_text(encoding="utf-8")
    root = ET.fromstring(written)
    element = root.find(f"{NS}net")
    assert element is not None
    assert element.get("id") == "net_1", "an id that is no NCName is made one"
    assert read_pnml(out) == net, "reading maps back to the original names"
    theirs, ours = drawing(AWKWARD), drawing(written)
    assert ours["nodes"] == theirs["nodes"]
    assert ours["arcs"] == theirs["arcs"]


def test_without_a_layout_labels_are_the_model_names() -> None:
    net, layout = read_pnml_document(AWKWARD)
    again, again_layout = parse_pnml_document(to_pnml(net))
    assert again == net
    assert again_layout.names() == {n: n for n in ("p 1", "2x", "p[thumb]", "go", "back")}
    assert again_layout.places["2x"].graphics is None
    assert layout.names()["2x"] == "2x"
    assert layout.names()["go"] == "start over"


def test_a_read_arc_keeps_its_bend_points_on_the_input_arc_it_becomes() -> None:
    text = (
        '<pnml><net id="n"><page id="g"><place id="p"/><transition id="t"/>'
        '<arc id="a" source="p" target="t"><type value="read"/>'
        '<graphics><position x="7" y="9"/></graphics></arc></page></net></pnml>'
    )
    net, layout = parse_pnml_document(text)
    written = to_pnml(net, layout=layout)
    arcs = {
        (a.get("source"), a.get("target")): positions(a.find(f"{NS}graphics"))
        for a in ET.fromstring(written).iter(f"{NS}arc")
    }
    assert arcs == {("p", "t"): (("7", "9"),), ("t", "p"): ()}
