"""``petrigrasp simulate SCENARIO``: one closed-loop run on the bundled gripper, with its metrics."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import Any

from petrigrasp.cli import args as A


def add_parser(sub: Any) -> None:
    sim = sub.add_parser(
        "simulate",
        help="run one scenario on the bundled gripper, print the metrics",
        description="Run SCENARIO.yaml closed loop (paper eqs. 18-22 metrics).",
    )
    sim.add_argument("scenario", metavar="SCENARIO", help="a scenario YAML file")
    sim.add_argument(
        "--coordination",
        type=A.on_off,
        default=True,
        metavar="on|off",
        help="with the coordination net (on, default) or the uncoordinated baseline (off)",
    )
    sim.add_argument("--format", choices=("text", "json"), default="text")
    sim.add_argument(
        "--plot",
        metavar="FILE.png",
        default=None,
        help="write Fig. 3 of the run, every joint (.png, .svg or .pdf)",
    )
    sim.add_argument(
        "--plot-scene",
        metavar="FILE.png",
        default=None,
        help="write the paper's Fig. 5: hand and object at the start and at the grasp",
    )
    sim.add_argument("--trace", metavar="FILE.csv", default=None, help="write the trace, one row per sample")
    sim.add_argument("--force", action="store_true", help="run a coordination net that fails its checks")
    sim.add_argument(
        "--strict",
        action="store_true",
        help="exit 2 on a value outside its plausible range (before the run) or when the run "
        "leaves what the model represents (valid: false)",
    )
    A.time_budget(sim)
    sim.set_defaults(func=run)


def warn_implausible(where: str, scenarios: Sequence[Any], strict: bool) -> None:
    """Every implausible value of ``scenarios`` as a warning on stderr, once; with ``strict`` exit 2."""
    from petrigrasp.grasp.plausible import implausible, refuse_or_warn

    found = list(dict.fromkeys(f for sc in scenarios for f in implausible(sc)))
    for line in refuse_or_warn(where, found, strict):
        print(line, file=sys.stderr)


def rows(results: Sequence[Any]) -> list[dict[str, Any]]:
    """The JSON rows of runs, with the paper's values beside them."""
    from petrigrasp.grasp.paper import annotate

    return annotate([r.to_dict() for r in results])


def run(args: argparse.Namespace) -> int:
    from petrigrasp.grasp.runner import run as run_scenario
    from petrigrasp.grasp.scenario import load_scenario
    from petrigrasp.io.output import check_outputs, write_files
    from petrigrasp.report.simulation import render_simulate, trace_csv

    scenario = load_scenario(args.scenario)
    warn_implausible(args.scenario, [scenario], args.strict)
    check_outputs([args.trace, args.plot, args.plot_scene], scenario.input_files())
    for plot in (args.plot, args.plot_scene):
        if plot:
            from petrigrasp.report.plots import check_plot_path

            check_plot_path(plot)
    result = run_scenario(scenario, args.coordination, force=args.force, time_budget_s=args.time_budget)
    print(render_simulate(rows([result])[0], args.format))
    files: list[tuple[str, str | bytes]] = []  # written together, all or none
    if args.trace:
        files.append((args.trace, trace_csv(result)))
    if args.plot or args.plot_scene:
        from petrigrasp.report.plots import figure_run, figure_scene, rendered

        if args.plot:
            files.append((args.plot, rendered(figure_run(result), args.plot)))
        if args.plot_scene:
            files.append((args.plot_scene, rendered(figure_scene(result), args.plot_scene)))
    write_files(files)
    written = [p for p, _ in files]
    if written:
        print(f"wrote {', '.join(written)}", file=sys.stderr)
    v = result.validity
    if args.strict and v is not None and not v.valid:
        print(f"petrigrasp: {args.scenario}: invalid run (--strict): {v.invalid_reason}", file=sys.stderr)
        return 2
    return 0
