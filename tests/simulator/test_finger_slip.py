"""The finger contact as the pad's shear compliance in series with a Coulomb slider: below mu_s F_n the
object moves by the pads' elastic deformation only (load / k_t), beyond it the contact slides and the
anchor moves with the slip, so a sliding pad stays deformed by mu_d F_n / k_t and, when the load goes,
gives back that deformation and nothing of the slide.

The pinch: both fingers open on their stops (phi = 0) and parallel, a cylinder 2 x 0.5 mm wider than the
gap squeezed with N = k_F x 0.5 mm = 0.25 N by each; no support; a load F along the fingers (+y, in-plane
gravity F / m) is carried by the two pads in parallel. simulator/data/two_finger.yaml: mu_s 0.6, mu_d
0.4, k_t 500 N/m."""

from __future__ import annotations

import numpy as np
import pytest

from simulator import ObjectSpec, load_gripper, load_params

pytestmark = pytest.mark.usefixtures("kernel")  # both plant implementations (conftest)

K_F, SQUEEZE, MASS = 500.0, 0.0005, 0.02
N = K_F * SQUEEZE  # 0.25 N per finger


def _pinch(params_dict):
    params_dict["support"]["enabled"] = False
    p = load_params(params_dict)
    gap = 2 * (p.fingers[1].base_xy_m[0] - p.fingers[1].half_width_m)
    obj = ObjectSpec(gap / 2 + SQUEEZE, 0.0, 0.035, mass_kg=MASS, k_F_N_per_m=K_F)
    g = load_gripper(p, obj=obj)
    g.reset()
    c = p.contact
    return g, obj, c.mu_static, c.mu_dynamic, c.tangential_stiffness_N_per_m


def _load(g, force: float, samples: int):
    g.change_world(False, (0.0, force / MASS))
    for _ in range(samples):
        s = g.step_open_loop(0.0, np.zeros(2))
    return s


def _ramp(g, force: float, samples: int = 50):
    """The load raised in equal steps over ``samples`` samples (0.5 s), slow against the pads' mode
    (sqrt(2 k_t / m) = 224 rad/s), so nothing overshoots."""
    for k in range(1, samples + 1):
        s = _load(g, force * k / samples, 1)
    return s


def _pads(g) -> np.ndarray:
    """Each pad's tangential deformation s, m (the friction spring's elongation)."""
    i = g.plant.i_sf
    return g.state[i : i + 2].copy()


def test_below_static_friction_the_object_moves_by_the_pads_deformation_only(params_dict) -> None:
    g, obj, mu_s, _, k_t = _pinch(params_dict)
    F = 0.95 * 2 * mu_s * N  # 0.285 N, just below the 0.3 N the two pads hold
    _ramp(g, F)
    s = _load(g, F, 50)
    assert not s.slipping.any()
    assert s.contact_true.all()
    dy = s.object_xy_m[1] - obj.y_m
    assert dy == pytest.approx(F / (2 * k_t), rel=1e-6)  # two pads in parallel: 0.285 mm
    assert np.abs(_pads(g)) == pytest.approx(np.full(2, F / (2 * k_t)), rel=1e-6)
    assert np.abs(s.friction_force_N) == pytest.approx(np.full(2, F / 2), rel=1e-6)
    assert abs(float(g.state[g.plant.i_obj + 3])) < 1e-9  # at rest: held, no creep


def test_beyond_static_friction_it_slides_and_the_anchor_moves_with_it(params_dict) -> None:
    """Breaking away, each pad carries mu_d N in its deformation, s = mu_d N / k_t (not the mu_s N it held
    an instant before); s stays there while the object slides millimetres, so the slide goes into the
    anchor, and the object accelerates at (F - 2 mu_d N) / m."""
    g, _, mu_s, mu_d, k_t = _pinch(params_dict)
    _ramp(g, 0.95 * 2 * mu_s * N)
    F = 1.05 * 2 * mu_s * N
    s = _load(g, F, 1)
    assert s.slipping.all()
    i = g.plant.i_obj
    y0, v0, t0 = float(s.object_xy_m[1]), float(g.state[i + 3]), s.t_s
    for _ in range(4):
        s = _load(g, F, 1)
        assert s.slipping.all()
        assert np.abs(_pads(g)) == pytest.approx(np.full(2, mu_d * N / k_t), rel=1e-12)  # 0.2 mm
        assert np.abs(s.friction_force_N) == pytest.approx(np.full(2, mu_d * N), rel=1e-12)
    a = (F - 2 * mu_d * N) / MASS
    assert float(g.state[i + 3]) - v0 == pytest.approx(a * (s.t_s - t0), rel=1e-9)
    assert float(s.object_xy_m[1]) - y0 > 10 * mu_s * N / k_t  # it slid far beyond any deformation


def test_after_a_slide_the_released_object_gives_back_the_pads_deformation_and_no_more(params_dict) -> None:
    """Load off after a slide: dynamic friction stops the object (a = 2 mu_d N / m), the contacts stick
    again, and the pads relax: from the furthest point the object returns by at most the deformation a
    sliding pad holds, mu_d N / k_t, and comes to rest with the pads undeformed, the slide kept."""
    g, obj, mu_s, mu_d, k_t = _pinch(params_dict)
    _ramp(g, 0.95 * 2 * mu_s * N)
    _load(g, 1.05 * 2 * mu_s * N, 4)
    ys = []
    g.change_world(False, (0.0, 0.0))
    for _ in range(200):  # 2 s
        s = g.step_open_loop(0.0, np.zeros(2))
        ys.append(float(s.object_xy_m[1]))
    far, last = max(ys), ys[-1]
    back = far - last
    assert 0.5 * mu_d * N / k_t < back <= mu_d * N / k_t * (1 + 1e-9)  # the pads' recovery, <= 0.2 mm
    assert not s.slipping.any()
    assert s.contact_true.all()
    assert np.abs(_pads(g)).max() < 1e-9
    assert abs(float(g.state[g.plant.i_obj + 3])) < 1e-9
    assert last - obj.y_m > 10 * mu_s * N / k_t  # the slide stays
