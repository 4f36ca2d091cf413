"""Hostile input (README, "Limits of the input"): every case of ``cases`` keeps every promise of ``harness``.

The default run takes every case but the long ones (``SLOW``); ``benchmarks/fuzz.py`` runs them all and
prints the counts per class and the slowest cases.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tests.fuzz.cases import all_cases
from tests.fuzz.harness import Case, check, run_case

CASES = all_cases()
# Cases of several seconds each: the 20,000-place nets and the nestings of 20,000 levels (those of 500
# already pass Python's recursion limit).
SLOW = {
    "net-20000-places",
    "net-20000-places-pnml",
    "joints-64-template",
    "simulate-outputs-ok",
    "sweep-jobs-many",
    *(c.id for c in CASES if c.id.startswith("nested-") and c.id.endswith("-20000")),
}


def _param(case: Case):  # a pytest ParameterSet
    marks = [pytest.mark.slow] if case.id in SLOW else []
    if case.readonly and os.geteuid() == 0:
        marks.append(pytest.mark.skip(reason="root writes read-only directories"))
    return pytest.param(case, id=case.id, marks=marks)


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_hostile_case(case: Case, tmp_path: Path) -> None:
    outcome = run_case(case, tmp_path)
    check(case, outcome, tmp_path)
