"""The command line: a thin front end over the library (DESIGN section 8).

Exit codes: 0 success and no required property violated; 1 a property violated; 2 bad input; 3 a budget
exhausted. User errors print ``file:line:col: message`` with the source line and a caret, never a
traceback. Heavy modules are imported inside the commands so that start-up stays quick.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

# The analysis and the simulator do integer and small-vector work; OpenBLAS's thread pool only costs
# start-up CPU (about 0.1 s of a second core on this machine) and competes with sweep workers.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from petrigrasp import __version__
from petrigrasp.errors import EXIT_BAD_INPUT, InputError, PetrigraspError

DEFAULT_MAX_STATES = 5_000_000
DEFAULT_TIME_BUDGET_S = 120.0


def _joints(text: str) -> int | tuple[str, ...]:
    if text.isdigit():
        return int(text)
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise argparse.ArgumentTypeError("expected a joint count or a comma-separated list of joint names")
    return names


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text!r}")
    return value


SIM_COMMANDS = ("simulate", "compare", "sweep")
COMMANDS = ("check", "convert", *SIM_COMMANDS)


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The whole command line, or with ``only`` the top level and that one command.

    Why ``only``: each subparser costs argparse a round of gettext lookups (stat calls for every locale
    directory), so ``petrigrasp check`` on a small net spares about 5 ms by not building the other four.
    """
    if only is not None and only not in COMMANDS:
        raise ValueError(f"unknown command {only!r}; known: {', '.join(COMMANDS)}")
    parser = argparse.ArgumentParser(
        prog="petrigrasp",
        description="Petri-net grasp coordination: check nets, convert them, run the gripper scenarios.")
    parser.add_argument("--version", action="version", version=f"petrigrasp {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    if only in (None, "check"):
        _add_check(sub)
    if only in (None, "convert"):
        _add_convert(sub)
    if only is None or only in SIM_COMMANDS:
        from petrigrasp.sim_commands import add_commands

        add_commands(sub, only)  # simulate, compare, sweep
    return parser


def _add_check(sub: argparse._SubParsersAction) -> None:
    check = sub.add_parser("check", help="analyse a net: state space, deadlocks, liveness, invariants",
                           description="Analyse a .pn (DSL), .pnml or Tina .net file.")
    check.add_argument("net", metavar="NET", help="a .pn, .pnml or .net file")
    check.add_argument("--joints", type=_joints, default=None,
                       help="instantiate a template net over N joints (j1..jN) or named joints a,b,c")
    check.add_argument("--net-name", dest="net_name", default=None,
                       help="which net of a .pn file holding several (default: the first)")
    check.add_argument("--max-states", type=_positive, default=DEFAULT_MAX_STATES,
                       help=f"state budget of the exploration (default {DEFAULT_MAX_STATES:,})")
    check.add_argument("--time-budget", type=_seconds, default=DEFAULT_TIME_BUDGET_S, metavar="SECONDS",
                       help=f"wall-clock budget of the exploration (default {DEFAULT_TIME_BUDGET_S:g} s)")
    check.add_argument("--format", choices=("text", "json", "markdown"), default="text")
    check.add_argument("--dot", metavar="FILE", default=None,
                       help="write the net, and the reachability graph when small, as DOT")
    check.add_argument("--require", default=None, metavar="PROPS",
                       help="comma-separated properties whose violation gives exit 1: bounded, "
                            "deadlock-free, live, quasi-live, safe, reversible "
                            "(default: bounded,deadlock-free)")
    check.add_argument("--quiet", action="store_true", help="no progress messages on stderr")
    check.set_defaults(func=_cmd_check)


def _add_convert(sub: argparse._SubParsersAction) -> None:
    convert = sub.add_parser("convert", help="convert a net between formats by file extension",
                             description="Read IN (.pn, .pnml, .net) and write OUT (.pnml, .net, .dot).")
    convert.add_argument("input", metavar="IN")
    convert.add_argument("output", metavar="OUT")
    convert.add_argument("--joints", type=_joints, default=None, help="joints of a template .pn net")
    convert.add_argument("--allow-lossy", action="store_true",
                         help="drop what the target format cannot hold (guards, signals) instead of failing")
    convert.set_defaults(func=_cmd_convert)


def _load(path: str, joints: int | tuple[str, ...] | None, net_name: str | None = None):
    from petrigrasp.io.convert import load_net

    options: dict[str, object] = {}
    if joints is not None:
        options["joints"] = joints
    if net_name is not None:
        options["net"] = net_name
    if options and not path.lower().endswith(".pn"):
        raise InputError(f"{path}: --joints and --net-name apply to .pn files only")
    return load_net(path, **options)


def _cmd_check(args: argparse.Namespace) -> int:
    from petrigrasp.analysis.check import CheckOptions, run_check
    from petrigrasp.report import render_check

    rules = None
    if args.net.lower().endswith(".pn"):
        from petrigrasp.dsl import load_grasp

        net, rules = load_grasp(args.net, joints=args.joints, net=args.net_name)
    else:
        net = _load(args.net, args.joints, args.net_name)
    options = CheckOptions(max_states=args.max_states, time_budget_s=args.time_budget,
                           require=CheckOptions.parse_require(args.require),
                           progress=None if args.quiet else _progress_printer())
    result = run_check(net, options, rules)
    print(render_check(result, args.format))
    if args.dot:
        from petrigrasp.report import write_check_dot

        write_check_dot(result, args.dot)
    return result.exit_code


def _progress_printer():
    """Print exploration progress to stderr, at most once a second, only when it takes a while."""
    import time

    start = time.monotonic()
    last = [start]

    def progress(states: int, depth: int) -> None:
        now = time.monotonic()
        if now - start > 2.0 and now - last[0] >= 1.0 and sys.stderr.isatty():
            last[0] = now
            print(f"\r  exploring: {states:,} states, depth {depth}", end="", file=sys.stderr, flush=True)

    return progress


def _cmd_convert(args: argparse.Namespace) -> int:
    from petrigrasp.io.convert import save_net

    net = _load(args.input, args.joints)
    save_net(net, args.output, allow_lossy=args.allow_lossy)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv[0] if argv and argv[0] in COMMANDS else None)
    args = parser.parse_args(argv)
    try:
        code = int(args.func(args))
        if sys.stdout is not None:  # write errors (a full disk) are reported here, not at exit
            sys.stdout.flush()
        return code
    except PetrigraspError as exc:
        print(f"petrigrasp: {exc.format()}" if exc.span is None else exc.format(), file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("petrigrasp: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except OSError as exc:  # a file that cannot be written, a directory given as a file
        print(f"petrigrasp: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


def run() -> None:
    """The console script: ``main``, then exit without the interpreter's teardown.

    Why: tearing down a process that has imported numpy (freeing modules and arrays one by one) takes
    about 10 ms here, a tenth of a small net's whole ``check``. Every command has finished its work,
    closed its files and printed everything when ``main`` returns, so the only thing left to do is to
    flush the standard streams. ``main`` itself returns normally, for callers in the same process.
    """
    import contextlib

    code = main()
    for stream in (sys.stdout, sys.stderr):
        if stream is not None:  # None: started with the stream closed
            # a reader that went away (``| head``) or a full disk: main has said what it could
            with contextlib.suppress(OSError):
                stream.flush()
    os._exit(code)


if __name__ == "__main__":
    run()
