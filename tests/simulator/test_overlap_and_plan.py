"""What an object overlaps at the start (hand-computed capsule geometry), the contact force a sample
reports, the balanced grasp torques of the plan (checked against forces computed here with plain
trigonometry), and the per-finger contact of the five-finger hand's detection."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from simulator import ObjectSpec, load_gripper, load_params, plan_grasp, start_overlaps


# two-finger hand open: each finger a capsule of half width 0.5 cm around the segment from (-/+3.5, 0) to
# (-/+3.5, 6.5) cm, so its inner surface is the line |x| = 3.0 cm for 0 <= y <= 6.5; the palm is y < 0
@pytest.mark.parametrize(
    ("obj_cm", "expected"),
    [
        ((3.2, 0.0, 4.75), {"thumb": 0.2, "forefinger": 0.2}),  # wider than the 6 cm gap by 2 x 2 mm
        ((1.0, 2.5, 3.0), {"forefinger": 0.5}),  # right edge at 3.5 cm
        ((1.5, 0.0, 1.0), {"palm": 0.5}),  # lowest point at y = -0.5 cm
        ((1.5, -2.0, 7.5), {"thumb": 1.5 + 0.5 - math.hypot(1.5, 1.0)}),  # over the thumb's tip (-3.5, 6.5)
        ((1.5, 0.0, 4.75), {}),  # the planned object starts clear
        ((2.4, 0.6, 4.75), {}),  # the sweep's largest, furthest object: touching, not overlapping
    ],
)
def test_start_overlaps_of_the_open_two_finger_hand(
    obj_cm: tuple[float, float, float], expected: dict[str, float]
) -> None:
    found = start_overlaps(load_params("two-finger"), ObjectSpec.from_cm(*obj_cm))
    assert {o.solid: round(o.depth_m * 100, 9) for o in found} == pytest.approx(expected)


def test_start_overlaps_name_the_deepest_link_of_a_multi_link_finger() -> None:
    p = load_params("five-finger")
    # 1 cm left of the fingers' inner surface (x = 3.0 cm) at the height of the longer fingers' tips
    found = start_overlaps(p, ObjectSpec.from_cm(1.0, 2.5, 7.2))
    assert {o.solid for o in found} == {"forefinger", "middle", "ring"}  # the little finger ends at 5.9 cm
    for o in found:
        assert o.part == f"{o.solid}_3"
        assert o.depth_m == pytest.approx(0.005)


def test_a_sample_reports_the_normal_force_of_each_link(params_dict: dict) -> None:
    # the object pinched between the open fingers, 0.5 mm into each: F_n = k_F * 0.5 mm
    params_dict["support"]["enabled"] = False
    p = load_params(params_dict)
    gap = 2 * (p.fingers[1].base_xy_m[0] - p.fingers[1].half_width_m)
    s = load_gripper(p, obj=ObjectSpec(gap / 2 + 0.0005, 0.0, 0.035, k_F_N_per_m=500.0)).reset()
    assert s.contact_force_N == pytest.approx([0.25, 0.25])
    free = load_gripper("two-finger", obj=ObjectSpec.from_cm(1.5, 0.0, 4.75)).reset()
    assert np.all(free.contact_force_N == 0.0)


def test_two_opposed_fingers_get_the_grasp_torque() -> None:
    plan = plan_grasp("two-finger", ObjectSpec.from_cm(1.5, 0.0, 4.75), contact_preload_Nm=0.01)
    assert plan.grasp_torque_Nm.tolist() == [0.05, 0.05]
    k_pc = plan.k_PC[0]
    assert plan.M_r_Nm[k_pc - 1].tolist() == [0.0, 0.0]  # eq. 1: the first sample with M_r > 0 ...
    assert plan.M_r_Nm[k_pc] == pytest.approx([0.01, 0.01], abs=1e-3)  # ... starts at the preload


def _fingertip_forces(p, plan, obj: ObjectSpec) -> dict[str, tuple[float, float]]:
    """Per finger, the normal force f n its plateau torques exert at its planned contact, by plain
    trigonometry: links as segments from joint to joint, the contact the point of the touching link
    closest to the centre, f from the base joint's torque over the moment arm of n about the base."""
    out = {}
    c = np.array([obj.x_m, obj.y_m])
    for f in p.fingers:
        idx = list(f.joint_indices)
        lam = plan.phi_contact_rad[idx[0]]
        pts = [np.array(f.base_xy_m)]
        for i, j in enumerate(idx):
            theta = lam * (i + 1)  # absolute angle of link i: the synergy bends every joint by lam
            L = p.joint.link_length_m[j]
            pts.append(pts[-1] + L * np.array([f.closing_direction * math.sin(theta), math.cos(theta)]))
        best = None
        for a, b in itertools.pairwise(pts):
            t = np.clip(np.dot(c - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
            q = a + t * (b - a)
            if best is None or np.linalg.norm(c - q) < np.linalg.norm(c - best):
                best = q
        n = (c - best) / np.linalg.norm(c - best)
        z = best - pts[0]
        arm = f.closing_direction * float(z[1] * n[0] - z[0] * n[1])  # torque of a unit force about the base
        out[f.name] = tuple(plan.grasp_torque_Nm[idx[0]] / arm * n)
    return out


def test_five_finger_plan_balances_the_thumb_against_four_fingers() -> None:
    p = load_params("five-finger")
    obj = ObjectSpec.from_cm(1.5, 0.0, 4.75)
    plan = plan_grasp(p, obj, grasp_torque_Nm=0.03)
    assert plan.participating.all()
    assert plan.grasp_torque_Nm.max() == pytest.approx(0.03)
    assert plan.grasp_torque_Nm[0] == pytest.approx(0.03)  # the thumb's base joint carries the most
    forces = _fingertip_forces(p, plan, obj)
    fx = {name: f[0] for name, f in forces.items()}
    assert fx["thumb"] > 0
    assert all(fx[n] < 0 for n in fx if n != "thumb")
    assert sum(fx.values()) == pytest.approx(0.0, abs=1e-3 * fx["thumb"])  # the sides balance along x
    for n in ("forefinger", "middle", "ring", "little"):
        assert fx[n] == pytest.approx(-fx["thumb"] / 4, rel=1e-3)  # shared equally on the fingers' side


def test_five_finger_joints_report_their_finger_contact() -> None:
    p = load_params("five-finger")
    obj = ObjectSpec.from_cm(1.5, 0.0, 4.75)
    plan = plan_grasp(p, obj)
    g = load_gripper(p, obj=obj)
    g.reset()
    seen = []
    for k in range(95):
        s = g.step(plan.phi_r_rad[k], plan.M_r_Nm[k])
        seen.append(s.contact.copy())
    c = np.array(seen)
    for f in p.fingers:
        idx = list(f.joint_indices)
        assert c[:, idx].any(), f.name  # every finger detects its contact before k = 95 ...
        assert (c[:, idx] == c[:, idx[:1]]).all(), f.name  # ... and all its joints report it together


def _first_touch_by_scan(params, obj, finger: int) -> float | None:
    """The smallest synergy angle at which ``finger`` touches ``obj``, by the plain point-by-point scan
    (0.05 degree steps, then bisection to 1e-9 rad): the reference for the planner's one-pass scan."""
    from simulator.contact_object import finger_contacts
    from simulator.kinematics import Kinematics

    kin, j = Kinematics(params), params.joint
    idx = np.array(params.fingers[finger].joint_indices)

    def penetration(lam: float) -> float:
        P, e = kin.frames(np.clip(np.full(params.n_joints, lam), j.min_angle_rad, j.max_angle_rad))
        *_, delta = finger_contacts(
            P,
            e,
            1.0 / np.array(j.link_length_m) ** 2,
            obj.radius_m + np.array(j.half_width_m),
            complex(obj.x_m, obj.y_m),
        )
        return float(np.max(delta[idx]))

    if penetration(0.0) > 0.0:
        return 0.0
    grid = np.linspace(0.0, float(np.max(j.max_angle_rad[idx])), 1801)
    for prev, lam in itertools.pairwise(grid):
        if penetration(float(lam)) > 0.0:
            a, b = float(prev), float(lam)
            while b - a > 1e-9:
                m = 0.5 * (a + b)
                a, b = (a, m) if penetration(m) > 0.0 else (m, b)
            return b
    return None


@pytest.mark.parametrize("gripper", ["two-finger", "five-finger"])
def test_first_touch_equals_the_point_by_point_scan(gripper: str) -> None:
    from simulator.plan import contact_synergy_angle

    params = load_params(gripper)
    for r, x, y in [(1.5, 0.0, 4.75), (0.8, -1.2, 3.0), (2.4, 0.6, 6.0), (1.0, 1.9, 9.0), (0.5, 0.0, 30.0)]:
        obj = ObjectSpec.from_cm(r, x, y)
        for f in range(len(params.fingers)):
            assert contact_synergy_angle(params, obj, f) == _first_touch_by_scan(params, obj, f)
