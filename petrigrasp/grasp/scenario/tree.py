"""Helpers over the merged YAML tree: plain mappings, dotted leaves, a value described for a message."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any


def plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [plain(v) for v in value]
    return value


# -- validation --------------------------------------------------------------------------------------
def describe(value: Any) -> str:
    if isinstance(value, str):
        return repr(value)
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"{str(value).lower()} (a boolean)"
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return repr(value)


def flatten(data: Mapping[str, Any], prefix: str) -> list[tuple[str, Any]]:
    out: list[tuple[str, Any]] = []
    for key, value in data.items():
        if isinstance(value, Mapping):
            out += flatten(value, f"{prefix}{key}.")
        else:
            out.append((f"{prefix}{key}", plain(value)))
    return out


def set_leaf(tree: dict[str, Any], path: str, value: Any) -> None:
    """Set the dotted ``path`` of a nested mapping, creating the mappings on the way."""
    *heads, last = path.split(".")
    node = tree
    for h in heads:
        node = node.setdefault(h, {})
        if not isinstance(node, dict):
            raise KeyError(path)
    node[last] = value
