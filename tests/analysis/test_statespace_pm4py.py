"""Differential test against pm4py's reachability graph on random bounded plain P/T nets.

What pm4py counts: ``construct_reachability_graph`` explores every marking (``marking_flow_petri``) and
names each state ``staterep(repr(marking))``: the marking's ``['name:count', ...]`` with every
non-word character removed, and ``TransitionSystem.State`` compares by that name. Different markings can
therefore collapse into one state (``p1:12`` and ``p11:2`` both give ``p112``), so we name places with
letters only, where the name is unambiguous. Its transitions are one per (state, transition,
successor): the same as our edges counted per firing. We compare the marking sets exactly (from
``marking_flow_petri``) and the two counts of the transition system.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from petrigrasp.analysis.statespace import explore
from petrigrasp.errors import BudgetExceeded
from petrigrasp.model.net import Net
from tests.strategies import letter_names, nets

pm4py = pytest.importorskip("pm4py")
from pm4py.objects.petri_net.obj import Marking, PetriNet  # noqa: E402
from pm4py.objects.petri_net.utils import petri_utils  # noqa: E402
from pm4py.objects.petri_net.utils.reachability_graph import (  # noqa: E402
    construct_reachability_graph,
    marking_flow_petri,
)

# Letters for names (see above): ``pa``, ``ta``, ...
PLAIN_NETS = nets(
    places=(1, 5),
    transitions=(1, 5),
    name_of=letter_names,
    net_name="plain",
    tokens=st.sampled_from([0, 1, 1, 2, 3]),
    weights=st.sampled_from([1, 1, 2, 3]),
    inputs=(1, 2),
    outputs=2,
)


def to_pm4py(net: Net) -> tuple[PetriNet, Marking, list]:
    pn = PetriNet(net.name)
    places = []
    for p in net.places:
        pl = PetriNet.Place(p.name)
        pn.places.add(pl)
        places.append(pl)
    for t in net.transitions:
        tr = PetriNet.Transition(t.name, t.name)
        pn.transitions.add(tr)
        for i, wt in t.inputs:
            petri_utils.add_arc_from_to(places[i], tr, pn, weight=wt)
        for i, wt in t.outputs:
            petri_utils.add_arc_from_to(tr, places[i], pn, weight=wt)
    m0 = Marking()
    for pl, p in zip(places, net.places, strict=True):
        if p.initial:
            m0[pl] = p.initial
    return pn, m0, places


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(PLAIN_NETS)
def test_same_reachability_graph_as_pm4py(net: Net) -> None:
    try:
        space = explore(net, max_states=300)
    except BudgetExceeded:
        return  # unbounded or large: pm4py would not finish ("never attempt with an unbounded net")
    pn, m0, places = to_pm4py(net)
    incoming, outgoing, _ = marking_flow_petri(pn, m0)
    theirs = {tuple(m.get(pl, 0) for pl in places) for m in incoming}
    ours = {tuple(int(c) for c in row) for row in space.markings}
    assert ours == theirs
    assert sum(len(v) for v in outgoing.values()) == space.n_edges
    ts = construct_reachability_graph(pn, m0)
    assert len(ts.states) == space.n_states
    assert len(ts.transitions) == space.n_edges
