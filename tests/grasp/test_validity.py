"""Runs flag what the model cannot represent: a finger deep inside a softened object, a torque the
actuators cannot produce; the shipped scenario 1 stays valid. The penetration and the actuators'
capacity are recomputed here by plain trigonometry and statics from simulator/data/two_finger.yaml."""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from petrigrasp.cli.main import main
from petrigrasp.grasp.runner import run
from petrigrasp.grasp.scenario import load_scenario
from tests.paths import SCENARIOS

SCENARIO_1 = SCENARIOS / "scenario-1.yaml"
# two_finger.yaml: thumb base (-3.5 cm, 0) closing toward +x, forefinger (+3.5 cm, 0) toward -x, each
# one 6.5 cm link of half width 0.5 cm
BASES, LINK, HALF_W = ((-0.035, 1.0), (0.035, -1.0)), 0.065, 0.005
P_MAX, D, M0, K_EL = 6.0e5, 5.0e-7, 0.01, 0.08


def _variant(tmp_path: Path, name: str, body: str) -> Path:
    p = tmp_path / f"{name}.yaml"
    p.write_text(f"include: {SCENARIO_1}\n{body}")
    return p


def _simulate(argv: list[str]) -> tuple[int, dict]:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["simulate", *argv, "--format", "json"])
    return code, json.loads(buf.getvalue())


def _penetration(finger: int, phi: float, ox: float, oy: float, r: float) -> float:
    """The overlap of the cylinder with a finger's capsule: r + w - dist(centre, link segment)."""
    bx, s = BASES[finger]
    ux, uy = s * math.sin(phi), math.cos(phi)
    t = min(max((ox - bx) * ux + oy * uy, 0.0), LINK)
    return r + HALF_W - math.hypot(ox - bx - t * ux, oy - t * uy)


def test_scenario_1_as_shipped_is_valid() -> None:
    code, d = _simulate([str(SCENARIO_1), "--strict"])
    assert code == 0
    assert d["valid"] is True
    assert d["invalid_reason"] is None
    assert d["saturated"] == []
    assert d["max_penetration_fraction"] < d["validity"]["max_penetration_fraction"] == 0.3


def test_softened_object_is_invalid(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    soft = _variant(tmp_path, "soft", "object:\n  k_F_N_per_m: 50.0\n")  # k_F / 10
    code, d = _simulate([str(soft), "--strict"])
    assert code == 2
    assert "invalid run" in capsys.readouterr().err
    assert d["valid"] is False
    assert "penetrates the object" in d["invalid_reason"]
    r = run(load_scenario(soft), True)
    deepest = max(
        _penetration(
            f,
            float(rec.plant.phi_rad[f]),
            float(rec.plant.object_xy_m[0]),
            float(rec.plant.object_xy_m[1]),
            0.015,
        )
        for rec in r.trace.records
        for f in (0, 1)
    )
    assert deepest / 0.015 > 0.3  # by hand: a finger goes more than 0.3 radii into the object
    assert r.validity is not None
    assert r.validity.max_penetration_fraction == pytest.approx(deepest / 0.015, rel=1e-9)


def test_infeasible_torque_is_saturated(tmp_path: Path) -> None:
    strong = _variant(tmp_path, "strong", "plan:\n  timing:\n    grasp_torque_Nm: 0.4\n")
    r = run(load_scenario(strong), True)
    v = r.validity
    assert v is not None
    assert not v.valid
    assert {s.joint for s in v.saturated} == {"thumb", "forefinger"}
    phi = np.array([rec.plant.phi_rad for rec in r.trace.records])
    torque = np.array([rec.plant.torque_Nm for rec in r.trace.records])
    capacity = P_MAX * D - M0 - K_EL * phi  # statics at the stall pressure, eqs. 13 and 16
    assert capacity.max() < 0.4  # the plateau is out of reach at any angle
    assert (torque <= capacity + 0.01).all()  # the plant never delivers more (dynamic overshoot aside)
    for s in v.saturated:
        assert s.duration_s > 1.0  # most of the 0.5 s ramp's top and the 1.5 s hold
        assert s.shortfall_Nm >= 0.4 - torque.max() - 1e-9


def test_bad_validity_key_is_named(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    bad = _variant(tmp_path, "bad", "validity:\n  max_penetration: 0.3\n")
    assert main(["simulate", str(bad)]) == 2
    assert "validity.max_penetration: unknown key" in capsys.readouterr().err
