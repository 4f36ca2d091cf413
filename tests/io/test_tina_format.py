"""Tina ``.net``: export and import, priorities, lossy features, and positioned errors."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from petrigrasp.errors import InputError, InterchangeError
from petrigrasp.io.tina import parse_tina, quote, read_tina, to_tina, write_tina
from petrigrasp.model.net import Net, Place
from tests.strategies import names, nets


def sample() -> Net:
    return Net.build(
        "sample net",
        [("p", 3), "q", ("r{1}", 1), "pl", "a\\b"],
        [
            {"name": "t1", "inputs": {"p": 2}, "outputs": {"q": 3}, "reads": {"r{1}": 1}},
            {
                "name": "t 2",
                "inputs": {"q": 1},
                "inhibitors": {"p": 4, "pl": 1},
                "outputs": {"a\\b": 1},
                "priority": 1,
            },
            {"name": "idle", "priority": 2},
            {"name": "tr", "inputs": {"p": 1}, "outputs": {"p": 1}, "reads": {"p": 2}, "priority": 1},
        ],
    )


def test_round_trip(tmp_path) -> None:
    net = sample()
    write_tina(net, tmp_path / "s.net")
    assert read_tina(tmp_path / "s.net") == net


def test_export_text() -> None:
    text = to_tina(sample())
    lines = text.splitlines()
    assert lines[0] == "net {sample net}"
    assert "pl p (3)" in lines
    assert "pl q" in lines
    assert "pl {r\\{1\\}} (1)" in lines
    assert "pl {pl}" in lines
    assert "tr t1 p*2 {r\\{1\\}}?1 -> q*3" in lines
    assert "tr {t 2} q p?-4 {pl}?-1 -> {a\\\\b}" in lines
    assert "tr idle ->" in lines
    # Full relation between levels: level 1 over level 0, level 2 over levels 0 and 1.
    assert "pr {t 2} {tr} > t1" in lines
    assert "pr idle > t1 {t 2} {tr}" in lines


def test_quote() -> None:
    assert quote("abc_1'") == "abc_1'"
    assert quote("net") == "{net}"
    assert quote("a b") == "{a b}"
    assert quote("}{\\") == "{\\}\\{\\\\}"


def test_priority_levels_are_renumbered() -> None:
    net = Net.build("n", [Place("p")], [{"name": "a", "priority": 5}, {"name": "b", "priority": 0}])
    again = parse_tina(to_tina(net))
    assert [t.priority for t in again.transitions] == [1, 0]


def test_hand_written_tina() -> None:
    text = """# a comment
net {my net}
tr t0 : lbl [0,w[ p0 p1*2K -> p2   # trailing comment
tr t1 p2?3 p0?-1 -> p0
pl p0 (1K)
pl p3 (2) t0 -> t1*2 t1?-5
lb t1 some label
nt note1 1 free text with ( brackets ] and {unbalanced
pr t1 < t0
"""
    net = parse_tina(text, "hand.net")
    expected = Net.build(
        "my net",
        [("p0", 1000), "p1", "p2", ("p3", 2)],
        [
            {"name": "t0", "inputs": {"p0": 1, "p1": 2000}, "outputs": {"p2": 1, "p3": 1}, "priority": 1},
            {
                "name": "t1",
                "inputs": {"p3": 2},
                "reads": {"p2": 3},
                "inhibitors": {"p0": 1, "p3": 5},
                "outputs": {"p0": 1},
            },
        ],
    )
    assert net == expected


def test_unmentioned_transitions_make_priorities_unlayered() -> None:
    # Tina's 'a > b' leaves c unordered against a; integer levels would put a above c as well.
    with pytest.raises(InterchangeError, match="not expressible as levels") as info:
        parse_tina("tr a ->\ntr b ->\ntr c ->\npr a > b\n", "p.net")
    assert info.value.span is not None
    assert info.value.span.line == 4


def test_priority_chains_are_closed_transitively() -> None:
    net = parse_tina("pl p\ntr a ->\ntr b ->\ntr c ->\npr a > b\npr b > c\n")
    assert [t.priority for t in net.transitions] == [2, 1, 0]


@pytest.mark.parametrize(
    ("text", "fragment", "line", "col"),
    [
        ("tr t p -> q\ntr t q -> p\n", "declared twice", 2, 4),
        ("pl p (1)\npl p (2)\n", "declared twice", 2, 4),
        ("tr t [1,3] p -> q\n", "time intervals", 1, 6),
        ("tr t p!2 -> q\n", "stopwatch", 1, 7),
        ("tr t p -> q?2\n", "read arc must go from a place", 1, 12),
        ("tr t p*0 -> q\n", "must be positive", 1, 8),
        ("tr t p*x -> q\n", "expected an arc weight", 1, 8),
        ("pl p (x)\n", "expected a marking", 1, 7),
        ("pl p (1\n", "expected ')'", 2, 1),
        ("tr t p q\n", "expected '->'", 2, 1),
        ("place p\n", "expected one of net, pl, tr", 1, 1),
        ("tr t p -> q %\n", "unexpected character", 1, 13),
        ("tr {t p -> q\n", "unterminated", 1, 4),
        ("tr a ->\ntr b ->\npr a > b\npr b > a\n", "priority cycle", 3, 4),
        ("pr a -> b\n", "expected '>' or '<'", 1, 6),
    ],
)
def test_errors(text: str, fragment: str, line: int, col: int) -> None:
    with pytest.raises(InterchangeError) as info:
        parse_tina(text, "bad.net")
    err = info.value
    assert fragment in err.message
    assert err.span is not None
    assert (err.span.file, err.span.line, err.span.column) == ("bad.net", line, col)


def test_resets_and_capacities_are_refused() -> None:
    net = Net.build(
        "n", [Place("p", 0, capacity=2), "q"], [{"name": "t", "resets": ["q"], "outputs": {"p": 1}}]
    )
    with pytest.raises(InterchangeError) as info:
        to_tina(net)
    assert "reset arcs (on 't')" in info.value.message
    assert "capacities (on 'p')" in info.value.message
    lossy = parse_tina(to_tina(net, allow_lossy=True))
    assert lossy == Net.build("n", ["p", "q"], [{"name": "t", "outputs": {"p": 1}}])


def test_missing_file(tmp_path) -> None:
    with pytest.raises(InputError, match=r"none\.net: no such file"):
        read_tina(tmp_path / "none.net")


# Names of any text but surrogates and line breaks. Only the order of priorities survives; they are
# made dense 0..k so the round trip is exact.
_names = names(exclude_categories=("Cs",), exclude_characters="\n\r", min_size=1, max_size=6)
TINA_NETS = nets(
    places=(1, 5),
    transitions=(0, 5),
    names=_names,
    net_name=_names,
    tokens=st.integers(0, 3),
    weights=st.integers(1, 5),
    inputs=(0, 3),
    outputs=3,
    reads=3,
    inhibitors=3,
    priorities=st.integers(0, 2),
    dense_priorities=True,
)


@settings(max_examples=60, deadline=None)
@given(TINA_NETS)
def test_round_trip_any_net(net: Net) -> None:
    assert parse_tina(to_tina(net)) == net
