"""Load and save nets by file extension, for ``petrigrasp convert IN OUT`` and ``check``.

Reading: ``.pnml`` (PNML P/T net), ``.net`` (Tina), ``.pn`` (the DSL, through ``petrigrasp.dsl.load``).
Writing: ``.pnml``, ``.net``, ``.dot``. Formats are imported on use, to keep the command line quick.
"""

from __future__ import annotations

import os
from types import ModuleType
from typing import TYPE_CHECKING, Any

from petrigrasp.errors import InterchangeError
from petrigrasp.model.net import Net

if TYPE_CHECKING:  # pragma: no cover - annotations only (pathlib costs 4 ms of start-up)
    from pathlib import Path

READ_EXTENSIONS = (".pn", ".pnml", ".net")
WRITE_EXTENSIONS = (".pnml", ".net", ".dot")


def _ext(path: str | Path) -> str:
    return os.path.splitext(path)[1].lower()


def load_net(path: str | Path, **dsl_options: Any) -> Net:
    """Read a net; ``dsl_options`` (e.g. ``joints``) are passed to the DSL loader for ``.pn`` files."""
    ext = _ext(path)
    if ext == ".pnml":
        from petrigrasp.io.pnml import read_pnml

        return read_pnml(path)
    if ext == ".net":
        from petrigrasp.io.tina import read_tina

        return read_tina(path)
    if ext == ".pn":
        try:
            from petrigrasp.dsl import load  # type: ignore[attr-defined]
        except ImportError as exc:
            raise InterchangeError(f"{path}: the .pn reader (petrigrasp.dsl.load) is not available: {exc}") \
                from None
        if isinstance(load, ModuleType):  # ``petrigrasp.dsl.load`` may be a module holding ``load``
            load = load.load
        return load(path, **dsl_options)
    raise InterchangeError(f"{path}: cannot read files with extension {ext or '(none)'!r}; "
                           f"supported: {', '.join(READ_EXTENSIONS)}")


def save_net(net: Net, path: str | Path, *, allow_lossy: bool = False) -> None:
    """Write a net in the format its extension names; lossy conversions raise unless allowed."""
    ext = _ext(path)
    if ext == ".pnml":
        from petrigrasp.io.pnml import write_pnml

        write_pnml(net, path, allow_lossy=allow_lossy)
    elif ext == ".net":
        from petrigrasp.io.tina import write_tina

        write_tina(net, path, allow_lossy=allow_lossy)
    elif ext == ".dot":
        from petrigrasp.io.dot import write_dot

        write_dot(net, path)
    else:
        raise InterchangeError(f"{path}: cannot write files with extension {ext or '(none)'!r}; "
                               f"supported: {', '.join(WRITE_EXTENSIONS)}")
