"""Hand-computed static equilibria with the object, joint limits, and friction (hold vs slip)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from simulator import ObjectSpec, load_gripper, load_params

pytestmark = pytest.mark.usefixtures("kernel")  # both plant implementations (conftest)


def _geometry(p, obj):
    """Thumb base B, the base-to-centre distance d and angle alpha from +y (toward +x)."""
    bx, by = p.fingers[0].base_xy_m
    h, v = obj.x_m - bx, obj.y_m - by
    return math.hypot(h, v), math.atan2(h, v)


def test_object_squeezed_to_the_penetration_that_balances_the_torque(params_dict) -> None:
    """Thumb with extra fluid dV pressing a fixed, frictionless cylinder. With the finger at phi, the
    finger axis is at distance d sin(alpha - phi) from the centre, so delta = r + w - d sin(alpha - phi),
    the normal force k_F delta acts at the foot of the perpendicular, lever l = d cos(alpha - phi), and
    (dV - D phi) / C * D - M_0 - k_el phi = k_F delta l. Solved here by bisection."""
    p = load_params(params_dict)  # a 1 t object: the support's static friction holds it in place
    obj = ObjectSpec.from_cm(1.5, 0.0, 4.75, mass_kg=1000.0, k_F_N_per_m=500.0, mu_static=0.0, mu_dynamic=0.0)
    j = p.joint
    D, C = j.actuator_displacement_m3_per_rad[0], j.actuator_compliance_m3_per_Pa[0]
    M0, k = j.return_preload_Nm[0], j.return_stiffness_Nm_per_rad[0]
    w = p.fingers[0].half_width_m
    d, alpha = _geometry(p, obj)
    dV = 2.5e-7

    def residual(phi: float) -> float:
        delta = max(obj.radius_m + w - d * math.sin(alpha - phi), 0.0)
        return (dV - D * phi) / C * D - M0 - k * phi - obj.k_F_N_per_m * delta * d * math.cos(alpha - phi)

    a, b = 0.0, math.radians(60)
    for _ in range(200):
        m = 0.5 * (a + b)
        a, b = (m, b) if residual(m) > 0 else (a, m)
    phi_star = 0.5 * (a + b)
    delta_star = obj.radius_m + w - d * math.sin(alpha - phi_star)
    M_star = obj.k_F_N_per_m * delta_star * d * math.cos(alpha - phi_star)
    assert delta_star > 1e-3
    assert M_star > 0.05  # a real squeeze, not a graze

    g = load_gripper(p, obj=obj)
    g.reset()
    x = g.state
    x[4] += dV
    g.set_state(x)
    for _ in range(200):
        s = g.step_open_loop(0.0, np.zeros(2))
    assert abs(s.phi_rad[0] - phi_star) < 1e-5
    assert abs(s.torque_Nm[0] - M_star) < 1e-3 * M_star
    assert s.torque_est_Nm[0] == pytest.approx(M_star, rel=1e-3)  # the estimate is exact at rest
    assert s.contact[0]
    assert s.contact_true[0]
    assert not s.contact_true[1]


def test_torque_control_holds_the_reference_and_the_penetration_matches(params_dict) -> None:
    """Closed loop, ideal sensing: the thumb closes in position control, touches, switches to torque
    control on M_ref and settles within the torque dead band; the object is squeezed by
    delta = M / (k_F l) with l the lever of the contact."""
    p = load_params(params_dict)  # a 1 t object: held in place by the support
    obj = ObjectSpec.from_cm(1.5, 0.0, 4.75, mass_kg=1000.0, mu_static=0.0, mu_dynamic=0.0)
    g = load_gripper(p, obj=obj, contact_sensing="ideal")
    g.reset()
    M_ref = 0.04
    for _ in range(250):
        s = g.step(np.radians([30.0, 0.0]), np.array([M_ref, 0.0]))
    assert s.mode[0] == "torque"
    assert abs(s.torque_Nm[0] - M_ref) <= p.controller.torque_deadband_Nm + 1e-4
    d, alpha = _geometry(p, obj)
    phi = s.phi_rad[0]
    lever = d * math.cos(alpha - phi)
    delta = obj.radius_m + p.fingers[0].half_width_m - d * math.sin(alpha - phi)
    assert delta == pytest.approx(s.torque_Nm[0] / (obj.k_F_N_per_m * lever), rel=1e-3)


def test_joint_limits_hold_under_saturated_pump() -> None:
    g = load_gripper("two-finger")
    g.reset()
    hi = math.pi / 2
    top = 0.0
    for _ in range(300):
        s = g.step_open_loop(1.0, np.ones(2))
        assert np.all(s.phi_rad <= hi)
        assert np.all(s.phi_rad >= 0.0)
        top = max(top, float(s.phi_rad.max()))
    assert top == hi  # it is driven onto the stop and stays exactly there
    assert 5.5e5 < s.pressure_Pa.max() <= 6.0e5  # approaching the 6 bar stall pressure, never above
    for _ in range(300):
        s = g.step_open_loop(-1.0, np.ones(2))
        assert np.all(s.phi_rad >= 0.0)
        assert np.all(s.phi_rad <= hi)
    assert np.all(s.phi_rad == 0.0)
    # closed loop with absurd references stays on the stops as well
    for _ in range(200):
        s = g.step(np.array([100.0, -100.0]), np.array([5.0, -5.0]))
        assert np.all(s.phi_rad <= hi)
        assert np.all(s.phi_rad >= 0.0)


def _pinch(params_dict, mass: float):
    """Both fingers open on their stops (phi = 0) and parallel; a cylinder wider than the gap by 2 x 0.5 mm
    is squeezed between them with N = k_F * 0.5 mm each. Gravity in the plane pulls it along +y
    (toward the finger tips); no support. Friction holds iff m g <= 2 mu_s N."""
    params_dict["support"]["enabled"] = False
    params_dict["world"]["gravity_in_plane_m_per_s2"] = [0.0, 9.81]
    p = load_params(params_dict)
    gap = 2 * (p.fingers[1].base_xy_m[0] - p.fingers[1].half_width_m)
    obj = ObjectSpec(gap / 2 + 0.0005, 0.0, 0.035, mass_kg=mass, k_F_N_per_m=500.0)
    g = load_gripper(p, obj=obj)
    g.reset()
    return p, obj, g, 500.0 * 0.0005


def test_friction_holds_a_light_object(params_dict) -> None:
    p, obj, g, N = _pinch(params_dict, 0.015)
    assert obj.mass_kg * 9.81 < 2 * p.contact.mu_static * N  # 0.147 N < 0.3 N
    for _ in range(50):
        s = g.step_open_loop(0.0, np.zeros(2))
    dy = s.object_xy_m[1] - obj.y_m
    # it only sinks into the tangential (pre-sliding) compliance: m g / (2 k_t) = 0.15 mm
    pre = obj.mass_kg * 9.81 / (2 * p.contact.tangential_stiffness_N_per_m)
    assert abs(dy - pre) < 0.1 * pre
    assert np.all(s.phi_rad == 0.0)
    assert s.contact_true.all()


def test_friction_lets_a_heavy_object_slip(params_dict) -> None:
    p, obj, g, N = _pinch(params_dict, 0.06)
    assert obj.mass_kg * 9.81 > 2 * p.contact.mu_static * N  # 0.59 N > 0.3 N
    a = 9.81 - 2 * p.contact.mu_dynamic * N / obj.mass_kg  # sliding: dynamic friction
    for _ in range(8):
        s = g.step_open_loop(0.0, np.zeros(2))
    dy = s.object_xy_m[1] - obj.y_m
    expect = 0.5 * a * s.t_s**2  # 2.1 cm after 80 ms
    assert abs(dy - expect) < 0.1 * expect


@pytest.mark.parametrize(("tilt_deg", "slides"), [(20.0, False), (35.0, True)])
def test_support_friction_on_an_incline(params_dict, tilt_deg, slides) -> None:
    """The support tilted by theta: in-plane gravity g sin(theta), normal g cos(theta). The object stays iff
    tan(theta) <= mu_s (0.5), else it slides with a = g (sin(theta) - mu_d cos(theta))."""
    th = math.radians(tilt_deg)
    params_dict["world"]["gravity_in_plane_m_per_s2"] = [0.0, 9.81 * math.sin(th)]
    params_dict["world"]["gravity_normal_m_per_s2"] = 9.81 * math.cos(th)
    p = load_params(params_dict)
    obj = ObjectSpec.from_cm(1.5, 0.0, 4.75, mass_kg=0.05)
    g = load_gripper(p, obj=obj)
    g.reset()  # the rigid Coulomb support has no presliding spring to overshoot under the sudden load
    for _ in range(20):
        s = g.step_open_loop(0.0, np.zeros(2))
    dy = s.object_xy_m[1] - obj.y_m
    assert not s.contact_true.any()
    if slides:
        a = 9.81 * (math.sin(th) - p.support.mu_dynamic * math.cos(th))
        assert abs(dy - 0.5 * a * s.t_s**2) < 0.05 * 0.5 * a * s.t_s**2
    else:
        assert abs(dy) < 1e-9  # not even a micrometre
