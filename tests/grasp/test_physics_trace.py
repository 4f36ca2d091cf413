"""The trace CSV's physics columns read back and held against physical relations: Coulomb's bound on
every friction force, the pump's pressure limits, and the torque balance of a joint at rest (eq. 13:
p_A D = M_el + M), with the parameters of simulator/data/two_finger.yaml written out here."""

from __future__ import annotations

import csv
import json
import math

import pytest

from petrigrasp.cli.main import main
from tests.paths import SCENARIOS

# simulator/data/two_finger.yaml and simulator.ObjectSpec's defaults
MU_S, MU_D = 0.6, 0.4  # contact
SUP_MU_S, SUP_MU_D = 0.5, 0.35  # support
MASS, G = 0.05, 9.81
P_MAX_BAR, P_MIN_BAR = 6.0, -0.8  # pump stall and suction
D, M0, K_EL = 5.0e-7, 0.01, 0.08  # actuator displacement, elastic return


@pytest.fixture(scope="module")
def run5(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, list[dict[str, str]]]:
    """Scenario 5 without coordination: the lone thumb shoves the object, so the support slips."""
    out = tmp_path_factory.mktemp("trace") / "t.csv"
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(
            [
                "simulate",
                str(SCENARIOS / "scenario-5.yaml"),
                "--coordination",
                "off",
                "--format",
                "json",
                "--trace",
                str(out),
            ]
        )
    assert code == 0
    with out.open(encoding="utf-8") as f:
        return json.loads(buf.getvalue()), list(csv.DictReader(f))


def test_object_lists_every_parameter_that_ran(run5) -> None:
    d, _ = run5
    # scenario-5.yaml gives radius and place only; the rest are the defaults that ran
    assert d["object"] == {
        "radius_cm": 1.275,
        "x_cm": -0.25,
        "y_cm": 4.75,
        "mass_kg": MASS,
        "k_F_N_per_m": 500.0,
        "normal_damping_N_s_per_m": 2.0,
        "mu_static": MU_S,
        "mu_dynamic": MU_D,
    }


def test_friction_within_coulomb(run5) -> None:
    _, rows = run5
    states = {"none": 0, "stick": 0, "slip": 0}
    sup_states = {"stick": 0, "slip": 0}
    for r in rows:
        for j in ("thumb", "forefinger"):
            Fn, Ft, st = float(r[f"{j}.F_n_N"]), float(r[f"{j}.F_t_N"]), r[f"{j}.friction"]
            states[st] += 1
            mu = MU_D if st == "slip" else MU_S
            assert abs(Ft) <= mu * Fn * (1 + 1e-7) + 1e-12, (r["k"], j)
            if st == "none":
                assert Fn == 0.0
                assert Ft == 0.0
        force = math.hypot(float(r["support_Fx_N"]), float(r["support_Fy_N"]))
        sup_states[r["support"]] += 1
        capacity = (SUP_MU_D if r["support"] == "slip" else SUP_MU_S) * MASS * G
        assert force <= capacity * (1 + 1e-7), r["k"]  # columns of 9 digits
    # the run goes through every state, so the bounds above were exercised in each
    assert min(states.values()) > 0
    assert min(sup_states.values()) > 0


def test_pressures_within_the_pump_limits(run5) -> None:
    _, rows = run5
    for r in rows:
        for col in ("p_VB_bar", "thumb.p_A_bar", "forefinger.p_A_bar"):
            assert P_MIN_BAR <= float(r[col]) <= P_MAX_BAR, (r["k"], col)
    assert max(float(r["thumb.p_A_bar"]) for r in rows) > 1.0  # the grasp pressurised the chamber


def test_torque_balance_of_a_joint_at_rest(run5) -> None:
    """Where a joint in contact stands still (its angle within 0.005 deg over two samples), eq. 13 has
    p_A D = M_0 + k_el phi + M: the pressure column, the angle and the contact torque agree."""
    _, rows = run5
    checked = 0
    for a, b, c in zip(rows, rows[1:], rows[2:], strict=False):
        for j in ("thumb", "forefinger"):
            still = abs(float(c[f"{j}.phi_deg"]) - float(a[f"{j}.phi_deg"])) < 0.005
            if still and float(b[f"{j}.F_n_N"]) > 0:
                phi = math.radians(float(b[f"{j}.phi_deg"]))
                balance = float(b[f"{j}.p_A_bar"]) * 1e5 * D - M0 - K_EL * phi
                assert balance == pytest.approx(float(b[f"{j}.M_Nm"]), abs=2e-3), (b["k"], j)
                checked += 1
    assert checked > 100
