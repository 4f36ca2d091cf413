#!/usr/bin/env python3
"""Peer: pm4py's reachability graph of a PNML P/T net.

Usage: ``pm4py_rg.py NET.pnml``. Prints one JSON line
``{"tool": "pm4py", "states": S, "edges": E, "markings": M, "firings": F}``.

What pm4py counts (pm4py 2.7, ``objects/petri_net/utils/reachability_graph.py``):

``construct_reachability_graph(net, im)`` is ``marking_flow_petri`` followed by
``construct_reachability_graph_from_flow``; this script calls the two in that order itself (the same
code path, the same work) so that it can report what the flow found as well as what the graph keeps.

* ``marking_flow_petri`` explores depth-first (``active.pop()``), keeping markings as ``Marking``
  counters and ``outgoing[m][t] = successor`` per enabled transition object ``t``. So it records one
  firing per (marking, transition): parallel firings of two transitions to the same successor stay
  two entries. ``markings`` is ``len(incoming)`` (distinct ``Marking`` objects, the true state count),
  ``firings`` the sum of ``len(outgoing[m])``. Note ``if nm not in active`` is a linear scan of the
  stack, so the exploration is quadratic in the frontier size.
* ``construct_reachability_graph_from_flow`` then builds a ``TransitionSystem`` whose states are named
  ``re.sub(r"\\W+", "", repr(marking))`` (``repr`` lists ``place:count`` for non-empty places) and whose
  arcs are labelled by ``repr(transition)``; ``TransitionSystem.State`` hashes and compares by name and
  ``Transition`` by (label, source name, target name). ``states`` is ``len(rg.states)`` and ``edges``
  ``len(rg.transitions)``: one edge per firing, labelled by transition, so on MCC nets (distinct
  transition ids) ``edges`` is the contest's ``rg_edges``, *unless* two markings get the same name
  after the non-word characters are stripped (e.g. ``p1:11`` and ``p11:1`` both become ``p111``), in
  which case states, and their edges, merge and ``states < markings``.
"""

from __future__ import annotations

import json
import sys
import time


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    import pm4py
    from pm4py.objects.petri_net.utils import reachability_graph as rgmod

    t1 = time.perf_counter()
    net, im, _fm = pm4py.read_pnml(argv[1])
    t2 = time.perf_counter()
    # construct_reachability_graph(net, im), inlined to keep the flow's counts.
    incoming, outgoing, _ = rgmod.marking_flow_petri(net, im)
    rg = rgmod.construct_reachability_graph_from_flow(incoming, outgoing)
    t3 = time.perf_counter()
    out = {
        "tool": "pm4py",
        "states": len(rg.states),
        "edges": len(rg.transitions),
        "markings": len(incoming),
        "firings": sum(len(succ) for succ in outgoing.values()),
        "import_s": round(t1 - t0, 4),
        "load_s": round(t2 - t1, 4),
        "build_s": round(t3 - t2, 4),
    }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
