"""DOT export: structure, the marking shown, arc styles; Graphviz parses it when installed."""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest

from petrigrasp.io.dot import net_to_dot
from petrigrasp.model.expr import BoolOp, Not, SignalRef
from petrigrasp.model.net import Net, Place, Signal

_QUOTED = r'"(?:[^"\\]|\\.)*"'
_NODE = re.compile(r"^  ([pt]\d+) \[(.*)\];$")
_EDGE = re.compile(r"^  ([pt]\d+) -> ([pt]\d+)(?: \[(.*)\])?;$")
_ATTRS = re.compile(rf"^(?:\w+=(?:{_QUOTED}|[\w.]+))(?:, \w+=(?:{_QUOTED}|[\w.]+))*$")


def net() -> Net:
    return Net.build(
        'odd "names" \\ here',
        [Place("p", 3), Place("q", 5, capacity=9), Place('r "x"'), Place("s\\n")],
        [
            {
                "name": "t",
                "inputs": {"p": 2},
                "outputs": {"q": 1},
                "reads": {'r "x"': 1},
                "guard": BoolOp("and", (SignalRef("C[thumb]"), Not(SignalRef("C[fore]")))),
            },
            {
                "name": "p",
                "inhibitors": {"q": 2, "p": 1},
                "resets": ["s\\n"],
                "priority": 1,
                "outputs": {"s\\n": 4},
            },
        ],
        signals=(Signal("C[thumb]"), Signal("C[fore]")),
    )


def structure(dot: str) -> tuple[dict[str, str], list[tuple[str, str, str]]]:
    """Check the shape of our DOT output line by line; return nodes and edges."""
    lines = dot.splitlines()
    assert re.fullmatch(rf"digraph {_QUOTED} \{{", lines[0])
    assert lines[-1] == "}"
    nodes, edges = {}, []
    for line in lines[1:-1]:
        if m := _NODE.match(line):
            assert _ATTRS.match(m.group(2)), line
            nodes[m.group(1)] = m.group(2)
        elif m := _EDGE.match(line):
            assert m.group(3) is None or _ATTRS.match(m.group(3)), line
            edges.append((m.group(1), m.group(2), m.group(3) or ""))
        else:
            assert re.fullmatch(r"  (rankdir=LR|(node|edge) \[fontname=\"Helvetica\"\]);", line), line
    for a, b, _ in edges:
        assert a in nodes, "every node an edge uses is declared"
        assert b in nodes, "every node an edge uses is declared"
    return nodes, edges


def test_structure_and_styles() -> None:
    nodes, edges = structure(net_to_dot(net()))
    assert nodes["p0"].count("shape=circle") == 1
    assert 'label="\u2022\u2022\u2022"' in nodes["p0"]
    assert 'label="5"' in nodes["p1"]
    assert 'xlabel="q (cap 9)"' in nodes["p1"]
    assert 'label=""' in nodes["p2"]
    assert "shape=box" in nodes["t0"]
    assert "C[thumb] and not C[fore]" in nodes["t0"]
    assert "prio 1" in nodes["t1"]
    styles = {(a, b): s for a, b, s in edges if "label" in s or "style" in s or "arrowhead" in s}
    assert styles[("p0", "t0")] == 'label="2"'
    assert "style=dashed" in styles[("p2", "t0")]
    assert "arrowhead=odot" in styles[("p1", "t1")]
    assert 'label="2"' in styles[("p1", "t1")]
    assert styles[("p0", "t1")] == "arrowhead=odot"
    assert "arrowhead=normalnormal" in styles[("p3", "t1")]
    assert ("t0", "p1", "") in edges
    assert ("t1", "p3", 'label="4"') in edges


def test_marking_argument() -> None:
    n = net()
    nodes, _ = structure(net_to_dot(n, {"p": 1, "s\\n": 12}))
    assert 'label="\u2022"' in nodes["p0"]
    assert 'label=""' in nodes["p1"]
    assert 'label="12"' in nodes["p3"]
    nodes, _ = structure(net_to_dot(n, n.marking({"q": 2})))
    assert 'label="\u2022\u2022"' in nodes["p1"]


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' is not installed")
def test_graphviz_parses_it() -> None:
    run = subprocess.run(
        ["dot", "-Tcanon"], input=net_to_dot(net()), capture_output=True, text=True, timeout=20, check=False
    )
    assert run.returncode == 0, run.stderr
    assert "odot" in run.stdout
    assert "normalnormal" in run.stdout
