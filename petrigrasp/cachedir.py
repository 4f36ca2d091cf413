"""The user's cache directory for what is expensive to build and safe to rebuild (the parser tables,
resolved nets, the checks of coordination nets) and the pickled-file cache they share:
``$PETRIGRASP_CACHE_DIR``, else ``$XDG_CACHE_HOME/petrigrasp``, else ``~/.cache/petrigrasp``. Only the
user can write it; everything in it is found by a digest of its inputs, so a stale or corrupt file is
rebuilt, never used. Imports nothing of ours, so every layer may use it."""

from __future__ import annotations

import functools
import os
from typing import Any

_PACKAGE = os.path.dirname(os.path.abspath(__file__))


def user_cache_dir(*parts: str) -> str | None:
    """The cache directory (or a subdirectory of it), created if need be; None where none is writable
    (then nothing is cached)."""
    base = os.environ.get("PETRIGRASP_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "petrigrasp"
    )
    path = os.path.join(base, *parts)
    try:
        os.makedirs(path, mode=0o700, exist_ok=True)
    except OSError:
        return None
    return path if os.access(path, os.W_OK) else None


@functools.cache
def code_digest(*parts: str) -> str:
    """A digest of the package's code a cached value comes from: ``parts`` are files or directories
    below ``petrigrasp/`` (every ``.py`` and ``.lark`` file in them), so editing any of them makes
    every value cached from them stale."""
    import hashlib

    h = hashlib.sha256()
    for part in parts:
        path = os.path.join(_PACKAGE, part)
        files = (
            [path]
            if os.path.isfile(path)
            else sorted(
                os.path.join(d, f)
                for d, _, names in os.walk(path)
                for f in names
                if f.endswith((".py", ".lark"))
            )
        )
        for f in files:
            h.update(os.path.relpath(f, _PACKAGE).encode())
            with open(f, "rb") as fh:
                h.update(fh.read())
    return h.hexdigest()[:16]


def read_pickle(path: str, kind: type) -> Any:
    """The ``kind`` object pickled at ``path``, or None: missing, truncated, from other code, too deep
    to load, or not a ``kind`` (the value is then built anew)."""
    import pickle

    try:
        with open(path, "rb") as f:
            value = pickle.load(f)
    except (
        OSError,
        EOFError,
        pickle.UnpicklingError,
        AttributeError,
        ImportError,
        TypeError,
        ValueError,
        IndexError,
        RecursionError,
        MemoryError,
    ):
        return None
    return value if isinstance(value, kind) else None


def write_pickle(path: str, value: object) -> None:
    """Pickle ``value`` to ``path`` whole or not at all (a temporary file beside it, renamed); a cache
    that cannot be written is only slower, so failures pass silently."""
    import contextlib
    import pickle
    import tempfile

    try:
        fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path), prefix=".cache-", suffix=".tmp")
    except OSError:
        return
    try:
        with os.fdopen(fd, "wb") as f:
            pickle.dump(value, f, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except (OSError, pickle.PicklingError, TypeError, AttributeError, RecursionError):
        with contextlib.suppress(OSError):
            os.unlink(tmp)
