"""Argument types and shared options of the commands; each raises ``argparse.ArgumentTypeError`` with a
message that names what was expected."""

from __future__ import annotations

import argparse
import re

from petrigrasp.limits import MAX_JOINTS

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def joints(text: str) -> int | tuple[str, ...]:
    """``--joints``: a joint count (members j1..jN) or comma-separated joint names."""
    if text.isdigit():
        n = int(text) if len(text) <= 6 else MAX_JOINTS + 1
        if not 1 <= n <= MAX_JOINTS:
            raise argparse.ArgumentTypeError(
                f"expected a joint count from 1 to {MAX_JOINTS}, got {_short(text)}"
            )
        return n
    names = tuple(n.strip() for n in text.split(","))
    if not names or not all(_NAME.fullmatch(n) for n in names):
        raise argparse.ArgumentTypeError(
            f"expected a joint count or comma-separated joint names (letters, "
            f"digits and _, not starting with a digit), got {_short(text)}"
        )
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"a joint is named twice in {_short(text)}")
    if len(names) > MAX_JOINTS:
        raise argparse.ArgumentTypeError(f"{len(names)} joints: a template takes at most {MAX_JOINTS}")
    return names


def positive_int(text: str) -> int:
    try:
        value = int(text[:19])  # beyond 18 digits is no budget but a typo, refused below
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {_short(text)}") from None
    if value <= 0 or len(text.strip()) > 18:
        raise argparse.ArgumentTypeError(
            f"expected a positive integer of at most 18 digits, got {_short(text)}"
        )
    return value


def seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {_short(text)}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive finite number of seconds, got {_short(text)}")
    return value


def _short(text: str) -> str:
    """``text`` quoted for a message, a long one cut."""
    return repr(text) if len(text) <= 40 else f"{text[:20]!r}... ({len(text)} characters)"


def on_off(text: str) -> bool:
    if text in ("on", "off"):
        return text == "on"
    raise argparse.ArgumentTypeError(f"expected 'on' or 'off', got {text!r}")


SIMULATION_TIME_BUDGET_S = 120.0  # grasp.runner.DEFAULT_TIME_BUDGET_S, without importing the application


def time_budget(parser: argparse.ArgumentParser) -> None:
    """``--time-budget`` of the simulation commands: per run, checked before it and during it."""
    parser.add_argument(
        "--time-budget",
        type=seconds,
        default=SIMULATION_TIME_BUDGET_S,
        metavar="SECONDS",
        help=f"wall-clock budget of each run (default {SIMULATION_TIME_BUDGET_S:g} s); a run "
        "whose parameters need more is refused before it starts",
    )


def variants(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--variant",
        metavar="NAME=NET.pn[:RULES]",
        action="append",
        default=[],
        help="a coordination variant to run every scenario under (repeatable; default: the "
        "scenario's own net, named by the net's name)",
    )
