"""The coordination-net checks of ``petrigrasp check`` (issue 4), against the nets' documented flaws and
against the independent explorer of ``sampled_reference.py`` (no symmetry, its own marker bookkeeping)."""

from __future__ import annotations

from pathlib import Path

import pytest

from petrigrasp.analysis.result import CheckResult
from petrigrasp.dsl import load_grasp
from petrigrasp.grasp.checks import check_coordination
from petrigrasp.model import Marking, step
from tests.analysis.sampled_reference import check_rules
from tests.paths import ROOT

NETS = sorted(
    [
        ROOT / "nets" / "grasp.pn",
        ROOT / "nets" / "uncoordinated.pn",
        *(ROOT / "nets" / "variants").glob("*.pn"),
    ]
)


def run_check(net, rules) -> CheckResult:
    return check_coordination(net, rules)


def facts(result: CheckResult) -> dict:
    """The coordination findings by key: the verdict, or the witness where there is one."""
    [ext] = [e for e in result.extensions if e.name == "coordination"]
    return {f.key: (f.witness if f.witness is not None else f.holds) for f in ext.findings}


FLAWED = {"flawed_grasp.pn": "phases", "flawed_deadlock.pn": "final", "flawed_markers.pn": "markers"}


@pytest.mark.parametrize("path", NETS, ids=lambda p: p.name)
@pytest.mark.parametrize("joints", [2, 4])
def test_shipped_coordination_nets_pass(path: Path, joints: int) -> None:
    net, rules = load_grasp(path, joints=joints)
    result = run_check(net, rules)
    assert result.violations == (), [v.message for v in result.violations]
    found = facts(result)
    assert found["one_phase_per_joint"]
    assert found["final_always_reachable"]
    assert found["markers_defined"]
    assert found["only_final_terminal"]
    assert found["phase3_not_reached"] is not None  # the paper's feedback is a reachable outcome


def test_fifteen_joints_complete_within_the_default_budget() -> None:
    net, rules = load_grasp(ROOT / "nets" / "grasp.pn", joints=15)
    result = run_check(net, rules)
    assert result.exit_code == 0
    assert result.sampled is not None
    assert result.sampled.symmetric is True
    # up to joint permutation; the only terminal markings are all joints disengaged, with or without the
    # failure feedback
    terminal = [w.marking for w in result.sampled.terminal_markings]
    assert len(terminal) == 2
    for m in terminal:
        assert all(m.get(f"disengage[j{i}]") == 1 for i in range(1, 16))


@pytest.mark.parametrize(("name", "kind"), sorted(FLAWED.items()))
def test_flawed_nets_are_rejected_with_a_witness(name: str, kind: str) -> None:
    net, rules = load_grasp(ROOT / "tests" / "data" / name)
    result = run_check(net, rules)
    assert result.exit_code == 1
    hit = [v for v in result.violations if v.requirement == kind]
    assert hit, [v.requirement for v in result.violations]
    assert hit[0].witness is not None, "the samples from the initial marking"
    assert hit[0].witness.sequence, "the samples from the initial marking"


def test_flawed_phase_witness_shows_a_joint_in_two_phases() -> None:
    net, rules = load_grasp(ROOT / "tests" / "data" / "flawed_grasp.pn")
    assert rules is not None
    v = next(v for v in run_check(net, rules).violations if v.requirement == "phases")
    families = [p.family for p in rules.phases]
    assert v.witness is not None
    counts = {j: sum(v.witness.marking.get(f"{f}[{j}]", 0) for f in families) for j in net.joints}
    assert any(c != 1 for c in counts.values())


@pytest.mark.parametrize(
    "path", [*NETS, *(ROOT / "tests" / "data" / n for n in sorted(FLAWED))], ids=lambda p: p.name
)
def test_verdicts_agree_with_the_independent_explorer(path: Path) -> None:
    # sampled_reference.py explores the sampled semantics without symmetry and tracks markers by its own
    # backward search; the kinds of violation must be the same
    net, rules = load_grasp(path, joints=3)
    assert rules is not None
    ours = {v.requirement for v in run_check(net, rules).violations} & {"phases", "markers", "final"}
    kinds = {"marker": "markers"}  # its name for the same finding
    theirs = {kinds.get(v.kind, v.kind) for v in check_rules(net, rules).violations} & {
        "phases",
        "markers",
        "final",
    }
    assert ours == theirs


def test_symmetric_and_exact_explorations_agree_on_four_joints() -> None:
    from petrigrasp.analysis.sampled import explore_sampled
    from petrigrasp.grasp.checks import monitors

    net, rules = load_grasp(ROOT / "nets" / "grasp.pn", joints=4)
    assert rules is not None
    mons = monitors(net, rules)
    exact = explore_sampled(net, symmetry=False, monitors=mons)
    sym = explore_sampled(net, symmetry=True, monitors=mons)

    # every exact state's orbit is a symmetric state: sort the joints' local vectors to compare
    def orbit(m: tuple[int, ...], mem: tuple) -> tuple:
        local = sorted(
            tuple(m[net.place_index[f"{f}[{j}]"]] for f in (p.family for p in rules.phases))
            + tuple(v for x, v in zip(exact.remembered, mem, strict=True) if x.endswith(f"[{j}]"))
            for j in net.joints
        )
        glob = (
            tuple(c for p, c in zip(net.places, m, strict=True) if "[" not in p.name),
            tuple(v for x, v in zip(exact.remembered, mem, strict=True) if "[" not in x),
        )
        return glob, tuple(local)

    assert len({orbit(m, mem) for m, mem in zip(exact.markings, exact.memory, strict=True)}) == sym.n_states


def test_a_witness_of_the_feedback_replays_with_the_firing_rule() -> None:
    net, rules = load_grasp(ROOT / "nets" / "grasp.pn")
    result = run_check(net, rules)
    fb = facts(result)["phase3_not_reached"]
    # replay the reported samples: the signal sets named in each sample, every other signal false
    m = step(net, net.initial_marking, {s.name: s.initial for s in net.signals}).marking
    for sample in fb.sequence:
        on = sample.split("{", 1)[1].split("}", 1)[0]
        names = {x.strip() for x in on.split(",") if x.strip()}
        m = step(net, m, {s.name: s.name in names for s in net.signals}).marking
    assert m == net.marking(fb.marking)
    assert isinstance(m, Marking)
    assert fb.marking.get("failed") == 1


def test_marker_requirements_of_table_I_by_hand() -> None:
    """Table I, read row by row (the check and the reference explorer both rely on this):

    phase 1: phi_r[k], M = 0                            -> no marker
    phase 2: phi_r[k_RC], M_hold                         -> k_RC
    phase 3: phi_r[k_RC], M_r[k_PC + k - k_SP3]          -> k_RC, k_PC, k_SP3
    phase 4: phi_r[k_RC], M_release                      -> k_RC
    phase 5: phi_r[k_EQ + k - k_SP5], M_release          -> k_EQ, k_SP5, and through eq. (10) k_EQ's own
             inputs k_PDE and k_RC
    The event markers (defined at run time) are k_RC (eq. 5, per joint: C(i,j) != 0), k_SP3 (eq. 8, all
    joints in phase 3) and k_SP5 (eq. 11, all in phase 5); k_PC, k_PDE, k_EQ come from the plan.
    """
    from petrigrasp.model.rules import marker_events, marker_requirements

    _, rules = load_grasp(ROOT / "nets" / "grasp.pn")
    assert rules is not None
    assert marker_requirements(rules) == {
        "approach": frozenset(),
        "wait_contact": {"k_RC"},
        "grasp": {"k_RC", "k_PC", "k_SP3"},
        "wait_release": {"k_RC"},
        "disengage": {"k_EQ", "k_SP5", "k_PDE", "k_RC"},
    }
    events = marker_events(rules, ("thumb", "forefinger"))
    assert set(events) == {"k_RC", "k_SP3", "k_SP5"}
    assert {j: str(c) for j, c in events["k_RC"].conditions.items()} == {
        "thumb": "C[thumb]",
        "forefinger": "C[forefinger]",
    }
    assert str(events["k_SP3"].conditions[None]) == "all(grasp)"
    assert str(events["k_SP5"].conditions[None]) == "all(disengage)"
