"""PNML as other editors write it: PIPE's and JARP's ``<value>`` labels, PIPE 5's token classes, bare labels
and attributes are read with the writer's meaning, and coloured tokens are refused, never read as 0.

Each file is written here after the editors' published formats (no file is copied); each net's state
count is computed by hand in its comment and checked by our explorer."""

from __future__ import annotations

from pathlib import Path

import pytest

from petrigrasp import cli
from petrigrasp.analysis.statespace import explore
from petrigrasp.errors import InterchangeError
from petrigrasp.io.pnml import parse_pnml

_NET = (
    '<?xml version="1.0" encoding="ISO-8859-1"?>\n<pnml><net id="Net-One" type="P/T net">{places}'
    '<transition id="T0"/>{arcs}</net></pnml>\n'
)


def _pipe(p0: str, p1: str, arc_in: str, arc_out: str = "") -> str:
    places = (
        f'<place id="P0"><name><value>P0</value></name>{p0}</place>'
        f'<place id="P1"><name><value>P1</value></name>{p1}</place>'
    )
    arcs = (
        f'<arc id="A0" source="P0" target="T0">{arc_in}</arc>'
        f'<arc id="A1" source="T0" target="P1">{arc_out}</arc>'
    )
    return _NET.format(places=places, arcs=arcs)


# P0 holds 2, T0 moves one token (weight 1) to P1: markings (2,0), (1,1), (0,2) -> 3 states, 2 firings
PIPE_4 = _pipe(
    "<initialMarking><value>2</value></initialMarking><capacity><value>0</value></capacity>",
    "<initialMarking><value>0</value></initialMarking><capacity><value>0</value></capacity>",
    "<inscription><value>1</value></inscription>",
    "<inscription><value>1</value></inscription>",
)
# PIPE 5: token classes; only Default is a P/T count
PIPE_5 = _pipe(
    "<initialMarking><value>Default,2</value></initialMarking><capacity><value>0</value></capacity>",
    "<initialMarking><value>Default,0</value></initialMarking>",
    "<inscription><value>Default,1</value></inscription>",
)
# a bare label and attributes; T0 takes 2 from P0 (weight="2"): (4,0) -> (2,1) -> (0,2): 3 states
BARE = _NET.format(
    places='<place id="P0"><initialMarking>4</initialMarking></place><place id="P1" initialMarking="0"/>',
    arcs='<arc id="A0" source="P0" target="T0" weight="2"/><arc id="A1" source="T0" target="P1"/>',
)


@pytest.mark.parametrize(
    ("text", "initial", "weight"),
    [(PIPE_4, (2, 0), 1), (PIPE_5, (2, 0), 1), (BARE, (4, 0), 2)],
    ids=["pipe-4", "pipe-5", "bare-and-attributes"],
)
def test_labels_are_read_as_their_writers_meant(text: str, initial: tuple[int, int], weight: int) -> None:
    net = parse_pnml(text, "n.pnml")
    assert tuple(p.initial for p in net.places) == initial
    assert [p.capacity for p in net.places] == [None, None]  # PIPE's capacity 0: no limit
    assert net.transitions[0].inputs == ((0, weight),)
    space = explore(net)
    assert (space.n_states, space.n_edges) == (3, 2)


def test_pipe_coloured_tokens_are_refused(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    coloured = _pipe(
        "<initialMarking><value>Red,1,Default,1</value></initialMarking>",
        "<initialMarking><value>Default,0</value></initialMarking>",
        "<inscription><value>Default,1</value></inscription>",
    )
    with pytest.raises(InterchangeError, match="classes Red"):
        parse_pnml(coloured, "c.pnml")
    declared = coloured.replace(
        "<place", '<token id="Red" enabled="true" red="255" green="0" blue="0"/><place', 1
    )
    f = tmp_path / "c.pnml"
    f.write_text(declared, encoding="latin-1")
    assert cli.main(["check", str(f)]) == 2
    assert "PIPE token class 'Red'" in capsys.readouterr().err


def test_a_label_whose_value_cannot_be_read_is_refused_not_read_as_zero() -> None:
    text = _pipe("<initialMarking><graphics/><amount>2</amount></initialMarking>", "", "")
    with pytest.raises(InterchangeError, match="holds no value this reader understands"):
        parse_pnml(text, "x.pnml")
    timed = BARE.replace('weight="2"', 'inscription="[0,inf)"')  # a TAPAAL interval is no weight
    with pytest.raises(InterchangeError, match="not an integer"):
        parse_pnml(timed, "t.pnml")


# a workflow net as ProM and pm4py write it: source -> a -> p1 -> b -> sink; its one final marking is
# sink = 1. Reachable: {source}, {p1}, {sink}; {sink} is dead and final, so it completes, no deadlock.
WORKFLOW = (
    '<?xml version="1.0" encoding="UTF-8"?>\n<pnml><net id="wf" '
    'type="http://www.pnml.org/version-2009/grammar/pnmlcoremodel"><page id="n0">'
    '<place id="source"><initialMarking><text>1</text></initialMarking></place><place id="p1"/>'
    '<place id="sink"/><transition id="a"/><transition id="b"/>'
    '<arc id="e1" source="source" target="a"/><arc id="e2" source="a" target="p1"/>'
    '<arc id="e3" source="p1" target="b"/><arc id="e4" source="b" target="sink"/></page>'
    '<finalmarkings><marking><place idref="sink"><text>1</text></place></marking></finalmarkings>'
    "</net></pnml>\n"
)


def test_final_markings_are_the_nets_declared_final_ones(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    f = tmp_path / "wf.pnml"
    f.write_text(WORKFLOW, encoding="utf-8")
    assert cli.main(["check", str(f), "--format", "json"]) == 0  # it completes: no deadlock violation
    import json

    d = json.loads(capsys.readouterr().out)
    assert d["deadlock"] == {"found": False, "dead_markings": 1, "unexpected": 0, "witness": None}
    without = tmp_path / "plain.pnml"
    without.write_text(
        WORKFLOW.replace(WORKFLOW[WORKFLOW.index("<finalmarkings>") : WORKFLOW.index("</net>")], ""),
        encoding="utf-8",
    )
    assert cli.main(["check", str(without)]) == 1  # the same net without them deadlocks in {sink}
    capsys.readouterr()


def test_final_markings_survive_conversion(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from petrigrasp.io.pnml import final_markings

    net = parse_pnml(WORKFLOW, "wf.pnml")
    assert final_markings(net) == [{"source": 0, "p1": 0, "sink": 1}]
    src, back, pn = tmp_path / "wf.pnml", tmp_path / "back.pnml", tmp_path / "wf.pn"
    src.write_text(WORKFLOW, encoding="utf-8")
    assert cli.main(["convert", str(src), str(back)]) == 0
    assert cli.main(["convert", str(src), str(pn)]) == 0
    assert final_markings(parse_pnml(back.read_text(encoding="utf-8"), "back.pnml")) == final_markings(net)
    assert "final source == 0 and p1 == 0 and sink == 1" in pn.read_text(encoding="utf-8")
    assert cli.main(["convert", str(src), str(tmp_path / "wf.net")]) == 2  # Tina has no final markings
    assert "final-marking predicate" in capsys.readouterr().err


def _two_nets(wrap: bool) -> str:
    one = (
        '<net id="{i}" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="g{i}">'
        '<place id="p"><initialMarking><text>{m}</text></initialMarking></place><place id="q"/>'
        '<transition id="t"/><arc id="a1" source="p" target="t"/><arc id="a2" source="t" target="q"/>'
        "</page></net>"
    )
    body = one.format(i="first", m=1) + one.format(i="second", m=3)
    if wrap:  # modular PNML wraps nets in <module>
        body = f'<module name="m">{body}</module>'
    return f"<pnml>{body}</pnml>"


@pytest.mark.parametrize("wrap", [False, True], ids=["nets", "module"])
def test_a_document_of_several_nets_is_read_one_net_at_a_time(
    tmp_path: Path, wrap: bool, capsys: pytest.CaptureFixture
) -> None:
    f = tmp_path / "two.pnml"
    f.write_text(_two_nets(wrap), encoding="utf-8")
    # p = m tokens move one by one to q: m + 1 markings
    assert explore(parse_pnml(f.read_text(encoding="utf-8"), "two.pnml", net="second")).n_states == 4
    assert explore(parse_pnml(f.read_text(encoding="utf-8"), "two.pnml", net="first")).n_states == 2
    assert cli.main(["check", str(f)]) == 2
    assert "holds 2 nets ('first', 'second'); choose one with --net-name ID" in capsys.readouterr().err
    assert (
        cli.main(["check", str(f), "--net-name", "second", "--require", "bounded", "--format", "json"]) == 0
    )
    import json

    assert json.loads(capsys.readouterr().out)["state_space"]["states"] == 4
    assert cli.main(["check", str(f), "--net-name", "secnod"]) == 2
    assert "did you mean 'second'?" in capsys.readouterr().err


# TAPAAL 1.x: attributes for markings, <inputArc>/<outputArc>/<inhibitorArc>, intervals on input arcs.
# P0 = 3; T0 takes 2 from P0 and gives 1 to P1 while P2 holds fewer than 1 token (inhibitor of weight 1):
# (3,0,0) -> (1,1,0), then T0 is disabled (P0 < 2): 2 states, 1 firing.
TAPAAL_1 = (
    '<pnml><net id="tapn" type="P/T net">'
    '<place id="P0" name="P0" initialMarking="3" invariant="&lt; inf"/>'
    '<place id="P1" name="P1" initialMarking="0" invariant="&lt; inf"/>'
    '<place id="P2" name="P2" initialMarking="0" invariant="&lt; inf"/>'
    '<transition id="T0" name="T0" urgent="false"/>'
    '<inputArc inscription="[0,inf)" weight="2" source="P0" target="T0"/>'
    '<outputArc weight="1" source="T0" target="P1"/>'
    '<inhibitorArc inscription="[0,inf)" weight="1" source="P2" target="T0"/>'
    "</net></pnml>"
)


def test_untimed_tapaal_1_nets_are_read_and_timed_ones_refused() -> None:
    net = parse_pnml(TAPAAL_1, "t.pnml")
    assert [p.initial for p in net.places] == [3, 0, 0]
    t = net.transitions[0]
    assert (t.inputs, t.outputs, t.inhibitors) == (((0, 2),), ((1, 1),), ((2, 1),))
    space = explore(net)
    assert (space.n_states, space.n_edges) == (2, 1)
    with pytest.raises(InterchangeError, match="is a time constraint"):
        parse_pnml(
            TAPAAL_1.replace('inscription="[0,inf)" weight="2"', 'inscription="[2,5]" weight="2"'), "t.pnml"
        )
    with pytest.raises(InterchangeError, match="is a time constraint"):
        parse_pnml(TAPAAL_1.replace('invariant="&lt; inf"', 'invariant="&lt;= 4"', 1), "t.pnml")
    with pytest.raises(InterchangeError, match="transport arcs"):
        parse_pnml(
            TAPAAL_1.replace(
                "<outputArc",
                '<transportArc inscription="[0,inf)" source="P0" transition="T0" target="P1"/><outputArc',
            ),
            "t.pnml",
        )


# TAPAAL 3's .tapn: the same net with <arc type="timed|normal|tapnInhibitor">, and a query beside the net.
TAPN = (
    '<pnml xmlns="http://www.informatik.hu-berlin.de/top/pnml/ptNetb"><net active="true" id="tapn" '
    'type="P/T net">'
    '<place id="P0" name="P0" initialMarking="3" invariant="&lt; inf" positionX="10" positionY="10"/>'
    '<place id="P1" name="P1" initialMarking="0" invariant="&lt; inf"/>'
    '<place id="P2" name="P2" initialMarking="0" invariant="&lt; inf"/>'
    '<transition id="T0" name="T0" infiniteServer="false" player="0" priority="0" urgent="false"/>'
    '<arc id="A0" inscription="[0,inf)" source="P0" target="T0" type="timed" weight="2">'
    '<arcpath arcPointType="false" id="0" xCoord="1" yCoord="1"/></arc>'
    '<arc id="A1" inscription="1" source="T0" target="P1" type="normal" weight="2"/>'
    '<arc id="A2" inscription="[0,inf)" source="P2" target="T0" type="tapnInhibitor" weight="1"/>'
    '</net><query active="true" name="Q" query="EF tapn.P1 = 1"/><k-bound bound="3"/>'
    '<feature isGame="false" isTimed="true"/></pnml>'
)


def test_untimed_tapn_files_are_read_and_timed_ones_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    from petrigrasp.io.pnml import parse_pnml_document

    net, layout = parse_pnml_document(TAPN, "t.tapn")
    # the TAPAAL 1.x file above, but for T0 giving 2 tokens to P1: its inscription="1" is no weight
    assert net == parse_pnml(TAPAAL_1.replace('weight="1" source="T0"', 'weight="2" source="T0"'), "t.pnml")
    assert [w.split(": ", 1)[1][:20] for w in layout.warnings] == ["TAPAAL query 'Q' (EF"]
    path = tmp_path / "t.tapn"
    path.write_text(TAPN)
    assert cli.main(["check", str(path), "--quiet", "--format", "json"]) == 1  # deadlocks after one firing
    assert '"states": 2' in capsys.readouterr().out
    for old, new, refusal in [
        ('inscription="[0,inf)" source="P0"', 'inscription="[1,4]" source="P0"', "is a time constraint"),
        ('type="tapnInhibitor"', 'type="transport"', "transport arc"),
        ("<k-bound", '<shared-place initialMarking="0" invariant="&lt; inf" name="S"/><k-bound', "composes"),
    ]:
        with pytest.raises(InterchangeError, match=refusal):
            parse_pnml(TAPN.replace(old, new), "t.tapn")


# -- nothing silently dropped ---------------------------------------------------------------------------
def _with(
    extra_place: str = "", extra_transition: str = "", transition_attrs: str = "", net_extra: str = ""
) -> str:
    return (
        '<pnml><net id="n" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="g">'
        f'<place id="p"><initialMarking><text>1</text></initialMarking>{extra_place}</place><place id="q"/>'
        f'<transition id="t"{transition_attrs}>{extra_transition}</transition>'
        '<arc id="a1" source="p" target="t"/><arc id="a2" source="t" target="q"/>'
        f"{net_extra}</page></net></pnml>"
    )


def test_what_is_not_read_is_said_with_its_line(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from petrigrasp.io.pnml import parse_pnml_document

    _, layout = parse_pnml_document(_with(extra_place="<colour>red</colour>"), "x.pnml")
    assert len(layout.warnings) == 1
    assert layout.warnings[0].startswith("x.pnml:1: place 'p': <colour> is not read")
    _, layout = parse_pnml_document(_with(transition_attrs=' guard="(x &gt; 5)"'), "x.pnml")
    assert "transition 't': its guard '(x > 5)' (a data Petri net) is not read" in layout.warnings[0]
    _, layout = parse_pnml_document(_with(net_extra="<variable name='x'/>"), "x.pnml")
    assert "<variable> in the net is not read" in layout.warnings[0]
    _, layout = parse_pnml_document(_with(transition_attrs=' positionX="3" delay="5" priority="2"'), "x.pnml")
    assert [w.split(": ", 2)[2] for w in layout.warnings] == [
        "the attribute delay='5' is not read",  # a canvas position is no loss; a delay or priority is
        "its priority '2' is not read",
    ]
    _, clean = parse_pnml_document(_with(), "x.pnml")
    assert clean.warnings == ()
    f = tmp_path / "x.pnml"
    f.write_text(_with(extra_place="<colour>red</colour>"), encoding="utf-8")
    assert cli.main(["check", str(f)]) == 1  # p -> q once, then dead: the check still runs ...
    assert "petrigrasp: warning: " in capsys.readouterr().err  # ... and says what it did not read
    assert cli.main(["convert", str(f), str(tmp_path / "y.pnml")]) == 2  # convert would lose it
    assert "would be lost" in capsys.readouterr().err
    assert cli.main(["convert", str(f), str(tmp_path / "y.pnml"), "--allow-lossy"]) == 0


def test_the_contest_nets_read_without_a_warning() -> None:
    from petrigrasp.io.pnml import read_pnml_document
    from tests.paths import MCC

    files = sorted(MCC.glob("*.pnml"))
    assert files
    for f in files:
        assert read_pnml_document(f)[1].warnings == (), f.name


def test_pipe_timing_that_changes_the_behaviour_is_refused() -> None:
    def pipe(timed: str, priority: str) -> str:
        labels = f"<timed><value>{timed}</value></timed><priority><value>{priority}</value></priority>"
        return (
            _with(extra_transition=labels)
            .replace('<transition id="t">', '<transition id="t">')
            .replace(
                "</page>",
                f'<transition id="u">{labels.replace(priority, "1").replace(timed, "false")}'
                "</transition></page>",
            )
        )

    parse_pnml(pipe("false", "1"), "ok.pnml")  # every transition immediate at one priority: the P/T net
    with pytest.raises(InterchangeError, match="mixes PIPE's timed and immediate"):
        parse_pnml(pipe("true", "1"), "mix.pnml")
    with pytest.raises(InterchangeError, match="PIPE priorities"):
        parse_pnml(pipe("false", "2"), "prio.pnml")
