"""Scenario YAML: the six Table II files load; bad files are rejected with the file, the key path, what was
expected and what was found (a table of labelled cases)."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from petrigrasp.grasp.scenario import ScenarioError, load_scenario

ROOT = Path(__file__).resolve().parents[2]
SCEN = ROOT / "scenarios"
TABLE_II = {
    1: (1.5, 0.0, 4.75),
    2: (1.5, -0.75, 9.0),
    3: (2.25, 0.0, 4.75),
    4: (1.125, 0.0, 4.75),
    5: (1.275, -0.25, 4.75),
    6: (2.25, 0.25, 4.75),
}


@pytest.mark.parametrize("n", range(1, 7))
def test_the_six_scenarios_are_table_ii(n: int) -> None:
    s = load_scenario(SCEN / f"scenario-{n}.yaml")
    assert s.name == f"scenario-{n}"
    assert s.paper_scenario == n
    assert (s.object.radius_cm, s.object.x_cm, s.object.y_cm) == TABLE_II[n]
    # one parameter set: everything but the real object is shared
    assert (s.planned_object.radius_cm, s.planned_object.x_cm, s.planned_object.y_cm) == (1.5, 0.0, 4.75)
    ref = load_scenario(SCEN / "scenario-1.yaml")
    assert (
        s.gripper,
        s.sample_time_s,
        s.duration_s,
        s.plan_timing,
        s.coordination,
        s.baseline,
        s.K_R_rad_per_Nm,
        s.contact_sensing,
    ) == (
        ref.gripper,
        ref.sample_time_s,
        ref.duration_s,
        ref.plan_timing,
        ref.coordination,
        ref.baseline,
        ref.K_R_rad_per_Nm,
        ref.contact_sensing,
    )
    assert s.coordination is not None
    assert s.coordination.path.name == "grasp.pn"
    assert s.baseline.path.name == "uncoordinated.pn"


GOOD = """\
include: common.yaml
object:
  radius_cm: 1.5
  x_cm: 0.0
  y_cm: 4.75
"""


def _common(tmp: Path) -> None:
    text = (SCEN / "common.yaml").read_text(encoding="utf-8").replace("../nets/", f"{ROOT}/nets/")
    (tmp / "common.yaml").write_text(text, encoding="utf-8")


# label -> (scenario text, substrings the message must contain)
BAD = {
    "wrong type": (
        GOOD.replace("radius_cm: 1.5", "radius_cm: 1.5cm"),
        ["object.radius_cm: expected a positive number, got '1.5cm'"],
    ),
    "unknown key with did-you-mean": (
        GOOD.replace("radius_cm", "radus_cm"),
        ["object.radus_cm: unknown key", "did you mean 'radius_cm'?"],
    ),
    "unknown top-level key": (
        GOOD + "cordination: none\n",
        ["cordination: unknown key", "did you mean 'coordination'?"],
    ),
    "missing key": (GOOD.replace("  y_cm: 4.75\n", ""), ["object: missing key 'y_cm'"]),
    "NaN": (GOOD.replace("x_cm: 0.0", "x_cm: .nan"), ["object.x_cm: expected a finite number, got nan"]),
    "negative radius": (
        GOOD.replace("radius_cm: 1.5", "radius_cm: -1.5"),
        ["object.radius_cm: expected a positive number, got -1.5"],
    ),
    "boolean for a number": (
        GOOD.replace("x_cm: 0.0", "x_cm: yes"),
        ["object.x_cm: expected a number, got true (a boolean)"],
    ),
    "include not found": (GOOD.replace("common.yaml", "comon.yaml"), ["include: no such file 'comon.yaml'"]),
    "not a mapping": ("- 1\n- 2\n", ["expected a mapping of keys at the top level, got a list"]),
    "bad YAML": (GOOD + "object: [\n", ["not valid YAML"]),
    "duplicate key": (GOOD + "object:\n  radius_cm: 2\n", ["duplicate key 'object'"]),
    "net file not found": (GOOD + "coordination:\n  net: nowhere.pn\n", ["coordination.net: no such file"]),
    "unknown rules parameter": (
        GOOD + "baseline:\n  params:\n    M_hld: 0.01\n",
        ["baseline.params.M_hld: unknown parameter", "did you mean 'M_hold'?"],
    ),
    "sign constraint of the rules": (
        GOOD + "coordination:\n  params:\n    M_hold: -0.01\n",
        ["coordination.params", "M_hold > 0"],
    ),
    "contact sensing": (
        GOOD + "gripper:\n  contact_sensing: modle\n",
        ["gripper.contact_sensing: expected 'model' or 'ideal', got 'modle'", "did you mean 'model'?"],
    ),
    "K_R zero": (GOOD + "metrics:\n  K_R_rad_per_Nm: 0\n", ["metrics.K_R_rad_per_Nm: expected a positive"]),
    "paper scenario": (GOOD + "paper_scenario: 7\n", ["paper_scenario: expected an integer 1..6"]),
    "unknown timing key": (
        GOOD + "plan:\n  timing:\n    hold: 1.0\n",
        ["plan.timing.hold: unknown key", "did you mean 'hold_s'?"],
    ),
    # the object must start clear of the open hand: what overlaps what, and by how much
    "object overlaps both open fingers": (
        GOOD.replace("radius_cm: 1.5", "radius_cm: 3.2"),
        [
            "object: the object (radius 3.2 cm at (0, 4.75) cm) overlaps the open thumb by 0.20 cm and "
            "the open forefinger by 0.20 cm at the start"
        ],
    ),
    "object overlaps one open finger": (
        GOOD.replace("radius_cm: 1.5", "radius_cm: 1.0").replace("x_cm: 0.0", "x_cm: 2.5"),
        ["overlaps the open forefinger by 0.50 cm at the start"],
    ),
    "object overlaps the palm": (
        GOOD.replace("y_cm: 4.75", "y_cm: 1.0"),
        ["object: the object (radius 1.5 cm at (0, 1) cm) overlaps the palm by 0.50 cm"],
    ),
    "planned object overlaps": (
        GOOD + "plan:\n  object:\n    radius_cm: 3.5\n",
        ["plan.object: the object (radius 3.5 cm at (0, 4.75) cm) overlaps the open thumb by 0.50 cm"],
    ),
    "outcome typo": (
        GOOD + "outcome:\n  min_force: 1\n",
        ["outcome.min_force: unknown key", "did you mean 'min_force_N'?"],
    ),
    "outcome not positive": (
        GOOD + "outcome:\n  min_hold_s: 0\n",
        ["outcome.min_hold_s: expected a positive"],
    ),
    "over an unknown finger": (
        GOOD + "coordination:\n  over: [thumb, forefingr]\n",
        ["coordination.over: 'forefingr' is neither a finger nor a joint", "did you mean 'forefinger'?"],
    ),
    "over and participating": (
        GOOD + "baseline:\n  over: gripper\n  participating: [thumb, forefinger]\n",
        ["baseline.over: give either 'over'"],
    ),
    "over a bad value": (
        GOOD + "coordination:\n  over: all\n",
        ["coordination.over: expected 'gripper' or a list"],
    ),
}


@pytest.mark.parametrize("label", sorted(BAD))
def test_bad_scenario_files(tmp_path: Path, label: str) -> None:
    text, expected = BAD[label]
    _common(tmp_path)
    f = tmp_path / "bad.yaml"
    f.write_text(text, encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(f)
    msg = info.value.message
    for part in expected:
        assert part in msg, f"{label}: {part!r} not in {msg!r}"
    assert info.value.exit_code == 2


def test_errors_name_the_file_and_line_the_key_came_from(tmp_path: Path) -> None:
    _common(tmp_path)
    f = tmp_path / "bad.yaml"
    f.write_text(GOOD.replace("radius_cm: 1.5", "radius_cm: 1.5cm"), encoding="utf-8")
    with pytest.raises(ScenarioError, match=rf"^{f.resolve()}:3: object.radius_cm"):
        load_scenario(f)
    # a bad value in the included file names the included file
    common = tmp_path / "common.yaml"
    text = common.read_text(encoding="utf-8").replace("K_R_rad_per_Nm: 10.0", "K_R_rad_per_Nm: ten")
    common.write_text(text, encoding="utf-8")
    f.write_text(GOOD, encoding="utf-8")
    with pytest.raises(
        ScenarioError,
        match=r"common\.yaml:\d+: metrics.K_R_rad_per_Nm: expected a positive "
        r"number, got 'ten'",
    ):
        load_scenario(f)


def test_missing_scenario_file(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load_scenario(tmp_path / "nope.yaml")


def test_include_cycle(tmp_path: Path) -> None:
    (tmp_path / "a.yaml").write_text("include: b.yaml\n", encoding="utf-8")
    (tmp_path / "b.yaml").write_text("include: a.yaml\n", encoding="utf-8")
    with pytest.raises(ScenarioError, match="include each other"):
        load_scenario(tmp_path / "a.yaml")


def test_overrides_merge_key_by_key(tmp_path: Path) -> None:
    _common(tmp_path)
    f = tmp_path / "s.yaml"
    f.write_text(
        GOOD
        + textwrap.dedent("""\
        gripper:
          contact_sensing: ideal
        plan:
          timing:
            over_close_deg: 6.0
        """),
        encoding="utf-8",
    )
    s = load_scenario(f)
    assert s.contact_sensing == "ideal"
    assert s.gripper == "two-finger"  # parameters kept from common
    assert s.duration_s == 3.73
    assert s.planned_object.radius_cm == 1.5
    assert dict(s.plan_timing)["over_close_rad"] == pytest.approx(0.10471975511965977)


def test_a_net_over_the_five_finger_hand(tmp_path: Path) -> None:
    """``over: gripper`` instantiates the template over every joint; finger names give their joints; the
    net written over (thumb, forefinger) does not fit the 15-joint hand without it."""
    _common(tmp_path)
    five = GOOD + "gripper:\n  parameters: five-finger\n"
    f = tmp_path / "five.yaml"
    f.write_text(five, encoding="utf-8")
    with pytest.raises(
        ScenarioError,
        match=r"the net's joints thumb, forefinger are not joints of the "
        r"gripper.*'over: gripper'",
    ):
        load_scenario(f)
    f.write_text(
        five + "coordination:\n  over: gripper\nbaseline:\n  over: [thumb, little_1]\n", encoding="utf-8"
    )
    s = load_scenario(f)
    assert s.coordination is not None
    assert len(s.coordination.joints or ()) == 15
    assert s.coordination.joints is not None
    assert s.coordination.joints[:4] == ("thumb_1", "thumb_2", "thumb_3", "forefinger_1")
    assert s.baseline.joints == ("thumb_1", "thumb_2", "thumb_3", "little_1")
    from petrigrasp.grasp.scenario import load_net_ref

    net, _ = load_net_ref(s.coordination)
    assert net.joints == s.coordination.joints
    assert len(net.places) == 5 * 15 + 1


def test_overlap_in_a_sweep_is_refused_before_any_run(capsys: pytest.CaptureFixture) -> None:
    from petrigrasp import cli

    code = cli.main(
        ["sweep", str(SCEN / "scenario-1.yaml"), "--vary", "object.radius_cm=1.5:3.3:2", "--quiet"]
    )
    err = capsys.readouterr().err
    assert code == 2
    assert (
        "grid point object.radius_cm=3.3: --vary: object: the object (radius 3.3 cm at (0, 4.75) cm) "
        "overlaps "
        "the open thumb by 0.30 cm"
    ) in err


def test_overlap_exits_2_from_simulate(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from petrigrasp import cli

    _common(tmp_path)
    f = tmp_path / "wedged.yaml"
    f.write_text(GOOD.replace("y_cm: 4.75", "y_cm: 1.0"), encoding="utf-8")
    assert cli.main(["simulate", str(f)]) == 2
    err = capsys.readouterr().err
    assert f"{f.resolve()}:2: object: the object" in err
    assert "overlaps the palm by 0.50 cm" in err
