"""The pipeline end to end: scenario -> plan + gripper + coordinator -> trace -> metrics -> reports and the
commands simulate / compare / sweep; determinism; and the acceptance target of docs/design.md on all six
scenarios both ways (twelve full runs, about 3 s)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from petrigrasp import cli
from petrigrasp.grasp.paper import annotate
from petrigrasp.grasp.runner import run, run_both
from petrigrasp.grasp.scenario import load_scenario
from petrigrasp.grasp.sweep import SweepSpecError, parse_vary, sweep
from petrigrasp.report.simulation import render_compare

ROOT = Path(__file__).resolve().parents[2]
SCEN = ROOT / "scenarios"


def _cli(argv: list[str]) -> int:
    return cli.main(argv)


@pytest.fixture(scope="module")
def six() -> dict[int, tuple]:
    return {n: run_both(load_scenario(SCEN / f"scenario-{n}.yaml")) for n in range(1, 7)}


def test_short_horizon_end_to_end() -> None:
    s = load_scenario(SCEN / "scenario-6.yaml")
    r = run(s, True, k_max=90)
    assert len(r.trace) == 90
    assert r.metrics.phases == (1, 2, 3)  # the forefinger touched first and waited; both in phase 3 by k = 90
    fore, thumb = r.trace.marker("k_RC", "forefinger"), r.trace.marker("k_RC", "thumb")
    assert fore is not None
    assert thumb is not None
    assert fore < thumb == r.trace.markers["k_SP3"]
    d = r.to_dict()
    for key in (
        "scenario",
        "coordination",
        "phases",
        "complete",
        "n_uP",
        "n_uV",
        "dx_cm",
        "dy_cm",
        "Q_e",
        "duration_s",
    ):
        assert key in d
    json.dumps(d)


def test_determinism() -> None:
    s = load_scenario(SCEN / "scenario-5.yaml")
    a, b = run(s, False, k_max=150), run(s, False, k_max=150)
    assert a.metrics == b.metrics
    assert a.trace.phases.tolist() == b.trace.phases.tolist()


def test_acceptance_phases(six: dict[int, tuple]) -> None:
    on = {n: six[n][0].metrics for n in six}
    off = {n: six[n][1].metrics for n in six}
    for n in (1, 3, 4):
        assert on[n].phases == (1, 3, 5), n
        assert off[n].phases == (1, 3, 5), n
    for n in (5, 6):
        assert {1, 2, 3, 5} <= set(on[n].phases), n
        assert on[n].complete, n  # through phase 2
        assert not off[n].complete, n
        assert off[n].phases == (1, 3), n  # the minimal aim is missed
        assert off[n].held_s > 1.5, n  # ... although the fingers closed and held the object physically
    assert on[2].phases == (1,)
    assert on[2].phase3_not_reached
    assert on[2].feedback
    assert off[2].phases == (1,)


def test_acceptance_coordination_lowers_q_e_everywhere(six: dict[int, tuple]) -> None:
    for n, (lc, no) in six.items():
        assert lc.metrics.Q_e < no.metrics.Q_e, n


@pytest.mark.xfail(
    strict=True,
    reason="Table I restarts the torque plan at M_r[k_PC] at k_SP3: a finger "
    "that arrives pressing is unloaded, then the whole ramp runs with the valves open; ours "
    "costs more valve time with LC in scenarios 1, 4, 5 (docs/scenarios.md)",
)
def test_acceptance_coordination_lowers_effort_everywhere(six: dict[int, tuple]) -> None:
    for n, (lc, no) in six.items():
        if n != 2:
            assert lc.metrics.n_uV < no.metrics.n_uV, n


@pytest.mark.xfail(
    strict=True,
    reason="ours reaches [1 2 3 4 5] in scenarios 5 and 6: the fingers lose "
    "contact 20 ms apart at the release, the one at the larger angle empties faster "
    "(docs/scenarios.md)",
)
def test_acceptance_exact_phases_5_and_6(six: dict[int, tuple]) -> None:
    for n in (5, 6):
        assert six[n][0].metrics.phases == (1, 2, 3, 5)


def test_compare_marks_differences(six: dict[int, tuple]) -> None:
    rows = annotate([r.to_dict() for pair in six.values() for r in pair])
    by = {(r["paper_scenario"], r["coordination"]): r for r in rows}
    assert "phases" not in by[(1, True)]["differs"]
    assert "phases" in by[(5, True)]["differs"]  # [1 2 3 4 5] vs the paper's [1 2 3 5]
    assert by[(2, True)]["paper"]["Q_e"] == 1.76
    text = render_compare(rows)
    assert "[1 2 3 4 5]* ([1 2 3 5])" in text
    assert "phase 3 not reached" in text
    md = render_compare(rows, "markdown")
    assert md.count("\n|") == 14  # header, rule, 12 rows
    assert len(json.loads(render_compare(rows, "json"))["rows"]) == 12


def test_simulate_command(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    trace, plot = tmp_path / "t.csv", tmp_path / "p.png"
    code = _cli(
        [
            "simulate",
            str(SCEN / "scenario-2.yaml"),
            "--format",
            "json",
            "--trace",
            str(trace),
            "--plot",
            str(plot),
        ]
    )
    assert code == 0
    d = json.loads(capsys.readouterr().out)
    assert d["phases"] == [1]
    assert d["coordination"] is True
    assert not d["complete"]
    assert d["phase3_not_reached"]
    assert d["K_R_rad_per_Nm"] == 10.0
    with trace.open(encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == d["samples"]
    for col in (
        "t_s",
        "thumb.phi_r_deg",
        "thumb.M_s_Nm",
        "forefinger.phi_deg",
        "forefinger.M_est_Nm",
        "thumb.contact",
        "thumb.contact_true",
        "thumb.phase",
        "thumb.valve",
        "pump",
        "object_x_cm",
    ):
        assert col in rows[0]
    assert plot.stat().st_size > 10_000
    code = _cli(["simulate", str(SCEN / "scenario-2.yaml"), "--coordination", "off"])
    out = capsys.readouterr().out
    assert code == 0
    assert "phases reached      [1]" in out
    assert "phase 3 not reached" in out


def test_command_errors_exit_2(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    assert _cli(["simulate", str(tmp_path / "none.yaml")]) == 2
    assert "no such scenario file" in capsys.readouterr().err
    assert _cli(["sweep", str(SCEN / "scenario-1.yaml"), "--vary", "x_cm=0:1:2"]) == 2
    assert "did you mean 'object.x_cm'?" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        _cli(["simulate", str(SCEN / "scenario-1.yaml"), "--coordination", "maybe"])


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("object.x_cm", "expected KEY=START:STOP:N"),
        ("object.x_cm=0:1", "expected START:STOP:N"),
        ("object.x_cm=a:1:3", "must be numbers"),
        ("object.x_cm=0:1:0", "positive integer"),
        ("object.z_cm=0:1:3", "not a numeric key"),
    ],
)
def test_bad_vary(spec: str, message: str) -> None:
    with pytest.raises(SweepSpecError, match=message):
        parse_vary(spec, known=("object.x_cm", "object.y_cm"))


def test_vary_grid() -> None:
    assert parse_vary("object.x_cm=-0.5:0.5:3").values == (-0.5, 0.0, 0.5)
    assert parse_vary("object.radius_cm=1.5:9:1").values == (1.5,)


def test_sweep_in_parallel(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    rows = sweep(
        SCEN / "scenario-1.yaml", [parse_vary("object.x_cm=0:0.3:2")], [True, False], jobs=2, progress=None
    )
    assert [(r["vary"]["object.x_cm"], r["coordination"]) for r in rows] == [
        (0.0, True),
        (0.0, False),
        (0.3, True),
        (0.3, False),
    ]
    assert all(r["error"] is None for r in rows)
    assert rows[0]["complete"]
    assert rows[1]["complete"]  # the planned object, both ways
    out_csv, out_png = tmp_path / "s.csv", tmp_path / "s.png"
    code = _cli(
        [
            "sweep",
            str(SCEN / "scenario-1.yaml"),
            "--vary",
            "object.x_cm=0:0.3:2",
            "--vary",
            "object.radius_cm=1.5:1.5:1",
            "--jobs",
            "2",
            "--csv",
            str(out_csv),
            "--plot",
            str(out_png),
        ]
    )
    captured = capsys.readouterr()
    assert code == 0
    assert captured.out.startswith("variant ")  # the summary per variant
    assert [v.split()[:5] for v in captured.out.splitlines()[2:4]] == [
        ["grasp", "grasp", "(grasp.pn:table_I)", "pass", "2"],
        ["baseline", "uncoordinated", "(uncoordinated.pn:pass_through)", "observer", "2"],
    ]
    assert captured.err.startswith("wrote ")
    assert captured.err.count("\n") == 1  # progress: on a terminal only
    with out_csv.open(encoding="utf-8") as f:
        table = list(csv.DictReader(f))
    assert len(table) == 4
    assert table[0]["object.x_cm"] == "0"
    assert table[0]["coordination"] == "on"
    assert out_png.stat().st_size > 5_000
