"""``include``: the files a scenario includes merged under it, remembering where each key came from, and
how a net section combines with an included one."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from petrigrasp.grasp.scenario.model import ScenarioError
from petrigrasp.grasp.scenario.tree import describe, plain
from petrigrasp.grasp.yamlfile import LineDict, read_yaml


def _read_yaml(path: Path) -> Any:
    return read_yaml(path, "scenario file", ScenarioError)


# -- merging includes, remembering where each key came from -----------------------------------------
@dataclass
class Origin:
    file: Path
    line: int | None


NET_SECTIONS = ("coordination", "baseline")  # the keys that name a net, its rules and their params


def _net_file(section: Mapping[str, Any], origin: Origin | None, fallback: Path) -> Path | None:
    net = section.get("net")
    if not isinstance(net, str):
        return None
    return ((origin.file if origin else fallback).parent / net).resolve()


def _inherit_net_section(
    base: dict[str, Any], over: Mapping[str, Any], origins: dict[str, Origin], file: Path, path: str
) -> None:
    """How an including file's net section combines with the included one's (docs/scenarios.md,
    "Includes"): another ``net`` file starts from that file's own rules and their defaults (the included
    ``rules``, ``net_name`` and ``params`` are dropped); other ``rules`` start from their own defaults
    (the included ``params`` are dropped); ``params: {}`` or ``params: null`` means none inherited.
    Parameters belong to the rules that declare them: carried into other rules they would be refused or,
    worse, mean something else."""
    if "net" in over and _net_file(over, Origin(file, None), file) != _net_file(
        base, origins.get(f"{path}.net"), file
    ):
        for key in ("rules", "net_name", "params"):
            base.pop(key, None)
    elif "rules" in over and over["rules"] != base.get("rules"):
        base.pop("params", None)
    if "params" in over and not over["params"]:
        base.pop("params", None)


def _merge(
    base: dict[str, Any],
    over: Mapping[str, Any],
    origins: dict[str, Origin],
    file: Path,
    prefix: str = "",
    known: dict[str, Origin] | None = None,
) -> None:
    """Merge ``over`` (read from ``file``) into ``base`` key by key, recording origins; ``known``: where
    the keys of ``base`` came from (default ``origins``)."""
    lines = getattr(over, "lines", {})
    for key, value in over.items():
        path = f"{prefix}{key}"
        if (
            not prefix
            and key in NET_SECTIONS
            and isinstance(value, Mapping)
            and isinstance(base.get(key), dict)
        ):
            _inherit_net_section(base[key], value, origins if known is None else known, file, path)
        origins[path] = Origin(file, lines.get(key))
        if isinstance(value, Mapping) and isinstance(base.get(key), dict):
            _merge(base[key], value, origins, file, path + ".")
        else:
            base[key] = plain(value)
            if isinstance(value, Mapping):
                _record(value, origins, file, path + ".")


def _record(value: Mapping[str, Any], origins: dict[str, Origin], file: Path, prefix: str) -> None:
    lines = getattr(value, "lines", {})
    for key, v in value.items():
        origins[f"{prefix}{key}"] = Origin(file, lines.get(key))
        if isinstance(v, Mapping):
            _record(v, origins, file, f"{prefix}{key}.")


def resolve_includes(
    path: Path, stack: tuple[Path, ...], origins: dict[str, Origin], files: list[Path]
) -> dict[str, Any]:
    path = path.resolve() if path.exists() else path
    if path in stack:
        chain = " -> ".join(str(p) for p in (*stack, path))
        raise ScenarioError(f"{path}: include: the files include each other ({chain})")
    data = _read_yaml(path)
    files.append(path)
    if data is None:
        data = LineDict()
        data.lines = {}
    if not isinstance(data, Mapping):
        raise ScenarioError(f"{path}: expected a mapping of keys at the top level, got {describe(data)}")
    merged: dict[str, Any] = {}
    inc = data.get("include")
    if inc is not None:
        line = getattr(data, "lines", {}).get("include")
        where = f"{path}:{line}" if line else str(path)
        items = inc if isinstance(inc, list) else [inc]
        for item in items:
            if not isinstance(item, str) or not item:
                raise ScenarioError(
                    f"{where}: include: expected a file name or a list of file names, got {describe(item)}"
                )
            target = path.parent / item
            if not target.exists():
                raise ScenarioError(f"{where}: include: no such file '{item}' (looked for {target})")
            try:
                sub = resolve_includes(target, (*stack, path), origins, files)
            except ScenarioError as exc:
                if target.is_file():  # a problem inside it: the message names it
                    raise
                raise ScenarioError(f"{where}: include '{item}': {exc.message}") from None
            _merge(merged, sub, {}, target, known=origins)  # the recursion recorded their origins
    own = LineDict({k: v for k, v in data.items() if k != "include"})
    own.lines = getattr(data, "lines", {})
    _merge(merged, own, origins, path)
    return merged
