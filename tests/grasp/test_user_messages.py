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
    assert code == 2 and "a net file, not a scenario" in err and "petrigrasp check" in err
    assert "YAML" not in err


def test_a_tiny_budget_is_shown_with_its_digits(capsys: pytest.CaptureFixture) -> None:
    code, err = _run(["simulate", str(SCENARIOS / "scenario-1.yaml"), "--time-budget", "0.001"], capsys)
    assert code == 3
    least = re.search(r"at least ([0-9.,]+) s, more than the time budget of ([0-9.]+) s", err)
    assert least is not None and float(least.group(1)) > 0 and least.group(2) == "0.001"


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
    assert code == 3 and "gripper.joint_defaults.inertia_kg_m2" in err and "object.mass_kg" not in err


def test_a_light_stiff_object_is_blamed_on_its_mass(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = tmp_path / "light.yaml"
    f.write_text(
        f"include: {SCENARIOS / 'scenario-1.yaml'}\nobject:\n  mass_kg: 1.0e-9\n  k_F_N_per_m: 1.0e+7\n",
        encoding="utf-8",
    )
    code, err = _run(["simulate", str(f), "--time-budget", "1"], capsys)
    assert code == 3 and "object.k_F_N_per_m over object.mass_kg" in err


def test_every_command_says_what_it_wrote(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    trace, fig = tmp_path / "t.csv", tmp_path / "f.png"
    code, err = _run(
        ["simulate", str(SCENARIOS / "scenario-1.yaml"), "--trace", str(trace), "--plot", str(fig)], capsys
    )
    assert code == 0 and err == f"wrote {trace}, {fig}\n" and trace.exists() and fig.exists()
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
    assert code == 0 and err == f"wrote 2 figures in {figures} and {tmp_path / 's.md'}\n"
    assert len(list(figures.glob("*.png"))) == 2
    dot = tmp_path / "n.dot"
    code, err = _run(["check", str(NETS / "grasp.pn"), "--dot", str(dot)], capsys)
    assert code == 0 and err == f"wrote {dot} and {tmp_path / 'n.rg.dot'}\n"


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
    assert code == 2 and time.perf_counter() - started < 30
    first = err.splitlines()[0]
    assert first == ("petrigrasp: connecting to the scheduler at tcp://127.0.0.1:9 (waiting up to 1 s: "
                     "--connect-timeout)")
    assert "cannot reach the scheduler within 1 s" in err and not (tmp_path / "s.csv").exists()
