"""The few functions of the flat API that are more than a name for a library function: reading a net
whatever its format, checking with keyword options, and formatting a check's report."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover - annotations only
    from petrigrasp.analysis.result import CheckResult
    from petrigrasp.model.net import Net

Joints = int | Sequence[str] | None


def parse(text: str, filename: str | None = None, *, joints: Joints = None, net: str | None = None) -> Net:
    """A net from the text of the net language (the net named ``net``, else the first); a template over
    joints is instantiated over ``joints`` (a count, giving j1..jN, or member names)."""
    from petrigrasp.dsl import loads

    return loads(text, filename, _joints(joints), net)


def load(path: str | Path, *, joints: Joints = None, net: str | None = None) -> Net:
    """A net from a file, by its extension: ``.pn`` (the net language), ``.pnml``, ``.net`` (Tina)."""
    from petrigrasp.io.convert import load_net

    return load_net(path, joints=_joints(joints), net=net)


def save(net: Net, path: str | Path, *, allow_lossy: bool = False) -> None:
    """Write ``net`` in the format its extension names (``.pnml``, ``.net``, ``.dot``, ...); what the
    format cannot hold is an error unless ``allow_lossy``."""
    from petrigrasp.io.convert import save_net

    save_net(net, path, allow_lossy=allow_lossy)


def convert(
    source: str | Path, target: str | Path, *, joints: Joints = None, allow_lossy: bool = False
) -> None:
    """Read ``source`` and write it to ``target``, each format chosen by its extension (PNML to PNML keeps
    the ids, labels and graphics)."""
    from petrigrasp.io.convert import convert as convert_net

    convert_net(source, target, joints=_joints(joints), allow_lossy=allow_lossy)


def check(
    net: Net,
    *,
    require: str | Sequence[str] | None = None,
    max_states: int = 5_000_000,
    time_budget_s: float | None = None,
) -> CheckResult:
    """``petrigrasp check`` on a net in memory. ``require`` names the properties whose violation counts
    (``"live,safe"`` or a list; default bounded and deadlock-free)."""
    from petrigrasp.analysis.check import run_check
    from petrigrasp.analysis.result import CheckOptions, parse_require

    text = require if require is None or isinstance(require, str) else ",".join(require)
    options = CheckOptions(max_states=max_states, time_budget_s=time_budget_s, require=parse_require(text))
    return run_check(net, options)


def render(result: CheckResult, fmt: str = "text") -> str:
    """A check's report as ``text``, ``markdown`` or ``json``."""
    from petrigrasp.report.check import render_check

    return render_check(result, fmt)


def _joints(joints: Joints) -> int | tuple[str, ...] | None:
    return joints if joints is None or isinstance(joints, int) else tuple(joints)
