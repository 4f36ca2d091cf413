"""The check reports: text, Markdown and JSON say the same things; DOT output is valid for any name."""

from __future__ import annotations

import io
import json
import re
import sys
from pathlib import Path

import pytest

from petrigrasp.analysis.check import run_check
from petrigrasp.cli.main import main
from petrigrasp.cli.progress import ProgressLine, exploration
from petrigrasp.dsl import load_grasp, loads
from petrigrasp.grasp.checks import check_coordination
from petrigrasp.report.check import check_to_dict, render_check
from petrigrasp.report.dot import state_space_dot, state_space_dot_path
from tests.paths import DATA, NETS


def _dot_is_balanced(text: str) -> bool:
    """Every double-quoted DOT string closes and braces balance outside them (a cheap validity test)."""
    outside = re.sub(r'"(?:[^"\\]|\\.)*"', '""', text)
    return '"' not in outside.replace('""', "") and outside.count("{") == outside.count("}")


def test_the_markdown_report_carries_the_coordination_checks_and_terminal_markings() -> None:
    result = check_coordination(*load_grasp(NETS / "grasp.pn"))
    md = render_check(result, "markdown")
    text = render_check(result, "text")
    for finding in result.extensions[0].findings:
        assert f"| {finding.label} |" in md
        assert finding.label in text
    for w in result.sampled.terminal_markings:  # type: ignore[union-attr]
        shown = "{" + ", ".join(w.marking) + "}"
        assert f"`{shown}`" in md
        assert shown in text


def test_json_of_a_coordination_net_has_its_findings_and_witnesses() -> None:
    d = check_to_dict(check_coordination(*load_grasp(NETS / "grasp.pn")))
    assert d["semantics"] == "sampled"
    assert d["coordination"]["rules"] == "table_I"
    assert d["coordination"]["one_phase_per_joint"] is True
    fb = d["coordination"]["phase3_not_reached"]
    assert fb["marking"]["failed"] == 1
    assert fb["sequence"]


def test_reachability_dot_escapes_names(tmp_path: Path) -> None:
    net = loads("net n place a = 1, b trans t: a -> b end")
    result = run_check(type(net)(name='my "quoted" net\\', places=net.places, transitions=net.transitions))
    dot = state_space_dot(result)
    assert dot is not None
    assert 'digraph "my \\"quoted\\" net\\\\ reachability"' in dot
    assert _dot_is_balanced(dot)


def test_dot_of_a_net_with_signals_writes_its_sampled_graph(tmp_path: Path, capsys) -> None:
    out = tmp_path / "grasp.dot"
    assert main(["check", str(NETS / "grasp.pn"), "--dot", str(out)]) == 0
    rg = tmp_path / "grasp.rg.dot"
    assert rg == state_space_dot_path(out)
    assert out.exists()
    assert rg.exists()
    text = rg.read_text()
    assert text.count(" -> ") == json.loads(_json(NETS / "grasp.pn", capsys))["state_space"]["edges"]
    assert _dot_is_balanced(text)


def _json(path: Path, capsys) -> str:
    capsys.readouterr()
    main(["check", str(path), "--format", "json"])
    return capsys.readouterr().out


def test_too_large_a_state_space_is_said_instead_of_drawn(tmp_path: Path, capsys) -> None:
    out = tmp_path / "k.dot"
    main(["check", str(DATA / "mcc" / "SharedMemory-PT-000005.pnml"), "--dot", str(out)])
    err = capsys.readouterr().err
    assert out.exists()
    assert not state_space_dot_path(out).exists()
    assert "1,863 states, more than 300" in err


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_the_progress_line_is_cleared_before_the_report(monkeypatch: pytest.MonkeyPatch) -> None:
    err = _Tty()
    monkeypatch.setattr(sys, "stderr", err)
    line = ProgressLine(True)
    exploration(line)(12_345, 7)
    assert "12,345 states, depth 7" in err.getvalue()
    # the process's memory beside it: this test process holds at least the interpreter and numpy
    mib = float(re.search(r"([\d,]+) MiB", err.getvalue()).group(1).replace(",", ""))  # type: ignore[union-attr]
    assert 10 < mib < 100_000
    line.clear()
    # whatever is printed next starts at the beginning of an empty line
    assert err.getvalue().endswith("\r" + " " * len(err.getvalue().split("\r")[1]) + "\r")


def test_no_progress_when_not_a_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    line = ProgressLine(True)
    exploration(line)(1, 1)
    line.clear()
    assert err.getvalue() == ""


def test_json_reports_hold_the_same_data_with_flat_lists_on_one_line() -> None:
    from petrigrasp.io.pnml import read_pnml
    from petrigrasp.report.check import json_text
    from tests.paths import MCC

    for name in ("Philosophers-PT-000005", "BridgeAndVehicles-PT-V04P05N02"):
        r = run_check(read_pnml(MCC / f"{name}.pnml"))
        data = check_to_dict(r)
        text = json_text(data)
        assert json.loads(text) == json.loads(json.dumps(data))
        for line in text.splitlines():  # a list of names or counts never spreads over lines
            assert not re.fullmatch(r'\s*("[^"]*"|-?\d+),?', line), line
    nested = {"a": [[1, 2], {"b": []}], "c": {}, "d": [], "e": 'x"y'}
    assert json.loads(json_text(nested)) == nested


# -- what a reader sees: terminating nets, long lines, names, witnesses --------------------------------
def test_a_terminating_net_says_so_once_and_keeps_its_lines_short() -> None:
    net, rules = load_grasp(NETS / "grasp.pn", joints=15)
    result = check_coordination(net, rules)
    text = render_check(result, "text")
    assert max(len(line) for line in text.splitlines()) <= 200
    n = len(net.transitions)
    assert "live (L4)                no (the net terminates in its declared final markings)" in text
    assert f"not live: {n} of {n} transitions, as in every net that terminates" in text
    assert "is not live: after" not in text
    verbose = render_check(result, "text", verbose=True)
    assert sum("is not live: after" in line for line in verbose.splitlines()) == n
    assert max(len(line) for line in verbose.splitlines()) > 200  # uncut: every name of every marking


def test_non_liveness_of_a_net_that_does_not_terminate_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    # 'once' fires only from the initial marking; 'a <-> b' cycles forever: not live, no final marking
    f = tmp_path / "n.pn"
    f.write_text(
        "net n\n  place s = 1, a, b\n  trans once: s -> a\n  trans go: a -> b\n  trans back: b -> a\nend\n",
        encoding="utf-8",
    )
    assert main(["check", str(f), "--require", "bounded"]) == 0
    out = capsys.readouterr().out
    lines = [line for line in out.splitlines() if "not live" in line]
    assert lines == ["  not live: once can never fire again after once"]
    assert main(["check", str(f), "--require", "bounded", "--verbose"]) == 0
    assert "  once is not live: after once it can never fire again" in capsys.readouterr().out


def test_names_that_are_not_identifiers_are_quoted(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = tmp_path / "q.pn"
    f.write_text(
        'net q\n  place "p 1" = 1, "2x"\n  trans "go back": "p 1" -> "p 1", "2x"\nend\n', encoding="utf-8"
    )
    assert main(["check", str(f)]) == 1  # unbounded
    out = capsys.readouterr().out
    assert 'unbounded places  "2x"' in out
    assert 'P-semiflows: "p 1"' in out
    assert 'repeating "go back" adds tokens to "2x"' in out
    assert 'witness: "go back"' in out
    assert 'reaches: {"p 1", "2x"}' in out


def test_a_sampled_witness_comes_with_its_notation_and_a_livelock_with_its_signals(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    f = tmp_path / "loop.pn"
    f.write_text(
        "net loop\n  signal C: bool\n  signal D: bool\n  place a = 1, b\n  trans go: a -> b when C\n"
        "  trans back: b -> a when C\nend\n",
        encoding="utf-8",
    )
    assert main(["check", str(f)]) == 1
    out = capsys.readouterr().out
    assert "the cycle go -> back repeats from {a}; it cycles in a sample that reads C" in out
    assert out.count("witness notation: one controller sample per 'signals {") == 1
