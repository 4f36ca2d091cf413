"""The parser is built once per user and loaded from the cache afterwards; what it parses is the same as
what the parser built from the grammar source parses."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from petrigrasp.dsl import parser as P
from tests.paths import NETS

SNIPPET = "from petrigrasp.dsl.parser import _parser, cache_file; _parser(); print(cache_file())"


def _in_fresh_process(env: dict[str, str]) -> str:
    out = subprocess.run(
        [sys.executable, "-c", SNIPPET], env={**os.environ, **env}, capture_output=True, text=True, check=True
    )
    return out.stdout.strip()


def test_a_second_process_loads_the_parser_from_the_cache(tmp_path: Path) -> None:
    path = Path(_in_fresh_process({"PETRIGRASP_CACHE_DIR": str(tmp_path)}))
    assert path.parent == tmp_path
    assert path.is_file()
    stamp = path.stat().st_mtime_ns
    assert Path(_in_fresh_process({"PETRIGRASP_CACHE_DIR": str(tmp_path)})) == path
    assert path.stat().st_mtime_ns == stamp  # read, not written again


def test_a_corrupt_cache_is_rebuilt(tmp_path: Path) -> None:
    path = Path(_in_fresh_process({"PETRIGRASP_CACHE_DIR": str(tmp_path)}))
    path.write_bytes(b"not a parser")
    assert Path(_in_fresh_process({"PETRIGRASP_CACHE_DIR": str(tmp_path)})) == path
    assert path.read_bytes() != b"not a parser"


def test_no_writable_cache_directory_means_no_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    blocked = tmp_path / "file"
    blocked.write_text("")
    monkeypatch.setenv("PETRIGRASP_CACHE_DIR", str(blocked / "sub"))  # a directory inside a file: impossible
    assert P.cache_file() is None


@pytest.mark.parametrize("path", sorted(NETS.rglob("*.pn")), ids=lambda p: p.name)
def test_the_cached_parser_parses_like_the_source_grammar(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    assert P._parser().parse(text) == P.build_parser(strict=True).parse(text)


def test_another_grammar_keeps_its_own_cache_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # two versions of the language side by side (two checkouts) must not overwrite each other's parser
    monkeypatch.setenv("PETRIGRASP_CACHE_DIR", str(tmp_path))
    ours = P.cache_file()
    monkeypatch.setattr(P, "grammar_text", lambda: "start: NAME\n%import common.CNAME -> NAME\n")
    theirs = P.cache_file()
    assert ours is not None
    assert theirs is not None
    assert ours != theirs
    assert os.path.dirname(ours) == os.path.dirname(theirs) == str(tmp_path)
