"""``make run``: check the coordination nets, then reproduce Tables III and IV from the six scenarios.

1. ``petrigrasp check`` of every net the scenarios name (the coordination net and the baseline's observer)
   with ``grasp.checks.checked`` (the coordination checks included); a net that fails stops the job with
   exit 1 and its report.
2. ``compare`` on scenarios/scenario-1..6.yaml: Tables III and IV beside the paper's (text), the same as
   Markdown and JSON in ``out/``, and the Fig.-3-like plot of each of the twelve runs in ``out/``.

    .venv/bin/python -m petrigrasp.cli.main_job [--out DIR] [--scenarios DIR]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from petrigrasp.errors import EXIT_OK, EXIT_VIOLATED, InputError, PetrigraspError

ROOT = Path(__file__).resolve().parents[2]


def check_nets(paths: Sequence[Path]) -> tuple[bool, list[str]]:
    """(all passed, report lines) for the coordination nets (with their rules) in ``paths``."""
    from petrigrasp.dsl import load_grasp
    from petrigrasp.grasp.checks import checked
    from petrigrasp.report.check import render_check

    ok = True
    lines: list[str] = []
    for path in paths:
        net, rules = load_grasp(path)
        lines.append(f"== petrigrasp check {path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}")
        if rules is None:
            raise InputError(f"{path}: the file declares no rules block for net '{net.name}'")
        result = checked(net, rules)  # the runs below reuse this verdict instead of checking again
        lines.append(render_check(result, "text"))
        ok = ok and result.exit_code == 0
    return ok, lines


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m petrigrasp.cli.main_job", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--out", default=str(ROOT / "out"), help="directory for tables and plots")
    parser.add_argument("--scenarios", default=str(ROOT / "scenarios"), help="directory of scenario-N.yaml")
    parser.add_argument("--no-plots", action="store_true")
    args = parser.parse_args(argv)
    try:
        return _run(Path(args.scenarios), Path(args.out), not args.no_plots)
    except PetrigraspError as exc:
        print(f"petrigrasp: {exc.format()}", file=sys.stderr)
        return exc.exit_code


def _run(scen_dir: Path, out: Path, plots: bool) -> int:
    from petrigrasp.cli.compare import compare
    from petrigrasp.grasp.scenario import load_scenario
    from petrigrasp.io.output import write_atomic
    from petrigrasp.report.simulation import render_compare

    paths = [scen_dir / f"scenario-{i}.yaml" for i in range(1, 7)]
    scenarios = [load_scenario(p) for p in paths]
    nets = sorted({ref.path for s in scenarios for ref in (s.coordination, s.baseline) if ref is not None})
    started = time.perf_counter()
    ok, lines = check_nets(nets)
    print("\n".join(lines))
    if not ok:
        print("\nmake run: a coordination net failed its checks; not running the scenarios", file=sys.stderr)
        return EXIT_VIOLATED
    print(f"\nnets checked in {time.perf_counter() - started:.1f} s\n")
    started = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    rows = compare(paths, out if plots else None)
    print(render_compare(rows, "text"))
    write_atomic(out / "tables.md", render_compare(rows, "markdown") + "\n")
    write_atomic(out / "tables.json", json.dumps({"rows": rows}, indent=2) + "\n")
    print(
        f"\n12 runs in {time.perf_counter() - started:.1f} s; wrote {out}/tables.md, tables.json"
        + (" and the plots" if plots else "")
    )
    script = Path(sys.executable).parent / "petrigrasp"
    if script.exists():
        activate = f"{_shown(script.parent)}/activate"
        print(f"the command line: {_shown(script)} ('. {activate}' puts it on the PATH)")
    return EXIT_OK


def _shown(path: Path) -> str:
    try:
        return str(path.relative_to(Path.cwd()))
    except ValueError:
        return str(path)


if __name__ == "__main__":
    sys.exit(main())
