"""``convert`` and ``check`` on standard input and output (``-``), the format options, and the messages."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from petrigrasp.dsl import load, loads
from petrigrasp.io.pnml import parse_pnml, read_pnml
from tests.paths import MCC, NETS

CHAIN = "net chain place a = 1, b, c trans t: a -> b trans u: b, c?-1 -> c end\n"


def run(*args: str, stdin: str = "") -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "petrigrasp", *args], input=stdin, capture_output=True, text=True, timeout=120
    )


def test_pn_from_stdin_to_a_pnml_file(tmp_path: Path) -> None:
    out = tmp_path / "out.pnml"
    r = run("convert", "-", str(out), "--format", "pn", stdin=CHAIN)
    assert r.returncode == 0, r.stderr
    assert read_pnml(out) == loads(CHAIN)


def test_pn_file_to_pnml_on_stdout_and_back(tmp_path: Path) -> None:
    src = tmp_path / "chain.pn"
    src.write_text(CHAIN)
    r = run("convert", str(src), "-", "--format", "pnml")
    assert r.returncode == 0, r.stderr
    assert parse_pnml(r.stdout) == loads(CHAIN)
    back = run("convert", "-", "-", "--input-format", "pnml", "--format", "pn", stdin=r.stdout)
    assert back.returncode == 0, back.stderr
    assert loads(back.stdout) == loads(CHAIN)


def test_shipped_net_through_the_command_line(tmp_path: Path) -> None:
    out = tmp_path / "grasp.pn"
    r = run("convert", str(NETS / "grasp.pn"), str(out), "--joints", "3")
    assert r.returncode == 2
    assert "rules block 'table_I'" in r.stderr
    assert "--allow-lossy" in r.stderr
    r = run("convert", str(NETS / "grasp.pn"), str(out), "--joints", "3", "--allow-lossy")
    assert r.returncode == 0, r.stderr
    assert load(out) == load(NETS / "grasp.pn", joints=3)


def test_check_reads_stdin() -> None:
    text = (MCC / "ERK-PT-000001.pnml").read_text(encoding="utf-8")
    r = run("check", "-", "--format", "json", "--input-format", "pnml", stdin=text)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["state_space"]["states"] == 13  # tests/data/mcc/oracle.csv
    r = run("check", "-", "--input-format", "pn", "--format", "json", stdin=CHAIN)
    assert r.returncode == 1
    assert json.loads(r.stdout)["deadlock"]["witness"]["sequence"] == ["t", "u"]


@pytest.mark.parametrize(
    ("args", "stdin", "message"),
    [
        (
            ("check", "-"),
            CHAIN,
            "NET '-' does not name its format; give it with --input-format (pn, pnml, net)",
        ),
        (
            ("check", "-", "--input-format", "pn"),
            "net a place p trans t p -> end",
            "<stdin>:1:23: unexpected 'p'",
        ),
        (
            ("check", "-", "--input-format", "pnml"),
            "<pnml><net id='n'><page id='g'><place id='p'/>",
            "<stdin>:1:",
        ),
        (
            ("convert", "-", "-", "--input-format", "pn"),
            CHAIN,
            "OUT '-' does not name its format; give it with --format",
        ),
        (("convert", "-", "x.pnml"), CHAIN, "IN '-' does not name its format; give it with --format"),
        (
            ("convert", str(NETS / "grasp.pn"), "x.pnml", "--format", "pn"),
            "",
            "--format pn: IN and OUT name their formats by their extensions",
        ),
        (
            ("convert", "-", "-", "--input-format", "pn", "--format", "pnml"),
            CHAIN.replace("c?-1", "c?-2"),
            "inhibitor arcs of weight above 1 (on 'u'",
        ),
        (
            ("convert", str(MCC / "ERK-PT-000001.pnml"), "-", "--format", "pn", "--joints", "2"),
            "",
            "--joints applies to .pn sources only",
        ),
    ],
)
def test_bad_input_is_named_and_exits_2(args: tuple[str, ...], stdin: str, message: str) -> None:
    r = run(*args, stdin=stdin)
    assert r.returncode == 2, r.stderr
    assert message in r.stderr, r.stderr
    assert "Traceback" not in r.stderr
    assert r.stdout == ""


def test_lossy_message_names_the_flag() -> None:
    capped = "net p place a capacity 2 end\n"
    r = run("convert", "-", "-", "--input-format", "pn", "--format", "pnml", stdin=capped)
    assert r.returncode == 2
    assert "Pass --allow-lossy" in r.stderr
    assert "allow_lossy" not in r.stderr
    r = run("convert", "-", "-", "--input-format", "pn", "--format", "pnml", "--allow-lossy", stdin=capped)
    assert r.returncode == 0
    assert parse_pnml(r.stdout).places[0].capacity is None
