"""YAML files (scenarios, gripper parameters) read within the limits of ``petrigrasp.limits``, with the line
of every mapping key kept for messages.

Why each rule: a file is read as every input is (``petrigrasp.sources``: regular files only, at most
``MAX_YAML_BYTES``, a BOM accepted, bad UTF-8 at its line and column); PyYAML builds documents
recursively, so nesting beyond ``MAX_NESTING`` is refused before anything is built; an alias repeats
what its anchor holds, so a kilobyte of nested aliases can stand for gigabytes (the "billion laughs"):
a document whose aliases expand beyond ``MAX_YAML_NODES`` nodes is refused, as is an alias to the
collection that holds it (a cycle); an integer of thousands of digits is refused before Python would
convert it. Only PyYAML's safe tags are known (no Python objects). Every error names the file and line.
The parser is libyaml's where PyYAML was built with it (4-12x faster than the pure-Python one on the
bundled files; the same events, nodes and marks), else PyYAML's own.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from petrigrasp.errors import InputError
from petrigrasp.limits import MAX_NESTING, MAX_YAML_BYTES, MAX_YAML_NODES
from petrigrasp.sources import read_text

_INT_DIGITS = 30  # far beyond any integer a scenario holds; Python refuses to convert beyond 4300


class LineDict(dict):
    """A mapping that remembers the line of each key (1-based)."""

    lines: dict[Any, int]


_SafeLoader: type[yaml.SafeLoader] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Loader(_SafeLoader):  # type: ignore[valid-type,misc]
    error: type[InputError] = InputError


def _construct_mapping(loader: _Loader, node: yaml.MappingNode) -> LineDict:
    loader.flatten_mapping(node)
    out = LineDict()
    out.lines = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, str):
            raise loader.error(f"line {key_node.start_mark.line + 1}: keys must be text, got {key!r}")
        if key in out:
            raise loader.error(
                f"line {key_node.start_mark.line + 1}: duplicate key '{key}' (first at line {out.lines[key]})"
            )
        out[key] = loader.construct_object(value_node, deep=True)
        out.lines[key] = key_node.start_mark.line + 1
    return out


def _construct_int(loader: _Loader, node: yaml.ScalarNode) -> int:
    digits = re.sub(r"[^0-9a-fA-F]", "", str(node.value))
    if len(digits) > _INT_DIGITS:
        raise loader.error(f"line {node.start_mark.line + 1}: an integer of {len(digits)} digits; refused")
    return int(yaml.constructor.SafeConstructor.construct_yaml_int(loader, node))


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)


def check_structure(text: str, name: str, error: type[InputError] = InputError) -> None:
    """Refuse ``text`` when it nests deeper than ``MAX_NESTING`` or its aliases expand beyond
    ``MAX_YAML_NODES`` nodes, from PyYAML's event stream (built without recursion), before any document
    is built. Syntax errors are left to the loader, which reports them."""
    sizes: dict[str, int] = {}  # anchor -> nodes of what it names, aliases expanded
    open_: list[list[Any]] = []  # [anchor, nodes so far] of each collection being read
    total = 0

    def refuse(message: str, event: yaml.Event) -> InputError:
        mark = event.start_mark
        where = "" if mark is None else f":{mark.line + 1}:{mark.column + 1}"
        return error(f"{name}{where}: {message}")

    try:
        for event in yaml.parse(text, Loader=_SafeLoader):
            if isinstance(event, yaml.CollectionStartEvent):
                if len(open_) >= MAX_NESTING:
                    raise refuse(
                        f"too deeply nested: more than {MAX_NESTING} levels of lists and mappings", event
                    )
                open_.append([event.anchor, 1])
                size = 0  # counted when it closes
                total += 1
            elif isinstance(event, yaml.CollectionEndEvent):
                anchor, size = open_.pop()
                if anchor is not None:
                    sizes[anchor] = size
            elif isinstance(event, yaml.ScalarEvent):
                size = 1
                total += 1
                if event.anchor is not None:
                    sizes[event.anchor] = 1
            elif isinstance(event, yaml.AliasEvent):
                if any(anchor == event.anchor for anchor, _ in open_):
                    raise refuse(f"alias *{event.anchor} refers to the collection that holds it", event)
                size = sizes.get(event.anchor or "", 1)  # an unknown anchor: the loader says so
                total += size
            else:
                continue
            if open_ and not isinstance(event, yaml.CollectionStartEvent):
                open_[-1][1] += size
            if total > MAX_YAML_NODES:
                raise refuse(
                    f"the document expands to more than {MAX_YAML_NODES:,} nodes (aliases repeat "
                    "what their anchor holds); refused",
                    event,
                )
    except yaml.YAMLError:
        return  # the loader reports it with its position


def check_file(path: str | Path, what: str) -> None:
    """Read the YAML file at ``path`` within the limits and check its structure, for a file another
    reader parses (the simulator's gripper parameters); an ``InputError`` names what is wrong."""
    check_structure(read_text(path, what, MAX_YAML_BYTES), str(path))


def read_yaml(path: str | Path, what: str, error: type[InputError] = InputError) -> Any:
    """The document of the YAML file at ``path`` (mappings as ``LineDict``); ``error`` for every problem,
    naming the file and the line."""
    name = str(path)
    try:
        text = read_text(path, what, MAX_YAML_BYTES)
    except InputError as exc:
        raise error(exc.format()) from None
    check_structure(text, name, error)

    class Loader(_Loader):
        pass

    Loader.error = error
    try:
        return yaml.load(text, Loader=Loader)  # a SafeLoader subclass
    except InputError as exc:
        raise error(f"{name}: {exc.message}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}:{mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise error(f"{name}{where}: not valid YAML: {problem}") from None
