"""The hostile-input suite (tests/fuzz) run whole, the slow cases included, with its figures.

    python benchmarks/fuzz.py [--class NAME ...] [--slowest N]

Runs every case of ``tests/fuzz/cases.py`` through the harness the tests use and prints, per class of
input, the cases, the failures of each promise (traceback, hang, undocumented exit code, changed input,
partial or stray output) and the time taken, then the slowest cases. It reports rather than gates: it
exits 0 unless its command line is misused, and the failures are listed with their first line.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tests.fuzz.cases import GENERATORS  # noqa: E402
from tests.fuzz.harness import check, run_case  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--class",
        dest="classes",
        action="append",
        choices=sorted(GENERATORS),
        help="run this class only (repeatable)",
    )
    ap.add_argument("--slowest", type=int, default=10, help="list the N slowest cases")
    args = ap.parse_args(argv)

    timings: list[tuple[float, str]] = []
    skipped = 0
    failures: list[tuple[str, str]] = []
    print(f"{'class':<14} {'cases':>6} {'failed':>7} {'seconds':>8}")
    for name in args.classes or list(GENERATORS):
        cases = list(GENERATORS[name]())
        failed = 0
        started = time.perf_counter()
        for case in cases:
            if case.readonly and os.geteuid() == 0:  # root writes read-only directories: nothing to test
                skipped += 1
                continue
            t0 = time.perf_counter()
            with tempfile.TemporaryDirectory() as tmp:
                outcome = run_case(case, Path(tmp))
                try:
                    check(case, outcome, Path(tmp))
                except AssertionError as exc:
                    failed += 1
                    failures.append((case.id, str(exc).splitlines()[0]))
            timings.append((time.perf_counter() - t0, case.id))
        print(f"{name:<14} {len(cases):>6} {failed:>7} {time.perf_counter() - started:>8.1f}")
    print(
        f"\nall: {len(timings)} cases, {len(failures)} failed, {sum(t for t, _ in timings):.1f} s"
        + (f" ({skipped} read-only-directory cases skipped: running as root)" if skipped else "")
    )
    for case_id, first in failures:
        print(f"  FAILED {case_id}: {first}")
    print(f"\nslowest {args.slowest}:")
    for seconds, case_id in sorted(timings, reverse=True)[: args.slowest]:
        print(f"  {seconds:6.2f} s  {case_id}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
