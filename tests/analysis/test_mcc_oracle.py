"""Every contest net gives exactly the Model Checking Contest's oracle answers (tests/data/mcc/oracle.csv)."""

from __future__ import annotations

import csv

import pytest

from petrigrasp.analysis.properties import analyse
from petrigrasp.analysis.statespace import explore
from petrigrasp.model.semantics import enabled_transitions, fire_sequence
from tests.paths import MCC as MCC_DIR


def _rows() -> list[dict[str, str]]:
    path = MCC_DIR / "oracle.csv"
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def _params():
    out = []
    for row in _rows():
        marks = [pytest.mark.slow] if int(row["states"]) > 1_000_000 else []
        out.append(pytest.param(row, id=row["model"], marks=marks))
    return out


def _bool(text: str) -> bool:
    assert text in ("TRUE", "FALSE")
    return text == "TRUE"


@pytest.mark.parametrize("row", _params())
def test_oracle(row: dict[str, str], read_net) -> None:
    net = read_net(MCC_DIR / f"{row['model']}.pnml")
    assert (len(net.places), len(net.transitions), net.arc_count) == (
        int(row["places"]),
        int(row["transitions"]),
        int(row["arcs"]),
    )
    space = explore(net)
    props = analyse(net, space)
    got = {
        "states": space.n_states,
        "rg_edges": space.n_edges,
        "max_tokens_in_place": space.max_tokens_place,
        "max_tokens_per_marking": space.max_tokens_marking,
        "reachability_deadlock": props.deadlock,
        "dead_markings": props.dead_markings,
        "liveness": props.live,
        "quasi_liveness": props.quasi_live,
        "one_safe": props.one_safe,
        "stable_marking": props.stable_marking,
    }
    want = {k: (_bool(row[k]) if row[k] in ("TRUE", "FALSE") else int(row[k])) for k in got}
    assert got == want
    # the witnesses replay from the initial marking
    if props.deadlock_witness is not None:
        m = fire_sequence(net, net.initial_marking, props.deadlock_witness.sequence)
        assert net.marking_dict(m) == props.deadlock_witness.marking
        assert enabled_transitions(net, m) == []
        assert len(props.deadlock_witness.sequence) == int(space.depth[props.deadlock_witness.state])
    for w in (props.non_live or {}).values():
        m = fire_sequence(net, net.initial_marking, w.sequence)
        assert net.marking_dict(m) == w.marking
