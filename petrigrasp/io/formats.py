"""The interchange formats by name, the format a path names by its extension, and ``-``: standard input
or output, which names none and is ``<stdin>`` in messages."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from petrigrasp.errors import InterchangeError

if TYPE_CHECKING:  # pragma: no cover - annotations only: no pathlib import at start-up
    from pathlib import Path

STDIO = "-"
READ_FORMATS = ("pn", "pnml", "net")  # the DSL, PNML, Tina
WRITE_FORMATS = ("pn", "pnml", "net", "dot")  # and a Graphviz drawing
READ_EXTENSIONS = tuple(f".{f}" for f in READ_FORMATS)
WRITE_EXTENSIONS = tuple(f".{f}" for f in WRITE_FORMATS)


def is_stdio(path: str | Path) -> bool:
    """Whether ``path`` stands for standard input or output."""
    return os.fspath(path) == STDIO


def source_name(path: str | Path) -> str:
    """The name messages give an input: its path, or ``<stdin>``."""
    return "<stdin>" if is_stdio(path) else os.fspath(path)


def _direction(writing: bool) -> tuple[str, tuple[str, ...]]:
    return ("write", WRITE_FORMATS) if writing else ("read", READ_FORMATS)


# Extensions of files in one of the formats: TAPAAL's .tapn is PNML (of its timed-arc nets)
ALIASES = {"tapn": "pnml"}


def named_format(path: str | Path, *, writing: bool = False) -> str | None:
    """The format ``path``'s extension names, if it is one that can be read (or written)."""
    if is_stdio(path):
        return None
    fmt = os.path.splitext(path)[1].lower().lstrip(".")
    fmt = fmt if writing else ALIASES.get(fmt, fmt)
    return fmt if fmt in _direction(writing)[1] else None


def format_of(path: str | Path, given: str | None = None, *, writing: bool = False) -> str:
    """The format of ``path``: ``given`` if any, else by its extension; an error names the choices."""
    verb, formats = _direction(writing)
    if given is not None:
        if given not in formats:
            raise InterchangeError(f"cannot {verb} format {given!r}; supported: {', '.join(formats)}")
        return given
    fmt = named_format(path, writing=writing)
    if fmt is not None:
        return fmt
    if is_stdio(path):
        raise InterchangeError(
            f"{'standard output' if writing else 'standard input'} ('-') has no extension "
            f"to tell its format; name it ({', '.join(formats)})"
        )
    ext = os.path.splitext(path)[1]
    raise InterchangeError(
        f"{path}: cannot {verb} files with extension {ext or '(none)'!r}; supported: "
        f"{', '.join(f'.{f}' for f in (formats if writing else (*formats, *ALIASES)))}, or name the format"
    )
