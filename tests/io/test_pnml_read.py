"""PNML import: pages, references, arc spellings, and a table of labelled bad inputs."""

from __future__ import annotations

from pathlib import Path

import pytest

from petrigrasp.errors import EXIT_BAD_INPUT, InputError, InterchangeError
from petrigrasp.io.pnml import (
    HIGH_LEVEL_MESSAGE,
    parse_pnml,
    parse_pnml_names,
    read_pnml,
    read_pnml_with_names,
)
from petrigrasp.model.net import Net, Place

DATA = Path(__file__).resolve().parents[1] / "data" / "pnml"
PT = "http://www.pnml.org/version-2009/grammar/ptnet"


def doc(*body: str, net_type: str = PT) -> str:
    """A one-page document; ``body[i]`` stands on line ``5 + i``."""
    head = [
        '<?xml version="1.0"?>',
        '<pnml xmlns="http://www.pnml.org/version-2009/grammar/pnml">',
        f'<net id="n" type="{net_type}">',
        '<page id="pg">',
    ]
    return "\n".join([*head, *body, "</page>", "</net>", "</pnml>", ""])


P = '<place id="p"/>'
Q = '<place id="q"/>'
T = '<transition id="t"/>'


def test_nested_pages_and_references() -> None:
    net, names = read_pnml_with_names(DATA / "nested-pages.pnml")
    # Counted by hand from the fixture: three places in document order across three pages, two
    # transitions, nine <arc> elements of which a1 and a6 both join p1 -> t1 (a6 through rt1).
    expected = Net.build(
        "Nested example",
        [Place("p1", 2), Place("p2"), Place("p3", 0, 4)],
        [
            {"name": "t1", "inputs": {"p1": 2}, "reads": {"p2": 1}, "outputs": {"p2": 3, "p3": 1}},
            {
                "name": "t2",
                "inputs": {"p2": 2},
                "inhibitors": {"p1": 5},
                "resets": ["p3"],
                "outputs": {"p1": 1},
            },
        ],
    )
    assert net == expected
    assert net.arc_count == 8
    assert names == {"p1": "start", "p2": "start", "p3": "p3", "t1": "go", "t2": "back"}


@pytest.mark.parametrize(
    "spelling",
    [
        '<arc id="a" source="p" target="t" type="inhibitor"/>',
        '<arc id="a" source="p" target="t"><type value="inhibitor"/></arc>',
        '<arc id="a" source="p" target="t"><type><text>inhibitor</text></type></arc>',
        '<arc id="a" source="p" target="t"><arctype><text>inhibitor</text></arctype></arc>',
        '<arc id="a" source="p" target="t" type="Inhibitor"><arctype><text>inhibitor</text></arctype></arc>',
        '<arc id="a" source="p" target="t"><arctype>inhibitor</arctype></arc>',  # pnml.org's specialarcs.rng
    ],
)
def test_inhibitor_spellings(spelling: str) -> None:
    net = parse_pnml(doc(P, T, spelling))
    assert net.transitions[0].inhibitors == ((0, 1),)
    assert not net.transitions[0].inputs


@pytest.mark.parametrize(
    ("value", "field"),
    [
        ("reset", "resets"),
        ("read", "reads"),
        ("test", "reads"),
        ("normal", "inputs"),
        ("", "inputs"),
    ],
)
def test_other_arc_kinds(value: str, field: str) -> None:
    net = parse_pnml(doc(P, T, f'<arc id="a" source="p" target="t"><type value="{value}"/></arc>'))
    assert getattr(net.transitions[0], field) == (((0, 1),) if field != "resets" else (0,))


def test_no_namespace_and_whitespace_and_defaults() -> None:
    text = (
        '<pnml><net id="plain"><page id="g"><place id="p"><initialMarking><text>\n 7\n</text>'
        '</initialMarking></place><transition id="t"/><arc id="a" source="t" target="p"/>'
        '<arc id="b" source="t" target="p"><inscription><text> 2 </text></inscription></arc>'
        "</page></net></pnml>"
    )
    net = parse_pnml(text)
    assert net.name == "plain"
    assert net.places[0].initial == 7
    assert net.transitions[0].outputs == ((0, 3),), "duplicate arcs add up"
    assert parse_pnml_names(text) == {"p": "p", "t": "t"}


def test_bytes_with_declared_encoding() -> None:
    text = doc('<place id="p"><name><text>caf\xe9</text></name></place>').replace(
        '<?xml version="1.0"?>', '<?xml version="1.0" encoding="iso-8859-1"?>'
    )
    assert parse_pnml_names(text.encode("iso-8859-1")) == {"p": "caf\xe9"}


def test_nupn_toolspecific_structure_is_not_high_level() -> None:
    body = (
        '<toolspecific tool="nupn" version="1.1"><structure units="1" root="u0" safe="true"/></toolspecific>'
    )
    assert len(parse_pnml(doc(P, body)).places) == 1


def test_missing_file() -> None:
    with pytest.raises(InputError, match=r"no-such-file\.pnml: no such file"):
        read_pnml(DATA / "no-such-file.pnml")


# Each case: label, document, a fragment the message must hold, the line it points at.
BAD = [
    ("malformed XML", doc(P, "<transition id='t'>", "</page>"), "malformed XML: mismatched tag", 7),
    ("missing net", '<?xml version="1.0"?>\n<pnml xmlns="x">\n</pnml>\n', "no <net>", 2),
    ("not pnml", "<graph/>", "root element is <graph>", 1),
    ("two nets", '<pnml>\n<net id="a"/>\n<net id="b"/>\n</pnml>', "2 nets", 3),
    ("unknown arc node", doc(P, T, '<arc id="a1" source="p" target="ghost"/>'), "'ghost'", 7),
    ("arc without target", doc(P, T, '<arc id="a1" source="p"/>'), "no target", 7),
    ("place-to-place arc", doc(P, Q, T, '<arc id="a1" source="p" target="q"/>'), "two places", 8),
    (
        "transition-to-transition arc",
        doc(T, '<transition id="u"/>', '<arc id="a1" source="t" target="u"/>'),
        "two transitions",
        7,
    ),
    ("arc to a page", doc(P, '<arc id="a1" source="p" target="pg"/>'), "is a <page>", 6),
    (
        "inscription x",
        doc(P, T, '<arc id="a1" source="p" target="t">', "<inscription><text>x</text></inscription></arc>"),
        "'x' is not an integer",
        8,
    ),
    (
        "inscription 0",
        doc(P, T, '<arc id="a1" source="p" target="t">', "<inscription><text>0</text></inscription></arc>"),
        "positive",
        8,
    ),
    (
        "inscription -1",
        doc(P, T, '<arc id="a1" source="p" target="t">', "<inscription><text>-1</text></inscription></arc>"),
        "got -1",
        8,
    ),
    (
        "inscription 1_0",
        doc(P, T, '<arc id="a1" source="p" target="t">', "<inscription><text>1_0</text></inscription></arc>"),
        "not an integer",
        8,
    ),
    (
        "marking -2",
        doc('<place id="p">', "<initialMarking><text>-2</text></initialMarking></place>"),
        "negative initial marking -2",
        6,
    ),
    (
        "marking 1.5",
        doc('<place id="p">', "<initialMarking><text>1.5</text></initialMarking></place>"),
        "'1.5' is not an integer",
        6,
    ),
    (
        "marking over capacity",
        doc(
            '<place id="p"><initialMarking><text>3</text></initialMarking>',
            "<capacity><text>2</text></capacity></place>",
        ),
        "exceeds its capacity",
        5,
    ),
    ("duplicate id", doc(P, T, '<transition id="p"/>'), "duplicate id 'p'", 7),
    ("duplicate arc id", doc(P, T, '<arc id="t" source="p" target="t"/>'), "duplicate id 't'", 7),
    ("place without id", doc("<place/>"), "without an id", 5),
    (
        "reference cycle",
        doc(
            '<referencePlace id="r1" ref="r2"/>',
            '<referencePlace id="r2" ref="r1"/>',
            T,
            '<arc id="a1" source="r1" target="t"/>',
        ),
        "reference cycle: r1 -> r2 -> r1",
        5,
    ),
    ("self reference", doc('<referencePlace id="r" ref="r"/>'), "reference cycle: r -> r", 5),
    ("reference to nothing", doc('<referencePlace id="r" ref="nowhere"/>'), "unknown node 'nowhere'", 5),
    ("reference of the wrong kind", doc(T, '<referencePlace id="r" ref="t"/>'), "'r' refers to 't'", 6),
    (
        "inhibitor out of a transition",
        doc(P, T, '<arc id="a1" source="t" target="p" type="inhibitor"/>'),
        "from a place to a transition",
        7,
    ),
    (
        "unknown arc type",
        doc(P, T, '<arc id="a1" source="p" target="t"><type value="flow"/></arc>'),
        "unknown arc type 'flow'",
        7,
    ),
    (
        "conflicting arc types",
        doc(P, T, '<arc id="a1" source="p" target="t" type="reset">', '<type value="inhibitor"/></arc>'),
        "conflicting",
        7,
    ),
    (
        "coloured net (type)",
        doc(P, net_type="http://www.pnml.org/version-2009/grammar/symmetricnet"),
        HIGH_LEVEL_MESSAGE,
        3,
    ),
    (
        "coloured net (hlpn)",
        doc(P, net_type="http://www.pnml.org/version-2009/grammar/highlevelnet"),
        HIGH_LEVEL_MESSAGE,
        3,
    ),
    (
        "coloured net (sort)",
        doc(
            '<place id="p">',
            "<type><text>Dot</text><structure><usersort declaration='d'/></structure></type></place>",
        ),
        "<type> label",
        6,
    ),
    (
        "coloured net (hlinitialMarking)",
        doc('<place id="p">', "<hlinitialMarking><text>1'a</text></hlinitialMarking></place>"),
        HIGH_LEVEL_MESSAGE,
        6,
    ),
    ("coloured net (declarations)", doc("<declaration><structure/></declaration>"), HIGH_LEVEL_MESSAGE, 5),
    (
        "two places, one model name",
        doc(
            '<place id="a"/>',
            '<place id="b"><toolspecific tool="petrigrasp" '
            'version="1"><modelName>a</modelName></toolspecific></place>',
        ),
        "has the model name 'a' of the place at line 5",
        6,
    ),
    (
        "read note on no place",
        doc(
            P,
            '<transition id="t"><toolspecific tool="petrigrasp" version="1">',
            '<read place="t" weight="1"/></toolspecific></transition>',
        ),
        "names 't', which is not a place",
        7,
    ),
    (
        "read note weight 0",
        doc(
            P,
            '<transition id="t"><toolspecific tool="petrigrasp" version="1">',
            '<read place="p" weight="0"/></toolspecific></transition>',
        ),
        "read weight must be a positive integer, got 0",
        7,
    ),
    (
        "coloured net (structure)",
        doc(
            P,
            T,
            '<arc id="a1" source="p" target="t"><inscription><text>1</text>',
            "<structure><numberconstant value='1'/></structure></inscription></arc>",
        ),
        "<structure>",
        8,
    ),
]


@pytest.mark.parametrize(("text", "fragment", "line"), [c[1:] for c in BAD], ids=[c[0] for c in BAD])
def test_bad_inputs(text: str, fragment: str, line: int) -> None:
    with pytest.raises(InterchangeError) as info:
        parse_pnml(text, "bad.pnml")
    err = info.value
    assert isinstance(err, InputError)
    assert err.exit_code == EXIT_BAD_INPUT
    assert fragment in err.message
    assert err.span is not None
    assert err.span.file == "bad.pnml"
    assert err.span.line == line
    shown = str(err)
    assert shown.startswith(f"bad.pnml:{line}:"), "the file and position lead the message"
    assert "^" in shown, "a caret points at the spot"


def test_error_names_the_offending_id() -> None:
    with pytest.raises(InterchangeError, match="arc 'a1'") as info:
        parse_pnml(
            doc(P, T, '<arc id="a1" source="p" target="t"><inscription><text>0</text></inscription></arc>'),
            "w.pnml",
        )
    assert info.value.span is not None
    assert info.value.span.column > 1


# -- encodings: what Python can decode is read; the rest is refused naming the encoding ----------------
_ENCODED = (
    '<?xml version="1.0" encoding="{enc}"?>\n<pnml xmlns="http://www.pnml.org/version-2009/grammar/pnml">'
    '<net id="n" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="pg">'
    '<place id="p1"><name><text>{label}</text></name><initialMarking><text>2</text></initialMarking>'
    "</place></page></net></pnml>\n"
)


@pytest.mark.parametrize(
    ("declared", "codec", "label"),
    [
        ("Shift_JIS", "shift_jis", "場所"),
        ("UTF-16", "utf-16", "場所"),
        ("ISO-8859-1", "latin-1", "Schlüssel"),
        ("EUC-JP", "euc_jp", "場所"),
        ("utf-8", "utf-8", "場所"),
    ],
)
def test_a_declared_encoding_python_knows_is_read(
    tmp_path: Path, declared: str, codec: str, label: str
) -> None:
    from petrigrasp.io.pnml import read_pnml_with_names

    f = tmp_path / "n.pnml"
    f.write_bytes(_ENCODED.format(enc=declared, label=label).encode(codec))
    net, names = read_pnml_with_names(f)
    assert [(p.name, p.initial) for p in net.places] == [("p1", 2)]
    assert names["p1"] == label


def test_an_unknown_encoding_is_refused_naming_it(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from petrigrasp import cli

    f = tmp_path / "n.pnml"
    f.write_bytes(_ENCODED.format(enc="x-klingon", label="p").encode("ascii"))
    assert cli.main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert "the XML declaration names the encoding 'x-klingon', which is not known here" in err
    assert "Traceback" not in err


def test_bytes_not_of_the_declared_encoding_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    from petrigrasp import cli

    f = tmp_path / "n.pnml"
    text = _ENCODED.format(enc="Shift_JIS", label="X")
    f.write_bytes(text.encode("ascii").replace(b">X<", b">\x81\x20<"))  # a lead byte without its trail
    assert cli.main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert "not valid Shift_JIS" in err
    assert f"{f}:2:" in err
