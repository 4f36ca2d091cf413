"""load_net/save_net by extension, the .pn delegation, and that io stays light to import."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import petrigrasp.dsl
from petrigrasp.errors import InterchangeError
from petrigrasp.io.convert import load_net, save_net
from petrigrasp.model.expr import SignalRef
from petrigrasp.model.net import Net, Signal

NESTED = Path(__file__).resolve().parents[1] / "data" / "pnml" / "nested-pages.pnml"


def sample() -> Net:
    return Net.build("sample", [("a", 2), "b"], [{"name": "go", "inputs": {"a": 2}, "outputs": {"b": 1},
                                                 "inhibitors": {"b": 3}, "reads": {"a": 1}}])


@pytest.mark.parametrize("ext", [".pnml", ".net", ".PNML"])
def test_save_and_load(tmp_path, ext: str) -> None:
    path = tmp_path / f"s{ext}"
    save_net(sample(), path)
    assert load_net(path) == sample()


def test_convert_pnml_to_tina(tmp_path) -> None:
    net = load_net(NESTED)
    with pytest.raises(InterchangeError, match="reset arcs"):
        save_net(net, tmp_path / "n.net")
    save_net(net, tmp_path / "n.dot")
    assert (tmp_path / "n.dot").read_text().startswith('digraph "Nested example" {')


def test_lossy_flag_is_passed_on(tmp_path) -> None:
    net = Net.build("g", ["p"], [{"name": "t", "inputs": {"p": 1}, "guard": SignalRef("c")}],
                    signals=(Signal("c"),))
    with pytest.raises(InterchangeError, match="guards"):
        save_net(net, tmp_path / "g.pnml")
    save_net(net, tmp_path / "g.pnml", allow_lossy=True)
    assert load_net(tmp_path / "g.pnml").transitions[0].guard is None


@pytest.mark.parametrize("name", ["x.txt", "x"])
def test_unknown_extension(tmp_path, name: str) -> None:
    with pytest.raises(InterchangeError, match=r"supported: \.pn, \.pnml, \.net"):
        load_net(tmp_path / name)
    with pytest.raises(InterchangeError, match=r"supported: \.pnml, \.net, \.dot"):
        save_net(sample(), tmp_path / name)
    with pytest.raises(InterchangeError, match=r"supported: \.pnml, \.net, \.dot"):
        save_net(sample(), tmp_path / "x.pn")


def test_pn_delegates_to_the_dsl(tmp_path, monkeypatch) -> None:
    seen = {}

    def fake_load(path, **options):
        seen.update(path=path, **options)
        return sample()

    monkeypatch.setattr(petrigrasp.dsl, "load", fake_load, raising=False)
    assert load_net(tmp_path / "g.pn", joints=3) == sample()
    assert seen == {"path": tmp_path / "g.pn", "joints": 3}


def test_pn_without_a_dsl(tmp_path, monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "petrigrasp.dsl", None)  # makes the import fail
    with pytest.raises(InterchangeError, match="not available"):
        load_net(tmp_path / "g.pn")


def test_missing_input(tmp_path) -> None:
    with pytest.raises(InterchangeError, match="cannot read"):
        load_net(tmp_path / "gone.pnml")


def test_io_imports_no_heavy_peer() -> None:
    code = ("import sys, petrigrasp.io; heavy = {'pm4py', 'networkx', 'snakes', 'pydot'} & set(sys.modules); "
            "assert not heavy, heavy")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
