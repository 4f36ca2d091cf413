"""Resolved documents are kept in the user's cache directory: a second process reads the model without
importing the parser; an edited text, other joints or a corrupt file never give a stale document."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from petrigrasp.dsl import cache, loads_document
from petrigrasp.errors import DSLSyntaxError
from tests.paths import NETS

SNIPPET = """
import sys
from petrigrasp.dsl import load_grasp
net, rules = load_grasp(sys.argv[1], joints=("a", "b", "c"))
print(len(net.places), rules.name, "lark" in sys.modules)
"""


def _fresh(tmp: Path, *args: str) -> list[str]:
    env = {**os.environ, "PETRIGRASP_CACHE_DIR": str(tmp)}
    return subprocess.run(
        [sys.executable, "-c", SNIPPET, *args], env=env, capture_output=True, text=True, check=True
    ).stdout.split()


def test_a_second_process_reads_the_model_without_the_parser(tmp_path: Path) -> None:
    first = _fresh(tmp_path, str(NETS / "grasp.pn"))
    second = _fresh(tmp_path, str(NETS / "grasp.pn"))
    assert first[:2] == second[:2]
    assert first[2] == "True"
    assert second[2] == "False"


def test_the_cached_document_equals_the_parsed_one(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PETRIGRASP_CACHE_DIR", str(tmp_path))
    text = (NETS / "grasp.pn").read_text(encoding="utf-8")
    built = loads_document(text, "grasp.pn", 4)
    path = cache.path_for(text, "grasp.pn", 4)
    assert path is not None
    assert Path(path).is_file()
    assert cache.read(path) == built == loads_document(text, "grasp.pn", 4)
    # other joints, another name or an edited text: another document, not the cached one
    assert len(loads_document(text, "grasp.pn", 3).nets[0].places) != len(built.nets[0].places)
    assert cache.path_for(text, "other.pn", 4) != path
    edited = text.replace("param M_hold = 0.02 Nm", "param M_hold = 0.03 Nm")
    assert edited != text
    assert loads_document(edited, "grasp.pn", 4).rules[0] != built.rules[0]


def test_a_corrupt_file_is_rebuilt_and_a_bad_text_is_never_stored(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("PETRIGRASP_CACHE_DIR", str(tmp_path))
    text = "net n\n  place p = 1\n  trans t: p -> p\nend\n"
    doc = loads_document(text, "n.pn")
    path = cache.path_for(text, "n.pn", None)
    assert path is not None
    Path(path).write_bytes(b"not a pickle")
    assert loads_document(text, "n.pn") == doc
    assert cache.read(path) == doc
    bad = "net n\n  place p = 1\n  trans t: p -> -> p\nend\n"
    for _ in range(2):  # the same positioned error both times
        with pytest.raises(DSLSyntaxError) as info:
            loads_document(bad, "n.pn")
        assert info.value.span is not None
        assert (info.value.span.line, info.value.span.column) == (3, 17)
    bad_path = cache.path_for(bad, "n.pn", None)
    assert bad_path is not None
    assert not Path(bad_path).exists()
