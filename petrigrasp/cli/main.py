"""The command line: a thin front end over the library and the application.

Exit codes: 0 success and no required property violated; 1 a property violated; 2 bad input; 3 a budget
exhausted. User errors print ``file:line:col: message`` with the source line and a caret, never a
traceback. Each command is a module of this package (``add_parser``, ``run``); heavy modules are
imported inside the commands so that start-up stays quick.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

# The analysis and the simulator do integer and small-vector work; OpenBLAS's thread pool only costs
# start-up CPU and competes with the sweep's worker processes for the cores.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from petrigrasp import __version__
from petrigrasp.errors import EXIT_BAD_INPUT, PetrigraspError

COMMANDS = ("check", "convert", "simulate", "compare", "sweep")  # each a module of this package


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The whole command line, or with ``only`` the top level and that one command.

    Why ``only``: each subparser costs argparse a round of gettext lookups (stat calls for every locale
    directory), so ``petrigrasp check`` on a small net spares about 5 ms by not building the other four.
    """
    from importlib import import_module

    if only is not None and only not in COMMANDS:
        raise ValueError(f"unknown command {only!r}; known: {', '.join(COMMANDS)}")
    parser = argparse.ArgumentParser(
        prog="petrigrasp",
        description="Petri-net grasp coordination: check nets, convert them, run the gripper scenarios.",
    )
    parser.add_argument("--version", action="version", version=f"petrigrasp {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        if only in (None, name):
            import_module(f"petrigrasp.cli.{name}").add_parser(sub)
    return parser


def _report_refusal(exc: PetrigraspError) -> None:
    """A coordination net refused before a run: the message, then the failed check's report."""
    coordinator = sys.modules.get("petrigrasp.grasp.coordinator")  # not imported: not a refusal
    if coordinator is not None and isinstance(exc, coordinator.CoordinationRefused) and exc.check is not None:
        from petrigrasp.report.check import render_check

        print(render_check(exc.check, "text"), file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv[0] if argv and argv[0] in COMMANDS else None)
    args = parser.parse_args(argv)
    try:
        code = int(args.func(args))
        if sys.stdout is not None:  # write errors (a full disk) are reported here, not at exit
            sys.stdout.flush()
        return code
    except BrokenPipeError:
        return 0
    except OSError as exc:  # a file that cannot be written; without a file name: standard output
        print(f"petrigrasp: {exc.filename or '<stdout>'}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except PetrigraspError as exc:
        print(f"petrigrasp: {exc.format()}" if exc.span is None else exc.format(), file=sys.stderr)
        _report_refusal(exc)
        return exc.exit_code
    except KeyboardInterrupt:
        print("petrigrasp: interrupted", file=sys.stderr)
        return 130


def run() -> None:
    """The console script: ``main``, then exit without the interpreter's teardown.

    Why: tearing down a process that has imported numpy frees modules and arrays one by one, a
    noticeable share of a small net's whole ``check`` (benchmarks/README.md). Every command has
    finished its work, closed its files and printed everything when ``main`` returns, so the only thing
    left to do is to flush the standard streams. ``main`` itself returns normally, for callers in the
    same process.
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
