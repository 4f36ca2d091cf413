"""closed_loop over the SampledPlant protocol, with a toy plant: fingers follow the angle reference and touch
an object at a fixed angle; the baseline observer reads Table IV as docs/design.md says."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pytest

from petrigrasp.dsl import load_grasp
from petrigrasp.errors import InputError
from petrigrasp.grasp import Coordinator, PlantSample, SampledPlant, closed_loop
from tests.grasp.ramp_plan import K_MAX, ROOT, make, plan


@dataclass(frozen=True)
class ToySample:
    t_s: float
    phi_rad: np.ndarray
    torque_Nm: np.ndarray
    torque_est_Nm: np.ndarray
    contact: np.ndarray
    contact_true: np.ndarray
    contact_force_N: np.ndarray
    valve: np.ndarray
    pump: float
    pressure_Pa: np.ndarray
    object_xy_m: np.ndarray
    mode: np.ndarray


@dataclass
class ToyPlant:
    """Each joint moves to min(phi_ref, contact angle); in contact it presses with a positive torque
    reference and stays; a negative torque reference opens it by 1 per sample."""

    contact_angle: tuple[float, ...]
    joints: tuple[str, ...] = ("thumb", "forefinger")
    sample_time_s: float = 0.1
    phi: np.ndarray = field(default_factory=lambda: np.zeros(2))
    k: int = 0

    def _sample(self, torque: np.ndarray) -> ToySample:
        touching = self.phi >= np.array(self.contact_angle) - 1e-9
        z = np.zeros(len(self.joints))
        return ToySample(
            self.k * self.sample_time_s,
            self.phi.copy(),
            torque,
            np.where(touching, torque, 0.0),
            touching,
            touching,
            np.where(touching, 1.0, 0.0),
            z,
            0.0,
            z,
            np.zeros(2),
            z.astype(int),
        )

    def reset(self) -> ToySample:
        self.phi, self.k = np.zeros(len(self.joints)), 0
        return self._sample(np.zeros(len(self.joints)))

    def step(self, phi_ref_rad: np.ndarray, torque_ref_Nm: np.ndarray) -> ToySample:
        self.k += 1
        touching = self.phi >= np.array(self.contact_angle) - 1e-9
        # in contact a positive torque keeps the finger on the object; otherwise it follows phi_ref
        stay = touching & (torque_ref_Nm > 0)
        follow = np.minimum(phi_ref_rad, self.contact_angle)
        opening = np.maximum(np.minimum(self.phi - 1.0, follow), 0.0)
        self.phi = np.where(stay, self.phi, np.where(torque_ref_Nm < 0, opening, follow))
        return self._sample(np.asarray(torque_ref_Nm, dtype=float))


def test_the_toy_plant_satisfies_the_protocol() -> None:
    p = ToyPlant((5.0, 5.0))
    assert isinstance(p, SampledPlant)
    assert isinstance(p.reset(), PlantSample)


def test_closed_loop_with_coordination_reaches_1_2_3_5(grasp) -> None:
    # the thumb's object is nearer (contact at phi = 3, k = 4 + 1 sample of lag) than the forefinger's (7)
    c = make(*grasp)
    trace = closed_loop(c, ToyPlant((3.0, 7.0)))
    assert len(trace) == K_MAX
    # k_RC: the thumb reaches phi = 3 under the reference phi_r[4] = 3 of sample 4, so C is read true at
    # sample 5; the forefinger (7 = phi_r[8]) at sample 9;
    # both open together when the shifted torque plan turns negative: phases [1 2 3 5], as Table III's
    # scenarios 5 and 6
    assert trace.phases_reached() == (1, 2, 3, 5)
    assert trace.marker("k_RC", "thumb") == 5
    assert trace.markers["k_SP3"] == 9
    assert not trace.failed
    # the records keep the plant sample C[k] was read from
    assert trace.plant_series("phi_rad").shape == (K_MAX, 2)
    assert trace.final_plant is not None


def test_closed_loop_checks_joints_and_sample_time(grasp) -> None:
    c = make(*grasp)
    with pytest.raises(InputError, match="samples every"):
        closed_loop(c, ToyPlant((3.0, 7.0), sample_time_s=0.01))
    with pytest.raises(InputError, match="plant joints"):
        closed_loop(c, ToyPlant((3.0, 7.0), joints=("a", "b")))


def _baseline(
    contact: Callable[[int], tuple[bool, ...]], m_z: Callable[[int], Sequence[float]]
) -> tuple[int, ...]:
    net, rules = load_grasp(ROOT / "nets/uncoordinated.pn")
    assert rules is not None
    phi, M = plan(2)
    c = Coordinator(net, rules, phi, M, net.joints, 0.1)
    for k in range(1, K_MAX + 1):
        r = c.step(contact(k), measured={"M_z": m_z(k)})
        assert r.phi_s.tolist() == phi[k - 1].tolist()
        assert r.M_s.tolist() == M[k - 1].tolist()  # (18), (19)
    return c.finish().phases_reached()


def test_baseline_observer_reads_table_iv() -> None:
    # simultaneous contact at 8, lost at 24 after k_PDE = 21: [1 3 5] (scenarios 1, 3, 4)
    both = lambda k: (8 <= k < 24, 8 <= k < 24)  # noqa: E731
    assert _baseline(both, lambda k: (0.0, 0.0)) == (1, 3, 5)
    # the thumb touches at 6 and presses alone with 0.03 Nm > M_hold + M_tol = 0.025 before the forefinger
    # touches at 12: not a coordinated grasp, [1 3] (scenarios 5, 6)
    early = lambda k: (6 <= k < 24, 12 <= k < 24)  # noqa: E731
    assert _baseline(early, lambda k: (0.03 if 6 <= k < 12 else 0.0, 0.0)) == (1, 3)
    # the same contact sequence with a light touch (0.02 Nm) counts as coordinated
    assert _baseline(early, lambda k: (0.02, 0.0)) == (1, 3, 5)
    # no contact at all: [1] (scenario 2)
    assert _baseline(lambda k: (False, False), lambda k: (0.0, 0.0)) == (1,)


def test_the_time_budget_leaves_out_the_first_samples_one_time_costs(
    grasp, monkeypatch: pytest.MonkeyPatch
) -> None:
    # a fresh install compiles the plant's kernel in its first step (up to a minute): that is not the
    # run's pace. A fake clock: the first step costs 1000 s, every later one 0.01 s.
    from petrigrasp.errors import BudgetExceeded
    from petrigrasp.grasp import loop

    clock = [0.0]
    monkeypatch.setattr(loop.time, "perf_counter", lambda: clock[0])

    class SlowStart(ToyPlant):
        def step(self, phi_ref_rad: np.ndarray, torque_ref_Nm: np.ndarray) -> ToySample:
            clock[0] += 1000.0 if self.k == 0 else 0.01
            return super().step(phi_ref_rad, torque_ref_Nm)

    c = make(*grasp)
    trace = closed_loop(c, SlowStart((3.0, 7.0)), time_budget_s=1.0)  # 29 samples x 0.01 s after the first
    assert len(trace) == K_MAX
    with pytest.raises(BudgetExceeded, match=r"took 0\.1 s for samples 2 to 16 of its 30, "):
        closed_loop(c, SlowStart((3.0, 7.0)), time_budget_s=0.1)  # looked at after 16: 15 x 0.01 s
