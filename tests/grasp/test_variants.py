"""Coordination variants as a dimension of compare and sweep: arguments, labels, checks, every key family
of --vary, parameter inheritance across includes, the feedback's two kinds, and the summary's arithmetic
recomputed from the CSV."""

from __future__ import annotations

import csv
import json
import math
import statistics
from pathlib import Path

import numpy as np
import pytest

from petrigrasp import cli
from petrigrasp.grasp.runner import make_plan, run
from petrigrasp.grasp.scenario import ScenarioError, load_scenario, read_scenario_file, sweepable_keys
from petrigrasp.grasp.sweep import SweepSpecError, parse_vary, run_sweep
from petrigrasp.grasp.variants import VariantError, VariantSpec, apply_variant, parse_variant
from tests.paths import DATA, NETS, SCENARIOS

NOWAIT = NETS / "variants" / "no_release_wait.pn"
LEAD = NETS / "variants" / "leader_follower.pn"
MAJORITY = NETS / "variants" / "majority_timeout.pn"


# -- --variant ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("nowait", "expected NAME=NET.pn"),
        ("=x.pn", "expected NAME=NET.pn"),
        ("1a=nets/grasp.pn", "must start with a letter"),
        ("baseline=nets/grasp.pn", "names the uncoordinated"),
        ("a=nets/none.pn", "no such net file"),
        ("a=scenarios/common.yaml", "expected a .pn net file"),
    ],
)
def test_bad_variant(text: str, message: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(SCENARIOS.parent)
    with pytest.raises(VariantError, match=message):
        parse_variant(text)


def test_variant_with_and_without_rules() -> None:
    assert parse_variant(f"lead={LEAD}:lead") == VariantSpec("lead", LEAD, "lead")
    assert parse_variant(f"lead={LEAD}") == VariantSpec("lead", LEAD, None)


def test_variant_takes_the_scenarios_params_its_rules_declare() -> None:
    sc = load_scenario(SCENARIOS / "scenario-1.yaml")  # coordination.params: M_hold 0.01 (common.yaml)
    nowait = apply_variant(sc, VariantSpec("n", NOWAIT, None))  # declares M_hold (0.02 in its file)
    lead = apply_variant(sc, VariantSpec("l", LEAD, None))  # declares no M_hold
    assert nowait.coordination is not None
    assert lead.coordination is not None
    assert nowait.coordination.params_dict == {"M_hold": 0.01}
    assert nowait.variant == "n"
    assert lead.coordination.params_dict == {}
    assert nowait.plan_timing == sc.plan_timing
    assert nowait.object == sc.object  # same physics and plan
    with pytest.raises(VariantError, match="declare no parameter 'M_hold'"):
        apply_variant(sc, VariantSpec("l", LEAD, None), {"M_hold": 0.01})
    with pytest.raises(VariantError, match="no rules 'table_I'"):
        apply_variant(sc, VariantSpec("l", LEAD, "table_I"))


def test_compare_keeps_argument_order_and_runs_the_baseline_once(capsys: pytest.CaptureFixture) -> None:
    code = cli.main(
        [
            "compare",
            str(SCENARIOS / "scenario-2.yaml"),
            str(SCENARIOS / "scenario-1.yaml"),
            "--variant",
            f"nowait={NOWAIT}",
            "--variant",
            f"paper={NETS / 'grasp.pn'}:table_I",
            "--format",
            "json",
        ]
    )
    assert code == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [(r["scenario"], r["variant"]) for r in rows] == [
        ("scenario-2", "nowait"),
        ("scenario-2", "paper"),
        ("scenario-2", "baseline"),
        ("scenario-1", "nowait"),
        ("scenario-1", "paper"),
        ("scenario-1", "baseline"),
    ]
    assert [r["net"] for r in rows[:3]] == ["no_release_wait", "grasp", "uncoordinated"]
    assert [r["rules"] for r in rows[:3]] == ["no_wait", "table_I", "pass_through"]
    assert [r["coordination"] for r in rows[:3]] == [True, True, False]
    # the paper's Table III is beside the paper's net only; Table IV beside the baseline
    assert rows[3]["paper"] is None
    assert rows[4]["paper"]["phases"] == [1, 3, 5]
    assert rows[5]["paper"] is not None


def test_a_failing_variant_is_reported_and_skipped(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    flawed = DATA / "flawed_grasp.pn"
    out = tmp_path / "s.csv"
    argv = [
        "sweep",
        str(SCENARIOS / "scenario-1.yaml"),
        "--vary",
        "object.x_cm=0",
        "--variant",
        f"flawed={flawed}",
        "--variant",
        f"nowait={NOWAIT}",
        "--csv",
        str(out),
        "--plot",
        str(tmp_path / "s.png"),
        "--summary",
        str(tmp_path / "s.json"),
        "--quiet",
    ]
    assert cli.main(argv) == 1  # a required property of a variant is violated
    captured = capsys.readouterr()
    assert "variant 'flawed'" in captured.err
    assert "skipped (--force runs it anyway)" in captured.err
    with out.open(encoding="utf-8") as f:
        variants = [r["variant"] for r in csv.DictReader(f)]
    assert variants == ["nowait", "baseline"]  # the others still run
    summary = json.loads((tmp_path / "s.json").read_text(encoding="utf-8"))
    flawed_entry = next(v for v in summary["variants"] if v["name"] == "flawed")
    assert flawed_entry["check"] == "fail (skipped)"
    assert flawed_entry["runs"] == 0
    assert cli.main([*argv, "--force"]) == 0
    with out.open(encoding="utf-8") as f:
        assert [r["variant"] for r in csv.DictReader(f)] == ["flawed", "nowait", "baseline"]


# -- --vary ------------------------------------------------------------------------------------------
def test_vary_lists_and_ranges() -> None:
    assert parse_vary("object.x_cm=0.3,-0.1,0").values == (0.3, -0.1, 0.0)  # in the order given
    assert parse_vary("object.x_cm=-0.5:0.5:3").values == (-0.5, 0.0, 0.5)
    assert parse_vary("gripper.detection.debounce_samples=3").values == (3.0,)
    for bad, message in (
        ("object.x_cm=1,a", "numbers separated by commas"),
        ("object.x_cm=1,1", "twice"),
        ("object.x_cm=1,inf", "finite"),
    ):
        with pytest.raises(SweepSpecError, match=message):
            parse_vary(bad)


def test_every_key_family_reaches_the_run() -> None:
    source = read_scenario_file(SCENARIOS / "scenario-1.yaml")
    base = source.scenario()
    keys = sweepable_keys(source, base)
    for family in (
        "object.",
        "plan.timing.",
        "coordination.params.",
        "baseline.params.",
        "gripper.controller.",
        "gripper.pump.",
        "gripper.valves.",
        "gripper.detection.",
        "outcome.",
        "metrics.",
    ):
        assert any(k.startswith(family) for k in keys), family
    assert "gripper.sample_time_s" in keys
    assert "paper_scenario" not in keys
    sc = source.scenario(
        {
            "gripper.controller.pump_proportional_gain": 1.5,
            "gripper.detection.debounce_samples": 3,
            "gripper.valves.laminar_pressure_Pa": 3.0e4,
            "object.mass_kg": 0.1,
            "coordination.params.M_hold": 0.012,
            "gripper.sample_time_s": 0.02,
            "outcome.min_hold_s": 0.5,
        }
    )
    params = sc.gripper_source
    assert params.controller.pump_proportional_gain == 1.5
    assert params.detection.debounce_samples == 3
    assert np.all(params.valves.laminar_pressure_Pa == 3.0e4)
    assert sc.coordination is not None
    assert sc.object.mass_kg == 0.1
    assert sc.coordination.params_dict["M_hold"] == 0.012
    assert sc.sample_time_s == 0.02
    assert sc.outcome.min_hold_s == 0.5
    # plan timing: a longer hold lengthens the plan by exactly that many samples of t_a = 0.01 s
    assert base.duration_s is not None
    hold = dict(base.plan_timing).get("hold_s", 1.5)
    longer = read_scenario_file(SCENARIOS / "scenario-1.yaml")
    a = make_plan(longer.scenario({"plan.duration_s": 9.0}))
    b = make_plan(longer.scenario({"plan.duration_s": 9.0, "plan.timing.hold_s": hold + 0.5}))
    k_pde = [int(np.argmax(np.diff(p.phi_r_rad[:, 0]) < 0)) for p in (a, b)]  # eq. 2, first opening step
    assert k_pde[1] - k_pde[0] == 50


def test_a_varied_value_is_validated_as_in_a_file() -> None:
    source = read_scenario_file(SCENARIOS / "scenario-1.yaml")
    with pytest.raises(
        ScenarioError,
        match=r"--vary: gripper\.controller\.pump_min_command: expected a number "
        r"<= 1\.0",
    ):
        source.scenario({"gripper.controller.pump_min_command": 1.5})
    with pytest.raises(ScenarioError, match=r"object\.radius_cm: expected a positive number"):
        source.scenario({"object.radius_cm": -1.0})


@pytest.mark.parametrize(
    ("key", "near"),
    [
        ("x_cm", "object.x_cm"),
        ("coordinaton.params.M_hold", "coordination.params.M_hold"),
        ("gripper.controller.pump_gain", "pump_proportional_gain"),
        ("name", "sweepable: "),
    ],
)
def test_unknown_vary_key_is_exit_2_with_the_nearest(
    key: str, near: str, capsys: pytest.CaptureFixture
) -> None:
    assert cli.main(["sweep", str(SCENARIOS / "scenario-1.yaml"), "--vary", f"{key}=0,1"]) == 2
    err = capsys.readouterr().err
    assert "is not a numeric key of the scenario" in err
    assert near in err


def test_list_keys(capsys: pytest.CaptureFixture) -> None:
    assert cli.main(["sweep", str(SCENARIOS / "scenario-1.yaml"), "--list-keys"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert any(line.startswith("coordination.params.M_hold ") and line.endswith("0.01") for line in out)
    assert any(line.startswith("gripper.controller.pump_integral_gain_per_s ") for line in out)


# -- parameters across include ------------------------------------------------------------------------
def _scenario(tmp_path: Path, body: str) -> Path:
    p = tmp_path / "s.yaml"
    p.write_text(f"include: {SCENARIOS / 'scenario-1.yaml'}\n{body}", encoding="utf-8")
    return p


def test_a_switch_of_rules_starts_from_their_own_defaults(tmp_path: Path) -> None:
    sc = load_scenario(_scenario(tmp_path, f"coordination:\n  net: {LEAD}\n"))  # common.yaml: M_hold 0.01
    assert sc.coordination is not None
    assert sc.coordination.rules is None
    assert sc.coordination.params == ()
    sc = load_scenario(_scenario(tmp_path, f"coordination:\n  net: {NOWAIT}\n  params: {{t_wait: 0.5}}\n"))
    assert sc.coordination is not None
    assert sc.coordination.params_dict == {"t_wait": 0.5}  # M_hold is not inherited from other rules


def test_same_rules_merge_params_and_empty_params_clear_them(tmp_path: Path) -> None:
    sc = load_scenario(_scenario(tmp_path, "coordination:\n  params: {t_wait: 0.5}\n"))
    assert sc.coordination is not None
    assert sc.coordination.params_dict == {"M_hold": 0.01, "t_wait": 0.5}
    for empty in ("{}", "null"):
        sc = load_scenario(_scenario(tmp_path, f"coordination:\n  params: {empty}\n"))
        assert sc.coordination is not None
        assert sc.coordination.params == ()


def test_an_undeclared_param_in_the_scenario_itself_is_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    path = _scenario(tmp_path, f"coordination:\n  net: {LEAD}\n  params: {{M_hodl: 0.01}}\n")
    assert cli.main(["simulate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "coordination.params.M_hodl: unknown parameter of rules 'lead'" in err


def test_gripper_sections_in_a_scenario(tmp_path: Path) -> None:
    sc = load_scenario(_scenario(tmp_path, "gripper:\n  controller:\n    pump_integral_gain_per_s: 3.0\n"))
    assert sc.gripper_source.controller.pump_integral_gain_per_s == 3.0
    with pytest.raises(ScenarioError, match=r"gripper\.controller\.pump_gian: unknown key"):
        load_scenario(_scenario(tmp_path, "gripper:\n  controller:\n    pump_gian: 3.0\n"))


# -- the feedback's two kinds -------------------------------------------------------------------------
def test_feedback_tells_never_grasped_from_lost_after_the_grasp() -> None:
    sc = load_scenario(SCENARIOS / "scenario-1.yaml")
    never = run(load_scenario(SCENARIOS / "scenario-2.yaml"), True)  # out of reach: no contact at all
    assert never.metrics.feedback_kind == "phase3_not_reached"
    assert not any(all(p == 3 for p in r.phases) for r in never.trace.records)
    lost = run(sc.with_object(y_cm=7.3), True)  # squeezed out of the fingertips after phase 3
    k = next(e.k for e in lost.trace.events if e.kind == "phase3_not_reached")
    assert any(all(p == 3 for p in r.phases) for r in lost.trace.records if r.k <= k)
    assert lost.metrics.feedback_kind == "contact_lost"
    assert lost.to_dict()["feedback_kind"] == "contact_lost"


# -- the summary against the CSV ----------------------------------------------------------------------
def _q(values: list[float]) -> tuple[float, float]:
    q = statistics.quantiles(values, n=4, method="inclusive") if len(values) > 1 else [values[0]] * 3
    return statistics.median(values), q[2] - q[0]


def test_summary_arithmetic_against_the_csv(tmp_path: Path) -> None:
    out = tmp_path / "s.csv"
    code = cli.main(
        [
            "sweep",
            str(SCENARIOS / "scenario-5.yaml"),
            "--vary",
            "object.x_cm=-0.3,0,0.2",
            "--vary",
            "coordination.params.M_hold=0.01,0.02",
            "--variant",
            f"paper={NETS / 'grasp.pn'}",
            "--variant",
            f"nowait={NOWAIT}",
            "--csv",
            str(out),
            "--plot",
            str(tmp_path / "s.png"),
            "--summary",
            str(tmp_path / "s.json"),
            "--quiet",
            "--jobs",
            "2",
        ]
    )
    assert code == 0
    with out.open(encoding="utf-8") as f:
        table = list(csv.DictReader(f))
    assert len(table) == 6 * 3
    assert {r["variant"] for r in table} == {"paper", "nowait", "baseline"}
    assert list(table[0])[:2] == ["object.x_cm", "coordination.params.M_hold"]
    summary = {
        v["name"]: v for v in json.loads((tmp_path / "s.json").read_text(encoding="utf-8"))["variants"]
    }
    truth = {"True": True, "False": False}
    for name, v in summary.items():
        every = [r for r in table if r["variant"] == name]
        assert v["runs"] == len(every) == 6
        rows = [r for r in every if truth[r["valid"]]]  # the others are counted apart
        assert v["invalid"] == len(every) - len(rows)
        assert v["aim"] == sum(truth[r["complete"]] for r in rows)
        assert v["grasped"] == sum(truth[r["grasped"]] for r in rows)
        lost = [
            r
            for r in rows
            if not truth[r["grasped"]] and (float(r["held_s"]) < 1.0 or r["lift_held"] == "False")
        ]
        assert v["missed_alarms"] == sum(not truth[r["phase3_not_reached"]] for r in lost)  # min_hold_s 1 s
        assert v["through_phase4"] == sum("4" in r["phases"].split() for r in rows)
        for m in ("moved_cm", "Q_e", "n_uV", "n_uP", "valve_open_s", "Q_e_rms", "pump_reversals_per_s"):
            med, iqr = _q([float(r[m]) for r in rows])
            assert math.isclose(v["median"][m], med, rel_tol=1e-4, abs_tol=1e-5), (name, m)
            assert math.isclose(v["iqr"][m], iqr, rel_tol=1e-4, abs_tol=1e-5), (name, m)
    # paired counts: the same points, both reaching the aim, movement lower / higher / within 0.001 cm
    point = lambda r: (r["object.x_cm"], r["coordination.params.M_hold"])  # noqa: E731
    paper = {point(r): r for r in table if r["variant"] == "paper"}
    base = {point(r): r for r in table if r["variant"] == "baseline"}
    both = [p for p in paper if truth[paper[p]["complete"]] and truth[base[p]["complete"]]]
    d = [float(paper[p]["moved_cm"]) - float(base[p]["moved_cm"]) for p in both]
    vs = summary["paper"]["vs"]["baseline"]
    assert vs["both_aim"] == len(both)
    assert (vs["better"], vs["worse"], vs["equal"]) == (
        sum(x < -1e-3 for x in d),
        sum(x > 1e-3 for x in d),
        sum(abs(x) <= 1e-3 for x in d),
    )
    assert vs["aim_only"] == sum(
        truth[paper[p]["complete"]] and not truth[base[p]["complete"]] for p in paper
    )


def test_sweep_rows_in_grid_order_with_the_baseline_once_per_point() -> None:
    run_ = run_sweep(
        SCENARIOS / "scenario-1.yaml",
        [parse_vary("object.x_cm=0,0.2")],
        jobs=1,
        variants=[VariantSpec("a", NETS / "grasp.pn"), VariantSpec("b", NOWAIT)],
    )
    assert [(r["vary"]["object.x_cm"], r["variant"]) for r in run_.rows] == [
        (0.0, "a"),
        (0.0, "b"),
        (0.0, "baseline"),
        (0.2, "a"),
        (0.2, "b"),
        (0.2, "baseline"),
    ]
    assert [c.spec.name for c in run_.variants] == ["a", "b"]
    assert not run_.skipped


def test_invalid_runs_are_counted_apart_and_missed_alarms_are_lost_objects() -> None:
    from petrigrasp.grasp.summary import summarize

    def row(
        x: float, moved: float, valid: bool = True, grasped: bool = True, held: float = 1.9, lift: bool = True
    ) -> dict:
        return {
            "scenario": "s",
            "variant": "a",
            "net": "n",
            "net_file": "n.pn",
            "rules": "r",
            "coordination": True,
            "vary": {"object.x_cm": x},
            "phases": [1, 3, 5],
            "complete": True,
            "grasped": grasped,
            "phase3_not_reached": False,
            "false_alarm": False,
            "moved_cm": moved,
            "n_uP": 10,
            "n_uV": 200,
            "Q_e": 2.0,
            "valve_open_s": 2.0,
            "Q_e_rms": 0.08,
            "pump_reversals_per_s": 3.0,
            "valid": valid,
            "held_s": held,
            "outcome": {"min_hold_s": 1.0},
            "lift": {"held": lift},
            "error": None,
        }

    rows = [
        row(0.0, 0.1),
        row(0.1, 0.3),
        row(0.2, 9.0, valid=False, grasped=False),
        row(0.3, 0.2, grasped=False, held=0.4),  # never held long enough, no feedback: missed
        row(0.4, 0.2, grasped=False, lift=False),  # lost when lifted, no feedback: missed
        row(0.5, 0.2, grasped=False),
    ]  # held, but not released at the end: not a missed alarm
    v = summarize(rows)["variants"][0]
    assert (v["runs"], v["invalid"], v["aim"], v["grasped"], v["missed_alarms"]) == (6, 1, 5, 2, 2)
    assert v["median"]["moved_cm"] == 0.2  # of the five valid runs: 0.1, 0.2, 0.2, 0.2, 0.3
