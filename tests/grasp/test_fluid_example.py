"""examples/fluid_moved.py, the evidence docs/scenarios.md gives for the effort rows marked '!'."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_fluid_table_rows_add_up_and_follow_the_effort() -> None:
    out = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "fluid_moved.py")],
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    ).stdout.splitlines()
    rows = {(int(f[0]), f[1]): [float(x) for x in f[2:]] for f in (line.split() for line in out[1:])}
    assert len(rows) == 12
    for total, before, after, torque_path, n_uv in rows.values():
        assert total > 0
        assert abs(before + after - total) <= 1
        assert n_uv > 0
        assert torque_path >= 0
    # scenario 2: the object is out of reach, the fingers move freely and coordination changes nothing
    assert rows[(2, "on")] == rows[(2, "off")]
    assert rows[(2, "on")][3] == 0
    # what docs/scenarios.md says of the table: where coordination costs less valve time (3 and 6) it moves
    # clearly less fluid; where it costs more (1, 4 and 5) the fluid moved is the same within 2 %
    for n in (3, 6):
        on, off = rows[(n, "on")], rows[(n, "off")]
        assert on[0] < 0.9 * off[0], n
        assert on[4] < off[4], n
    for n in (1, 4, 5):
        on, off = rows[(n, "on")], rows[(n, "off")]
        assert abs(on[0] - off[0]) <= 0.02 * off[0], n
        assert on[4] > off[4], n
