"""Four coordination variants over the 13 x 8 grid of scenario 1, plus the uncoordinated baseline once per
point (520 runs), as one whole `petrigrasp sweep` process on every core.

    python benchmarks/variants.py [--repeat N] [--jobs J]

Prints the wall and CPU time of each fresh process (best and median of N) and the aggregate factor (every
run's simulated seconds over the wall time); the target is the whole sweep within 60 s wall on 2 cores.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 60.0
VARIANTS = (
    "paper=nets/grasp.pn",
    "no_release_wait=nets/variants/no_release_wait.pn",
    "majority_timeout=nets/variants/majority_timeout.pn",
    "leader_follower=nets/variants/leader_follower.pn",
)
GRID = ("object.x_cm=-0.6:0.6:13", "object.radius_cm=1.0:2.4:8")


def command(tmp: str, jobs: int | None) -> list[str]:
    argv = [
        sys.executable,
        "-m",
        "petrigrasp",
        "sweep",
        "scenarios/scenario-1.yaml",
        "--quiet",
        "--csv",
        f"{tmp}/grid.csv",
        "--plot",
        f"{tmp}/grid.png",
        "--summary",
        f"{tmp}/grid.json",
    ]
    for g in GRID:
        argv += ["--vary", g]
    for v in VARIANTS:
        argv += ["--variant", v]
    return argv + (["--jobs", str(jobs)] if jobs else [])


def one(jobs: int | None) -> tuple[float, float, int]:
    """(wall s, CPU s of the children, rows) of one fresh process."""
    with tempfile.TemporaryDirectory() as tmp:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(
            command(tmp, jobs), cwd=ROOT, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
        )
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        rows = len(Path(tmp, "grid.csv").read_text(encoding="utf-8").splitlines()) - 1
    return wall, cpu, rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    args = ap.parse_args(argv)
    from petrigrasp.grasp.runner import make_plan
    from petrigrasp.grasp.scenario import load_scenario

    plan = make_plan(load_scenario(ROOT / "scenarios" / "scenario-1.yaml"))  # one plan for the grid
    one(args.jobs)  # warm-up: the compiled kernel's cache, the checks' cache
    runs = [one(args.jobs) for _ in range(args.repeat)]
    walls = [w for w, _, _ in runs]
    rows = runs[0][2]
    simulated = rows * plan.k_max * plan.t_a_s
    best, med = min(walls), statistics.median(walls)
    print(
        f"{rows} runs ({len(VARIANTS)} variants + the baseline over {' x '.join(GRID)}) on "
        f"{args.jobs or os.cpu_count()} workers; {simulated:.0f} s simulated"
    )
    print(
        f"wall: best {best:.1f} s, median {med:.1f} s over {args.repeat} fresh processes; CPU median "
        f"{statistics.median(c for _, c, _ in runs):.1f} s"
    )
    print(f"aggregate factor: best {simulated / best:.0f}x, median {simulated / med:.0f}x real time")
    verdict = "PASS" if best <= TARGET_S else "FAIL"
    print(f"target: the whole sweep within {TARGET_S:.0f} s wall on 2 cores: {verdict} (best {best:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
