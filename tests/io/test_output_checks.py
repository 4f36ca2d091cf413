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

    def render_half_and_fail() -> None:
        with atomic_path(target) as tmp:
            Path(tmp).write_text("half")
            raise RuntimeError("the renderer failed")

    with pytest.raises(RuntimeError):
        render_half_and_fail()
    assert target.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.csv"]
    write_atomic(target, "new\n")
    assert target.read_text() == "new\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.csv"]


def test_write_errors_name_the_file(tmp_path: Path) -> None:
    with pytest.raises(InterchangeError, match=r"missing/o\.csv: cannot write"):
        write_atomic(tmp_path / "missing" / "o.csv", "x")


# -- all outputs or none -------------------------------------------------------------------------------
def test_a_directory_that_refuses_files_is_found_before_the_work(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    """/proc grants write permission to root and still refuses new files: a probe file finds it."""
    from petrigrasp import cli
    from tests.paths import SCENARIOS

    if not Path("/proc/self").exists():
        pytest.skip("no /proc here")
    trace = tmp_path / "t.csv"
    code = cli.main(
        ["simulate", str(SCENARIOS / "scenario-1.yaml"), "--trace", str(trace), "--plot", "/proc/x.png"]
    )
    assert code == 2
    assert "/proc/x.png: cannot write in '/proc'" in capsys.readouterr().err
    assert not trace.exists()
    csv_path = tmp_path / "s.csv"
    code = cli.main(
        [
            "sweep",
            str(SCENARIOS / "scenario-1.yaml"),
            "--vary",
            "object.x_cm=0",
            "--csv",
            str(csv_path),
            "--plot",
            "/proc/x.png",
            "--quiet",
        ]
    )
    assert code == 2
    assert not csv_path.exists()
    assert list(tmp_path.iterdir()) == []


def test_a_disk_that_fills_leaves_no_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    """A short write (ENOSPC on the second of three files) is exit 2 naming that file, and none of the
    three is written, nor any temporary file left."""
    import errno
    import os

    from petrigrasp import cli
    from petrigrasp.io import output
    from tests.paths import SCENARIOS

    real = output._write_fd
    calls = {"n": 0}

    def write_fd(fd: int, raw: bytes) -> None:
        calls["n"] += 1
        if calls["n"] == 2:
            os.close(fd)
            raise OSError(errno.ENOSPC, "No space left on device")
        real(fd, raw)

    monkeypatch.setattr(output, "_write_fd", write_fd)
    csv_path, png, summary = tmp_path / "s.csv", tmp_path / "s.png", tmp_path / "s.md"
    code = cli.main(
        [
            "sweep",
            str(SCENARIOS / "scenario-1.yaml"),
            "--vary",
            "object.x_cm=0",
            "--csv",
            str(csv_path),
            "--plot",
            str(png),
            "--summary",
            str(summary),
            "--quiet",
            "--jobs",
            "1",
        ]
    )
    err = capsys.readouterr().err
    assert code == 2
    assert f"{png}: cannot write: No space left on device" in err
    assert list(tmp_path.iterdir()) == []


def test_write_files_replaces_existing_targets_only_when_all_are_written(tmp_path: Path) -> None:
    from petrigrasp.io.output import write_files

    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    a.write_text("old", encoding="utf-8")
    with pytest.raises(InterchangeError, match="cannot write"):
        write_files([(a, "new"), (tmp_path / "missing" / "b.txt", "x")])
    assert a.read_text(encoding="utf-8") == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]
    assert write_files([(a, "new"), (b, b"bytes")]) == [a, b]
    assert a.read_text(encoding="utf-8") == "new"
    assert b.read_bytes() == b"bytes"
