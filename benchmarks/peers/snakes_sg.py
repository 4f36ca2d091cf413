#!/usr/bin/env python3
"""Peer: SNAKES' state graph of a PNML P/T net.

Usage: ``snakes_sg.py NET.pnml``. Prints one JSON line
``{"tool": "snakes", "states": S, "edges": E, "successor_pairs": P}``.

Loading: SNAKES 0.9.33's ``snakes.pnml.loads`` reads ISO ``ptnet`` PNML (as the MCC ships it) itself:
``Place.__pnmlload__`` turns ``<initialMarking><text>k</text>`` into ``[dot] * k`` and
``PetriNet.__pnmlload__`` turns an arc inscription ``k`` into ``Value(dot)`` (k = 1) or
``MultiArc([Value(dot)] * k)`` (k > 1), which is how SNAKES writes a weighted arc to a black-token
place. Place and transition names are the PNML ids. So no converter is needed; the script checks the
loaded net has as many places, transitions and arcs as the PNML file.

Building: ``StateGraph(net).build()`` explores breadth-first (``_todo.pop(0)``, a list, so quadratic
in the frontier) and stores ``_succ[state][target] = {(transition, mode), ...}``. On a black-token net
each enabled transition has exactly one mode (the empty substitution), so ``edges`` (the total number
of labels) counts firings, like the contest's ``rg_edges``; ``successor_pairs`` (the number of distinct
(state, target) pairs) is the count with parallel firings merged. ``states`` is ``len(g)``.
"""

from __future__ import annotations

import json
import sys
import time
import xml.etree.ElementTree as ET


def _pnml_sizes(path: str) -> tuple[int, int, int]:
    """Places, transitions and arcs in the PNML file (namespace-agnostic)."""
    counts = {"place": 0, "transition": 0, "arc": 0}
    for el in ET.parse(path).iter():
        tag = el.tag.rsplit("}", 1)[-1]
        if tag in counts:
            counts[tag] += 1
    return counts["place"], counts["transition"], counts["arc"]


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    path = argv[1]
    t0 = time.perf_counter()
    import snakes.nets
    import snakes.pnml

    t1 = time.perf_counter()
    with open(path, encoding="utf-8") as fh:
        net = snakes.pnml.loads(fh.read())
    if not isinstance(net, snakes.nets.PetriNet):
        print(f"snakes_sg: {path}: SNAKES did not load a PetriNet", file=sys.stderr)
        return 2
    places, transitions, arcs = _pnml_sizes(path)
    loaded_arcs = sum(len(t.input()) + len(t.output()) for t in net.transition())
    if (len(net.place()), len(net.transition()), loaded_arcs) != (places, transitions, arcs):
        print(
            f"snakes_sg: {path}: loaded {len(net.place())}/{len(net.transition())}/{loaded_arcs} "
            f"places/transitions/arcs, the file has {places}/{transitions}/{arcs}",
            file=sys.stderr,
        )
        return 2
    t2 = time.perf_counter()
    g = snakes.nets.StateGraph(net)
    g.build()
    t3 = time.perf_counter()
    succ = g._succ  # the graph's own adjacency: state -> target -> {(transition, mode)}
    out = {
        "tool": "snakes",
        "states": len(g),
        "edges": sum(len(labels) for targets in succ.values() for labels in targets.values()),
        "successor_pairs": sum(len(targets) for targets in succ.values()),
        "import_s": round(t1 - t0, 4),
        "load_s": round(t2 - t1, 4),
        "build_s": round(t3 - t2, 4),
    }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
