"""Outputs checked before the work (io.output.check_outputs) and written whole or not at all."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from petrigrasp.errors import InterchangeError
from petrigrasp.io.output import OutputError, atomic_path, check_outputs, write_atomic


def test_an_output_that_is_an_input_is_refused_by_any_path(tmp_path: Path) -> None:
    src = tmp_path / "n.pn"
    src.write_text("net n place p end\n")
    (tmp_path / "link.pn").symlink_to(src)
    os.link(src, tmp_path / "hard.pn")
    for out in (src, tmp_path / "link.pn", tmp_path / "hard.pn", tmp_path / "." / "n.pn"):
        with pytest.raises(OutputError, match="is also an input"):
            check_outputs([out], [src])


def test_two_outputs_that_are_one_file_are_refused(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match="named for two outputs"):
        check_outputs([tmp_path / "a.csv", tmp_path / "x" / ".." / "a.csv"])


def test_directories_are_checked(tmp_path: Path) -> None:
    (tmp_path / "d.dot").mkdir()
    with pytest.raises(OutputError, match=r"d\.dot: is a directory"):
        check_outputs([tmp_path / "d.dot"])
    with pytest.raises(OutputError, match="no such directory"):
        check_outputs([tmp_path / "none" / "a.csv"])
    check_outputs([tmp_path / "none" / "a.csv"], create=True)  # the command makes it
    (tmp_path / "f").write_text("")
    with pytest.raises(OutputError, match="not a directory"):
        check_outputs([], directories=[tmp_path / "f"])


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes read-only directories")
def test_a_read_only_directory_is_refused(tmp_path: Path) -> None:
    ro = tmp_path / "ro"
    ro.mkdir(mode=0o555)
    with pytest.raises(OutputError, match="permission denied"):
        check_outputs([ro / "a.csv"])


def test_standard_output_is_no_file() -> None:
    check_outputs(["-", None], ["-"])


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "o.csv"
    target.write_text("old\n")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        Path(tmp).write_text("half")
        raise RuntimeError("the renderer failed")
    assert target.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.csv"]
    write_atomic(target, "new\n")
    assert target.read_text() == "new\n" and sorted(p.name for p in tmp_path.iterdir()) == ["o.csv"]


def test_write_errors_name_the_file(tmp_path: Path) -> None:
    with pytest.raises(InterchangeError, match=r"missing/o\.csv: cannot write"):
        write_atomic(tmp_path / "missing" / "o.csv", "x")
