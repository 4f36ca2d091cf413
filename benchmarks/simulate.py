"""Real-time factor of the bundled simulator: a two-finger grasp of the planned object (Table II, scenario 1)
over the paper-like horizon (close, grasp, hold, release, open), model-based contact detection, binary valves.

    python benchmarks/simulate.py [--repeat N] [--profile]

Prints simulated seconds per wall second (best and median of N runs); the target is >= 20x real time.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import sys
import time

from simulator import ObjectSpec, load_gripper, plan_grasp


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--profile", action="store_true", help="print a cProfile of one run")
    ap.add_argument("--gripper", default="two-finger")
    args = ap.parse_args(argv)

    planned = ObjectSpec.from_cm(1.5, 0.0, 4.75)
    plan = plan_grasp(args.gripper, planned)
    g = load_gripper(
        args.gripper, obj=planned, contact_sensing="model", samples=plan.k_max, runs=args.repeat + 1
    )  # the warm-up and the timed runs: the kernel auto picks for them
    simulated = plan.t_s[-1]
    g.run(plan.phi_r_rad[:50], plan.M_r_Nm[:50])  # warm-up (imports, caches)
    walls = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        tr = g.run(plan.phi_r_rad, plan.M_r_Nm)
        walls.append(time.perf_counter() - t0)
    best, med = min(walls), statistics.median(walls)
    contacts = tr.first_contact()
    print(
        f"gripper: {g.params.name}; joints {g.joints}; t_a = {g.sample_time_s * 1e3:.0f} ms; "
        f"RK4 {g.integrator.n_sub} steps/sample (h = {g.integrator.h * 1e3:.2f} ms); {g.kernel} kernel"
    )
    print(f"horizon: {simulated:.2f} s simulated, {plan.k_max} samples; first detected contact {contacts}")
    print(f"wall per run: best {best * 1e3:.1f} ms, median {med * 1e3:.1f} ms over {args.repeat} runs")
    print(
        f"real-time factor: best {simulated / best:.1f}x, median {simulated / med:.1f}x "
        f"(target >= 20x); {med / plan.k_max * 1e6:.0f} us per sample"
    )
    if args.profile:
        prof = cProfile.Profile()
        prof.enable()
        g.run(plan.phi_r_rad, plan.M_r_Nm)
        prof.disable()
        pstats.Stats(prof).sort_stats("tottime").print_stats(12)
    return 0


if __name__ == "__main__":
    sys.exit(main())
