"""The repository is self-contained: nothing in it reads or names a directory beside the checkout."""

from __future__ import annotations

import subprocess

from tests.paths import MCC, ROOT


def _tracked() -> list[str]:
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    return [line for line in out.splitlines() if line]


def test_no_file_names_a_directory_outside_the_checkout() -> None:
    outside = ("../" + "shared", "/work/" + "shared")  # split so that this file does not name them
    hits = []
    for rel in _tracked():
        path = ROOT / rel
        try:
            text = path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, FileNotFoundError):
            continue
        hits += [f"{rel}: {needle}" for needle in outside if needle in text]
    assert hits == []


def test_the_contest_data_is_in_the_repository() -> None:
    tracked = set(_tracked())
    rel = MCC.relative_to(ROOT)
    for name in (
        "oracle.csv",
        "formula_oracle.csv",
        "Kanban-PT-00005.pnml",
        "formulas/Kanban-PT-00005/CTLCardinality.xml",
    ):
        assert f"{rel}/{name}" in tracked, name
