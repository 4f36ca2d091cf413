#!/usr/bin/env python3
"""Query benchmark: every formula of a contest category against building the state space it is read on.

For one Model Checking Contest net (default Kanban-PT-00005: 2,546,432 states, 24,460,016 edges) this
times, in one process:

* the build: ``analysis.statespace.explore`` of the net (PNML read before the clock starts);
* per category: ``analysis.query.evaluate`` of its 16 formulas over that state space, from scratch (its
  own graph, transpose, sparse matrix and component test: nothing carried over from another category);
* per reachability category also ``analysis.query.answer``, which explores on the fly and stops when
  every formula is decided, and whose time includes that exploration.

Each time is the median of ``--repeat`` runs. Every answer is compared with ``formula_oracle.csv``: a
wrong answer is a FAIL whatever the time, and so is an undecided one in a required category. The
target (docs/design.md, "Targets"): all the formulas of a required category within 2x the build (PASS/FAIL per
category). The LTL categories (``--ltl``) are timed for information; their answers may be undecided
(budget), never wrong.

It reports; it does not gate: the exit status is 0 unless the command line is misused (2).
"""

from __future__ import annotations

import argparse
import csv
import gc
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))

from petrigrasp.analysis.query import answer, evaluate  # noqa: E402
from petrigrasp.analysis.statespace import explore  # noqa: E402
from petrigrasp.io.formulas import read_formulas  # noqa: E402
from petrigrasp.io.pnml import read_pnml  # noqa: E402

MCC = REPO / "tests" / "data" / "mcc"
REQUIRED = (
    "ReachabilityCardinality",
    "ReachabilityFireability",
    "UpperBounds",
    "CTLCardinality",
    "CTLFireability",
)
LTL = ("LTLCardinality", "LTLFireability")
TARGET = 2.0  # all formulas of a category within TARGET x the build


def _median_time(fn, repeat: int):
    times, result = [], None
    for _ in range(repeat):
        gc.collect()
        t = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), result


def _wrong(answers, oracle: dict[str, str]) -> tuple[list[str], list[str]]:
    wrong, undecided = [], []
    for a in answers:
        want = oracle[a.id]
        if a.value is None:
            undecided.append(a.id)
        elif a.value != (want == "TRUE" if want in ("TRUE", "FALSE") else int(want)):
            wrong.append(a.id)
    return wrong, undecided


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--model", default="Kanban-PT-00005", help="a net of tests/data/mcc (default Kanban)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per measurement, median reported (default 3)")
    ap.add_argument("--ltl", action="store_true", help="also time the two LTL categories (information)")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error("--repeat must be at least 1")
    with (MCC / "formula_oracle.csv").open(newline="") as f:
        oracle = {r["formula"]: r["answer"] for r in csv.DictReader(f)}
    net = read_pnml(MCC / f"{args.model}.pnml")
    build, space = _median_time(lambda: explore(net), args.repeat)
    print(
        f"{args.model}: {space.n_states:,} states, {space.n_edges:,} edges; build {build:.2f} s "
        f"(median of {args.repeat})"
    )
    print(f"{'category':<25} {'evaluate':>9} {'x build':>8}  {'on the fly':>10}  answers   target")
    categories = REQUIRED + (LTL if args.ltl else ())
    for cat in categories:
        queries = read_formulas(MCC / "formulas" / args.model / f"{cat}.xml", net)
        t, answers = _median_time(lambda q=queries: evaluate(space, q), args.repeat)
        wrong, undecided = _wrong(answers, oracle)
        fly = "-"
        if cat.startswith("Reachability"):
            tf, (fly_answers, _) = _median_time(lambda q=queries: answer(net, q), args.repeat)
            fw, fu = _wrong(fly_answers, oracle)
            wrong += fw
            undecided += fu
            fly = f"{tf:.2f} s"
        required = cat in REQUIRED
        ok = not wrong and not (required and undecided)
        check = "ok" if ok else "FAIL answers"
        if undecided and not required:
            check += f" ({len(undecided)} undecided)"
        verdict = ("PASS" if ok and t <= TARGET * build else "FAIL") if required else "info"
        print(
            f"{cat:<25} {t:>7.2f} s {t / build:>7.2f}x  {fly:>10}  {check:<9} {verdict} (<= {TARGET:g}x)"
            if required
            else f"{cat:<25} {t:>7.2f} s {t / build:>7.2f}x  {fly:>10}  {check:<9} {verdict}"
        )
        for ident in wrong:
            print(f"  wrong: {ident}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
