"""What the language means: templates, arc kinds, guards, environment rules, and the grammar itself."""

from __future__ import annotations

import string

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from petrigrasp.dsl import loads, loads_all
from petrigrasp.dsl.parser import build_parser
from petrigrasp.errors import DSLSemanticError, DSLSyntaxError
from petrigrasp.model import Marking, enabled, fire, step

GRASP = """
# two joints by default; --joints overrides
net grasp over J = (thumb, fore)
  signal C[j in J]: bool
  place approach[j in J] = 1, waiting[j in J], grasping[j in J]
  trans early[j in J]: approach[j] -> waiting[j]  when C[j] and not all(C)
  trans close[j in J]: approach[j] -> grasping[j] when all(C)
  trans join[j in J]:  waiting[j] -> grasping[j]  when all(C)
  env C[j in J]: rise when approach[j]; fall when grasping[j]
  final all(grasping)
end
"""


def test_grammar_has_no_lalr_conflicts() -> None:
    # strict mode makes lark raise on any shift/reduce or reduce/reduce conflict, and on colliding terminals
    build_parser(strict=True)


def test_template_instantiates_one_place_and_transition_per_joint() -> None:
    net = loads(GRASP)
    assert [p.name for p in net.places] == [
        "approach[thumb]",
        "approach[fore]",
        "waiting[thumb]",
        "waiting[fore]",
        "grasping[thumb]",
        "grasping[fore]",
    ]
    assert net.joints == ("thumb", "fore")
    assert len(net.transitions) == 6
    assert [s.name for s in net.signals] == ["C[thumb]", "C[fore]"]
    assert net.initial_marking == Marking((1, 1, 0, 0, 0, 0))


@pytest.mark.parametrize("joints", [1, 4, 15])
def test_joint_count_override(joints: int) -> None:
    net = loads(GRASP, joints=joints)
    assert len(net.places) == 3 * joints
    assert len(net.transitions) == 3 * joints
    assert net.joints == tuple(f"j{i}" for i in range(1, joints + 1))


def test_named_joint_list_override() -> None:
    net = loads(GRASP, joints=["thumb", "index", "middle"])
    assert "grasping[middle]" in net.place_index


def test_guards_follow_the_contact_vector() -> None:
    net = loads(GRASP)
    m0 = net.initial_marking
    only_thumb = {"C[thumb]": True, "C[fore]": False}
    both = {"C[thumb]": True, "C[fore]": True}
    assert enabled(net, m0, "early[thumb]", only_thumb)
    assert not enabled(net, m0, "early[fore]", only_thumb)
    assert not enabled(net, m0, "close[thumb]", only_thumb)
    # one sample with only the thumb in contact: thumb waits (phase 2), forefinger still approaches
    r = step(net, m0, only_thumb)
    assert net.marking_dict(r.marking) == {"waiting[thumb]": 1, "approach[fore]": 1}
    # next sample, both in contact: thumb joins, forefinger closes directly (phase 1 -> 3)
    r2 = step(net, r.marking, both)
    assert net.marking_dict(r2.marking) == {"grasping[thumb]": 1, "grasping[fore]": 1}
    assert [net.transitions[i].name for i in r2.fired] == ["close[fore]", "join[thumb]"]


def test_environment_rules_and_final_predicate_are_instantiated() -> None:
    net = loads(GRASP)
    rules = {r.signal: r for r in net.environment}
    assert str(rules["C[fore]"].rise) == "approach[fore]"
    assert str(rules["C[fore]"].fall) == "grasping[fore]"
    assert str(net.final) == "all(grasping)"


def test_arc_kinds_weights_and_duplicates() -> None:
    net = loads("""
      net arcs
        place a = 5, b, c, d = 2, e = 1 capacity 3
        trans t: a*2, a, b?3, c?-1, reset d -> e*2, e
      end""")
    t = net.transitions[0]
    ix = net.place_index
    assert t.inputs == ((ix["a"], 3),)  # duplicate arcs between one pair add up
    assert t.reads == ((ix["b"], 3),)
    assert t.inhibitors == ((ix["c"], 1),)
    assert t.resets == (ix["d"],)
    assert t.outputs == ((ix["e"], 3),)
    assert net.places[ix["e"]].capacity == 3


def test_forall_arcs_and_count_guard() -> None:
    net = loads("""
      net majority over J = (a, b, c)
        signal C[j in J]: bool
        place ready[j in J] = 1, done
        trans go: ready[j] for j in J -> done when count(C) * 2 > size(J)
      end""")
    go = net.transitions[0]
    assert len(go.inputs) == 3
    m = net.initial_marking
    assert not enabled(net, m, "go", {"C[a]": True, "C[b]": False, "C[c]": False})
    after = fire(net, m, "go", {"C[a]": True, "C[b]": True, "C[c]": False})
    assert net.marking_dict(after) == {"done": 1}


def test_several_nets_in_one_file() -> None:
    nets = loads_all("net a place p end\nnet b place q end")
    assert [n.name for n in nets] == ["a", "b"]
    assert loads("net a place p end\nnet b place q end", net="b").name == "b"
    with pytest.raises(DSLSemanticError, match="no net 'c'"):
        loads("net a place p end", net="c")


def test_comments_and_line_breaks_are_free() -> None:
    net = loads("net a # comment\n place p = 1,\n   q # another\n trans t:\n p\n ->\n q\nend")
    assert net.marking_dict(fire(net, net.initial_marking, "t")) == {"q": 1}


_ALPHABET = string.ascii_letters[:8] + string.digits[:4] + " \n#[]()*?-,:=;.<>!+_"
_TOKENS = [
    "net",
    "end",
    "place",
    "trans",
    "signal",
    "env",
    "final",
    "over",
    "in",
    "for",
    "when",
    "rise",
    "fall",
    "bool",
    "int",
    "real",
    "capacity",
    "priority",
    "reset",
    "all",
    "any",
    "count",
    "size",
    "and",
    "or",
    "not",
    "true",
    "false",
    "->",
    "J",
    "j",
    "p",
    "q",
    "C",
    "1",
    "2",
    "0",
    "-1",
]


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet=_ALPHABET, max_size=80))
def test_any_text_gives_a_net_or_a_dsl_error(text: str) -> None:
    try:
        loads(text, "fuzz.pn")
    except (DSLSyntaxError, DSLSemanticError) as exc:
        assert exc.span is not None  # noqa: PT017 - the text may also parse: no pytest.raises
        exc.format()


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from([*_TOKENS, ":", "[", "]", "(", ")", ",", "*", "?", "=", ";"]), max_size=40))
def test_any_token_soup_gives_a_net_or_a_dsl_error(tokens: list[str]) -> None:
    text = "net a over J = (x, y) " + " ".join(tokens) + " end"
    try:
        loads(text, "fuzz.pn")
    except (DSLSyntaxError, DSLSemanticError) as exc:
        assert exc.span is not None  # noqa: PT017 - the text may also parse: no pytest.raises
        exc.format()
