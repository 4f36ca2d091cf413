"""Writing an exported text to a file, with the file named in every error."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from petrigrasp.errors import InterchangeError


def write_rendered(path: str | Path, render: Callable[[], str]) -> None:
    """Write ``render()`` to ``path`` (UTF-8); a rendering or writing failure names the file."""
    try:
        text = render()
    except InterchangeError as exc:
        raise InterchangeError(f"{path}: {exc.message}") from None
    try:
        Path(path).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise InterchangeError(f"{path}: cannot write: {exc.strerror or exc}") from None
