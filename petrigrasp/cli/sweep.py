"""``petrigrasp sweep SCENARIO --vary KEY=START:STOP:N|v1,v2 ... [--variant NAME=NET.pn[:RULES] ...]``: a
grid of perturbed scenarios under every coordination variant and the uncoordinated baseline, on all
cores or a Dask cluster: a CSV table, the robustness map and the variant summary."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from petrigrasp.cli import args as A
from petrigrasp.errors import EXIT_VIOLATED


def add_parser(sub: Any) -> None:
    sw = sub.add_parser(
        "sweep",
        help="a grid of perturbed scenarios under every variant: robustness map",
        description="Vary any numeric key of the scenario over a grid, run every point under "
        "each coordination variant and the uncoordinated baseline in parallel, "
        "write a CSV table, a robustness map and a summary per variant.",
    )
    sw.add_argument("scenario", metavar="SCENARIO")
    sw.add_argument(
        "--vary",
        metavar="KEY=START:STOP:N|v1,v2,...",
        action="append",
        default=[],
        help="N values from START to STOP, or the values listed; KEY any numeric key of the "
        "scenario (--list-keys prints them)",
    )
    A.variants(sw)
    sw.add_argument(
        "--coordination",
        choices=("on", "off", "both"),
        default="both",
        help="on: the variants only; off: the baseline only; both (default)",
    )
    sw.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    sw.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="run on the dask.distributed cluster whose scheduler listens at ADDRESS "
        "(e.g. tcp://host:8786) instead of local processes",
    )
    sw.add_argument(
        "--connect-timeout",
        type=A.seconds,
        default=30.0,
        metavar="SECONDS",
        help="how long to wait for the scheduler (default 30 s)",
    )
    sw.add_argument("--csv", metavar="FILE.csv", default=None, help="the table (default: out/sweep-NAME.csv)")
    sw.add_argument(
        "--plot",
        metavar="FILE.png|.svg|.pdf",
        default=None,
        help="the robustness map, a panel per variant (default: out/sweep-NAME.png)",
    )
    sw.add_argument(
        "--plot-diff",
        metavar="A,B",
        default=None,
        help="add a panel comparing variants A and B point by point",
    )
    sw.add_argument(
        "--summary",
        metavar="FILE.md|FILE.json",
        default=None,
        help="write the variant summary (default: beside the CSV, NAME-summary.md)",
    )
    sw.add_argument("--list-keys", action="store_true", help="print the keys --vary accepts and exit")
    sw.add_argument("--force", action="store_true", help="run variants whose nets fail their checks")
    sw.add_argument(
        "--strict",
        action="store_true",
        help="exit 2 when a grid point holds a value outside its plausible range, before any run",
    )
    sw.add_argument("--quiet", action="store_true", help="no progress line on stderr")
    A.time_budget(sw)
    sw.set_defaults(func=run)


def list_keys(path: str) -> int:
    from petrigrasp.grasp.scenario import read_scenario_file, sweepable_keys

    source = read_scenario_file(path)
    for key, value in sorted(sweepable_keys(source, source.scenario()).items()):
        print(f"{key:56} {'(default)' if value is None else format(value, 'g')}")
    return 0


def run(args: argparse.Namespace) -> int:
    if args.list_keys:
        return list_keys(args.scenario)
    from petrigrasp.cli.progress import ProgressLine, counter
    from petrigrasp.cli.simulate import warn_implausible
    from petrigrasp.grasp.scenario import read_scenario_file
    from petrigrasp.grasp.summary import summarize
    from petrigrasp.grasp.sweep import MAX_SWEEP_RUNS, SweepSpecError, grid, parse_vary, run_sweep
    from petrigrasp.grasp.variants import parse_variant
    from petrigrasp.io.output import check_outputs, write_files
    from petrigrasp.report.plots import check_plot_path, figure_sweep, rendered
    from petrigrasp.report.simulation import sweep_csv
    from petrigrasp.report.summary import check_summary_path, render_summary, summary_file

    if not args.vary:
        raise SweepSpecError(
            "--vary: give at least one KEY=START:STOP:N or KEY=v1,v2,... (--list-keys prints the keys)"
        )
    varies = [parse_vary(v) for v in args.vary]
    specs = [parse_variant(v) for v in args.variant]
    if args.jobs is not None and args.jobs < 1:
        raise SweepSpecError(f"--jobs: expected a positive integer, got {args.jobs}")
    modes = {"on": [True], "off": [False], "both": [True, False]}[args.coordination]
    total = len(grid(varies)) * ((len(specs) or 1) * (True in modes) + (False in modes))
    if total > MAX_SWEEP_RUNS:
        raise SweepSpecError(
            f"the grid has {total:,} runs, more than the sweep limit of {MAX_SWEEP_RUNS:,} "
            "(a run takes about 0.15 s of one core)"
        )
    if args.scheduler is not None and args.jobs is not None:
        raise SweepSpecError("--jobs and --scheduler exclude each other: the cluster's workers run the grid")
    diff = _diff_pair(args.plot_diff)
    source = read_scenario_file(args.scenario)
    name = Path(args.scenario).stem
    csv_path = Path(args.csv) if args.csv else Path("out") / f"sweep-{name}.csv"
    png_path = Path(args.plot) if args.plot else Path("out") / f"sweep-{name}.png"
    summary_path = Path(args.summary) if args.summary else csv_path.with_name(f"{csv_path.stem}-summary.md")
    check_summary_path(summary_path)
    scenario = source.scenario()
    inputs = [*scenario.input_files(), *(s.net for s in specs)]
    check_outputs([csv_path, png_path, summary_path], inputs, create=True)
    check_plot_path(png_path)
    line = ProgressLine(not args.quiet)
    result = run_sweep(
        source,
        varies,
        modes,
        args.jobs,
        progress=counter(line, "sweep"),
        scheduler=args.scheduler,
        time_budget_s=args.time_budget,
        variants=specs,
        force=args.force,
        on_checked=report_checks,
        connect_timeout_s=args.connect_timeout,
        on_planned=lambda scs: warn_implausible(args.scenario, scs, args.strict),
        connecting=lambda m: print(f"petrigrasp: {m}", file=sys.stderr, flush=True),
    )
    line.clear()
    rows = result.rows
    if diff is not None:
        known = list(dict.fromkeys(r["variant"] for r in rows))
        for n in diff:
            if n not in known:
                raise SweepSpecError(f"--plot-diff: no variant '{n}' ran (ran: {', '.join(known)})")
    for p in (csv_path, png_path, summary_path):
        p.parent.mkdir(parents=True, exist_ok=True)
    summary = summarize(rows, result.variants, result.skipped)
    figure = figure_sweep(rows, result.keys, title=f"{name}: " + " x ".join(result.keys), diff=diff)
    write_files(
        [
            (csv_path, sweep_csv(rows, result.keys)),
            (png_path, rendered(figure, png_path)),
            (summary_path, summary_file(summary, summary_path)),
        ]
    )  # all three or none
    print(render_summary(summary, "text"))
    print(f"wrote {csv_path}, {png_path} and {summary_path}", file=sys.stderr)
    errors = sum(1 for r in rows if r.get("error"))
    code = 0
    if errors:
        first = next(r["error"] for r in rows if r.get("error"))
        print(
            f"petrigrasp: {errors} of {len(rows)} run(s) failed (first: {first}); see the 'error' column",
            file=sys.stderr,
        )
        code = EXIT_VIOLATED
    if result.skipped:
        code = EXIT_VIOLATED
    return code


def _diff_pair(text: str | None) -> tuple[str, str] | None:
    from petrigrasp.grasp.sweep import SweepSpecError

    if text is None:
        return None
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 2 or not all(parts) or parts[0] == parts[1]:
        raise SweepSpecError(f"--plot-diff {text!r}: expected two different variant names, A,B")
    return parts[0], parts[1]


def report_checks(checks: list[Any], skipped: list[Any]) -> None:
    """Every variant whose net fails its checks, on stderr, before the first run."""
    from petrigrasp.report.check import render_check

    for c in [*checks, *skipped]:
        if c.passed:
            continue
        ran = c in checks
        print(
            f"petrigrasp: variant '{c.spec.name}' ({c.spec.net}, rules {c.rules}): the net fails its "
            f"checks; {'running it anyway (--force)' if ran else 'skipped (--force runs it anyway)'}",
            file=sys.stderr,
        )
        print(render_check(c.result, "text"), file=sys.stderr)
