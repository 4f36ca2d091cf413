"""The command line as a user meets it: exit codes, messages without tracebacks, JSON keys."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from petrigrasp.cli.main import main
from tests.paths import MCC


def run(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "petrigrasp", *args], capture_output=True, text=True, timeout=120, env=env
    )


def write(tmp_path: Path, name: str, text: str) -> str:
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_syntax_error_exits_2_with_position_and_no_traceback(tmp_path: Path) -> None:
    f = write(tmp_path, "bad.pn", "net a\n  place p\n  trans t p -> p\nend\n")
    r = run("check", f)
    assert r.returncode == 2
    assert f"{f}:3:11: unexpected 'p'" in r.stderr
    assert "^" in r.stderr
    assert "Traceback" not in r.stderr


def test_missing_file_exits_2(tmp_path: Path) -> None:
    r = run("check", str(tmp_path / "nothere.pn"))
    assert r.returncode == 2
    assert "no such file" in r.stderr
    assert "Traceback" not in r.stderr


def test_bad_pnml_exits_2(tmp_path: Path) -> None:
    f = write(tmp_path, "bad.pnml", "<pnml><net id='n' type='x'><page id='g'><place id='p'/>")
    r = run("check", f)
    assert r.returncode == 2
    assert "bad.pnml" in r.stderr
    assert "Traceback" not in r.stderr


def test_deadlock_exits_1_with_a_replayable_witness(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    # a -> b -> c, and c enables nothing: one dead marking {c}, reached by "t u"
    f = write(tmp_path, "chain.pn", "net chain place a = 1, b, c trans t: a -> b trans u: b -> c end")
    code = main(["check", f, "--format", "json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 1
    assert d["state_space"]["states"] == 3
    assert d["state_space"]["edges"] == 2
    assert d["deadlock"]["found"] is True
    assert d["deadlock"]["dead_markings"] == 1
    assert d["deadlock"]["witness"] == {"marking": {"c": 1}, "sequence": ["t", "u"]}
    assert d["violations"][0]["property"] == "deadlock-free"


def test_declared_final_marking_is_not_a_violation(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = write(tmp_path, "chain.pn", "net chain place a = 1, b, c trans t: a -> b trans u: b -> c final c end")
    assert main(["check", f, "--format", "json"]) == 0
    d = json.loads(capsys.readouterr().out)
    # the one dead marking {c} is declared final: counted, but not a deadlock
    assert d["deadlock"] == {"found": False, "dead_markings": 1, "unexpected": 0, "witness": None}


def test_unbounded_net_is_answered_by_coverability(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    # t moves the token and doubles in 'heap': heap grows without bound
    f = write(tmp_path, "grow.pn", "net grow place a = 1, heap trans t: a -> a, heap end")
    code = main(["check", f, "--max-states", "50", "--format", "json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 1
    assert d["bounded"] is False
    assert d["unbounded_places"] == ["heap"]
    assert d["violations"][0]["property"] == "bounded"


def test_budget_on_a_large_bounded_net_exits_3(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    # 8 independent toggles: 2**8 = 256 states; inhibitor arcs make Karp-Miller inapplicable
    decl = " ".join(f"trans up{i}: off{i} -> on{i} trans down{i}: on{i} -> off{i}" for i in range(8))
    places = ", ".join(f"off{i} = 1, on{i}" for i in range(8))
    f = write(tmp_path, "toggles.pn", f"net toggles place {places}, z {decl} trans g: z?-1 -> end")
    assert main(["check", f, "--max-states", "100"]) == 3
    out = capsys.readouterr().out
    assert "BUDGET EXHAUSTED" in out
    assert "100" in out


def test_require_unknown_property_is_bad_input(tmp_path: Path) -> None:
    f = write(tmp_path, "a.pn", "net a place p end")
    r = run("check", f, "--require", "lively")
    assert r.returncode == 2
    assert "unknown property 'lively'" in r.stderr
    assert "did you mean 'live'" in r.stderr


def test_json_keys_of_design_section_8(capsys: pytest.CaptureFixture) -> None:
    main(["check", str(MCC / "ERK-PT-000001.pnml"), "--format", "json"])
    d = json.loads(capsys.readouterr().out)
    for key in (
        "net",
        "places",
        "transitions",
        "state_space",
        "deadlock",
        "quasi_live",
        "live",
        "one_safe",
        "stable_marking",
        "reversible",
        "dead_transitions",
        "place_bounds",
    ):
        assert key in d
    assert set(d["state_space"]) == {"states", "edges", "max_tokens_place", "max_tokens_marking"}
    assert set(d["deadlock"]) >= {"found", "witness"}


def test_markdown_report_and_dot_files(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = write(tmp_path, "chain.pn", "net chain place a = 1, b, c trans t: a -> b trans u: b -> c end")
    dot = tmp_path / "chain.dot"
    main(["check", f, "--format", "markdown", "--dot", str(dot)])
    md = capsys.readouterr().out
    assert md.startswith("# Reachability analysis of `chain`")
    assert "| deadlock | yes" in md
    assert "digraph" in dot.read_text()
    rg = (tmp_path / "chain.rg.dot").read_text()
    assert rg.count("->") == 2
    assert "fillcolor" in rg  # two firings; the dead marking highlighted


def test_convert_round_trip(tmp_path: Path) -> None:
    src = write(tmp_path, "n.pn", "net n place a = 2, b, c trans t: a*2, c?-1 -> b end")
    out = tmp_path / "n.pnml"
    assert main(["convert", src, str(out)]) == 0
    from petrigrasp.dsl import load
    from petrigrasp.io.pnml import read_pnml

    assert read_pnml(out) == load(src)


def test_process_exit_keeps_exit_code_and_whole_output(tmp_path: Path) -> None:
    """The console entry skips the interpreter's teardown: the exit code and every byte of a large
    report (piped, so block-buffered) must still come out, and writing to a reader that quit is quiet."""
    import os

    buffered = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    f = write(tmp_path, "chain.pn", "net chain place a = 1, b, c trans t: a -> b trans u: b -> c end")
    r = run("check", f, "--format", "json", env=buffered)
    assert r.returncode == 1
    assert r.stdout.endswith("}\n")
    assert json.loads(r.stdout)["deadlock"]["found"]
    names = {f"p{i}" for i in range(3000)}
    big = write(
        tmp_path,
        "wide.pn",
        f"net wide place {', '.join(f'{p} = 1' for p in sorted(names))} trans t: p0 -> p0 end",
    )
    r = run("check", big, "--format", "json", env=buffered)
    assert r.returncode == 0, r.stderr
    assert r.stdout.endswith("}\n")
    assert len(r.stdout) > 65536
    assert set(json.loads(r.stdout)["place_bounds"]) == names
    head = subprocess.run(
        f"{sys.executable} -m petrigrasp check {big} --format json | head -c 100",
        shell=True,
        capture_output=True,
        text=True,
        timeout=120,
        env=buffered,
    )
    assert len(head.stdout) == 100
    assert "Traceback" not in head.stderr
    assert "Exception" not in head.stderr


@pytest.mark.parametrize(
    "argv",
    [
        ["check", "net.pnml", "--format", "json", "--max-states", "10", "--require", "live"],
        ["convert", "a.pn", "b.pnml", "--joints", "3", "--allow-lossy"],
        ["simulate", "s.yaml", "--coordination", "off", "--format", "json"],
        ["compare", "a.yaml", "b.yaml", "--format", "markdown"],
        ["sweep", "s.yaml", "--vary", "object.x_cm=0:1:3", "--jobs", "2"],
    ],
)
def test_one_command_parser_reads_its_arguments_as_the_whole_one(argv: list[str]) -> None:
    """``main`` builds only the command named first; it must parse that command exactly as the full
    parser does, and every command the full parser knows must be buildable alone."""
    from petrigrasp.cli.main import COMMANDS, build_parser

    assert vars(build_parser(argv[0]).parse_args(argv)) == vars(build_parser().parse_args(argv))
    full = build_parser()
    commands = next(a for a in full._actions if a.dest == "command").choices
    assert commands is not None
    assert sorted(commands) == sorted(COMMANDS)
