"""What the rules language means: markers' kinds and scopes, units, guards, and what it exposes to the
analysis (marker_requirements, marker_events)."""

from __future__ import annotations

import math
import string
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from petrigrasp.dsl import Document, load_grasp, loads_document, loads_rules
from petrigrasp.errors import DSLSemanticError, DSLSyntaxError
from petrigrasp.model import Scope
from petrigrasp.model.rules import Context, marker_events, marker_requirements

ROOT = Path(__file__).resolve().parents[2]
NETS = sorted(str(p.relative_to(ROOT)) for p in [*ROOT.glob("nets/*.pn"), *ROOT.glob("nets/variants/*.pn")])

NET = """net g over J = (a, b)
  signal C[j in J]: bool
  signal release: bool
  place approach[j in J] = 1, grasp[j in J]
  trans close[j in J]: approach[j] -> grasp[j] when all(C)
end
"""


def doc(body: str, phases: str | None = None) -> Document:
    phases = phases or "  phase approach: phi = phi_r[k]; M = 0 Nm\n  phase grasp: phi = phi_r[k]; M = 0 Nm\n"
    return loads_document(NET + "rules r for g\n" + body + phases + "end\n")


@pytest.mark.parametrize("path", NETS)
@pytest.mark.parametrize("joints", [2, 4, 15])
def test_shipped_nets_parse_for_2_4_and_15_joints(path: str, joints: int) -> None:
    net, rules = load_grasp(ROOT / path, joints=joints)
    assert rules is not None
    assert len(net.joints) == joints
    families = {p.family for p in rules.phases}
    assert all(f"{f}[j{joints}]" in net.place_index for f in families)


def test_table_i_markers_kinds_and_scopes() -> None:
    _, rules = load_grasp(ROOT / "nets/grasp.pn")
    assert rules is not None
    got = {m.name: (m.kind, m.scope, sorted(m.depends)) for m in rules.markers}
    assert got == {
        "k_PC": ("plan", "joint", []),
        "k_PDE": ("plan", "joint", []),
        "k_RC": ("event", "joint", []),
        "k_SP3": ("event", "global", []),
        "k_EQ": ("plan", "joint", ["k_PDE", "k_RC"]),
        "k_SP5": ("event", "global", []),
    }
    assert rules.phase_numbers == {
        "approach": 1,
        "wait_contact": 2,
        "grasp": 3,
        "wait_release": 4,
        "disengage": 5,
    }
    assert [s.name for s in rules.signals] == ["release", "timeout"]


def test_marker_requirements_follow_dependencies() -> None:
    _, rules = load_grasp(ROOT / "nets/grasp.pn")
    assert rules is not None
    assert marker_requirements(rules) == {
        "approach": frozenset(),
        "wait_contact": {"k_RC"},
        "grasp": {"k_RC", "k_PC", "k_SP3"},
        "wait_release": {"k_RC"},
        "disengage": {"k_EQ", "k_RC", "k_PDE", "k_SP5"},
    }


def test_defined_guards_remove_requirements() -> None:
    # in 'then', k_RC counts as defined, and so does everything k_EQ needs from it
    d = doc(
        "  marker k_PDE = first k where phi_r[k] < phi_r[k - 1]\n  marker k_RC = first k where C[k]\n"
        "  marker k_EQ = first k where k >= k_PDE and phi_r[k] <= phi_r[k_RC]\n",
        "  phase approach: phi = phi_r[k]; M = 0 Nm\n"
        "  phase grasp: phi = if defined(k_RC) then phi_r[k_EQ] else phi_r[k]; M = 0 Nm\n",
    )
    assert marker_requirements(d.rules[0]) == {"approach": frozenset(), "grasp": {"k_EQ", "k_PDE"}}
    d = doc(
        "  marker k_RC = first k where C[k]\n",
        "  phase approach: phi = phi_r[k]; M = 0 Nm\n"
        "  phase grasp: phi = phi_r[k]; M = if defined(k_RC) and k > k_RC then 1 Nm else 0 Nm\n",
    )
    assert marker_requirements(d.rules[0])["grasp"] == frozenset()


def test_marker_events_are_net_predicates() -> None:
    net, rules = load_grasp(ROOT / "nets/grasp.pn")
    assert rules is not None
    ev = marker_events(rules, net.joints)
    assert set(ev) == {"k_RC", "k_SP3", "k_SP5"}
    assert ev["k_RC"].scope == "joint"
    assert str(ev["k_RC"].conditions["thumb"]) == "C[thumb]"
    sp3 = ev["k_SP3"].conditions[None]
    assert sp3 is not None
    places = {p.name: 0 for p in net.places}
    assert not sp3.evaluate(Scope({}, places))
    places.update({"grasp[thumb]": 1, "grasp[forefinger]": 1})
    assert sp3.evaluate(Scope({}, places))


def test_units_degrees_seconds_and_samples() -> None:
    d = doc(
        "  param a = 90 deg, t = 0.25 s, n = 3 samples, M_x = 2 * 0.5 Nm\n"
        "  marker k_X = first k where k >= n + samples(t)\n"
    )
    r = d.rules[0]
    values = r.param_values()
    assert math.isclose(values["a"], math.pi / 2)
    assert values["n"] == 3
    assert values["M_x"] == 1.0
    assert [p.unit for p in r.params] == ["rad", "s", "samples", "Nm"]
    # a plan marker without signals: first k >= 3 + ceil(0.25 / t_a) = 3 + 3 with t_a = 0.1 s
    ctx = Context(
        0, None, ("a", "b"), {"phi_r": np.zeros((10, 2)), "M_r": np.zeros((10, 2))}, 10, 0.1, values, {}, {}
    )
    m = r.marker("k_X")
    assert m.kind == "plan"
    assert m.scope == "global"
    hits = []
    for kk in range(1, 11):
        ctx.vars = {m.var: kk}
        if m.condition.evaluate(ctx):
            hits.append(kk)
    assert hits[0] == 6


def test_if_then_else_and_count() -> None:
    d = doc(
        "  marker k_RC = first k where C[k]\n  marker k_2 = first k where count(C) >= 2\n",
        "  phase approach: phi = if C then phi_r[k_RC] else phi_r[k]; M = 0 Nm\n"
        "  phase grasp: phi = phi_r[k]; M = 0 Nm\n",
    )
    r = d.rules[0]
    assert r.marker("k_2").scope == "global"
    assert r.marker("k_2").kind == "event"


def test_parameters_may_read_earlier_ones_only() -> None:
    r = doc("  param M_hold = 0.02 Nm, M_release = -0.5 * M_hold\n").rules[0]
    assert r.param_values() == {"M_hold": 0.02, "M_release": -0.01}
    assert r.param_values({"M_hold": 0.04})["M_release"] == -0.02  # derived values follow overrides
    with pytest.raises(DSLSemanticError, match="declared later"):
        doc("  param M_release = -0.5 * M_hold, M_hold = 0.02 Nm\n")


def test_builtin_sign_constraints_apply_to_overrides() -> None:
    r = doc("  param M_release = -0.01 Nm\n").rules[0]
    assert [q.text for q in r.requirements] == ["M_release < 0 Nm (eqs. 9, 12)"]
    with pytest.raises(Exception, match="M_release < 0 Nm"):
        r.param_values({"M_release": 0.01})


def test_a_file_may_hold_several_nets_and_rules_in_any_order() -> None:
    text = (
        "rules r2 for g\n  phase approach: phi = phi_r[k]; M = 0 Nm\n  phase grasp: phi = phi_r[k]; "
        "M = 0 Nm\nend\n" + NET + "net other place p end\n"
    )
    d = loads_document(text)
    assert [n.name for n in d.nets] == ["g", "other"]
    assert d.rules_for("g") is not None
    assert loads_rules(text).name == "r2"
    with pytest.raises(DSLSemanticError, match="no rules 'r3'"):
        loads_rules(text, name="r3")
    with pytest.raises(DSLSemanticError, match="declared twice"):
        loads_document(text + text.split(NET)[0])


_TOKENS = [
    "rules",
    "for",
    "g",
    "end",
    "param",
    "require",
    "marker",
    "first",
    "where",
    "signal",
    "phase",
    "phi",
    "M",
    "=",
    ":",
    ";",
    ",",
    "k",
    "k_RC",
    "C",
    "C[k]",
    "phi_r[k]",
    "M_r[k_RC]",
    "0.02",
    "Nm",
    "rad",
    "s",
    "clamp(",
    "defined(",
    ")",
    "all(",
    "any(",
    "if",
    "then",
    "else",
    "and",
    "not",
    ">",
    "+",
    "-",
    "*",
    "1",
    "approach",
    "grasp",
    "release",
    "true",
]


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from(_TOKENS), max_size=30))
def test_any_rules_token_soup_gives_rules_or_a_dsl_error(tokens: list[str]) -> None:
    text = NET + "rules r for g " + " ".join(tokens) + " end"
    try:
        loads_document(text, "fuzz.pn")
    except (DSLSyntaxError, DSLSemanticError) as exc:
        assert exc.span is not None  # noqa: PT017 - the text may also parse: no pytest.raises
        exc.format()


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet=string.ascii_letters[:6] + "_[]()=:;,.<>+-* \n0123456789", max_size=60))
def test_any_rules_text_gives_rules_or_a_dsl_error(body: str) -> None:
    try:
        loads_document(NET + "rules r for g\n" + body + "\nend\n", "fuzz.pn")
    except (DSLSyntaxError, DSLSemanticError) as exc:
        assert exc.span is not None  # noqa: PT017 - the text may also parse: no pytest.raises
        exc.format()


def test_scaled_units_are_converted_to_the_rules_si_units() -> None:
    """mNm, mrad, deg and ms are written as the plots and plans show them and computed in Nm, rad, s."""
    from petrigrasp.dsl import loads_grasp

    grasp = (ROOT / "nets" / "grasp.pn").read_text(encoding="utf-8")
    text = grasp.replace(
        "param M_hold = 0.02 Nm, M_release = -0.01 Nm",
        "param M_hold = 12 mNm, M_release = -10 mNm, a = 5 mrad, b = 1.5 deg, c = 250 ms",
    )
    _, rules = loads_grasp(text, "g.pn")
    assert rules is not None
    values = rules.param_values()
    assert math.isclose(values["M_hold"], 0.012)
    assert math.isclose(values["M_release"], -0.010)
    assert math.isclose(values["a"], 0.005)
    assert math.isclose(values["b"], math.radians(1.5))
    assert math.isclose(values["c"], 0.25)
    units = {p.name: p.unit for p in rules.params}
    assert (units["M_hold"], units["a"], units["b"], units["c"]) == ("Nm", "rad", "rad", "s")
