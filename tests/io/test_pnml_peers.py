"""pm4py and SNAKES read the PNML we write and find our state counts; what pm4py would misread is refused.

pm4py's reachability graph (``marking_flow_petri``, the markings as keys, so no name collapses them; see
``tests/analysis/test_statespace_pm4py.py``) uses its classic semantics for P/T nets and
``InhibitorResetSemantics`` for nets with inhibitor arcs, which blocks a transition when the place holds any
token at all. SNAKES (``snakes.pnml.loads``) reads plain ``ptnet`` PNML; it knows no ISO inhibitor arc,
so it is asked about P/T nets only.
"""

from __future__ import annotations

import csv
import warnings

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from petrigrasp.analysis.statespace import explore
from petrigrasp.errors import InterchangeError
from petrigrasp.io.pnml import read_pnml, to_pnml
from petrigrasp.model.net import Net, Place
from tests.paths import MCC
from tests.strategies import nets

pm4py = pytest.importorskip("pm4py")
from pm4py.objects.petri_net.importer.variants.pnml import import_net_from_string  # noqa: E402
from pm4py.objects.petri_net.inhibitor_reset.semantics import InhibitorResetSemantics  # noqa: E402
from pm4py.objects.petri_net.semantics import ClassicSemantics  # noqa: E402
from pm4py.objects.petri_net.utils.reachability_graph import Parameters, marking_flow_petri  # noqa: E402

pytestmark = [
    pytest.mark.filterwarnings("ignore:the Petri net has been imported without a specified final"),
    pytest.mark.filterwarnings("ignore::DeprecationWarning"),
]  # pm4py's and SNAKES' own imports


def pm4py_markings(text: str) -> set[frozenset[tuple[str, int]]]:
    """The reachable markings pm4py finds in a PNML text, as sets of (place id, count)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pn, m0, _ = import_net_from_string(text)
    inhibited = any(type(a).__name__ == "InhibitorArc" for a in pn.arcs)
    semantics = InhibitorResetSemantics() if inhibited else ClassicSemantics()
    incoming, _, _ = marking_flow_petri(pn, m0, parameters={Parameters.PETRI_SEMANTICS: semantics})
    return {frozenset((p.name, c) for p, c in m.items() if c) for m in incoming}


def our_markings(net: Net) -> set[frozenset[tuple[str, int]]]:
    space = explore(net)
    return {
        frozenset((net.places[i].name, c) for i, c in enumerate(space.marking(s).counts) if c)
        for s in range(space.n_states)
    }


def snakes_states(text: str) -> int:
    snakes_pnml = pytest.importorskip("snakes.pnml")
    import snakes.nets

    graph = snakes.nets.StateGraph(snakes_pnml.loads(text))
    graph.build()
    return len(graph)


# Two clients read one server token each in turn: 4 states. Read as two input arcs of a shared token
# (what a P/T reader made of <type value="read"/>), the clients would exclude each other: 3.
SHARED_READ = Net.build(
    "shared",
    [("server", 1), ("a", 1), ("b", 1), "a_done", "b_done"],
    [
        {"name": "ta", "reads": {"server": 1}, "inputs": {"a": 1}, "outputs": {"a_done": 1}},
        {"name": "tb", "reads": {"server": 1}, "inputs": {"b": 1}, "outputs": {"b_done": 1}},
    ],
)
# t consumes 1 of p but needs 2 there: from p = 3 it fires twice (3, 2 -> 1 left): 3 states. Summing the
# read into the input (weight 3) would fire once: 2 states.
READ_AND_CONSUME = Net.build(
    "needs_two", [("p", 3), "q"], [{"name": "t", "inputs": {"p": 1}, "reads": {"p": 2}, "outputs": {"q": 1}}]
)
# A zero test: 'fill' moves a token from 'src' into 'tank' only while 'tank' is empty, 'drain' empties it:
# (src, tank) = (2, 0), (1, 1), (1, 0), (0, 1), (0, 0): 5 states.
ZERO_TEST = Net.build(
    "zero_test",
    [("src", 2), "tank"],
    [
        {"name": "fill", "inputs": {"src": 1}, "inhibitors": {"tank": 1}, "outputs": {"tank": 1}},
        {"name": "drain", "inputs": {"tank": 1}},
    ],
)


@pytest.mark.parametrize(
    ("net", "states"),
    [(SHARED_READ, 4), (READ_AND_CONSUME, 3), (ZERO_TEST, 5)],
    ids=["shared-read", "read-and-consume", "zero-test"],
)
def test_pm4py_finds_our_states(net: Net, states: int) -> None:
    ours = our_markings(net)
    assert len(ours) == states  # counted by hand above
    assert pm4py_markings(to_pnml(net)) == ours


@pytest.mark.parametrize(
    ("net", "states"), [(SHARED_READ, 4), (READ_AND_CONSUME, 3)], ids=["shared-read", "read-and-consume"]
)
def test_snakes_finds_our_states(net: Net, states: int) -> None:
    assert snakes_states(to_pnml(net)) == states


@pytest.mark.parametrize(
    "net",
    [
        # enabled with one token in p (1 < 2); pm4py's zero test blocks it
        Net.build(
            "heavy",
            [("p", 1), "q"],
            [{"name": "t", "inputs": {"p": 1}, "inhibitors": {"p": 2}, "outputs": {"q": 1}}],
        ),
        # firing empties p; without the reset arc p keeps its 2 tokens
        Net.build(
            "reset",
            [("go", 1), ("p", 2), "q"],
            [{"name": "t", "inputs": {"go": 1}, "resets": ["p"], "outputs": {"q": 1}}],
        ),
        # p holds at most 1 of the 2 tokens of q; without the capacity both go over
        Net.build(
            "cap",
            [("q", 2), Place("p", 0, capacity=1)],
            [{"name": "t", "inputs": {"q": 1}, "outputs": {"p": 1}}],
        ),
    ],
    ids=["inhibitor-weight-2", "reset", "capacity"],
)
def test_what_pm4py_would_misread_is_refused(net: Net) -> None:
    with pytest.raises(InterchangeError, match="--allow-lossy"):
        to_pnml(net)
    # written anyway, pm4py finds other states than ours: the refusal is not caution but a real loss
    assert pm4py_markings(to_pnml(net, allow_lossy=True)) != our_markings(net)


ORACLE = {r["model"]: int(r["states"]) for r in csv.DictReader((MCC / "oracle.csv").open())}
SMALL = [m for m, n in ORACLE.items() if n <= 3000]  # pm4py takes about a second per thousand states


@pytest.mark.parametrize("model", SMALL)
def test_pm4py_reads_our_contest_nets_with_the_oracle_counts(model: str) -> None:
    net = read_pnml(MCC / f"{model}.pnml")
    theirs = pm4py_markings(to_pnml(net))
    assert len(theirs) == ORACLE[model]
    assert theirs == our_markings(net)


# Weighted, read and weight-1 inhibitor arcs; no transition adds tokens, so every net is bounded.
NONINCREASING_NETS = nets(
    places=(1, 4),
    transitions=(1, 4),
    tokens=st.integers(0, 3),
    weights=st.integers(1, 3),
    inputs=(0, 2),
    outputs=2,
    nonincreasing=True,
    reads=2,
    inhibitors=1,
    inhibitor_weights=st.just(1),
)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(NONINCREASING_NETS)
def test_pm4py_agrees_on_random_nets(net: Net) -> None:
    assert pm4py_markings(to_pnml(net)) == our_markings(net)


def test_a_weighted_inhibitor_arc_pm4py_wrote_is_read_as_pm4py_reads_it() -> None:
    from pm4py.objects.petri_net.exporter.variants.pnml import export_petri_as_string
    from pm4py.objects.petri_net.obj import InhibitorNet, Marking, PetriNet
    from pm4py.objects.petri_net.utils.petri_utils import add_arc_from_to

    from petrigrasp.io.pnml import parse_pnml_document

    pn = InhibitorNet("heavy")
    p, q, r = (PetriNet.Place(x) for x in "pqr")
    t = PetriNet.Transition("t", "t")
    for place in (p, q, r):
        pn.places.add(place)
    pn.transitions.add(t)
    add_arc_from_to(r, t, pn)
    add_arc_from_to(p, t, pn, weight=2, type="inhibitor")  # one token in p: "fewer than 2" would enable t
    add_arc_from_to(t, q, pn)
    text = export_petri_as_string(pn, Marking({p: 1, r: 1}), Marking())
    text = text.decode() if isinstance(text, bytes) else text
    net, layout = parse_pnml_document(text, "pm4py.pnml")
    assert our_markings(net) == pm4py_markings(text) == {frozenset({("p", 1), ("r", 1)})}
    assert any("as pm4py reads it" in w and "inscription 2" in w for w in layout.warnings)
    # the same arc with TAPAAL's spelling (and ours) keeps its threshold
    tapaal, layout = parse_pnml_document(text.replace('target="t">', 'target="t" type="inhibitor">', 1))
    assert len(our_markings(tapaal)) == 2
    assert not layout.warnings
