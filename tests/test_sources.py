"""Input files are read the same way for every format: bounded, regular files only, BOM accepted, a
non-UTF-8 byte reported at its line and column."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from petrigrasp.dsl import load
from petrigrasp.sources import SourceError, read_text

NET = "net n\n  place a = 1, b\n  trans t: a -> b\nend\n"


def test_a_byte_order_mark_is_accepted(tmp_path: Path) -> None:
    f = tmp_path / "bom.pn"
    f.write_bytes(b"\xef\xbb\xbf" + NET.encode())
    assert [p.name for p in load(f).places] == ["a", "b"]


def test_a_non_utf8_byte_is_reported_at_its_line_and_column(tmp_path: Path) -> None:
    f = tmp_path / "latin1.pn"
    f.write_bytes("net n\n  place \u00e4 = 1,".encode() + b" \xe4x\nend\n")  # 15 characters, then 0xe4
    with pytest.raises(SourceError) as info:
        load(f)
    assert str(info.value.span) == f"{f}:2:16"
    assert "0xe4 is not UTF-8" in info.value.message


@pytest.mark.parametrize("kind", ["directory", "missing", "fifo", "device"])
def test_what_is_not_a_regular_file_is_refused_at_once(tmp_path: Path, kind: str) -> None:
    path = {
        "directory": tmp_path,
        "missing": tmp_path / "none.pn",
        "fifo": tmp_path / "pipe",
        "device": Path("/dev/zero"),
    }[kind]
    if kind == "fifo":
        os.mkfifo(path)  # nobody writes to it: opening it must not wait
    message = {
        "directory": "is a directory",
        "missing": "no such file",
        "fifo": "not a regular file",
        "device": "not a regular file",
    }[kind]
    with pytest.raises(SourceError, match=message):
        read_text(path)


def test_a_file_beyond_the_limit_is_refused(tmp_path: Path) -> None:
    f = tmp_path / "big.pn"
    f.write_bytes(b"#" * 2048)
    with pytest.raises(SourceError, match="larger than the input limit"):
        read_text(f, limit=1024)
    assert len(read_text(f, limit=4096)) == 2048
