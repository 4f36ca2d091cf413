"""The coordinator against Table I, with the expected values computed by hand in the comments.

The plan is the ramp of conftest.py (k_PC = 8, k_PDE = 21, M_hold = 0.5, M_release = -0.25).
Joint order: (thumb, forefinger).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from petrigrasp.dsl import load_grasp
from petrigrasp.errors import InputError
from petrigrasp.grasp import PHASE3_NOT_REACHED, CoordinationRefused, Coordinator
from petrigrasp.grasp.checks import check_coordination
from petrigrasp.model.rules import RuleEvaluationError
from tests.grasp.ramp_plan import K_MAX, PARAMS, make, plan, ramp_M, ramp_phi, run
from tests.paths import DATA


def _replay(contact: list[tuple[bool, ...]]) -> Callable[[int], tuple[bool, ...]]:
    """contact(k) for k = 1.., from a list of samples."""
    return lambda k: contact[k - 1]


def test_early_contact_of_one_finger_waits_then_grasps_and_releases(grasp) -> None:
    # thumb touches at k = 6 (before k_PC = 8), forefinger at k = 9; forefinger loses contact at 24,
    # thumb at 26.
    c = make(*grasp)
    refs = run(c, lambda k: (6 <= k < 26, 9 <= k < 24))
    t = c.finish()
    ph = t.phases
    # phase 1 for k = 1..5: phi_s = phi_r[k] = k - 1 (eq. 3), M_s = 0 (eq. 4)
    for k in range(1, 6):
        assert tuple(ph[k - 1]) == (1, 1)
        assert refs[k - 1].phi_s.tolist() == [k - 1, k - 1]
        assert refs[k - 1].M_s.tolist() == [0, 0]
    # k = 6..8: thumb waits in phase 2: k_RC(thumb) = 6 (eq. 5), phi_s = phi_r[6] = 5 (eq. 6),
    # M_s = M_hold = 0.5 (eq. 7); the forefinger still approaches: phi_s = k - 1, M_s = 0
    assert t.marker("k_RC", "thumb") == 6
    for k in (6, 7, 8):
        assert tuple(ph[k - 1]) == (2, 1)
        assert refs[k - 1].phi_s.tolist() == [5, k - 1]
        assert refs[k - 1].M_s.tolist() == [0.5, 0]
    # k = 9: all in contact -> phase 3 for both, k_SP3 = 9 (eq. 8), k_RC(forefinger) = 9.
    # M_s = M_r[k_PC + k - k_SP3] = M_r[8 + k - 9] = M_r[k - 1]: 1, 2, 3, 4, 5 for k = 9..13, then 5 up to
    # k = 21 (M_r[20]), M_r[21] = 3 at k = 22, M_r[22] = 1 at k = 23.
    # phi_s = phi_r[k_RC]: thumb phi_r[6] = 5, forefinger phi_r[9] = 8.
    assert t.markers["k_SP3"] == 9
    assert t.marker("k_RC", "forefinger") == 9
    assert t.records[8].fired == ("close[forefinger]", "join[thumb]")
    for k in range(9, 24):
        assert tuple(ph[k - 1]) == (3, 3)
        assert refs[k - 1].phi_s.tolist() == [5, 8]
        assert refs[k - 1].M_s.tolist() == [ramp_M(k - 1)] * 2
    assert [refs[k - 1].M_s[0] for k in (9, 13, 21, 22, 23)] == [1, 5, 5, 3, 1]
    # release = k_PC + k - k_SP3 >= k_PDE  <=>  8 + k - 9 >= 21  <=>  k >= 22
    release = t.signal("release")
    assert not release[20]
    assert release[21]
    # k = 24: forefinger lost contact ahead of the thumb -> phase 4: phi_s = phi_r[k_RC] = 8,
    # M_s = M_release (eq. 9); the thumb stays in 3: M_s = M_r[23] = -1, then M_r[24] = -3 at k = 25
    for k in (24, 25):
        assert tuple(ph[k - 1]) == (3, 4)
        assert refs[k - 1].phi_s.tolist() == [5, 8]
        assert refs[k - 1].M_s.tolist() == [ramp_M(k - 1), -0.25]
    # k = 26: all lost -> phase 5 for both, k_SP5 = 26 (eq. 11).
    # k_EQ (eq. 10): first k >= k_PDE = 21 with phi_r[k] <= phi_r[k_RC]:
    #   thumb: 30 - k <= 5 -> k_EQ = 25; forefinger: 30 - k <= 8 -> k_EQ = 22.
    # phi_s = phi_r[k_EQ + k - k_SP5]: thumb phi_r[k - 1] = 31 - k... i.e. 5, 4, 3, 2, 1 for k = 26..30;
    # forefinger phi_r[k - 4] = 8, 7, 6, 5, 4. M_s = M_release (eq. 12).
    assert t.markers["k_SP5"] == 26
    assert t.marker("k_EQ", "thumb") == 25
    assert t.marker("k_EQ", "forefinger") == 22
    for k in range(26, 31):
        assert tuple(ph[k - 1]) == (5, 5)
        assert refs[k - 1].phi_s.tolist() == [ramp_phi(k - 1), ramp_phi(k - 4)]
        assert refs[k - 1].M_s.tolist() == [-0.25, -0.25]
    assert refs[25].phi_s.tolist() == [5, 8]
    assert refs[29].phi_s.tolist() == [1, 4]
    assert t.phases_reached() == (1, 2, 3, 4, 5)
    assert not t.failed
    assert t.markers["k_PC"] == (8, 8)
    assert t.markers["k_PDE"] == (21, 21)


def test_simultaneous_contact_goes_from_1_to_3_directly_and_clamps_at_k_max(grasp) -> None:
    # both touch at k = 5 (early: k_PC = 8) and keep contact to the end.
    c = make(*grasp)
    refs = run(c, lambda k: (k >= 5, k >= 5))
    t = c.finish()
    # k = 5: close[j] for both, no phase 2; k_RC = k_SP3 = 5; phi_s = phi_r[5] = 4
    assert tuple(t.phases[3]) == (1, 1)
    assert tuple(t.phases[4]) == (3, 3)
    assert 2 not in t.phases_reached()
    assert t.records[4].fired == ("close[thumb]", "close[forefinger]")
    # M_s = M_r[k_PC + k - k_SP3] = M_r[k + 3] while k + 3 <= 30; here k_PC > k_RC, so Table I's
    # second disjunct decides: for k + 3 > k_max = 30 (k >= 28) the else branch M_r[k_max] = M_r[30] = -15.
    for k in range(5, 28):
        assert refs[k - 1].M_s.tolist() == [ramp_M(k + 3)] * 2
    for k in (28, 29, 30):
        assert refs[k - 1].M_s.tolist() == [ramp_M(K_MAX)] * 2 == [-15, -15]
    assert all(r.phi_s.tolist() == [4, 4] for r in refs[4:])
    # release from 8 + k - 5 >= 21, k >= 18; contact is never lost, so phase 3 to the end
    assert t.phases_reached() == (1, 3)


def test_release_clamps_phase_5_at_k_max(grasp) -> None:
    # both touch at k = 5 and lose contact at k = 19 (release started at k = 18).
    c = make(*grasp)
    refs = run(c, lambda k: (5 <= k < 19, 5 <= k < 19))
    t = c.finish()
    assert tuple(t.phases[17]) == (3, 3)
    assert tuple(t.phases[18]) == (5, 5)  # 3 -> 5 directly, no 4
    assert t.markers["k_SP5"] == 19
    # k_EQ: first k >= 21 with 30 - k <= phi_r[5] = 4 -> 26. phi_s = phi_r[clamp(26 + k - 19)] =
    # phi_r[k + 7]: 4, 3, 2, 1, 0 for k = 19..23, then k + 7 > 30: the else branch phi_r[k_max] = 0.
    assert t.marker("k_EQ", "thumb") == 26
    assert [refs[k - 1].phi_s[0] for k in range(19, 24)] == [4, 3, 2, 1, 0]
    assert all(refs[k - 1].phi_s.tolist() == [0, 0] for k in range(24, 31))
    assert all(refs[k - 1].M_s.tolist() == [-0.25, -0.25] for k in range(19, 31))


def test_no_contact_stays_in_phase_1_and_reports_failure(grasp) -> None:
    # timeout = not defined(k_SP3) and all(k >= k_PC + samples(t_wait)) = k >= 8 + 10 = 18
    c = make(*grasp)
    refs = run(c, lambda k: (False, False))
    t = c.finish()
    assert t.phases_reached() == (1,)
    assert all(r.phi_s.tolist() == [ramp_phi(r.k)] * 2 and r.M_s.tolist() == [0, 0] for r in refs)
    assert t.failed
    [event] = t.events
    assert event.kind == PHASE3_NOT_REACHED
    assert event.k == 18
    assert t.records[17].fired == ("give_up",)
    assert not t.signal("timeout")[16]


def test_object_dropped_in_phase_3_is_reported(grasp) -> None:
    # both touch at 9 (on time); the thumb loses contact at 12, before the release (k >= 22)
    c = make(*grasp)
    run(c, lambda k: (9 <= k < 12, k >= 9))
    t = c.finish()
    assert [e.k for e in t.events] == [12]
    assert "dropped[thumb]" in t.records[11].fired
    assert tuple(t.phases[11]) == (3, 3)  # the joints stay; the superior level decides


def test_lost_contact_while_waiting_keeps_waiting(grasp) -> None:
    # thumb touches at 6, loses it at 8 (object pushed away), touches again at 10 with the forefinger
    c = make(*grasp)
    refs = run(c, lambda k: (6 <= k < 8 or k >= 10, k >= 10))
    t = c.finish()
    assert [tuple(t.phases[k - 1]) for k in (6, 8, 9, 10)] == [(2, 1), (2, 1), (2, 1), (3, 3)]
    assert refs[8].phi_s[0] == 5  # still phi_r[k_RC] with the first contact, k_RC = 6
    assert t.marker("k_RC", "thumb") == 6


def test_non_participating_joints_keep_their_reference(grasp) -> None:
    net, rules = grasp
    joints = ("thumb", "middle", "forefinger")
    phi, M = plan(3)
    phi[:, 1] += 100.0
    c = Coordinator(net, rules, phi, M, joints, 0.1, PARAMS)
    for k in range(1, K_MAX + 1):
        r = c.step(np.array([k >= 6, True, k >= 9]))  # all plan joints: the participating ones are taken
        assert r.phi_s[1] == ramp_phi(k) + 100
        assert r.M_s[1] == ramp_M(k)
    assert c.finish().marker("k_RC", "forefinger") == 9


def test_parameters_can_be_overridden_but_keep_their_signs(grasp) -> None:
    c = make(*grasp, params={"M_hold": 1.5})
    assert c.step((True, False)).M_s.tolist() == [1.5, 0]
    with pytest.raises(InputError, match="M_hold > 0 Nm"):
        make(*grasp, params={"M_hold": -1.0})
    with pytest.raises(InputError, match="unknown parameter"):
        make(*grasp, params={"M_holt": 1.0})


def test_a_net_that_failed_its_checks_is_refused_unless_forced(grasp) -> None:
    failed = check_coordination(*load_grasp(DATA / "flawed_grasp.pn"))
    assert failed.exit_code == 1
    with pytest.raises(CoordinationRefused, match="failed its checks") as info:
        make(*grasp, check=failed)
    assert info.value.exit_code == 1
    assert info.value.check is failed
    assert "(--force runs it anyway)" in info.value.message  # the flag by its name
    make(*grasp, check=failed, force=True)
    make(*grasp, check=check_coordination(*grasp))  # a net that passes runs


def test_bad_plans_and_inputs_are_input_errors(grasp) -> None:
    net, rules = grasp
    phi, M = plan(2)
    with pytest.raises(InputError, match="plan arrays"):
        Coordinator(net, rules, phi[:, :1], M, net.joints, 0.1)
    with pytest.raises(InputError, match="defines no k_PC for joint 'thumb'"):
        Coordinator(net, rules, phi, np.zeros_like(M), net.joints, 0.1)
    with pytest.raises(InputError, match="not joints of the plan"):
        Coordinator(net, rules, phi, M, ("a", "b"), 0.1)
    c = Coordinator(net, rules, phi, M, net.joints, 0.1)
    with pytest.raises(InputError, match="expected 2 values"):
        c.step((True, False, True))
    for _ in range(K_MAX):
        c.step((False, False))
    with pytest.raises(InputError, match="beyond the plan"):
        c.step((False, False))


def test_a_rule_reading_an_undefined_marker_names_it(grasp) -> None:
    from petrigrasp.dsl import loads_grasp

    text = (grasp[1].source or "").replace(
        "phase approach:     phi = phi_r[k];", "phase approach:     phi = phi_r[k_RC];"
    )
    net, rules = loads_grasp(text, "grasp.pn")
    assert rules is not None
    c = make(net, rules)
    with pytest.raises(RuleEvaluationError, match="reads marker 'k_RC'") as info:
        c.step((False, False))
    assert info.value.span is not None
    assert "grasp.pn" in info.value.format()


def test_remembered_net_steps_fire_as_the_net_does(grasp) -> None:
    # The coordinator remembers each net step by (marking, signal values); contact patterns that revisit
    # the same states must fire exactly what a coordinator stepping the net afresh every sample fires.
    rng = np.random.default_rng(7)
    for _ in range(20):
        pattern = rng.random((K_MAX, 2)) < rng.uniform(0.2, 0.9)
        remembered, afresh = make(*grasp), make(*grasp)
        afresh._step_memo = None  # the reference: step_ready on every sample
        contact = [tuple(row) for row in pattern.tolist()]
        run(remembered, _replay(contact))
        run(afresh, _replay(contact))
        assert remembered._step_memo, "the paper's net reads only signals and marking: steps are remembered"
        a, b = remembered.finish(), afresh.finish()
        assert [(r.fired, r.marking, r.phi_s, r.M_s) for r in a.records] == [
            (r.fired, r.marking, r.phi_s, r.M_s) for r in b.records
        ]
        assert a.events == b.events
