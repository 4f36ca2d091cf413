"""Messages a new user meets: each names what to do, with the flag, key or command that does it."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from petrigrasp import cli
from tests.paths import NETS, SCENARIOS


def _run(argv: list[str], capsys: pytest.CaptureFixture) -> tuple[int, str]:
    code = cli.main(argv)
    return code, capsys.readouterr().err


@pytest.mark.parametrize("command", ["simulate", "compare"])
def test_a_net_file_given_as_a_scenario_says_what_it_is(command: str, capsys: pytest.CaptureFixture) -> None:
    code, err = _run([command, str(NETS / "grasp.pn")], capsys)
    assert code == 2
    assert "a net file, not a scenario" in err
    assert "petrigrasp check" in err
    assert "YAML" not in err


def test_a_tiny_budget_is_shown_with_its_digits(capsys: pytest.CaptureFixture) -> None:
    code, err = _run(["simulate", str(SCENARIOS / "scenario-1.yaml"), "--time-budget", "0.001"], capsys)
    assert code == 3
    least = re.search(r"at least ([0-9.,]+) s, more than the time budget of ([0-9.]+) s", err)
    assert least is not None
    assert float(least.group(1)) > 0
    assert least.group(2) == "0.001"


def test_a_tiny_finger_inertia_is_blamed_on_the_inertia(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    # a finger of 1e-12 kg m^2: the contact's stiffness over that inertia sets the step, not the object's mass
    f = tmp_path / "tiny.yaml"
    f.write_text(
        f"include: {SCENARIOS / 'scenario-1.yaml'}\ngripper:\n  joint_defaults:\n"
        "    inertia_kg_m2: 1.0e-12\n",
        encoding="utf-8",
    )
    code, err = _run(["simulate", str(f), "--time-budget", "1"], capsys)
    assert code == 3
    assert "gripper.joint_defaults.inertia_kg_m2" in err
    assert "object.mass_kg" not in err


def test_a_light_stiff_object_is_blamed_on_its_mass(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = tmp_path / "light.yaml"
    f.write_text(
        f"include: {SCENARIOS / 'scenario-1.yaml'}\nobject:\n  mass_kg: 1.0e-9\n  k_F_N_per_m: 1.0e+7\n",
        encoding="utf-8",
    )
    code, err = _run(["simulate", str(f), "--time-budget", "1"], capsys)
    assert code == 3
    assert "object.k_F_N_per_m over object.mass_kg" in err


def test_every_command_says_what_it_wrote(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    trace, fig = tmp_path / "t.csv", tmp_path / "f.png"
    code, err = _run(
        ["simulate", str(SCENARIOS / "scenario-1.yaml"), "--trace", str(trace), "--plot", str(fig)], capsys
    )
    assert code == 0
    assert err == f"wrote {trace}, {fig}\n"
    assert trace.exists()
    assert fig.exists()
    figures = tmp_path / "figs"
    code, err = _run(
        [
            "compare",
            str(SCENARIOS / "scenario-2.yaml"),
            "--plot-dir",
            str(figures),
            "--summary",
            str(tmp_path / "s.md"),
        ],
        capsys,
    )
    assert code == 0
    assert err == f"wrote 2 figures in {figures} and {tmp_path / 's.md'}\n"
    assert len(list(figures.glob("*.png"))) == 2
    dot = tmp_path / "n.dot"
    code, err = _run(["check", str(NETS / "grasp.pn"), "--dot", str(dot)], capsys)
    assert code == 0
    assert err == f"wrote {dot} and {tmp_path / 'n.rg.dot'}\n"


def test_a_scheduler_that_does_not_answer_is_said_at_once_and_given_up_on(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    import time

    started = time.perf_counter()
    code, err = _run(
        [
            "sweep",
            str(SCENARIOS / "scenario-1.yaml"),
            "--vary",
            "object.x_cm=0",
            "--scheduler",
            "tcp://127.0.0.1:9",
            "--connect-timeout",
            "1",
            "--csv",
            str(tmp_path / "s.csv"),
            "--quiet",
        ],
        capsys,
    )
    assert code == 2
    assert time.perf_counter() - started < 30
    first = err.splitlines()[0]
    assert first == (
        "petrigrasp: connecting to the scheduler at tcp://127.0.0.1:9 (waiting up to 1 s: --connect-timeout)"
    )
    assert "cannot reach the scheduler within 1 s" in err
    assert not (tmp_path / "s.csv").exists()


def test_a_plan_of_a_million_seconds_is_refused_before_it_is_allocated(tmp_path: Path) -> None:
    """The plan's length follows from its timing: refused (exit 2, naming plan.timing) within a 1.5 GiB
    address space, where its arrays (3.9 GB at t_a = 10 ms) could not even be allocated."""
    import resource
    import subprocess
    import sys

    f = tmp_path / "long.yaml"
    f.write_text(
        f"include: {SCENARIOS / 'scenario-1.yaml'}\nplan:\n  duration_s: null\n  timing:\n"
        "    start_s: 1.0e+6\n",
        encoding="utf-8",
    )

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (3 << 29, 3 << 29))

    done = subprocess.run(
        [sys.executable, "-m", "petrigrasp", "simulate", str(f)],
        capture_output=True,
        text=True,
        preexec_fn=cap,
        timeout=120,
    )
    assert done.returncode == 2, done.stderr
    assert "plan.timing: the plan lasts 1,000,003.5 s" in done.stderr
    assert "Traceback" not in done.stderr


def _odd(tmp_path: Path) -> Path:
    # M_hold of 10 Nm: 33 times what an actuator gives at 6 bar (6e5 Pa x 5e-7 m^3/rad = 0.3 Nm);
    # a radius of 0.13 mm: no cylinder the fingers close on
    f = tmp_path / "odd.yaml"
    f.write_text(
        f"include: {SCENARIOS / 'scenario-1.yaml'}\ncoordination:\n  params:\n    M_hold: 10\n"
        "object:\n  radius_cm: 0.01275\n  x_cm: 0\n  y_cm: 4.75\n",
        encoding="utf-8",
    )
    return f


def test_implausible_values_are_warned_and_refused_with_strict(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    f = _odd(tmp_path)
    code, err = _run(["simulate", str(f), "--strict"], capsys)
    assert code == 2
    assert "object.radius_cm = 0.01275 lies outside its plausible range 0.5 to 5" in err
    assert "(and 1 more)" in err
    assert "--strict" in err
    code, err = _run(["simulate", str(f), "--format", "json"], capsys)
    warnings = [line for line in err.splitlines() if line.startswith("petrigrasp: warning:")]
    assert code == 0
    assert len(warnings) == 2
    assert "coordination.params.M_hold = 10 lies outside its plausible range -0.3 to 0.3" in warnings[1]
    for shipped in ("scenario-1", "scenario-5", "five-finger-3"):  # the shipped scenarios are plausible
        code, err = _run(
            ["simulate", str(SCENARIOS / f"{shipped}.yaml"), "--strict", "--trace", str(tmp_path / "t.csv")],
            capsys,
        )
        assert code == 0
        assert "warning" not in err


def test_a_sweep_warns_once_per_implausible_value_and_strict_refuses_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    out = tmp_path / "s.csv"
    argv = [
        "sweep",
        str(SCENARIOS / "scenario-1.yaml"),
        "--vary",
        "coordination.params.M_hold=0.01,0.5",
        "--vary",
        "object.x_cm=0,0.1",
        "--csv",
        str(out),
        "--quiet",
        "--jobs",
        "1",
    ]
    code, err = _run([*argv, "--strict"], capsys)
    assert code == 2
    assert "coordination.params.M_hold = 0.5" in err
    assert not out.exists()
    code, err = _run(argv, capsys)
    assert code == 0
    assert err.count("coordination.params.M_hold = 0.5 lies outside") == 1
