"""The t_a-independent forms of eqs. 20-22, recomputed by hand from the trace's plant samples."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from petrigrasp.grasp.runner import RunResult, run
from petrigrasp.grasp.scenario import load_scenario
from tests.paths import SCENARIOS

COMMON = SCENARIOS / "common.yaml"


def _scenario_at(tmp_path: Path, t_a: float) -> Path:
    p = tmp_path / f"t_a_{t_a:g}.yaml"
    p.write_text(
        f"include: {COMMON}\ngripper:\n  sample_time_s: {t_a}\n"
        "object:\n  radius_cm: 1.5\n  x_cm: 0.0\n  y_cm: 4.75\n"
    )
    return p


def _by_hand(r: RunResult) -> tuple[float, float, float]:
    """(valve-open seconds, pump changes per second, RMS deviation) straight from the plant samples."""
    tr = r.trace
    t_a = tr.t_a_s
    plants = [rec.plant for rec in tr.records]
    held = [*plants[1:], tr.final_plant]  # the sample after k carries the command held from k
    valve_s = sum(float(np.sum(p.valve)) for p in held) * t_a
    signs = [float(np.sign(p.pump)) for p in held]
    changes = sum(abs(b - a) for a, b in itertools.pairwise(signs))
    seconds = len(plants) * t_a
    sq = 0.0
    count = 0
    for rec, p in zip(tr.records, plants, strict=True):
        for j in range(len(tr.joints)):
            dphi = rec.phi_s[j] - float(p.phi_rad[j])
            dM = (rec.M_s[j] - float(p.torque_Nm[j])) * r.scenario.K_R_rad_per_Nm
            sq += dphi * dphi + dM * dM
            count += 1
    return valve_s, changes / seconds, math.sqrt(sq / count)


def test_normalised_metrics_at_two_sample_times(tmp_path: Path) -> None:
    got = {}
    for t_a in (0.01, 0.02):
        r = run(load_scenario(_scenario_at(tmp_path, t_a)), True)
        assert r.trace.t_a_s == t_a
        valve_s, per_s, rms = _by_hand(r)
        m = r.metrics
        assert m.valve_open_s == pytest.approx(valve_s, rel=1e-12)
        assert m.pump_reversals_per_s == pytest.approx(per_s, rel=1e-12)
        assert m.Q_e_rms == pytest.approx(rms, rel=1e-9)
        d = r.to_dict()
        assert d["valve_open_s"] == pytest.approx(valve_s, abs=1e-6)
        assert d["Q_e_rms"] == pytest.approx(rms, abs=1e-8)
        assert d["pump_reversals_per_s"] == pytest.approx(per_s, abs=1e-6)
        got[t_a] = m
    a, b = got[0.01], got[0.02]
    # the sums scale with the number of samples (half as many at 20 ms) ...
    assert b.n_uV < 0.6 * a.n_uV
    # ... the normalised forms describe the same grasp at either rate
    assert b.valve_open_s == pytest.approx(a.valve_open_s, rel=0.1)
    assert b.Q_e_rms == pytest.approx(a.Q_e_rms, rel=0.15)
