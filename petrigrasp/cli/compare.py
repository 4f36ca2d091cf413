"""``petrigrasp compare SCENARIO... [--variant NAME=NET.pn[:RULES] ...]``: Tables III and IV, each scenario
under every coordination variant and once without coordination, beside the paper's values, and the
variant summary."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from petrigrasp.cli import args as A
from petrigrasp.errors import EXIT_VIOLATED

if TYPE_CHECKING:  # pragma: no cover - annotations only
    from petrigrasp.grasp.variants import VariantCheck, VariantSpec


def add_parser(sub: Any) -> None:
    cmp = sub.add_parser(
        "compare",
        help="Tables III and IV: each scenario under every variant and without LC",
        description="Run each SCENARIO under every coordination variant (default: its own "
        "net) and once without coordination; print ours beside the paper's "
        "Tables III and IV, then the summary per variant.",
    )
    cmp.add_argument("scenarios", metavar="SCENARIO", nargs="+")
    A.variants(cmp)
    cmp.add_argument("--format", choices=("text", "json", "markdown"), default="text")
    cmp.add_argument("--plot-dir", metavar="DIR", help="write Fig. 3 of every run")
    cmp.add_argument(
        "--summary", metavar="FILE.md|FILE.json", default=None, help="also write the variant summary to FILE"
    )
    cmp.add_argument("--force", action="store_true", help="run variants whose nets fail their checks")
    cmp.add_argument(
        "--strict",
        action="store_true",
        help="exit 2 on a scenario value outside its plausible range, before any run",
    )
    A.time_budget(cmp)
    cmp.set_defaults(func=run)


@dataclass(frozen=True)
class Comparison:
    """What ``compare`` ran: the annotated rows (per scenario: every variant, then the baseline) and
    the variants with their check verdicts (skipped ones apart)."""

    rows: list[dict[str, Any]]
    checks: list[VariantCheck]
    skipped: list[VariantCheck]


def compare(
    paths: Sequence[str | Path],
    plot_dir: str | Path | None = None,
    force: bool = False,
    time_budget_s: float | None = None,
    variants: Sequence[VariantSpec] = (),
) -> list[dict[str, Any]]:
    """The rows of ``run_compare``."""
    return run_compare(paths, plot_dir, force, time_budget_s, variants).rows


def run_compare(
    paths: Sequence[str | Path],
    plot_dir: str | Path | None = None,
    force: bool = False,
    time_budget_s: float | None = None,
    variants: Sequence[VariantSpec] = (),
    on_checked: Callable[[list[VariantCheck], list[VariantCheck]], None] | None = None,
) -> Comparison:
    """Run each scenario under every variant (default: its own net) and once without coordination, on
    the same plan; the annotated rows in that order (and plots, when ``plot_dir`` is given). Every
    scenario is validated and every variant checked before the first run; a variant whose net fails its
    checks is skipped unless ``force``."""
    from petrigrasp.grasp.paper import annotate
    from petrigrasp.grasp.runner import RunResult, check_budget, make_plan, run
    from petrigrasp.grasp.scenario import load_scenario
    from petrigrasp.grasp.variants import apply_variant, check_names, check_variant, own_variant

    scenarios = [load_scenario(p) for p in paths]
    check_names(variants)
    planned = []  # (scenario, its variant scenarios)
    checks: dict[tuple[Any, ...], VariantCheck] = {}
    for sc in scenarios:
        specs = list(variants) or ([own_variant(sc)] if sc.coordination is not None else [])
        applied = [apply_variant(sc, spec) for spec in specs]
        for v in applied:
            ref = v.coordination
            assert ref is not None
            key = (v.variant, ref.path, ref.rules, ref.joints, ref.participating, ref.params)
            if key not in checks:
                checks[key] = check_variant(v)
        planned.append((sc, applied))
    ok = [c for c in checks.values() if c.passed or force]
    skipped = [c for c in checks.values() if not (c.passed or force)]
    if on_checked is not None:
        on_checked(ok, skipped)
    skip_names = {c.spec.name for c in skipped}
    total = sum(len(a) + 1 for _, a in planned)
    for sc, _ in planned if time_budget_s is not None else ():  # every run's cost before the first run
        check_budget(sc, time_budget_s, runs=total)
    if plot_dir is not None:
        from petrigrasp.io.output import check_outputs, write_files
        from petrigrasp.report.plots import check_plot_path, figure_run, rendered

        check_plot_path("fig.png")  # matplotlib is there
        check_outputs([], directories=[plot_dir])
    results: list[tuple[RunResult, bool]] = []
    for sc, applied in planned:
        plan = make_plan(sc)  # the planned object's: the same for every variant and the baseline
        for v in applied:
            if v.variant in skip_names:
                continue
            own = sc.coordination is not None and _same_net(v.coordination, sc.coordination)
            results.append(
                (run(v, True, plan=plan, force=True, runs=total, time_budget_s=time_budget_s), own)
            )
        results.append(
            (run(sc, False, plan=plan, force=force, runs=total, time_budget_s=time_budget_s), True)
        )
    if plot_dir is not None:  # after every run: a run that fails leaves no figures behind
        out = Path(plot_dir)
        out.mkdir(parents=True, exist_ok=True)
        names = [out / f"{r.scenario.stem}-{r.variant_name}.png" for r, _ in results]
        write_files([(p, rendered(figure_run(r), p)) for p, (r, _) in zip(names, results, strict=True)])
    dicts = [r.to_dict() for r, _ in results]
    for d, (_, own) in zip(dicts, results, strict=True):
        d["own_net"] = own  # the paper's Table III is beside the scenario's own net only
    return Comparison(annotate(dicts), ok, skipped)


def _same_net(a: Any, b: Any) -> bool:
    """Whether two net references run the same net and rules with the same parameters."""
    from petrigrasp.grasp.scenario import load_net_ref

    (na, ra), (nb, rb) = load_net_ref(a), load_net_ref(b)
    return bool(
        a.path == b.path
        and na.name == nb.name
        and ra.name == rb.name
        and ra.param_values(a.params_dict) == rb.param_values(b.params_dict)
    )


def run(args: argparse.Namespace) -> int:
    from petrigrasp.cli.simulate import warn_implausible
    from petrigrasp.cli.sweep import report_checks
    from petrigrasp.grasp.scenario import load_scenario
    from petrigrasp.grasp.summary import summarize
    from petrigrasp.grasp.variants import parse_variant
    from petrigrasp.report.simulation import render_compare
    from petrigrasp.report.summary import check_summary_path, render_summary, write_summary

    specs = [parse_variant(v) for v in args.variant]
    if args.summary:
        check_summary_path(args.summary)
    for path in args.scenarios:
        warn_implausible(path, [load_scenario(path)], args.strict)
    result = run_compare(
        args.scenarios, args.plot_dir, args.force, args.time_budget, specs, on_checked=report_checks
    )
    summary = summarize(result.rows, result.checks, result.skipped, point=lambda r: r["scenario"])
    if args.format == "json":
        print(json.dumps({"rows": result.rows, **summary}, indent=2))
    else:
        print(render_compare(result.rows, args.format))
        print()
        print(render_summary(summary, args.format))
    written = [f"{len(result.rows)} figures in {args.plot_dir}"] if args.plot_dir else []
    if args.summary:
        write_summary(summary, args.summary)
        written.append(str(args.summary))
    if written:
        print(f"wrote {' and '.join(written)}", file=sys.stderr)
    return EXIT_VIOLATED if result.skipped else 0
