"""The contest nets of tests/data/mcc: the counts of oracle.csv, round trips, and pm4py as a peer."""

from __future__ import annotations

import csv
import xml.etree.ElementTree as ET
from collections import Counter

import pytest

from petrigrasp.io.pnml import parse_pnml, read_pnml, read_pnml_names, to_pnml
from petrigrasp.io.tina import parse_tina, to_tina
from petrigrasp.model.net import Net
from tests.paths import MCC

ROWS = list(csv.DictReader((MCC / "oracle.csv").open()))


def _ids(rows: list[dict[str, str]]) -> list[str]:
    return [r["model"] for r in rows]


@pytest.fixture(scope="module")
def nets() -> dict[str, Net]:
    assert MCC is not None
    return {r["model"]: read_pnml(MCC / f"{r['model']}.pnml") for r in ROWS}


def test_every_file_has_an_oracle_row() -> None:
    assert MCC is not None
    assert sorted(p.stem for p in MCC.glob("*.pnml")) == sorted(_ids(ROWS))


@pytest.mark.parametrize("row", ROWS, ids=_ids(ROWS))
def test_counts_match_the_oracle(row: dict[str, str], nets: dict[str, Net]) -> None:
    net = nets[row["model"]]
    assert net.name == row["model"]
    assert len(net.places) == int(row["places"])
    assert len(net.transitions) == int(row["transitions"])
    # The oracle's arc count is the number of <arc> elements. The model sums duplicate arcs between one
    # pair into one, so the two agree exactly when a file has no duplicates; count both to say which.
    assert MCC is not None
    root = ET.parse(MCC / f"{row['model']}.pnml").getroot()
    pairs = Counter((a.get("source"), a.get("target")) for a in root.iter() if a.tag.endswith("}arc"))
    elements = sum(pairs.values())
    assert elements == int(row["arcs"]), "oracle counts <arc> elements"
    duplicates = {k: v for k, v in pairs.items() if v > 1}
    assert net.arc_count == elements - sum(v - 1 for v in duplicates.values()), (
        f"duplicate arcs {duplicates} are summed into one model arc each"
    )
    assert not duplicates, "none of the contest files has duplicate arcs, so arcs == model arcs"
    weights = [w for t in net.transitions for arcs in (t.inputs, t.outputs) for _, w in arcs]
    assert max(weights) == int(row["max_arc_weight"])
    assert net.is_plain_pt


@pytest.mark.parametrize("row", ROWS, ids=_ids(ROWS))
def test_pnml_round_trip(row: dict[str, str], nets: dict[str, Net]) -> None:
    net = nets[row["model"]]
    assert parse_pnml(to_pnml(net), "again.pnml") == net


@pytest.mark.parametrize("row", ROWS, ids=_ids(ROWS))
def test_tina_round_trip(row: dict[str, str], nets: dict[str, Net]) -> None:
    net = nets[row["model"]]
    assert parse_tina(to_tina(net), "again.net") == net


def test_display_names_are_the_labels() -> None:
    assert MCC is not None
    path = MCC / "FMS-PT-00002.pnml"
    root = ET.parse(path).getroot()
    labels = {}
    for el in root.iter():
        if el.tag.endswith("}place") or el.tag.endswith("}transition"):
            text = el.find("{*}name/{*}text")
            labels[el.get("id")] = text.text.strip() if text is not None and text.text else el.get("id")
    names = read_pnml_names(path)
    assert names == labels
    # In these files every label equals its id; tests/data/pnml/nested-pages.pnml covers labels that differ.
    net = read_pnml(path)
    assert {p.name for p in net.places} | {t.name for t in net.transitions} == set(labels)


@pytest.mark.filterwarnings("ignore:the Petri net has been imported without a specified final marking")
@pytest.mark.parametrize("row", ROWS, ids=_ids(ROWS))
def test_agrees_with_pm4py(row: dict[str, str], nets: dict[str, Net]) -> None:
    pm4py = pytest.importorskip("pm4py")
    assert MCC is not None
    pn, im, _fm = pm4py.read_pnml(str(MCC / f"{row['model']}.pnml"))
    net = nets[row["model"]]
    # pm4py names its places and transitions by PNML id, as we do.
    assert {p.name for p in pn.places} == {p.name for p in net.places}
    assert {t.name for t in pn.transitions} == {t.name for t in net.transitions}
    assert {p.name: c for p, c in im.items() if c} == net.marking_dict(net.initial_marking)
    theirs = {(a.source.name, a.target.name): a.weight for a in pn.arcs}
    ours = {}
    for t in net.transitions:
        for p, w in t.inputs:
            ours[(net.places[p].name, t.name)] = w
        for p, w in t.outputs:
            ours[(t.name, net.places[p].name)] = w
    assert ours == theirs
