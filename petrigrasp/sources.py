"""Reading input files the same way for every format: bounded in size, regular files only, UTF-8 with or
without a byte-order mark, and every failure a positioned ``InputError`` naming the file.

Why each rule: a path to ``/dev/zero`` or a huge file would exhaust memory, and a FIFO without a writer
would block for ever, so only regular files up to ``MAX_INPUT_BYTES`` are read (``-`` reads standard
input up to the same size); editors on some systems write a BOM, which is accepted everywhere; a byte
that is not UTF-8 is reported at its line and column, not as a byte offset.
"""

from __future__ import annotations

import os
import re
import stat
import sys

from petrigrasp.errors import InputError, Span
from petrigrasp.limits import MAX_INPUT_BYTES


class SourceError(InputError):
    """An input file cannot be read as text."""


def read_bytes(path: str | os.PathLike[str], what: str = "file", limit: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of ``path`` (``-``: standard input), refused beyond ``limit`` or when not a regular file."""
    name = os.fspath(path)
    if name == "-":
        data = sys.stdin.buffer.read(limit + 1)
        if len(data) > limit:
            raise SourceError(f"<stdin>: input larger than {limit // (1024 * 1024)} MiB; refused")
        return data
    try:
        fd = os.open(name, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))  # a FIFO must not block the open
    except FileNotFoundError:
        raise SourceError(f"{name}: no such {what}") from None
    except IsADirectoryError:
        raise SourceError(f"{name}: is a directory, not a {what}") from None
    except OSError as exc:
        raise SourceError(f"{name}: cannot read: {exc.strerror or exc}") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise SourceError(f"{name}: is a directory, not a {what}")
        if not stat.S_ISREG(info.st_mode):
            raise SourceError(f"{name}: not a regular file (a device, FIFO or socket); refused")
        if info.st_size > limit:
            raise SourceError(
                f"{name}: {info.st_size:,} bytes, larger than the input limit of "
                f"{limit // (1024 * 1024)} MiB; refused"
            )
        with os.fdopen(fd, "rb", closefd=True) as f:
            fd = -1
            data = f.read(limit + 1)
    except OSError as exc:
        raise SourceError(f"{name}: cannot read: {exc.strerror or exc}") from None
    finally:
        if fd >= 0:
            os.close(fd)
    if len(data) > limit:
        raise SourceError(f"{name}: larger than the input limit of {limit // (1024 * 1024)} MiB; refused")
    return data


def decode(data: bytes, name: str) -> str:
    """UTF-8 text (a leading byte-order mark dropped); a byte that is not UTF-8 is a positioned error."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        start = exc.start - (3 if data.startswith(b"\xef\xbb\xbf") else 0)
        body = data[3:] if data.startswith(b"\xef\xbb\xbf") else data
        before = body[: max(start, 0)]  # valid UTF-8: decoding failed first at ``start``
        line = before.count(b"\n") + 1
        column = len(before[before.rfind(b"\n") + 1 :].decode("utf-8")) + 1
        where = Span(name, line, column)
        raise SourceError(f"byte 0x{data[exc.start]:02x} is not UTF-8 text", where) from None


def read_text(path: str | os.PathLike[str], what: str = "file", limit: int = MAX_INPUT_BYTES) -> str:
    """``read_bytes`` then ``decode``."""
    name = os.fspath(path)
    return decode(read_bytes(path, what, limit), "<stdin>" if name == "-" else name)


_DECLARED = re.compile(rb"""\A\s*<\?xml[^>]*?\bencoding\s*=\s*["']([A-Za-z0-9._:-]+)["']""")
_EXPAT_OWN = {"utf-8", "utf8", "us-ascii", "ascii"}  # bytes expat reads as they are, with positions


def decode_xml(data: bytes, filename: str | None) -> bytes | str:
    """The document as expat can read it: UTF-8 (or ASCII) bytes as they are; any other encoding that a
    byte-order mark or the XML declaration names, decoded by Python's codec (expat itself refuses
    multi-byte encodings such as Shift-JIS). An encoding Python does not know, or bytes that are not of
    the declared one, are an ``SourceError`` naming it (exit 2)."""
    import codecs

    for bom, codec in (
        (codecs.BOM_UTF8, "utf-8-sig"),
        (codecs.BOM_UTF32_LE, "utf-32"),
        (codecs.BOM_UTF32_BE, "utf-32"),
        (codecs.BOM_UTF16_LE, "utf-16"),
        (codecs.BOM_UTF16_BE, "utf-16"),
    ):
        if data.startswith(bom):
            return _decode(data, codec, codec, filename)
    if data[:2] in (b"<\x00", b"\x00<"):  # UTF-16 without a byte-order mark (XML 1.0, appendix F)
        return _decode(data, "utf-16-le" if data[0] else "utf-16-be", "UTF-16", filename)
    m = _DECLARED.match(data[:1024])
    if m is None:
        return data
    name = m.group(1).decode("ascii")
    try:
        codec = codecs.lookup(name).name
    except LookupError:
        raise SourceError(
            f"the XML declaration names the encoding '{name}', which is not known here",
            Span(filename, 1, m.start(1) + 1),
            hint="UTF-8 (or an encoding Python's codecs know) reads everywhere",
        ) from None
    if codec.replace("_", "-") in _EXPAT_OWN:
        return data
    return _decode(data, codec, name, filename)


def _decode(data: bytes, codec: str, name: str, filename: str | None) -> str:
    try:
        return data.decode(codec)
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise SourceError(
            f"the file is not valid {name}: {exc.reason} at byte {exc.start:,}", Span(filename, line, 1)
        ) from None
