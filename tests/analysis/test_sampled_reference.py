"""The rule-consistency checks on the sampled state space: the shipped nets pass, the flawed ones fail
with a witness that replays."""

from __future__ import annotations

from pathlib import Path

import pytest

from petrigrasp.dsl import load_grasp, loads_document
from petrigrasp.errors import BudgetExceeded
from petrigrasp.model import step
from tests.analysis.sampled_reference import check_rules, explore_sampled

ROOT = Path(__file__).resolve().parents[2]
GOOD = [
    "nets/grasp.pn",
    "nets/uncoordinated.pn",
    "nets/variants/no_release_wait.pn",
    "nets/variants/majority_timeout.pn",
    "nets/variants/leader_follower.pn",
]


@pytest.mark.parametrize("path", GOOD)
@pytest.mark.parametrize("joints", [2, 3])
def test_shipped_nets_pass(path: str, joints: int) -> None:
    net, rules = load_grasp(ROOT / path, joints=joints)
    assert rules is not None
    report = check_rules(net, rules)
    assert report.ok, report.format()


def test_state_counts_of_the_paper_net() -> None:
    # 2 joints: 35 sampled states; 4 joints: 239 (regression values of this encoding)
    assert check_rules(*load_grasp(ROOT / "nets/grasp.pn", joints=2)).states == 35  # type: ignore[arg-type]
    assert check_rules(*load_grasp(ROOT / "nets/grasp.pn", joints=4)).states == 239  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("path", "kind", "fragment"),
    [
        ("tests/data/flawed_grasp.pn", "phases", "is in 2 phases (approach, wait_contact)"),
        ("tests/data/flawed_deadlock.pn", "final", "no environment behaviour reaches the final predicate"),
        ("tests/data/flawed_markers.pn", "marker", "phase 'grasp' reads marker 'k_SP3'"),
    ],
)
def test_flawed_nets_are_rejected_with_a_witness(path: str, kind: str, fragment: str) -> None:
    net, rules = load_grasp(ROOT / path)
    assert rules is not None
    report = check_rules(net, rules)
    assert not report.ok
    [v] = [v for v in report.violations if v.kind == kind]
    assert fragment in v.message
    assert len(v.witness) >= 2
    assert "VIOLATED" in report.format()


def test_witness_of_the_marker_flaw_is_the_leader_grasping_alone() -> None:
    net, rules = load_grasp(ROOT / "tests/data/flawed_markers.pn")
    [v] = check_rules(net, rules).violations  # type: ignore[arg-type]
    assert v.witness[-1] == "signals {C[thumb]} -> {approach[forefinger], grasp[thumb]}"
    # replay it on the net: the thumb touches alone and enters phase 3 while k_SP3 (all in 3) is undefined
    m = step(net, net.initial_marking, {s.name: False for s in net.signals}).marking
    m = step(net, m, {"C[thumb]": True, "C[forefinger]": False, "release": False, "timeout": False}).marking
    assert net.marking_dict(m) == {"grasp[thumb]": 1, "approach[forefinger]": 1}


def test_guarded_marker_is_not_required() -> None:
    # majority_timeout guards k_RC with defined(k_RC); without the guard the check finds the path
    path = ROOT / "nets/variants/majority_timeout.pn"
    guarded = "phase grasp:        phi = if defined(k_RC) then phi_r[k_RC] else phi_r[k];"
    text = path.read_text().replace(guarded, "phase grasp:        phi = phi_r[k_RC];")
    doc = loads_document(text, joints=3)
    report = check_rules(doc.nets[0], doc.rules[0])
    assert [v.message for v in report.violations] == [
        "phase 'grasp' reads marker 'k_RC' of joint 'j1', which is not defined on this path to a marking "
        "with 'grasp[j1]'"
    ]


def test_budget() -> None:
    net, _ = load_grasp(ROOT / "nets/grasp.pn", joints=4)
    with pytest.raises(BudgetExceeded):
        explore_sampled(net, max_states=50)


def test_livelock_is_a_violation() -> None:
    doc = loads_document("""
      net loop over J = (a)
        signal C[j in J]: bool
        place p[j in J] = 1, q[j in J]
        trans go[j in J]: p[j]?1 -> q[j] when C[j]
      end
      rules r for loop
        phase p: phi = phi_r[k]; M = 0 Nm
        phase q: phi = phi_r[k]; M = 0 Nm
      end""")
    report = check_rules(doc.nets[0], doc.rules[0])
    [v] = report.violations
    assert v.kind == "livelock"
    assert "within one sample" in v.message
    assert v.witness[-1] == "signals {C[a]} -> no stable marking"
