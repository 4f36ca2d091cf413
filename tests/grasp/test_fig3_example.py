"""examples/fig3.py runs and writes its figure (the curves themselves are checked by the Table I tests)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_fig3_example_writes_a_png(tmp_path: Path) -> None:
    spec = importlib.util.spec_from_file_location("fig3", ROOT / "examples" / "fig3.py")
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    out = module.main(tmp_path / "fig3.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
