"""The plan and the geometry facts of Table II: which finger touches first, with the reference unmodified."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from simulator import ObjectSpec, ParameterError, load_gripper, load_params, plan_grasp
from simulator.detection import DETECTION_LATENCY_SAMPLES

pytestmark = pytest.mark.usefixtures("kernel")  # both plant implementations (conftest)


def _tangent_angle(p, obj: ObjectSpec, finger: int) -> float:
    """One-link finger from base B closing toward the object: it touches when its axis is r + w from the
    centre, phi_c = alpha - asin((r + w) / d), alpha the base-to-centre angle from +y, d the distance."""
    bx, by = p.fingers[finger].base_xy_m
    h = abs(obj.x_m - bx)
    d = math.hypot(h, obj.y_m - by)
    return math.atan2(h, obj.y_m - by) - math.asin((obj.radius_m + p.fingers[finger].half_width_m) / d)


def test_plan_shape(plan, planned) -> None:
    p = load_params("two-finger")
    phi_c = _tangent_angle(p, planned, 0)
    assert plan.phi_contact_rad == pytest.approx([phi_c, phi_c], abs=1e-8)
    assert math.degrees(phi_c) == pytest.approx(16.57, abs=0.01)
    # over-closing beyond the largest late-finger travel of Table II (scenario 5 forefinger, scenario 4)
    late = (
        max(
            _tangent_angle(p, ObjectSpec.from_cm(1.275, -0.25, 4.75), 1),
            _tangent_angle(p, ObjectSpec.from_cm(1.125, 0.0, 4.75), 0),
        )
        - phi_c
    )
    assert math.degrees(late) == pytest.approx(4.66, abs=0.01)
    top = plan.phi_r_rad.max(axis=0)
    assert np.all(top - phi_c > late + math.radians(2))
    t_a = plan.t_a_s
    # k_PC (eq. 1): first sample after the planned contact instant, M_r == 0 before it
    for j in range(2):
        k_pc = plan.k_PC[j]
        assert plan.M_r_Nm[:k_pc, j].max() == 0.0
        assert plan.M_r_Nm[k_pc, j] > 0.0
        assert (k_pc - 1) * t_a <= plan.t_contact_s[j] < k_pc * t_a + 1e-12
        # the reference has just crossed the contact angle there
        assert plan.phi_r_rad[k_pc - 1, j] <= phi_c + 1e-12 <= plan.phi_r_rad[k_pc, j] + 1e-12
        # k_PDE (eq. 2): first decreasing sample, at the release; M_r <= 0 soon after
        k_pde = plan.k_PDE[j]
        assert np.all(np.diff(plan.phi_r_rad[:k_pde, j]) >= 0.0)
        assert plan.phi_r_rad[k_pde, j] < plan.phi_r_rad[k_pde - 1, j]
        k_rel = k_pde + round(plan.timing.release_ramp_s / t_a) + 1
        assert np.all(plan.M_r_Nm[k_rel:, j] < 0.0)
        assert plan.M_r_Nm[k_pde - 2, j] == pytest.approx(plan.timing.grasp_torque_Nm)
        assert plan.phi_r_rad[-1, j] == 0.0


def test_plan_timing_is_parameterised(planned) -> None:
    a = plan_grasp("two-finger", planned, 0.01, 5.0, hold_s=2.0, close_speed_rad_per_s=math.radians(20))
    assert a.k_max == 501
    assert a.t_contact_s[0] == pytest.approx(0.2 + a.phi_contact_rad[0] / math.radians(20))
    assert a.t_release_s == pytest.approx(a.t_contact_s[0] + 0.5 + 2.0)


def test_plan_contact_preload(planned) -> None:
    """M_r steps to contact_preload_Nm at k_PC and ramps from there (hand values: phi_c = 16.57 deg, so
    t_c = 0.2 + 16.57 / 40 = 0.61425 s, k_PC = 62 at t = 0.62 s, 0.00575 s into the 0.5 s ramp)."""
    base = plan_grasp("two-finger", planned, 0.01)
    pre = plan_grasp("two-finger", planned, 0.01, contact_preload_Nm=0.01)
    assert base.timing.contact_preload_Nm == 0.0  # the bundled file: the ramp starts from zero
    assert list(pre.k_PC) == list(base.k_PC) == [62, 62]  # eq. 1 is unchanged by the preload
    assert base.M_r_Nm[62, 0] == pytest.approx(0.05 * 0.00575 / 0.5, abs=2e-5)  # 0.000575 Nm
    assert pre.M_r_Nm[61, 0] == 0.0
    assert pre.M_r_Nm[62, 0] == pytest.approx(0.01 + 0.04 * 0.00575 / 0.5, abs=2e-5)  # 0.01046 Nm
    assert pre.M_r_Nm[87, 0] == pytest.approx(0.01 + 0.04 * 0.25575 / 0.5, abs=2e-5)  # 0.03046 Nm
    assert pre.M_r_Nm[112, 0] == pytest.approx(0.05)  # t = 1.12 s > t_c + 0.5 s: plateau
    np.testing.assert_array_equal(pre.phi_r_rad, base.phi_r_rad)
    with pytest.raises(ParameterError, match="contact_preload_Nm"):
        load_params({**_raw_two_finger(), "plan": {"contact_preload_Nm": 0.06}})


def _raw_two_finger() -> dict:
    from simulator.params import read_file

    return dict(read_file(Path(plan_grasp.__code__.co_filename).parent / "data" / "two_finger.yaml"))


def _first_contacts(plan, obj: ObjectSpec, k_end: int = 140):
    g = load_gripper("two-finger", obj=obj)
    tr = g.run(plan.phi_r_rad[:k_end], plan.M_r_Nm[:k_end])
    return tr.first_contact(detected=True), tr.first_contact(detected=False)


@pytest.fixture(scope="module")
def contacts(plan, table_ii, kernel):  # per plant implementation
    return {k: _first_contacts(plan, ObjectSpec.from_cm(*v)) for k, v in table_ii.items()}


def test_detection_follows_true_contact_in_every_scenario(contacts) -> None:
    for det, true in contacts.values():
        for j in det:
            if true[j] is None:
                assert det[j] is None
            else:
                assert true[j] <= det[j] <= true[j] + DETECTION_LATENCY_SAMPLES


def test_table_ii_first_contacts(contacts, plan) -> None:
    (d1, _), (d2, _), (d3, _), (d4, _), (d5, _), (d6, _) = (contacts[k] for k in range(1, 7))
    k_pc = int(plan.k_PC[0])
    # 1: as planned, both touch in the same sample, close to the planned contact instant
    assert d1["thumb"] == d1["forefinger"]
    assert 0 <= d1["thumb"] - k_pc <= 10
    # 2: outside the workspace, no contact
    assert d2 == {"thumb": None, "forefinger": None}
    # 3: bigger, both early and in the same sample; 4: smaller, both late and in the same sample
    assert d3["thumb"] == d3["forefinger"] < d1["thumb"]
    assert d4["thumb"] == d4["forefinger"] > d1["thumb"]
    # 5: shifted toward the thumb and smaller: thumb first
    # 6: shifted toward the forefinger and bigger: forefinger first
    assert d5["thumb"] < d5["forefinger"]
    assert d6["forefinger"] < d6["thumb"]
