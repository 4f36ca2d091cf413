"""Movement that is slip: the support is a Coulomb contact in its rigid limit, so an object moves on it
only while it slides, stops where the friction's impulse brings it to rest and stays there, without the
springback and ringing of a presliding spring. Checked against the closed-form slide of a block on a
plane, v^2 / (2 mu_d g), with simulator/data/two_finger.yaml's support (mu_s 0.5, mu_d 0.35)."""

from __future__ import annotations

import numpy as np
import pytest

from simulator import ObjectSpec, load_gripper

pytestmark = pytest.mark.usefixtures("kernel")  # both plant implementations (conftest)

G, MU_S, MU_D = 9.81, 0.5, 0.35


def _gripper():
    g = load_gripper("two-finger", obj=ObjectSpec.from_cm(1.5, 0.0, 4.75))
    g.reset()
    return g


def test_a_launched_object_slides_the_coulomb_distance_and_stays() -> None:
    g = _gripper()
    x = g.state
    i = g.plant.i_obj
    x[i + 2] = 0.010  # 10 mm/s along x, as a push leaves it
    g.set_state(x)
    xs = [x[i]]
    for _ in range(60):  # 0.6 s
        s = g.step_open_loop(0.0, np.zeros(2))
        xs.append(float(s.object_xy_m[0]))
        assert not s.contact_true.any()
    slide = xs[-1] - xs[0]
    assert slide == pytest.approx(0.010**2 / (2 * MU_D * G), rel=1e-6)  # 14.56 um
    rest = np.array(xs[1:])  # it stops within the first sample (t = v / (mu_d g) = 2.9 ms)
    assert np.ptp(rest) == 0.0  # stays put to the last bit: no springback, no ringing
    assert float(np.hypot(*g.state[i + 2 : i + 4])) == 0.0
    assert s.support_slip_m[0] == pytest.approx(slide, rel=1e-12)
    assert s.support_slip_m[1] == 0.0


def test_pushed_then_released_it_stops_where_the_friction_brings_it() -> None:
    """Pushed by an in-plane load of 0.6 m g (beyond mu_s m g) until it moves at 10 mm/s or more, then
    released: from the release it slides v^2 / (2 mu_d g) and stays within 1 um of where it stopped."""
    g = _gripper()
    i = g.plant.i_obj
    g.change_world(True, (0.6 * G, 0.0))
    s = g.step_open_loop(0.0, np.zeros(2))
    assert s.support_slipping
    v = float(g.state[i + 2])
    assert v >= 0.010  # a = (0.6 - mu_d) g for 10 ms: 24.5 mm/s
    x_release = float(s.object_xy_m[0])
    g.change_world(True, (0.0, 0.0))
    xs = []
    for _ in range(50):
        s = g.step_open_loop(0.0, np.zeros(2))
        xs.append(float(s.object_xy_m[0]))
    assert xs[-1] - x_release == pytest.approx(v * v / (2 * MU_D * G), rel=1e-6)
    stopped = next(k for k in range(len(xs)) if xs[k] == xs[-1])
    assert stopped <= 1  # v / (mu_d g) = 7 ms
    assert max(abs(x - xs[-1]) for x in xs[stopped:]) < 1e-6  # stays where it stopped ...
    assert not s.support_slipping
    assert float(np.hypot(*g.state[i + 2 : i + 4])) == 0.0  # ... at rest


def test_a_load_below_static_friction_moves_nothing() -> None:
    g = _gripper()
    g.change_world(True, (0.99 * MU_S * G, 0.0))  # just below the break-away load
    x0 = g.state[g.plant.i_obj : g.plant.i_obj + 2].copy()
    for _ in range(50):
        s = g.step_open_loop(0.0, np.zeros(2))
    assert not s.support_slipping
    assert np.array_equal(s.object_xy_m, x0)  # no presliding creep at all
    assert np.hypot(*s.support_force_N) == pytest.approx(0.99 * MU_S * 0.05 * G, rel=1e-12)
