"""load_net/save_net/convert by format: extensions, named formats, standard input and output, the
rules-block loss, and that reading PNML stays light to import."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import pytest

from petrigrasp.dsl import loads
from petrigrasp.errors import InputError, InterchangeError
from petrigrasp.io.convert import convert, load_net, save_net
from petrigrasp.io.formats import format_of
from petrigrasp.model.expr import SignalRef
from petrigrasp.model.net import Net, Signal
from tests.paths import DATA, MCC, NETS

NESTED = DATA / "pnml" / "nested-pages.pnml"


def sample() -> Net:
    return Net.build(
        "sample",
        [("a", 2), "b"],
        [{"name": "go", "inputs": {"a": 2}, "outputs": {"b": 1}, "inhibitors": {"b": 1}, "reads": {"a": 1}}],
    )


@pytest.mark.parametrize("ext", [".pnml", ".net", ".pn", ".PNML"])
def test_save_and_load(tmp_path: Path, ext: str) -> None:
    path = tmp_path / f"s{ext}"
    save_net(sample(), path)
    assert load_net(path) == sample()


def test_a_named_format_beats_the_extension(tmp_path: Path) -> None:
    path = tmp_path / "s.txt"
    save_net(sample(), path, format="net")
    assert path.read_text().startswith("net sample\n")
    assert load_net(path, format="net") == sample()


def test_convert_pnml_to_tina(tmp_path: Path) -> None:
    with pytest.raises(InterchangeError, match="reset arcs"):
        convert(NESTED, tmp_path / "n.net")
    convert(NESTED, tmp_path / "n.dot")
    assert (tmp_path / "n.dot").read_text().startswith('digraph "Nested example" {')


def test_lossy_flag_is_passed_on(tmp_path: Path) -> None:
    net = Net.build(
        "g", ["p"], [{"name": "t", "inputs": {"p": 1}, "guard": SignalRef("c")}], signals=(Signal("c"),)
    )
    with pytest.raises(InterchangeError, match="guards"):
        save_net(net, tmp_path / "g.pnml")
    save_net(net, tmp_path / "g.pnml", allow_lossy=True)
    assert load_net(tmp_path / "g.pnml").transitions[0].guard is None


@pytest.mark.parametrize("name", ["x.txt", "x"])
def test_unknown_extension(tmp_path: Path, name: str) -> None:
    with pytest.raises(InterchangeError, match=r"supported: \.pn, \.pnml, \.net, \.tapn, or name the format"):
        load_net(tmp_path / name)
    with pytest.raises(InterchangeError, match=r"supported: \.pn, \.pnml, \.net, \.dot, or name"):
        save_net(sample(), tmp_path / name)
    with pytest.raises(InterchangeError, match="cannot read format 'dot'; supported: pn, pnml, net"):
        format_of("x", "dot")


def test_stdin_needs_a_format_and_is_named_in_errors(monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(InterchangeError, match=r"standard input \('-'\) has no extension"):
        load_net("-")
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"net a place p trans t p -> end")))
    with pytest.raises(InputError) as info:
        load_net("-", format="pn")
    assert str(info.value).startswith("<stdin>:1:")


@pytest.mark.parametrize("fmt", ["pn", "pnml", "net"])
def test_stdin_and_stdout(
    fmt: str, monkeypatch: pytest.MonkeyPatch, capsysbinary: pytest.CaptureFixture
) -> None:
    save_net(sample(), "-", format=fmt)
    written = capsysbinary.readouterr().out
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(written)))
    assert load_net("-", format=fmt) == sample()


def test_a_refused_conversion_writes_nothing_to_stdout(capsysbinary: pytest.CaptureFixture) -> None:
    with pytest.raises(InterchangeError, match="<stdout>: net 'g'"):
        save_net(Net.build("g", ["p"], [{"name": "t", "priority": 1}]), "-", format="pnml")
    assert capsysbinary.readouterr().out == b""


def test_rules_blocks_are_a_loss(tmp_path: Path) -> None:
    with pytest.raises(InterchangeError, match="the rules block 'table_I' for net 'grasp' would be lost"):
        convert(NETS / "grasp.pn", tmp_path / "g.pn")
    convert(NETS / "grasp.pn", tmp_path / "g.dot")  # a drawing loses nothing it claims to hold
    convert(NETS / "grasp.pn", tmp_path / "g.pn", allow_lossy=True)
    text = (tmp_path / "g.pn").read_text()
    assert "rules" not in text
    assert loads(text) == load_net(NETS / "grasp.pn")


def test_pn_options(tmp_path: Path) -> None:
    two = tmp_path / "two.pn"
    two.write_text("net a over J place p[j in J] end\nnet b over J place q[j in J] = 1 end\n")
    assert [p.name for p in load_net(two, joints=2).places] == ["p[j1]", "p[j2]"]
    assert [p.name for p in load_net(two, net="b", joints=("x",)).places] == ["q[x]"]
    with pytest.raises(InterchangeError, match=r"joints apply to \.pn sources only"):
        load_net(NESTED, joints=2)
    with pytest.raises(InterchangeError, match=r"no net 'b' in the PNML document"):  # PNML: nets by id
        convert(NESTED, tmp_path / "n.pnml", net="b")


def test_missing_input(tmp_path: Path) -> None:
    for name in ("gone.pnml", "gone.pn", "gone.net"):
        with pytest.raises(InputError, match=rf"{name}: no such file"):
            load_net(tmp_path / name)


def test_reading_and_writing_pnml_imports_no_heavy_module(tmp_path: Path) -> None:
    code = (
        "import sys; from petrigrasp.io.convert import convert; "
        f"convert({str(MCC / 'ERK-PT-000001.pnml')!r}, {str(tmp_path / 'n.pnml')!r}); "
        "heavy = {'pm4py', 'networkx', 'snakes', 'lark', 'petrigrasp.dsl'} & set(sys.modules); "
        "assert not heavy, heavy"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
    assert (tmp_path / "n.pnml").exists()
