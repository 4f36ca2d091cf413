"""The flat Python API: its documented examples run, and it reaches the same answers as the layers."""

from __future__ import annotations

import doctest

import pytest

import petrigrasp as pg
from tests.paths import MCC, NETS, ROOT


def test_the_package_docstring_examples_run() -> None:
    failed, attempted = doctest.testmod(pg, optionflags=doctest.ELLIPSIS)
    assert attempted >= 10
    assert failed == 0


def test_the_readme_examples_run(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)  # the examples name files relative to the checkout
    failed, attempted = doctest.testfile(
        str(ROOT / "README.md"), module_relative=False, optionflags=doctest.ELLIPSIS
    )
    assert attempted >= 10
    assert failed == 0


def test_every_documented_name_resolves() -> None:
    assert set(pg.__all__) == set(pg._WHERE)
    for name in pg.__all__:
        assert getattr(pg, name) is not None, name
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        _ = pg.nope


def test_load_explore_and_check_agree_with_the_contest_oracle() -> None:
    net = pg.load(MCC / "Philosophers-PT-000005.pnml")
    assert pg.explore(net).n_states == 243  # oracle.csv
    result = pg.check(net, require=["deadlock-free"])
    assert result.exit_code == 1
    assert result.deadlock is not None
    assert result.deadlock.dead_markings == 2


def test_to_networkx_views(tmp_path) -> None:
    net = pg.load(NETS / "grasp.pn")
    g = pg.to_networkx(net)
    assert g.number_of_nodes() == len(net.places) + len(net.transitions)
    assert g.number_of_edges() == net.arc_count
    sampled = pg.explore_sampled(net)
    sg = pg.to_networkx(sampled)
    assert sg.number_of_nodes() == sampled.n_states
    assert sg.number_of_edges() == sampled.n_edges
    with pytest.raises(TypeError, match="takes a Net"):
        pg.to_networkx("grasp.pn")  # type: ignore[arg-type]


def test_convert_by_extension(tmp_path) -> None:
    out = tmp_path / "philosophers.net"
    pg.convert(MCC / "Philosophers-PT-000005.pnml", out)
    assert pg.explore(pg.load(out)).n_states == 243
