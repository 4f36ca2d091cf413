"""The simulation subcommands of the command line (DESIGN section 8): ``simulate``, ``compare``, ``sweep``.

``add_commands(subparsers)`` registers them on the CLI's subparsers; every command returns an exit code
and raises ``InputError`` subclasses for user errors (``cli.main`` prints them, exit 2). Heavy modules are
imported inside the commands.
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from petrigrasp.errors import EXIT_VIOLATED, InputError, PetrigraspError, did_you_mean

if TYPE_CHECKING:  # pragma: no cover - the commands import pathlib when they run (4 ms of every start-up)
    from pathlib import Path

MAX_SWEEP_RUNS = 100_000
SWEEP_KEYS = ("object.radius_cm", "object.x_cm", "object.y_cm", "object.mass_kg", "object.k_F_N_per_m",
              "object.mu_static", "object.mu_dynamic")


class SweepSpecError(InputError):
    """A ``--vary`` specification is malformed."""


def _on_off(text: str) -> bool:
    if text in ("on", "off"):
        return text == "on"
    raise argparse.ArgumentTypeError(f"expected 'on' or 'off', got {text!r}")


def add_commands(subparsers: Any, only: str | None = None) -> None:
    """Register ``simulate``, ``compare`` and ``sweep`` (or ``only`` that one) on an ``add_subparsers()``
    object."""
    if only in (None, "simulate"):
        _add_simulate(subparsers)
    if only in (None, "compare"):
        _add_compare(subparsers)
    if only in (None, "sweep"):
        _add_sweep(subparsers)


def _add_simulate(subparsers: Any) -> None:
    sim = subparsers.add_parser("simulate", help="run one scenario on the bundled gripper, print the metrics",
                                description="Run SCENARIO.yaml closed loop (paper eqs. 18-22 metrics).")
    sim.add_argument("scenario", metavar="SCENARIO", help="a scenario YAML file")
    sim.add_argument("--coordination", type=_on_off, default=True, metavar="on|off",
                     help="with the coordination net (on, default) or the uncoordinated baseline (off)")
    sim.add_argument("--format", choices=("text", "json"), default="text")
    sim.add_argument("--plot", metavar="FILE.png", default=None, help="write a Fig.-3-like plot of the run")
    sim.add_argument("--trace", metavar="FILE.csv", default=None, help="write the trace, one row per sample")
    sim.add_argument("--force", action="store_true", help="run a coordination net that fails its checks")
    sim.set_defaults(func=cmd_simulate)


def _add_compare(subparsers: Any) -> None:
    cmp = subparsers.add_parser("compare", help="Tables III and IV: each scenario with and without LC",
                                description="Run each SCENARIO with and without coordination; print ours "
                                            "beside the paper's Tables III and IV.")
    cmp.add_argument("scenarios", metavar="SCENARIO", nargs="+")
    cmp.add_argument("--format", choices=("text", "json", "markdown"), default="text")
    cmp.add_argument("--plot-dir", metavar="DIR", help="write a Fig.-3-like plot of every run")
    cmp.add_argument("--force", action="store_true", help="run coordination nets that fail their checks")
    cmp.set_defaults(func=cmd_compare)


def _add_sweep(subparsers: Any) -> None:
    sw = subparsers.add_parser("sweep", help="a grid of perturbed scenarios on all cores: robustness map",
                               description="Vary object keys over grids, run every point with and without "
                                           "coordination in parallel, write a CSV table and a robustness "
                                           "map (minimal aim reached).")
    sw.add_argument("scenario", metavar="SCENARIO")
    sw.add_argument("--vary", metavar="KEY=START:STOP:N", action="append", required=True,
                    help=f"a grid of N values from START to STOP; KEY one of {', '.join(SWEEP_KEYS)}")
    sw.add_argument("--coordination", choices=("on", "off", "both"), default="both")
    sw.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    sw.add_argument("--csv", metavar="FILE.csv", default=None, help="the table (default: out/sweep-NAME.csv)")
    sw.add_argument("--plot", metavar="FILE.png", default=None,
                    help="the robustness map (default: out/sweep-NAME.png)")
    sw.add_argument("--quiet", action="store_true", help="no progress line on stderr")
    sw.set_defaults(func=cmd_sweep)


# -- simulate ----------------------------------------------------------------------------------------
def _rows(results: Sequence[Any]) -> list[dict[str, Any]]:
    from petrigrasp.sim_report import annotate

    return annotate([r.to_dict() for r in results])


def cmd_simulate(args: argparse.Namespace) -> int:
    from petrigrasp.runner import run
    from petrigrasp.scenario import load_scenario
    from petrigrasp.sim_report import plot_run, render_simulate, write_trace_csv

    scenario = load_scenario(args.scenario)
    result = run(scenario, args.coordination, force=args.force)
    row = _rows([result])[0]
    print(render_simulate(row, args.format))
    if args.trace:
        write_trace_csv(result, args.trace)
    if args.plot:
        plot_run(result, args.plot)
    return 0


# -- compare -----------------------------------------------------------------------------------------
def compare(paths: Sequence[str | Path], plot_dir: str | Path | None = None,
            force: bool = False) -> list[dict[str, Any]]:
    """Run each scenario both ways; the annotated rows (and plots, when ``plot_dir`` is given)."""
    from pathlib import Path

    from petrigrasp.runner import run_both
    from petrigrasp.scenario import load_scenario
    from petrigrasp.sim_report import plot_run

    scenarios = [load_scenario(p) for p in paths]  # all validated before the first run
    results = []
    for sc in scenarios:
        pair = run_both(sc, force=force)
        results.extend(pair)
        if plot_dir is not None:
            out = Path(plot_dir)
            out.mkdir(parents=True, exist_ok=True)
            for r in pair:
                plot_run(r, out / f"{sc.name}-lc-{'on' if r.coordination else 'off'}.png")
    return _rows(results)


def cmd_compare(args: argparse.Namespace) -> int:
    from petrigrasp.sim_report import render_compare

    print(render_compare(compare(args.scenarios, args.plot_dir, args.force), args.format))
    return 0


# -- sweep -------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Vary:
    key: str
    values: tuple[float, ...]


def parse_vary(text: str) -> Vary:
    """``KEY=START:STOP:N`` -> N values from START to STOP inclusive (N = 1: START)."""
    key, sep, spec = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise SweepSpecError(f"--vary {text!r}: expected KEY=START:STOP:N, e.g. object.x_cm=-0.5:0.5:11")
    if key not in SWEEP_KEYS:
        short = f"object.{key}" if f"object.{key}" in SWEEP_KEYS else None
        raise SweepSpecError(f"--vary {text!r}: unknown key '{key}'",
                             hint=(f"did you mean '{short}'?" if short else did_you_mean(key, SWEEP_KEYS))
                             or f"known: {', '.join(SWEEP_KEYS)}")
    parts = spec.split(":")
    if len(parts) != 3:
        raise SweepSpecError(f"--vary {text!r}: expected START:STOP:N after '=', got {spec!r}")
    try:
        start, stop = float(parts[0]), float(parts[1])
    except ValueError:
        raise SweepSpecError(f"--vary {text!r}: START and STOP must be numbers, got {parts[0]!r}, "
                             f"{parts[1]!r}") from None
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise SweepSpecError(f"--vary {text!r}: START and STOP must be finite")
    try:
        n = int(parts[2])
    except ValueError:
        raise SweepSpecError(f"--vary {text!r}: N must be a positive integer, got {parts[2]!r}") from None
    if n < 1:
        raise SweepSpecError(f"--vary {text!r}: N must be a positive integer, got {n}")
    if n > MAX_SWEEP_RUNS:
        raise SweepSpecError(f"--vary {text!r}: N = {n:,} exceeds the sweep limit of {MAX_SWEEP_RUNS:,} runs")
    values = (start,) if n == 1 else tuple(start + (stop - start) * i / (n - 1) for i in range(n))
    return Vary(key, tuple(round(v, 12) for v in values))


def _sweep_point(task: tuple[Any, dict[str, float], bool]) -> dict[str, Any]:
    """One grid point (runs in a worker process)."""
    from petrigrasp.runner import run

    scenario, vary, coordination = task
    row: dict[str, Any] = {"vary": vary, "coordination": coordination}
    try:
        sc = scenario.with_object(**{k.split(".", 1)[1]: v for k, v in vary.items()})
        d = run(sc, coordination).to_dict()
        row.update({k: d[k] for k in ("phases", "complete", "phase3_not_reached", "n_uP", "n_uV", "dx_cm",
                                      "dy_cm", "Q_e", "held_s", "released", "duration_s")})
        row["error"] = None
    except PetrigraspError as exc:
        row["error"] = exc.message
        row["complete"] = False
    return row


class Progress:
    """A one-line progress bar on stderr: ``\\r  sweep  123/400  31%  [#####.....]  eta 12 s``."""

    def __init__(self, total: int, enabled: bool = True, width: int = 30) -> None:
        self.total, self.enabled, self.width = total, enabled, width
        self.done = 0
        self.started = time.monotonic()
        self._last = 0.0

    def advance(self, n: int = 1) -> None:
        self.done += n
        now = time.monotonic()
        if not self.enabled or (now - self._last < 0.1 and self.done < self.total):
            return
        self._last = now
        frac = self.done / self.total if self.total else 1.0
        elapsed = now - self.started
        eta = elapsed / frac - elapsed if frac > 0 else 0.0
        bar = "#" * round(frac * self.width)
        print(f"\r  sweep {self.done:>6}/{self.total}  {frac:4.0%}  [{bar.ljust(self.width, '.')}]  "
              f"eta {eta:5.0f} s", end="", file=sys.stderr, flush=True)
        if self.done >= self.total:
            print(file=sys.stderr, flush=True)


def sweep(scenario_path: str | Path, varies: Sequence[Vary], modes: Sequence[bool], jobs: int | None = None,
          progress: bool = True) -> list[dict[str, Any]]:
    """Run the grid (the product of every ``Vary``) in each mode on ``jobs`` processes; rows in grid order."""
    from petrigrasp.scenario import load_scenario

    keys = [v.key for v in varies]
    if len(set(keys)) != len(keys):
        raise SweepSpecError(f"--vary: a key is given twice ({', '.join(keys)})")
    scenario = load_scenario(scenario_path)
    grid = [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*(v.values for v in varies))]
    tasks = [(scenario, point, mode) for point in grid for mode in modes]
    if len(tasks) > MAX_SWEEP_RUNS:
        raise SweepSpecError(f"--vary: {len(tasks)} runs exceed the limit of {MAX_SWEEP_RUNS}")
    bar = Progress(len(tasks), progress)
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(tasks)))
    results: list[dict[str, Any] | None] = [None] * len(tasks)
    if jobs == 1:
        for i, t in enumerate(tasks):
            results[i] = _sweep_point(t)
            bar.advance()
    else:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        with ProcessPoolExecutor(max_workers=jobs) as pool:
            futures = {pool.submit(_sweep_point, t): i for i, t in enumerate(tasks)}
            for f in as_completed(futures):
                results[futures[f]] = f.result()
                bar.advance()
    return [r for r in results if r is not None]


def write_sweep_csv(rows: Sequence[dict[str, Any]], keys: Sequence[str], path: str | Path) -> Path:
    import csv
    from pathlib import Path

    cols = ["coordination", "phases", "complete", "phase3_not_reached", "n_uP", "n_uV", "dx_cm", "dy_cm",
            "Q_e", "held_s", "released", "error"]
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow([*keys, *cols])
        for r in rows:
            vals = []
            for c in cols:
                v = r.get(c)
                if c == "coordination":
                    v = "on" if v else "off"
                elif c == "phases" and v is not None:
                    v = " ".join(str(x) for x in v)
                elif isinstance(v, float):
                    v = f"{v:.6g}"
                vals.append("" if v is None else v)
            w.writerow([*(f"{r['vary'][k]:g}" for k in keys), *vals])
    return path


def cmd_sweep(args: argparse.Namespace) -> int:
    from pathlib import Path

    from petrigrasp.sim_report import plot_robustness

    varies = [parse_vary(v) for v in args.vary]
    if args.jobs is not None and args.jobs < 1:
        raise SweepSpecError(f"--jobs: expected a positive integer, got {args.jobs}")
    modes = {"on": [True], "off": [False], "both": [True, False]}[args.coordination]
    total = math.prod(len(v.values) for v in varies) * len(modes)
    if total > MAX_SWEEP_RUNS:
        raise SweepSpecError(f"the grid has {total:,} runs, more than the sweep limit of {MAX_SWEEP_RUNS:,} "
                             "(a run takes about 0.15 s of one core)")
    rows = sweep(args.scenario, varies, modes, args.jobs, progress=not args.quiet)
    keys = [v.key for v in varies]
    name = Path(args.scenario).stem
    csv_path = Path(args.csv) if args.csv else Path("out") / f"sweep-{name}.csv"
    png_path = Path(args.plot) if args.plot else Path("out") / f"sweep-{name}.png"
    for p in (csv_path, png_path):
        p.parent.mkdir(parents=True, exist_ok=True)
    write_sweep_csv(rows, keys, csv_path)
    plot_robustness(rows, keys, png_path)
    errors = sum(1 for r in rows if r.get("error"))
    for mode in modes:
        sel = [r for r in rows if r["coordination"] is mode]
        ok = sum(1 for r in sel if r["complete"])
        print(f"coordination {'on' if mode else 'off'}: minimal aim reached in {ok} of {len(sel)} runs")
    print(f"wrote {csv_path} and {png_path}")
    if errors:
        first = next(r["error"] for r in rows if r.get("error"))
        print(f"petrigrasp: {errors} of {len(rows)} run(s) failed (first: {first}); see the 'error' column",
              file=sys.stderr)
        return EXIT_VIOLATED
    return 0
