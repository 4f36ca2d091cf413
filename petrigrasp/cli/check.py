"""``petrigrasp check NET``: analyse a net and say which required properties hold (exit 0, 1, 2 or 3)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from petrigrasp.cli import args as A
from petrigrasp.io.formats import READ_FORMATS

DEFAULT_MAX_STATES = 5_000_000
DEFAULT_TIME_BUDGET_S = 120.0


def add_parser(sub: Any) -> None:
    check = sub.add_parser(
        "check",
        help="analyse a net: state space, deadlocks, liveness, invariants",
        description="Analyse a .pn (DSL), .pnml or Tina .net file, or standard input (-).",
    )
    check.add_argument("net", metavar="NET", help="a .pn, .pnml or .net file; - for standard input")
    check.add_argument(
        "--input-format",
        choices=READ_FORMATS,
        default=None,
        help="the format of NET, whatever its name (needed for -)",
    )
    check.add_argument(
        "--joints",
        type=A.joints,
        default=None,
        help="instantiate a template net over N joints (j1..jN) or named joints a,b,c",
    )
    check.add_argument(
        "--net-name",
        dest="net_name",
        default=None,
        help="which net of a .pn file holding several (default: the first)",
    )
    check.add_argument(
        "--max-states",
        type=A.positive_int,
        default=DEFAULT_MAX_STATES,
        help=f"state budget of the exploration (default {DEFAULT_MAX_STATES:,})",
    )
    check.add_argument(
        "--time-budget",
        type=A.seconds,
        default=DEFAULT_TIME_BUDGET_S,
        metavar="SECONDS",
        help=f"wall-clock budget of the exploration (default {DEFAULT_TIME_BUDGET_S:g} s)",
    )
    check.add_argument("--format", choices=("text", "json", "markdown"), default="text")
    check.add_argument(
        "--dot",
        metavar="FILE",
        default=None,
        help="write the net as DOT to FILE, and the state space, when small, to FILE.rg.dot",
    )
    check.add_argument(
        "--require",
        default=None,
        metavar="PROPS",
        help="comma-separated properties whose violation gives exit 1: bounded, "
        "deadlock-free, live, quasi-live, safe, reversible "
        "(default: bounded,deadlock-free)",
    )
    check.add_argument(
        "--formulas",
        action="append",
        default=[],
        metavar="FILE.xml",
        help="answer every formula of a Model Checking Contest property file (repeatable)",
    )
    check.add_argument("--quiet", action="store_true", help="no progress messages on stderr")
    check.add_argument(
        "--verbose",
        action="store_true",
        help="text report: every terminal marking and non-live transition, lines uncut",
    )
    check.set_defaults(func=run)


def load(args: argparse.Namespace) -> tuple[Any, Any]:
    """The net to check and its rules (``.pn`` only; else None), from NET or standard input."""
    from petrigrasp.errors import InputError
    from petrigrasp.io.formats import format_of, named_format, source_name
    from petrigrasp.sources import read_text

    if args.input_format is None and named_format(args.net) is None:
        raise InputError(
            f"NET {args.net!r} does not name its format; give it with --input-format "
            f"({', '.join(READ_FORMATS)})"
        )
    fmt = format_of(args.net, args.input_format)
    if fmt == "pn":
        from petrigrasp.dsl import loads_grasp

        return loads_grasp(read_text(args.net), source_name(args.net), joints=args.joints, net=args.net_name)
    if args.joints is not None:
        raise InputError(f"{source_name(args.net)}: --joints applies to .pn files only")
    if args.net_name is not None and fmt != "pnml":
        raise InputError(f"{source_name(args.net)}: --net-name applies to .pn and .pnml files only")
    from petrigrasp.io.convert import load_net

    def warn(message: str) -> None:
        if not args.quiet:
            print(f"petrigrasp: warning: {message}", file=sys.stderr)

    return load_net(args.net, format=fmt, net=args.net_name, warn=warn), None


def run(args: argparse.Namespace) -> int:
    from petrigrasp.analysis.result import CheckOptions, parse_require
    from petrigrasp.cli.progress import ProgressLine, counter, exploration
    from petrigrasp.report.check import render_check

    require = parse_require(args.require)
    if args.dot:
        from petrigrasp.io.output import check_outputs
        from petrigrasp.report.dot import state_space_dot_path

        check_outputs([args.dot, state_space_dot_path(args.dot)], [args.net, *args.formulas])
    net, rules = load(args)
    formulas: tuple[Any, ...] = ()
    if args.formulas:
        from petrigrasp.io.formulas import read_formulas

        formulas = tuple(q for path in args.formulas for q in read_formulas(path, net))
    line = ProgressLine(not args.quiet, delay_s=2.0)
    options = CheckOptions(
        max_states=args.max_states,
        time_budget_s=args.time_budget,
        require=require,
        progress=exploration(line),
        formulas=formulas,
        formula_progress=counter(line, "formulas") if formulas else None,
        phase=lambda name: line.show(f"  {name} ...", force=True),
    )
    if rules is not None:
        from petrigrasp.grasp.checks import check_coordination

        result = check_coordination(net, rules, options)
    else:
        from petrigrasp.analysis.check import run_check

        result = run_check(net, options)
    line.clear()
    print(render_check(result, args.format, verbose=args.verbose))
    if args.dot:
        import sys

        from petrigrasp.report.dot import write_check_dot

        written, why = write_check_dot(result, args.dot)
        if not args.quiet:
            tail = f"; not the state space: {why}" if why is not None else ""
            print(f"wrote {' and '.join(map(str, written))}{tail}", file=sys.stderr)
    return result.exit_code
