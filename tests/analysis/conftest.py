"""Shared fixtures for the analysis tests: the contest nets of ``shared/mcc`` and their reader."""

from __future__ import annotations

from pathlib import Path

import pytest

from petrigrasp.io.pnml import read_pnml

MCC_DIR = Path(__file__).resolve().parents[2].parent / "shared" / "mcc"


@pytest.fixture(scope="session")
def mcc_dir() -> Path:
    if not MCC_DIR.is_dir():
        pytest.skip("shared/mcc not found")
    return MCC_DIR


@pytest.fixture(scope="session", name="read_net")
def read_net_fixture():
    """The project's PNML reader."""
    return read_pnml
