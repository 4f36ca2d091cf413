"""Throughput of the main job (docs/design.md, "Targets"): simulated seconds per wall second, in one run.

    python benchmarks/throughput.py [--repeat N] [--process-repeat N] [--numpy] [--json FILE]

Prints, for the two-finger hand (scenario 1 of Table II) and the five-finger hand (15 joints, the planned
object, the paper's net over every participating joint):
- the plant alone (``Gripper.run`` on the plan), compiled kernel, and the numpy reference for two fingers;
- the closed loop (``petrigrasp.grasp.loop.closed_loop``: coordinator + gripper) with the coordinator's
  share timed around ``Coordinator.step`` alone (microseconds per sample) and the plant's the rest;
- the kernels' first-call compile time (a fresh process, an empty numba cache directory), then fresh
  processes with the cache filled and with the numpy kernel (median of --process-repeat): the first call
  (what numba's load costs) and one two-finger grasp of the plan each;
- auto's break-even plant work from those, beside ``simulator.jit.AUTO_WORK``;
- each command as a whole process (``petrigrasp simulate`` on two and five fingers, ``compare``, a small
  ``sweep``, ``make run``'s main job), spawned fresh and timed as a whole (median of --process-repeat,
  after one warm-up run that fills the caches) with each kernel forced and with auto, and the kernel auto
  picks for it.
In-process figures are the best of --repeat runs (wall clock; CPU seconds beside them, which a loaded
machine inflates less). Each target is printed PASS or FAIL.
"""

from __future__ import annotations

import argparse
import compileall
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

TARGETS = {  # name: (threshold, "min" | "max", unit)
    "two fingers, closed loop": (50.0, "min", "x"),
    "two fingers, simulate process": (5.0, "min", "x"),
    "five fingers, closed loop": (20.0, "min", "x"),
    "coordinator, 2 joints": (50.0, "max", "us/sample"),
    "coordinator, 15 joints": (200.0, "max", "us/sample"),
    "sweep, 200 runs, 2 jobs": (60.0, "min", "x"),
}
GOALS = {"two fingers, closed loop": 100.0}
# The sweeps of the targets: scenario 1 over (x, radius), both modes, on 2 local jobs; the 1000-run one is
# the goal "under a minute" (--sweep-1000).
SWEEPS = {
    200: ("object.x_cm=-0.6:0.6:10", "object.radius_cm=1.0:2.4:10"),
    1000: ("object.x_cm=-0.6:0.6:25", "object.radius_cm=1.0:2.4:20"),
}

_FIRST_CALL = """
import json, sys, time
t0 = time.perf_counter()
import numpy as np
from simulator import ObjectSpec, load_gripper, plan_grasp
t1, c1 = time.perf_counter(), time.process_time()
planned = ObjectSpec.from_cm(1.5, 0.0, 4.75)
plan = plan_grasp("two-finger", planned)
g = load_gripper("two-finger", obj=planned, kernel=sys.argv[1])
g.reset()
g.step(np.zeros(2), np.zeros(2))
g.step_open_loop(0.5, np.ones(2))
t2, c2 = time.perf_counter(), time.process_time()
g.run(plan.phi_r_rad, plan.M_r_Nm)
c3 = time.process_time()
print(json.dumps({"import_s": t1 - t0, "first_call_s": t2 - t1, "first_call_cpu_s": c2 - c1,
                  "run_cpu_s": c3 - c2, "work": 2 * plan.k_max * g.integrator.n_sub}))
"""
# (name, the command after ``petrigrasp``, or ``None`` for the main job; runs of one process)
COMMANDS = (
    ("simulate, two fingers", ["simulate", "scenarios/scenario-1.yaml", "--format", "json"], 1),
    ("simulate, five fingers", ["simulate", "scenarios/five-finger-1.yaml", "--format", "json"], 1),
    ("compare, one scenario", ["compare", "scenarios/scenario-1.yaml", "--format", "json"], 2),
    (
        "sweep, 4 points x 2 modes, 2 jobs",
        [
            "sweep",
            "scenarios/scenario-1.yaml",
            "--vary",
            "object.x_cm=-0.3:0.3:4",
            "--coordination",
            "both",
            "--jobs",
            "2",
            "--quiet",
            "--csv",
            "{tmp}/sweep.csv",
        ],
        4,
    ),
    ("make run (12 runs, no plots)", None, 12),
)
KERNEL_CHOICES = ("numpy", "compiled", "auto")


def _best(fn, repeat: int) -> tuple[float, float]:
    """(best wall seconds, best CPU seconds) of ``fn()`` over ``repeat`` runs."""
    walls, cpus = [], []
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        fn()
        cpus.append(time.process_time() - c)
        walls.append(time.perf_counter() - w)
    return min(walls), min(cpus)


def _plan_and_gripper(gripper: str, kernel: str):
    from simulator import ObjectSpec, load_gripper, plan_grasp

    planned = ObjectSpec.from_cm(1.5, 0.0, 4.75)
    plan = plan_grasp(gripper, planned)
    return plan, load_gripper(gripper, obj=planned, contact_sensing="model", kernel=kernel)


def plant_alone(gripper: str, kernel: str, repeat: int) -> dict:
    plan, g = _plan_and_gripper(gripper, kernel)
    g.run(plan.phi_r_rad[:20], plan.M_r_Nm[:20])  # warm-up
    wall, cpu = _best(lambda: g.run(plan.phi_r_rad, plan.M_r_Nm), repeat)
    sim = float(plan.t_s[-1])
    return {
        "simulated_s": sim,
        "wall_s": wall,
        "cpu_s": cpu,
        "factor": sim / wall,
        "factor_cpu": sim / cpu,
        "samples": plan.k_max,
        "n_sub": g.integrator.n_sub,
    }


def closed_loop_run(gripper: str, repeat: int) -> dict:
    from petrigrasp.dsl import load_grasp
    from petrigrasp.grasp.coordinator import Coordinator
    from petrigrasp.grasp.loop import closed_loop

    plan, g = _plan_and_gripper(gripper, "compiled")
    joints = tuple(j for j, p in zip(g.joints, plan.participating, strict=True) if p)
    net, rules = load_grasp(ROOT / "nets" / "grasp.pn", joints=joints)
    assert rules is not None
    coord = Coordinator(net, rules, plan.phi_r_rad, plan.M_r_Nm, g.joints, g.sample_time_s)
    spent = [0.0, 0.0]
    step = coord.step

    def timed_step(*a, **kw):  # the coordinator's share: Coordinator.step alone
        w, c = time.perf_counter(), time.process_time()
        out = step(*a, **kw)
        spent[1] += time.process_time() - c
        spent[0] += time.perf_counter() - w
        return out

    coord.step = timed_step  # type: ignore[method-assign]
    closed_loop(coord, g)  # warm-up
    best = None
    for _ in range(repeat):
        spent[:] = [0.0, 0.0]
        wall, cpu = _best(lambda: closed_loop(coord, g), 1)
        if best is None or wall < best[0]:
            best = (wall, cpu, spent[0], spent[1])
    assert best is not None
    wall, cpu, c_wall, c_cpu = best
    k = coord.k_max
    sim = k * g.sample_time_s
    return {
        "joints": len(g.joints),
        "participating": len(joints),
        "simulated_s": sim,
        "wall_s": wall,
        "cpu_s": cpu,
        "factor": sim / wall,
        "factor_cpu": sim / cpu,
        "coordinator_us": c_wall / k * 1e6,
        "coordinator_us_cpu": c_cpu / k * 1e6,
        "plant_us": (wall - c_wall) / k * 1e6,
        "plant_us_cpu": (cpu - c_cpu) / k * 1e6,
        "plant_factor": sim / (wall - c_wall),
        "phases": list(coord.trace().phases_reached()),
    }


def _command(argv: list[str] | None, tmp: str) -> list[str]:
    if argv is None:
        return [sys.executable, "-m", "petrigrasp.cli.main_job", "--no-plots", "--out", f"{tmp}/out"]
    exe = Path(sys.executable).parent / "petrigrasp"
    head = [str(exe)] if exe.exists() else [sys.executable, "-m", "petrigrasp"]
    return head + [a.format(tmp=tmp) for a in argv]


def command_process(argv: list[str] | None, kernel: str, repeat: int) -> dict:
    """A fresh process of the command, timed as a whole (wall, and the CPU of the child and the workers
    it waited for), with $SIMULATOR_KERNEL set to ``kernel`` (unset for auto)."""
    env = dict(os.environ)
    env.pop("SIMULATOR_KERNEL", None)
    if kernel != "auto":
        env["SIMULATOR_KERNEL"] = kernel
    walls, cpus = [], []
    with tempfile.TemporaryDirectory() as tmp:
        cmd = _command(argv, tmp)
        for _ in range(repeat):
            t = time.perf_counter()
            child = subprocess.Popen(
                cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT, env=env
            )
            _, status, usage = os.wait4(child.pid, 0)
            walls.append(time.perf_counter() - t)
            cpus.append(usage.ru_utime + usage.ru_stime)
            if status != 0:
                raise RuntimeError(f"{' '.join(cmd)} failed ({status})")
    return {"wall_s": statistics.median(walls), "best_s": min(walls), "cpu_s": statistics.median(cpus)}


def simulated_s(argv: list[str]) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run(_command(argv, tmp), capture_output=True, text=True, check=True, cwd=ROOT)
    return float(json.loads(out.stdout)["simulated_s"])


def auto_pick(argv: list[str] | None, runs: int) -> str:
    """The kernel auto picks for the command: its gripper's plant work (simulator.jit) for ``runs``."""
    from petrigrasp.grasp.runner import make_plan
    from petrigrasp.grasp.scenario import load_scenario
    from simulator import jit, load_gripper

    scenario = load_scenario(ROOT / (argv[1] if argv is not None else "scenarios/scenario-1.yaml"))
    plan = make_plan(scenario)
    g = load_gripper(scenario.gripper, kernel="numpy", sample_time_s=scenario.sample_time_s)
    work = jit.plant_work(len(g.joints), plan.k_max, g.integrator.n_sub, runs)
    return f"{'compiled' if work > jit.AUTO_WORK else 'numpy'} (work {work:,})"


def commands(repeat: int) -> dict:
    out: dict = {}
    for name, argv, runs in COMMANDS:
        command_process(argv, "compiled", 1)  # warm-up: every cache filled
        row: dict = {"runs": runs, "auto_picks": auto_pick(argv, runs)}
        for kernel in KERNEL_CHOICES:
            row[kernel] = command_process(argv, kernel, repeat)
        out[name] = row
    return out


def sweep_aggregate(runs: int) -> dict:
    """The sweep of ``runs`` runs (SWEEPS) as one whole process on auto (the small sweep of ``commands``,
    run before, has filled every cache): wall and CPU, and the aggregate factor, every run's simulated
    time over the wall time."""
    from petrigrasp.grasp.runner import make_plan
    from petrigrasp.grasp.scenario import read_scenario_file
    from petrigrasp.grasp.sweep import grid, parse_vary

    x, radius = SWEEPS[runs]
    argv = [
        "sweep",
        "scenarios/scenario-1.yaml",
        "--vary",
        x,
        "--vary",
        radius,
        "--coordination",
        "both",
        "--jobs",
        "2",
        "--quiet",
        "--csv",
        "{tmp}/sweep.csv",
    ]
    source = read_scenario_file(ROOT / "scenarios" / "scenario-1.yaml")
    simulated = 0.0
    for point in grid([parse_vary(x), parse_vary(radius)]):
        plan = make_plan(source.scenario(point))
        simulated += 2 * plan.k_max * plan.t_a_s  # both modes run the whole plan
    timing = command_process(argv, "auto", 1)
    return {
        "runs": runs,
        "simulated_s": simulated,
        **timing,
        "factor": simulated / timing["wall_s"],
        "factor_cpu": simulated / timing["cpu_s"],
    }


def compile_and_cached_start(repeat: int) -> dict:
    """The first call with an empty numba cache (the compile), then ``repeat`` fresh processes each with
    the cache filled and with the numpy kernel: their first call and one grasp of the plan (median)."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        env.pop("SIMULATOR_KERNEL", None)

        def start(kernel: str) -> dict:
            t = time.perf_counter()
            out = subprocess.run(
                [sys.executable, "-c", _FIRST_CALL, kernel],
                capture_output=True,
                text=True,
                check=True,
                env=env,
                cwd=ROOT,
            )
            return {**json.loads(out.stdout), "process_s": time.perf_counter() - t}

        runs: dict = {"first": start("compiled")}
        for name, kernel in (("cached", "compiled"), ("numpy", "numpy")):
            starts = [start(kernel) for _ in range(repeat)]
            runs[name] = {k: statistics.median(r[k] for r in starts) for k in starts[0]}
    return runs


def _verdict(name: str, value: float) -> str:
    threshold, kind, unit = TARGETS[name]
    ok = value >= threshold if kind == "min" else value <= threshold
    goal = GOALS.get(name)
    extra = f"; goal {goal:g}{unit} {'met' if value >= goal else 'not met'}" if goal else ""
    return f"{'PASS' if ok else 'FAIL'} ({'>=' if kind == 'min' else '<='} {threshold:g}{unit}{extra})"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="in-process runs per figure (best is reported)")
    ap.add_argument(
        "--process-repeat", type=int, default=3, help="fresh processes per command and kernel (median)"
    )
    ap.add_argument("--numpy", action="store_true", help="also time the numpy reference on five fingers")
    ap.add_argument(
        "--sweep-1000", action="store_true", help="also time the 1000-run sweep (the goal: under a minute)"
    )
    ap.add_argument("--json", metavar="FILE", help="also write every figure as JSON")
    args = ap.parse_args(argv)
    for package in ("petrigrasp", "simulator"):  # as pip does for installed packages (benchmarks/README.md)
        compileall.compile_dir(str(ROOT / package), quiet=1)

    from simulator import jit

    if not jit.load():
        print(f"NOTE: the compiled kernel is unavailable ({jit.UNAVAILABLE}); nothing to measure")
        return 1
    res: dict = {"compile": compile_and_cached_start(args.process_repeat)}
    res["plant_2"] = plant_alone("two-finger", "compiled", args.repeat)
    res["plant_2_numpy"] = plant_alone("two-finger", "numpy", max(1, args.repeat // 2))
    res["plant_15"] = plant_alone("five-finger", "compiled", args.repeat)
    if args.numpy:
        res["plant_15_numpy"] = plant_alone("five-finger", "numpy", 1)
    res["loop_2"] = closed_loop_run("two-finger", args.repeat)
    res["loop_15"] = closed_loop_run("five-finger", args.repeat)
    res["commands"] = commands(args.process_repeat)
    res["simulate_2_s"] = simulated_s(COMMANDS[0][1])
    res["sweep_200"] = sweep_aggregate(200)
    if args.sweep_1000:
        res["sweep_1000"] = sweep_aggregate(1000)

    c = res["compile"]
    cached, numpy_start = c["cached"], c["numpy"]
    load_cpu = cached["first_call_cpu_s"] - numpy_start["first_call_cpu_s"]
    unit = (numpy_start["run_cpu_s"] - cached["run_cpu_s"]) / numpy_start["work"]
    res["break_even"] = {"load_cpu_s": load_cpu, "saved_per_unit_cpu_s": unit, "work": load_cpu / unit}
    print(
        f"kernels: first call {c['first']['first_call_s']:.2f} s in a fresh process with an empty cache "
        f"(compile), {c['cached']['first_call_s']:.3f} s with the cache filled (cached start; CPU "
        f"{c['cached']['first_call_cpu_s']:.3f} s against {c['numpy']['first_call_cpu_s']:.3f} s for the "
        f"numpy kernel's; simulator import {c['cached']['import_s']:.3f} s, whole process "
        f"{c['cached']['process_s']:.2f} s)"
    )
    print(
        f"auto's break-even (fresh processes, median of {args.process_repeat}): numba's load "
        f"{load_cpu:.3f} s CPU / {unit * 1e3:.3f} ms CPU saved per unit of plant work (one two-finger "
        f"grasp: numpy {numpy_start['run_cpu_s']:.3f} s, compiled {cached['run_cpu_s']:.3f} s, "
        f"{numpy_start['work']:,} units) = {load_cpu / unit:,.0f} units; simulator.jit.AUTO_WORK = "
        f"{jit.AUTO_WORK:,}"
    )
    print(f"{'figure':40s} {'simulated':>9s} {'wall':>9s} {'factor':>8s} {'CPU factor':>10s}")
    rows = [
        ("plant alone, two fingers, compiled", res["plant_2"]),
        ("plant alone, two fingers, numpy", res["plant_2_numpy"]),
        ("plant alone, five fingers, compiled", res["plant_15"]),
    ]
    if args.numpy:
        rows.append(("plant alone, five fingers, numpy", res["plant_15_numpy"]))
    rows += [("closed loop, two fingers", res["loop_2"]), ("closed loop, five fingers", res["loop_15"])]
    for name, r in rows:
        print(
            f"{name:40s} {r['simulated_s']:8.2f}s {r['wall_s'] * 1e3:7.1f}ms {r['factor']:7.1f}x "
            f"{r['factor_cpu']:9.1f}x"
        )
    for n, key in ((2, "loop_2"), (15, "loop_15")):
        r = res[key]
        print(
            f"closed loop, {n} joints ({r['participating']} participating): coordinator "
            f"{r['coordinator_us']:.0f} us/sample (CPU {r['coordinator_us_cpu']:.0f}), plant "
            f"{r['plant_us']:.0f} us/sample (CPU {r['plant_us_cpu']:.0f}), plant share alone "
            f"{r['plant_factor']:.0f}x; phases {r['phases']}"
        )
    print(f"whole processes, median of {args.process_repeat} (wall s / CPU s):")
    print(f"  {'command':36s} {'runs':>4s} {'numpy':>13s} {'compiled':>13s} {'auto':>13s}  auto picks")
    for name, row in res["commands"].items():
        cells = " ".join(f"{row[k]['wall_s']:6.2f}/{row[k]['cpu_s']:<6.2f}" for k in KERNEL_CHOICES)
        print(f"  {name:36s} {row['runs']:4d} {cells}  {row['auto_picks']}")
    for key in ("sweep_200", "sweep_1000"):
        if key in res:
            r = res[key]
            print(
                f"sweep of {r['runs']} runs (scenario 1, both modes, 2 jobs, auto): "
                f"{r['simulated_s']:.0f} s simulated in {r['wall_s']:.1f} s wall ({r['factor']:.1f}x), "
                f"{r['cpu_s']:.1f} s CPU ({r['factor_cpu']:.1f}x)"
            )
    if "sweep_1000" in res:
        wall = res["sweep_1000"]["wall_s"]
        print(f"  goal: 1000 runs under a minute: {'met' if wall < 60 else 'not met'} ({wall:.1f} s)")
    sim = res["commands"][COMMANDS[0][0]]["auto"]
    factor = res["simulate_2_s"] / sim["wall_s"]
    print("targets:")
    for name, value in (
        ("two fingers, closed loop", res["loop_2"]["factor"]),
        ("two fingers, simulate process", factor),
        ("five fingers, closed loop", res["loop_15"]["factor"]),
        ("coordinator, 2 joints", res["loop_2"]["coordinator_us"]),
        ("coordinator, 15 joints", res["loop_15"]["coordinator_us"]),
        ("sweep, 200 runs, 2 jobs", res["sweep_200"]["factor"]),
    ):
        unit_name = TARGETS[name][2]
        print(f"  {name:32s} {value:8.1f}{unit_name:10s} {_verdict(name, value)}")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
