"""The README's examples are real: its nets load and check, and its error message is what the code says."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from petrigrasp.analysis.check import run_check
from petrigrasp.dsl import loads, loads_grasp
from petrigrasp.errors import DSLSemanticError

README = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
BLOCKS = re.findall(r"```[a-z]*\n(.*?)```", README, re.S)
NETS = [b for b in BLOCKS if re.match(r"(#[^\n]*\n)*net \w+", b) and "\nend" in b]
RULES = [b for b in BLOCKS if b.startswith("rules ")]


@pytest.mark.parametrize("text", NETS, ids=lambda b: b.split("\n", 1)[0][:40])
def test_readme_nets_load_and_pass_check(text: str) -> None:
    net = loads(text, "README.md")
    assert run_check(net).exit_code == 0


def test_readme_rules_block_matches_the_shipped_net() -> None:
    grasp = (Path(__file__).resolve().parent.parent / "nets" / "grasp.pn").read_text(encoding="utf-8")
    net_text = grasp[: grasp.index("rules table_I")]
    for block in RULES:
        _, rules = loads_grasp(net_text + block, "README.md")
        assert rules is not None
        assert rules.name == "table_I"


def test_readme_error_example_is_what_the_code_prints() -> None:
    shown = next(b for b in BLOCKS if b.startswith("grasp.pn:5:39"))
    source = (
        "net grasp over J = (thumb, forefinger)\n  signal C[j in J]: bool\n"
        "  place approach[j in J] = 1\n  place wait_contact[j in J], grasp[j in J]\n"
        "  trans early[j in J]: approach[j] -> aproach[j] when C[j]\nend\n"
    )
    with pytest.raises(DSLSemanticError) as info:
        loads(source, "grasp.pn")
    assert info.value.format() == shown.rstrip("\n")


CONSOLE = re.findall(r"```console\n(.*?)```", README, re.S)
ROOT = Path(__file__).resolve().parent.parent
_SECONDS = re.compile(r"\d+\.\d+ s\)$")  # the check's own duration: the one figure that varies


def _sessions(block: str) -> list[tuple[str, int, list[str]]]:
    """(command, expected exit code, shown output lines) for every ``$ `` line of a console block;
    ``# exit N`` after a command states its exit code (default 0)."""
    out: list[tuple[str, int, list[str]]] = []
    for line in block.splitlines():
        if line.startswith("$ "):
            command, _, comment = line[2:].partition("#")
            code = int(comment.split()[1]) if comment.strip().startswith("exit") else 0
            out.append((command.strip(), code, []))
        elif out:
            out[-1][2].append(line)
    return out


def _shown_in(shown: list[str], actual: list[str]) -> bool:
    """The shown lines appear in the actual output in order; ``...`` stands for any lines."""
    norm = [_SECONDS.sub("s)", x) for x in actual]
    pos = 0
    for i, line in enumerate(shown):
        if line == "...":
            continue
        want = _SECONDS.sub("s)", line)
        exact_next = i > 0 and shown[i - 1] != "..."
        if exact_next:
            if pos >= len(norm) or norm[pos] != want:
                return False
            pos += 1
        else:
            try:
                pos = norm.index(want, pos) + 1
            except ValueError:
                return False
    return True


def test_the_readme_has_console_examples() -> None:
    assert len(CONSOLE) >= 2
    assert all(_sessions(b) for b in CONSOLE)


@pytest.mark.parametrize("block", CONSOLE, ids=lambda b: b.split("\n", 1)[0][2:42])
def test_readme_console_examples_run_as_shown(block: str) -> None:
    """Each command runs from the repository's root with the virtualenv's scripts on the PATH, as the
    Quick start leaves them, exits as stated and prints the lines shown."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    for command, code, shown in _sessions(block):
        done = subprocess.run(
            command, shell=True, cwd=ROOT, env=env, capture_output=True, text=True, timeout=120
        )
        assert done.returncode == code, f"{command}: exit {done.returncode}\n{done.stderr}"
        assert _shown_in(shown, done.stdout.splitlines()), f"{command} printed:\n{done.stdout}"


def test_the_console_matcher_refuses_what_was_not_printed() -> None:
    actual = ["net x: 1 places", "  a", "  b", "OK: fine (1.23 s)"]
    assert _shown_in(["net x: 1 places", "  a", "...", "OK: fine (0.02 s)"], actual)
    assert not _shown_in(["net x: 1 places", "  b"], actual)  # not the line that follows
    assert not _shown_in(["  c"], actual)
