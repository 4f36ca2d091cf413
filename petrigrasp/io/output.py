"""Writing output files: whole or not at all, with the file named in every error, and checked before the
work that produces them.

A file is written to a temporary file in the same directory and renamed over the target when complete,
so a full disk or an interrupted run never leaves a truncated file, and a target that existed keeps its
old content until the new one is whole. The path ``-`` is standard output, written once the whole text
is rendered, so a refused conversion writes nothing.

``check_outputs`` runs before a command does its work: an output that is one of the command's inputs
(the same file by any path) is refused, as are two outputs that are one file, an output that is a
directory, and a directory that does not exist or cannot be written, so a long run never ends in
"cannot write" and never overwrites what it read.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

from petrigrasp.errors import InputError, InterchangeError
from petrigrasp.io.formats import is_stdio


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[str]:
    """A temporary path beside ``path`` (with its extension, for writers that go by it) to write the
    whole file to; renamed over ``path`` when the block ends without an exception, removed when it
    raises. ``OSError`` in the block or the rename becomes an ``InterchangeError`` naming ``path``."""
    target = Path(path)
    directory = target.parent if str(target.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=f".part{target.suffix}", dir=directory)
    except OSError as exc:
        raise InterchangeError(f"{path}: cannot write: {exc.strerror or exc}") from None
    os.close(fd)
    try:
        yield tmp
        mode = os.stat(target).st_mode & 0o777 if target.exists() else 0o666 & ~_umask()
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except OSError as exc:
        raise InterchangeError(f"{path}: cannot write: {exc.strerror or exc}") from None
    finally:
        with contextlib.suppress(OSError):
            os.unlink(tmp)  # gone after the rename; left over otherwise


def write_atomic(path: str | Path, data: str | bytes, *, encoding: str = "utf-8") -> None:
    """Write ``data`` to ``path`` atomically (see the module docstring)."""
    raw = data.encode(encoding) if isinstance(data, str) else data
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        f.write(raw)


def write_files(files: Iterable[tuple[str | Path, str | bytes]], *, encoding: str = "utf-8") -> list[Path]:
    """Write every file whole, or none of them: each goes to a temporary file beside its target first, and
    only when all are written (a full disk or an unwritable directory shows there) are they renamed over
    their targets. A failure names its file and leaves no temporary file and no new target behind."""
    staged: list[tuple[str, Path]] = []
    try:
        for path, data in files:
            target = Path(path)
            directory = target.parent if str(target.parent) else Path(".")
            raw = data.encode(encoding) if isinstance(data, str) else data
            try:
                fd, tmp = tempfile.mkstemp(
                    prefix=f".{target.name}.", suffix=f".part{target.suffix}", dir=directory
                )
            except OSError as exc:
                raise InterchangeError(f"{path}: cannot write: {exc.strerror or exc}") from None
            staged.append((tmp, target))
            try:
                _write_fd(fd, raw)
            except OSError as exc:
                raise InterchangeError(f"{path}: cannot write: {exc.strerror or exc}") from None
        for tmp, target in staged:
            mode = os.stat(target).st_mode & 0o777 if target.exists() else 0o666 & ~_umask()
            try:
                os.chmod(tmp, mode)
                os.replace(tmp, target)
            except OSError as exc:
                raise InterchangeError(f"{target}: cannot write: {exc.strerror or exc}") from None
    finally:
        for tmp, _ in staged:
            with contextlib.suppress(OSError):
                os.unlink(tmp)  # gone after the rename; left over otherwise
    return [t for _, t in staged]


def _write_fd(fd: int, raw: bytes) -> None:
    """Write ``raw`` to the open file ``fd`` and close it; a short write or a failed close raises."""
    with os.fdopen(fd, "wb") as f:
        f.write(raw)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_rendered(path: str | Path, render: Callable[[], str]) -> None:
    """Write ``render()`` to ``path`` (UTF-8, atomically; ``-``: standard output); a rendering or writing
    failure names the file."""
    try:
        text = render()
    except InterchangeError as exc:
        raise InterchangeError(f"{'<stdout>' if is_stdio(path) else path}: {exc.message}") from None
    if is_stdio(path):
        _write_stdout(text)
    else:
        write_atomic(path, text)


def _write_stdout(text: str) -> None:
    # Bytes, since the documents declare UTF-8 whatever the terminal's encoding.
    buffer = getattr(sys.stdout, "buffer", None)
    try:
        if buffer is None:
            sys.stdout.write(text)
            return
        sys.stdout.flush()
        buffer.write(text.encode("utf-8"))
        buffer.flush()
    except BrokenPipeError:
        raise
    except OSError as exc:
        raise InterchangeError(f"<stdout>: cannot write: {exc.strerror or exc}") from None


# -- checked before the work ------------------------------------------------------------------------
class OutputError(InputError):
    """An output path that cannot or must not be written (exit code 2)."""


def _same(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)


def check_outputs(
    outputs: Iterable[str | Path | None],
    inputs: Iterable[str | Path] = (),
    *,
    directories: Iterable[str | Path | None] = (),
    create: bool = False,
) -> None:
    """Refuse, before any work, output files that could not be written whole or would overwrite an input
    (module docstring). ``directories`` are output directories the command creates if need be; with
    ``create`` the command creates the directories of the files too."""
    files = [Path(p) for p in outputs if p is not None and not is_stdio(p)]
    read = [Path(p) for p in inputs if not is_stdio(p)]
    for i, out in enumerate(files):
        for src in read:
            if _same(out, src):
                raise OutputError(
                    f"{out}: is also an input ({src}); refused, writing it would overwrite the input"
                )
        for other in files[:i]:
            if _same(out, other):
                raise OutputError(f"{out}: named for two outputs ({other}); give each its own file")
        if out.is_dir():
            raise OutputError(f"{out}: is a directory; give a file name")
        if out.exists() and not out.is_file():
            raise OutputError(f"{out}: not a regular file (a device, FIFO or socket); refused")
        _writable_directory(out.parent if str(out.parent) else Path("."), out, create=create)
    for d in directories:
        if d is None:
            continue
        d = Path(d)
        if d.exists() and not d.is_dir():
            raise OutputError(f"{d}: not a directory")
        _writable_directory(d, d, create=True)


def _writable_directory(directory: Path, named: Path, *, create: bool) -> None:
    """``directory`` exists (or, with ``create``, can be made) and can be written; errors name ``named``."""
    probe = directory
    while create and not probe.exists() and probe != probe.parent:
        probe = probe.parent  # the nearest existing directory is where the new ones are made
    if not probe.exists():
        raise OutputError(f"{named}: no such directory '{directory}'")
    if not probe.is_dir():
        raise OutputError(f"{named}: '{probe}' is not a directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputError(f"{named}: cannot write: permission denied on the directory '{probe}'")
    try:  # what permissions do not say (a read-only mount, /proc, a quota): a file is made and removed
        fd, tmp = tempfile.mkstemp(prefix=".petrigrasp-probe-", dir=probe)
    except OSError as exc:
        raise OutputError(f"{named}: cannot write in '{probe}': {exc.strerror or exc}") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(tmp)
