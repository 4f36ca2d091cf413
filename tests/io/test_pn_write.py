"""The ``.pn`` writer: every net the language can say comes back equal, templates included; the rest is
refused with the language's reason."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from petrigrasp.dsl import load, loads
from petrigrasp.errors import InterchangeError
from petrigrasp.io import pn
from petrigrasp.io.pn import quote, to_pn, write_pn
from petrigrasp.io.pnml import read_pnml
from petrigrasp.model.expr import Aggregate, Arith, BoolOp, Const, PlaceRef, SignalRef
from petrigrasp.model.net import Net, Place, Signal
from tests.paths import MCC, NETS
from tests.strategies import names, nets

SHIPPED = sorted([*NETS.glob("*.pn"), *(NETS / "variants").glob("*.pn")])
CONTEST = sorted(MCC.glob("*.pnml"))


def statements(text: str, keyword: str) -> int:
    """How many lines of a .pn text start with ``keyword`` (the shipped nets put a statement on a line)."""
    return sum(1 for line in text.splitlines() if line.strip().startswith(keyword + " "))


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
@pytest.mark.parametrize("joints", [None, 3, ("only",)], ids=["default", "three", "one"])
def test_shipped_nets_come_back_equal_as_templates(path: Path, joints: int | tuple[str, ...] | None) -> None:
    net = load(path, joints=joints)
    text = to_pn(net)
    assert loads(text, "again.pn") == net
    assert to_pn(loads(text)) == text, "writing is a fixpoint"
    source = path.read_text(encoding="utf-8").split("\nrules ")[0]
    # one trans line per trans statement of the source: every template came back as one
    assert statements(text, "trans") == statements(source, "trans")
    assert statements(text, "env") == statements(source, "env")
    assert '"' not in text, "identifiers need no quotes"


@pytest.mark.parametrize("path", CONTEST, ids=lambda p: p.stem)
def test_contest_nets_through_pn_equal_the_pnml_model(path: Path) -> None:
    net = read_pnml(path)
    text = to_pn(net)
    assert loads(text) == net
    assert text.count("\n  place ") == len(net.places)
    assert text.count("\n  trans ") == len(net.transitions)


def test_names_that_are_not_identifiers_are_quoted() -> None:
    odd = ["end", "place", "all", "cId-87", "a b", 'say "hi"', "back\\slash", "caf\xe9", "", "2x", "p[1]"]
    net = Net.build(
        "net",
        [Place(n, i) for i, n in enumerate(odd)],
        [{"name": "trans", "inputs": {n: 1 for n in odd[:4]}, "outputs": {"p[1]": 2}}],
    )
    text = to_pn(net)
    assert loads(text) == net
    assert '"end"' in text
    assert '"a b"' in text
    assert r'"say \"hi\""' in text
    assert r'"back\\slash"' in text
    assert quote("ok_1") == "ok_1"
    assert quote("not") == '"not"'
    assert quote("x-1") == '"x-1"'


def test_every_arc_kind_capacity_priority_and_signal_kind() -> None:
    net = loads("""net all_kinds
      signal go: bool = true, n: int in -2..3 = 1, level: real = 2
      place p = 3 capacity 5, q, r = 1
      trans t: p*2, q?1, r?-2, reset q -> q*3 when go and n >= 0 - 1 priority 2
      trans u: -> when not go or level * 2.5 < 1e-3
      env go: rise when p > 1; fall when q + r == 0
      final p == 0 and (q > 1 or r)
    end""")
    assert loads(to_pn(net)) == net


TEMPLATES = """net shapes over J = (a, b, j)
  signal C[j in J]: bool
  place p[j in J] = 2 capacity 4, q, r[i in J]
  trans t[i in J]: p[i]*2, p[k] for k in J, r[a]?2, reset r[k] for k in J, q?-3 -> q*2, r[i] when C[i] or C[a]
  trans u[i in J]: p[a], reset r[i], reset r[b] -> p[i] priority 1
  env C[i in J]: rise when p[i] + q > 1 and any(C); fall when count(r) >= 2
  final not any(r)
end"""


def test_template_arcs_own_fixed_and_every_member() -> None:
    net = loads(TEMPLATES)
    text = to_pn(net)
    assert loads(text) == net
    # a member named j: the bound variable takes another name, so p[j] still means the member
    assert "trans t[j2 in J]: p[j2]*2, p[k] for k in J, r[a]?2" in text
    assert "reset r[k] for k in J" in text
    assert "trans u[j2 in J]: p[a], reset r[j2], reset r[b]" in text
    assert "env C[j2 in J]: rise when p[j2] + q > 1 and any(C)" in text


def test_instances_that_differ_are_written_one_by_one() -> None:
    # p[a] and p[b] hold different markings, t[b] has an arc t[a] has not: no template can say that
    net = Net.build(
        "uneven",
        [Place("p[a]", 1), Place("p[b]", 2), "q"],
        [{"name": "t[a]", "inputs": {"p[a]": 1}}, {"name": "t[b]", "inputs": {"p[b]": 1, "q": 1}}],
        joints=("a", "b"),
    )
    text = to_pn(net)
    assert loads(text) == net
    assert 'place "p[a]" = 1' in text
    assert 'trans "t[b]": "p[b]", q ->' in text


@pytest.mark.parametrize(
    ("net", "reason"),
    [
        (Net.build("clash", ["x"], [{"name": "x", "inputs": {"x": 1}}]), "'x' is already declared"),
        (Net.build("cap0", [Place("p", 0, capacity=0)], []), "capacity must be positive"),
        (Net.build("empty", [], []), "declares no places"),
        (Net.build("nl", ["a\nb"], []), "line break"),
        (
            Net.build(
                "nested",
                ["p"],
                [
                    {
                        "name": "t",
                        "guard": BoolOp(
                            "and", (BoolOp("and", (SignalRef("a"), SignalRef("a"))), SignalRef("a"))
                        ),
                    }
                ],
                signals=(Signal("a"),),
            ),
            "nested ones of one kind flattened",
        ),
        (
            Net.build("minus", ["p"], [{"name": "t", "guard": Arith("-", Const(-1), Const(2))}]),
            "without a sign",
        ),
        (Net.build("float_init", ["p"], [], signals=(Signal("f", "real", initial=0.5),)), "initial values"),
        (
            Net.build("family", ["p"], [], signals=(Signal("C[a]", family="C"),), joints=("a", "b")),
            "not one signal per joint",
        ),
        (
            Net.build(
                "aggregate",
                [Place("p[a]", 1), "p[b]"],
                [],
                joints=("a", "b"),
                final=Aggregate("all", "p", (PlaceRef("p[a]"), PlaceRef("p[b]"))),
            ),
            "an aggregate reads the places of 'p'",
        ),
    ],
    ids=lambda x: x if isinstance(x, str) else x.name,
)
def test_what_the_language_cannot_say_is_refused(net: Net, reason: str) -> None:
    with pytest.raises(InterchangeError) as info:
        to_pn(net)
    assert reason in info.value.message


def test_a_text_that_reads_back_differently_is_never_returned(monkeypatch: pytest.MonkeyPatch) -> None:
    # The writer's last guard, shown with a writer that loses a marking: the text is read back first.
    lines = pn._Writer.lines
    monkeypatch.setattr(pn._Writer, "lines", lambda self: [x.replace(" = 1", "") for x in lines(self)])
    with pytest.raises(InterchangeError, match="would read back with a different place 'approach"):
        to_pn(load(NETS / "grasp.pn"))


def test_write_names_the_file(tmp_path: Path) -> None:
    with pytest.raises(InterchangeError, match=r"out\.pn: "):
        write_pn(Net.build("cap0", [Place("p", 0, capacity=0)], []), tmp_path / "out.pn")
    assert not (tmp_path / "out.pn").exists()
    write_pn(loads(TEMPLATES), tmp_path / "out.pn")
    assert load(tmp_path / "out.pn") == loads(TEMPLATES)


# Names of every sort but line breaks; places and transitions share the language's one namespace.
_names = names(exclude_categories=("Cs", "Cc"), max_size=6)
PN_NETS = nets(
    places=(1, 7),
    transitions=(1, 7),
    names=_names,
    one_namespace=True,
    max_nodes=8,
    net_name=_names,
    tokens=st.integers(0, 4),
    max_capacity=6,
    weights=st.integers(1, 5),
    inputs=(0, 3),
    outputs=3,
    reads=3,
    inhibitors=3,
    resets=2,
    priorities=st.integers(-2, 2),
)


@settings(max_examples=60, deadline=None)
@given(PN_NETS)
def test_round_trip_any_net(net: Net) -> None:
    assert loads(to_pn(net)) == net
