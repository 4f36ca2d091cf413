"""Labelled bad rules inputs: each fails with the right message at the right position.

``@@`` in a case marks where the error must point; it is removed before parsing.
"""

from __future__ import annotations

import pytest

from petrigrasp.dsl import loads_document
from petrigrasp.errors import DSLSemanticError, DSLSyntaxError, PetrigraspError

NET = """net g over J = (a, b)
  signal C[j in J]: bool
  signal release: bool
  place approach[j in J] = 1, grasp[j in J]
  place failed
  trans close[j in J]: approach[j] -> grasp[j] when all(C)
end
"""
OK_PHASES = "  phase approach: phi = phi_r[k]; M = 0 Nm\n  phase grasp: phi = phi_r[k_RC]; M = M_hold\n"
HEAD = "  param M_hold = 0.02 Nm\n  marker k_RC = first k where C[k]\n"


def rules(body: str, head: str = HEAD, phases: str = OK_PHASES, net: str = "g") -> str:
    return NET + f"rules r for {net}\n" + head + body + phases + "end\n"


# label, source (with @@ at the expected position), error class, message fragment
CASES = [
    (
        "a phase without a rule",
        NET + "@@rules r for g\n" + HEAD + "  phase approach: phi = phi_r[k]; M = 0 Nm\nend\n",
        DSLSemanticError,
        "give no rule for phase 'grasp' of net 'g'",
    ),
    (
        "unknown name, did you mean",
        rules(
            "",
            phases="  phase approach: phi = phi_r[k]; M = @@M_hodl\n"
            "  phase grasp: phi = phi_r[k]; M = 0 Nm\n",
        ),
        DSLSemanticError,
        "unknown name 'M_hodl'\n",
    ),
    (
        "misspelt phase",
        rules("  @@phase grsp: phi = phi_r[k]; M = 0 Nm\n"),
        DSLSemanticError,
        "did you mean 'grasp'",
    ),
    (
        "phase rule on a single place",
        rules("  @@phase failed: phi = phi_r[k]; M = 0 Nm\n"),
        DSLSemanticError,
        "'failed' is a single place",
    ),
    (
        "phase given twice",
        rules("", phases=OK_PHASES + "  @@phase grasp: phi = phi_r[k]; M = 0 Nm\n"),
        DSLSemanticError,
        "already has a rule at line",
    ),
    (
        "duplicate marker",
        rules("  @@marker k_RC = first k where C[k]\n"),
        DSLSemanticError,
        "'k_RC' is already declared as a marker at line 10",
    ),
    (
        "duplicate parameter",
        rules("  param @@M_hold = 0.03 Nm\n"),
        DSLSemanticError,
        "already declared as a parameter",
    ),
    ("name of a net signal", rules("  param @@C = 1\n"), DSLSemanticError, "'C' is a signal of net 'g'"),
    ("built-in name", rules("  @@marker k_max = first k where C[k]\n"), DSLSemanticError, "is built in"),
    (
        "torque set to an angle",
        rules(
            "",
            phases="  phase approach: phi = phi_r[k]; M = @@phi_r[k]\n"
            "  phase grasp: phi = phi_r[k]; M = 0 Nm\n",
        ),
        DSLSemanticError,
        "M_s is a torque (Nm); this expression is rad (an angle)",
    ),
    (
        "angle set to a torque",
        rules(
            "", phases="  phase approach: phi = @@M_hold; M = 0 Nm\n  phase grasp: phi = phi_r[k]; M = 0 Nm\n"
        ),
        DSLSemanticError,
        "phi_s is an angle (rad); this expression is Nm",
    ),
    (
        "adding an angle and a torque",
        rules(
            "",
            phases="  phase approach: phi = @@phi_r[k] + 0.1 Nm; M = 0 Nm\n"
            "  phase grasp: phi = phi_r[k]; M = 0 Nm\n",
        ),
        DSLSemanticError,
        "units do not match: '+' between rad (an angle) and Nm (a torque)",
    ),
    (
        "product of torques",
        rules(
            "",
            phases="  phase approach: phi = phi_r[k]; M = @@M_hold * M_hold\n"
            "  phase grasp: phi = phi_r[k]; M = 0 Nm\n",
        ),
        DSLSemanticError,
        "a product of Nm and Nm",
    ),
    (
        "index is an angle",
        rules(
            "",
            phases="  phase approach: phi = phi_r[@@phi_r[k]]; M = 0 Nm\n"
            "  phase grasp: phi = phi_r[k]; M = 0 Nm\n",
        ),
        DSLSemanticError,
        "an index counts samples; this is rad",
    ),
    (
        "trajectory without index",
        rules(
            "", phases="  phase approach: phi = @@phi_r; M = 0 Nm\n  phase grasp: phi = phi_r[k]; M = 0 Nm\n"
        ),
        DSLSemanticError,
        "'phi_r' is a trajectory; index it",
    ),
    ("unknown unit", rules("  param M_x = 0.02 @@Nmm\n"), DSLSemanticError, "unknown unit 'Nmm'"),
    (
        "sign constraint built in",
        rules("", head="  param @@M_hold = -0.02 Nm\n  marker k_RC = first k where C[k]\n"),
        DSLSemanticError,
        "sign constraint M_hold > 0 Nm (eq. 7) does not hold: M_hold = -0.02",
    ),
    (
        "sign constraint required",
        rules("  param @@M_release = 0.01 Nm\n  require M_release < 0 Nm\n"),
        DSLSemanticError,
        "sign constraint M_release < 0 Nm does not hold: M_release = 0.01",
    ),
    (
        "requirement is not a condition",
        rules("  require @@M_hold\n"),
        DSLSemanticError,
        "'require' needs a condition",
    ),
    (
        "marker cycle",
        rules("  @@marker k_A = first k where k > k_B\n  marker k_B = first k where k > k_A\n"),
        DSLSemanticError,
        "marker 'k_A' depends on itself: k_A -> k_B -> k_A",
    ),
    (
        "marker condition is a number",
        rules("  marker k_X = first k where @@M_r[k]\n"),
        DSLSemanticError,
        "needs a condition",
    ),
    (
        "signal read at a marker",
        rules("  marker k_X = first k where @@C[k_RC]\n"),
        DSLSemanticError,
        "'C' is known at the current sample only",
    ),
    (
        "condition compared with a number",
        rules("  marker k_X = first k where @@C[k] > 0\n"),
        DSLSemanticError,
        "'>' compares numbers",
    ),
    ("parameter reads time", rules("  param x = @@k\n"), DSLSemanticError, "'k' is not a constant"),
    (
        "signal not in the net",
        rules("  @@signal relase = true\n"),
        DSLSemanticError,
        "signal 'relase' is not declared in net 'g'",
    ),
    (
        "global signal reads one joint",
        rules("  signal release = @@C\n"),
        DSLSemanticError,
        "signal 'C' is per joint; signal 'release' is one value for all joints",
    ),
    (
        "defined of a parameter",
        rules(
            "",
            phases="  phase approach: phi = phi_r[k]; M = if @@defined(M_hold) "
            "then M_hold else 0 Nm\n  phase grasp: phi = phi_r[k]; M = 0 Nm\n",
        ),
        DSLSemanticError,
        "defined(...) takes one marker name",
    ),
    (
        "unknown function",
        rules(
            "",
            phases="  phase approach: phi = phi_r[@@clmp(k)]; M = 0 Nm\n"
            "  phase grasp: phi = phi_r[k]; M = 0 Nm\n",
        ),
        DSLSemanticError,
        "hint: did you mean 'clamp'?",
    ),
    (
        "clamp of an angle",
        rules(
            "",
            phases="  phase approach: phi = phi_r[clamp(@@phi_r[k])]; M = 0 Nm\n"
            "  phase grasp: phi = phi_r[k]; M = 0 Nm\n",
        ),
        DSLSemanticError,
        "clamp(x) keeps a sample index",
    ),
    (
        "phase misses M",
        rules("", phases="  phase approach: phi = phi_r[k]; M = 0 Nm\n  @@phase grasp: phi = phi_r[k]\n"),
        DSLSemanticError,
        "does not set 'M'",
    ),
    (
        "unknown output",
        rules(
            "",
            phases="  phase approach: phi = phi_r[k]; M = 0 Nm\n  phase grasp: phi = phi_r[k]; @@Ms = 0 Nm\n",
        ),
        DSLSemanticError,
        "not 'Ms'",
    ),
    (
        "rules for an unknown net",
        NET + "rules r for @@gg\n" + HEAD + OK_PHASES + "end\n",
        DSLSemanticError,
        "which this file does not declare",
    ),
    (
        "first without a variable",
        rules("  marker k_X = first @@where C[k]\n"),
        DSLSyntaxError,
        "unexpected 'where'; expected one of: a name",
    ),
    (
        "rules without end",
        NET + "rules r for g\n" + HEAD + OK_PHASES[:-1] + "@@\n",
        DSLSyntaxError,
        "unexpected end of file",
    ),
    (
        "unit in a net guard",
        "net a signal c: bool place p trans t: p -> when c and @@1 Nm > 0 end",
        DSLSemanticError,
        "units ('Nm') belong in rules blocks",
    ),
    (
        "function in a net guard",
        "net a signal c: bool place p trans t: p -> when @@clamp(1) > 0 end",
        DSLSemanticError,
        "'clamp(...)' belongs in rules blocks",
    ),
    (
        "computed index in a net",
        "net a over J = (x) place p[j in J] final p[x] > 0 and @@p[1 + 1] > 0 end",
        DSLSemanticError,
        "in a net an index is a joint or a bound variable",
    ),
]


def _position(source: str) -> tuple[str, int, int]:
    at = source.index("@@")
    before = source[:at]
    line = before.count("\n") + 1
    column = at - (before.rfind("\n") + 1) + 1
    return source.replace("@@", ""), line, column


@pytest.mark.parametrize(("label", "source", "cls", "fragment"), CASES, ids=[c[0] for c in CASES])
def test_bad_rules_are_reported_with_position(
    label: str, source: str, cls: type[PetrigraspError], fragment: str
) -> None:
    text, line, column = _position(source)
    with pytest.raises(cls) as info:
        loads_document(text, "bad.pn")
    err = info.value
    shown = err.format()
    assert fragment in shown, shown
    if "unknown" in label or "misspelt" in label:
        assert "hint: did you mean" in shown, shown
    assert err.span is not None
    assert (err.span.line, err.span.column) == (line, column), shown
    assert shown.startswith(f"bad.pn:{line}:{column}: ")
    lines = shown.splitlines()
    assert lines[1] == "  " + text.splitlines()[line - 1]
    assert lines[2].index("^") == column + 1


def test_the_valid_base_resolves() -> None:
    doc = loads_document(rules(""))
    [r] = doc.rules
    assert [p.family for p in r.phases] == ["approach", "grasp"]
    assert r.phase_numbers == {"approach": 1, "grasp": 2}
