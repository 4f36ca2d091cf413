"""``check --formulas`` and a net's own properties on the command line: exit codes, JSON keys in file
order, the text and Markdown reports, positioned errors, and the README's counterexample."""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import pytest

from petrigrasp.cli.main import main
from petrigrasp.model.net import Marking
from petrigrasp.model.semantics import fire_sequence
from tests.paths import DATA, MCC, ROOT

ERK = MCC / "ERK-PT-000001.pnml"
FORMULAS = MCC / "formulas" / "ERK-PT-000001"


def _check(capsys: pytest.CaptureFixture, *args: str) -> tuple[int, str]:
    code = main(["check", *args, "--quiet"])
    return code, capsys.readouterr().out


def test_formulas_in_file_order_with_values_and_witnesses(capsys: pytest.CaptureFixture) -> None:
    code, out = _check(
        capsys,
        str(ERK),
        "--format",
        "json",
        "--formulas",
        str(FORMULAS / "UpperBounds.xml"),
        "--formulas",
        str(FORMULAS / "ReachabilityCardinality.xml"),
    )
    assert code == 0  # formulas from a file are answered, not required
    d = json.loads(out)
    ids = [f["id"] for f in d["formulas"]]
    assert ids == [f"ERK-PT-000001-UpperBounds-{i:02d}" for i in range(16)] + [
        f"ERK-PT-000001-ReachabilityCardinality-{i:02d}" for i in range(16)
    ]
    with (MCC / "formula_oracle.csv").open() as f:
        oracle = {r["formula"]: r["answer"] for r in csv.DictReader(f)}
    for a in d["formulas"]:
        want = oracle[a["id"]]
        assert a["value"] == (want == "TRUE" if want in ("TRUE", "FALSE") else int(want))
        assert set(a) >= {"id", "value", "witness"}
        if a["witness"] is not None:
            assert set(a["witness"]) >= {"marking", "sequence"}
    assert "properties" not in d  # a PNML net has none


def test_text_and_markdown_list_every_formula(capsys: pytest.CaptureFixture) -> None:
    xml = str(FORMULAS / "CTLFireability.xml")
    _, text = _check(capsys, str(ERK), "--formulas", xml)
    _, md = _check(capsys, str(ERK), "--formulas", xml, "--format", "markdown")
    for i in range(16):
        assert f"ERK-PT-000001-CTLFireability-{i:02d}" in text
        assert f"| ERK-PT-000001-CTLFireability-{i:02d} |" in md
    assert "## Formulas" in md


def test_bad_formula_file_exits_2_with_its_position(tmp_path: Path) -> None:
    from tests.cli.test_check_convert import run

    bad = tmp_path / "bad.xml"
    bad.write_text(
        "<property-set>\n  <property><id>x</id><formula><exists-path><finally>"
        "<is-fireable><transition>nope</transition></is-fireable></finally></exists-path>"
        "</formula></property>\n</property-set>\n"
    )
    r = run("check", str(ERK), "--formulas", str(bad))
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert re.search(rf"{re.escape(str(bad))}:2:\d+: unknown transition 'nope'", r.stderr), r.stderr


def test_a_violated_property_exits_1_with_its_counterexample(capsys: pytest.CaptureFixture) -> None:
    net = DATA / "flawed_early_grip.pn"
    code, out = _check(capsys, str(net), "--format", "json")
    assert code == 1
    d = json.loads(out)
    answers = {a["id"]: a for a in d["properties"]}
    bad = answers["no_grip_while_approaching"]
    assert bad["value"] is False
    assert bad["witness"]["role"] == "counterexample"
    assert bad["witness"]["marking"] == {"approach[thumb]": 1, "grasp[forefinger]": 1}
    assert [v["property"] for v in d["violations"]] == ["property no_grip_while_approaching"]
    assert answers["can_disengage"]["value"] is True


def test_the_shipped_grasp_properties_hold(capsys: pytest.CaptureFixture) -> None:
    code, out = _check(capsys, str(ROOT / "nets" / "grasp.pn"), "--format", "json")
    d = json.loads(out)
    assert code == 0
    assert d["properties"]
    assert all(a["value"] is True for a in d["properties"])


def test_the_readme_counterexample_is_what_check_prints(capsys: pytest.CaptureFixture) -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    start = readme.index("$ petrigrasp check tests/data/flawed_early_grip.pn")
    shown = readme[start : readme.index("```", start)]
    _, out = _check(capsys, str(DATA / "flawed_early_grip.pn"))
    lines = shown.splitlines()[1:]
    assert len(lines) > 5
    printed = out.splitlines()
    for line in lines:
        if line.strip() != "...":
            assert line in printed, line


def test_a_lasso_replays_and_returns(capsys: pytest.CaptureFixture, tmp_path: Path) -> None:
    """AF q fails on a net that can circle between p and r forever: the counterexample is a lasso."""
    f = tmp_path / "circle.pn"
    f.write_text(
        "net circle\n  place p = 1, q, r\n  trans a: p -> r\n  trans b: r -> p\n  trans c: p -> q\n"
        "  property reach_q: AF q > 0\nend\n"
    )
    code, out = _check(capsys, str(f), "--format", "json", "--require", "bounded")
    assert code == 1
    w = json.loads(out)["properties"][0]["witness"]
    from petrigrasp.dsl import load

    net = load(f)
    start = fire_sequence(net, net.initial_marking, w["sequence"])
    assert fire_sequence(net, start, w["loop"]) == start
    assert w["loop"]
    assert isinstance(start, Marking)


def test_formula_evaluation_reports_its_progress() -> None:
    """Long formula files tell how far they are (the command line draws it on a terminal)."""
    from petrigrasp import load
    from petrigrasp.analysis.check import run_check
    from petrigrasp.analysis.result import CheckOptions
    from petrigrasp.io.formulas import read_formulas

    name = "Philosophers-PT-000005"
    net = load(DATA / "mcc" / f"{name}.pnml")
    formulas = tuple(read_formulas(DATA / "mcc" / "formulas" / name / "ReachabilityCardinality.xml", net))
    seen: list[tuple[int, int]] = []
    run_check(net, CheckOptions(formulas=formulas, formula_progress=lambda d, t: seen.append((d, t))))
    n = len(formulas)
    assert n > 1
    assert seen == [(i, n) for i in range(1, n + 1)]
