"""The fixed-step RK4 scheme is accurate: it agrees with scipy's Radau (rtol 1e-8) on the same model and
inputs, and with itself at a ten times smaller step where stick/slip events make Radau a different model
(the Radau path holds the stick/slip state over a whole sample, RK4 updates it every step)."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from simulator import ObjectSpec, load_gripper

pytestmark = pytest.mark.usefixtures("kernel")  # both plant implementations (conftest)


def _replay(plan, obj, variants):
    """Closed-loop commands of samples 40..110 (approach, first contacts, torque build-up), replayed open
    loop from the same state by each variant (kwargs of load_gripper)."""
    ref = load_gripper("two-finger", obj=obj)
    ref.run(plan.phi_r_rad[:41], plan.M_r_Nm[:41])
    x0 = ref.state
    cmds = []
    for k in range(40, 110):
        s = ref.step(plan.phi_r_rad[k], plan.M_r_Nm[k])
        cmds.append((s.pump, s.valve.copy()))
    out = []
    for source, kw in variants:
        g = load_gripper(source, obj=obj, **kw)
        g.reset()
        g.set_state(x0)
        out.append([g.step_open_loop(u_P, u_V) for u_P, u_V in cmds])
    return out


def _max_diff(a, b, name: str) -> float:
    return max(
        float(np.abs(np.asarray(getattr(sa, name)) - np.asarray(getattr(sb, name))).max())
        for sa, sb in zip(a, b, strict=True)
    )


def test_rk4_matches_radau(plan, table_ii) -> None:
    a, b = _replay(
        plan,
        ObjectSpec.from_cm(*table_ii[1]),
        [("two-finger", {}), ("two-finger", {"integration_method": "scipy"})],
    )
    assert any(s.contact_true.all() for s in b)
    assert np.degrees(_max_diff(a, b, "phi_rad")) < 0.02  # degrees (the position dead band is 0.5)
    assert _max_diff(a, b, "pressure_Pa") < 300.0  # Pa, of ~1e5
    assert _max_diff(a, b, "torque_Nm") < 5e-4  # Nm (the torque dead band is 3e-3)
    assert _max_diff(a, b, "object_xy_m") < 5e-5  # m


@pytest.mark.parametrize("scenario", [5, 6])
def test_rk4_converges_with_step_size_through_stick_slip(plan, table_ii, params_dict, scenario) -> None:
    fine = copy.deepcopy(params_dict)
    fine["integration"]["max_step_s"] = 0.0005
    a, b = _replay(plan, ObjectSpec.from_cm(*table_ii[scenario]), [(params_dict, {}), (fine, {})])
    assert any(s.contact_true.all() for s in b)
    assert np.degrees(_max_diff(a, b, "phi_rad")) < 0.05
    assert _max_diff(a, b, "torque_Nm") < 1e-3
    assert _max_diff(a, b, "object_xy_m") < 1e-4  # m; stick/slip events shift by a step
