"""The verdict on a coordination net is computed once per content and kept across processes."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from petrigrasp.dsl import load_grasp, loads_grasp
from petrigrasp.grasp import checks
from tests.paths import DATA, NETS

SNIPPET = """
import sys, time
from petrigrasp.dsl import load_grasp
from petrigrasp.grasp import checks
called = []
original = checks.check_coordination
checks.check_coordination = lambda *a, **k: called.append(1) or original(*a, **k)
result = checks.checked(*load_grasp(sys.argv[1], joints=int(sys.argv[2])))
print(result.exit_code, len(called))
"""


def _run(tmp_path: Path, net: Path, joints: int = 2) -> str:
    env = {**os.environ, "PETRIGRASP_CACHE_DIR": str(tmp_path)}
    out = subprocess.run(
        [sys.executable, "-c", SNIPPET, str(net), str(joints)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return out.stdout.strip()


def test_a_second_process_reuses_the_verdict(tmp_path: Path) -> None:
    assert _run(tmp_path, NETS / "grasp.pn") == "0 1"  # checked
    assert _run(tmp_path, NETS / "grasp.pn") == "0 0"  # read from the cache
    assert _run(tmp_path, NETS / "grasp.pn", joints=3) == "0 1"  # another net: checked
    assert _run(tmp_path, DATA / "flawed_grasp.pn") == "1 1"
    assert _run(tmp_path, DATA / "flawed_grasp.pn") == "1 0"


def test_a_corrupt_cache_entry_is_checked_anew(tmp_path: Path) -> None:
    _run(tmp_path, NETS / "grasp.pn")
    for f in (tmp_path / "checks").iterdir():
        f.write_bytes(b"garbage")
    assert _run(tmp_path, NETS / "grasp.pn") == "0 1"


def test_the_digest_follows_content_not_names_or_layout() -> None:
    net, rules = load_grasp(NETS / "grasp.pn")
    text = (NETS / "grasp.pn").read_text(encoding="utf-8")
    same, same_rules = loads_grasp("\n\n# another layout\n" + text, "elsewhere.pn")
    assert checks.content_digest(net, rules) == checks.content_digest(same, same_rules)
    changed, changed_rules = loads_grasp(text.replace("M_hold = 0.02 Nm", "M_hold = 0.03 Nm"))
    assert checks.content_digest(net, rules) != checks.content_digest(changed, changed_rules)
    flipped, flipped_rules = loads_grasp(text.replace("when C[j] and not all(C)", "when C[j]"))
    assert checks.content_digest(net, rules) != checks.content_digest(flipped, flipped_rules)
