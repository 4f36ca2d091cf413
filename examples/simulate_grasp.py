"""One grasp with the bundled two-finger hand and the plan passed through unmodified (no coordination).

    python examples/simulate_grasp.py [--scenario 1..6] [--out DIR] [--ideal]

Runs scenarios/scenario-<N>.yaml with the baseline (the references unmodified, eqs. 18-19) and writes
DIR/grasp_scenario<N>.png, the paper's Fig. 3 for both joints (``report.plots.plot_run``), and
DIR/fingers_scenario<N>.png, the paper's Fig. 5: the fingers and the object at the start and at the grasp
(``report.plots.plot_scene``, as ``petrigrasp simulate ... --plot-scene``). Without the coordination
layer the modified reference equals the planned one.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

from petrigrasp.grasp.runner import run
from petrigrasp.grasp.scenario import load_scenario
from petrigrasp.report.plots import plot_run, plot_scene

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--scenario", type=int, default=1, choices=range(1, 7))
    ap.add_argument("--out", type=Path, default=Path("out"))
    ap.add_argument("--ideal", action="store_true", help="ideal contact sensing instead of model-based")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    scenario = load_scenario(SCENARIOS / f"scenario-{args.scenario}.yaml")
    if args.ideal:
        scenario = replace(scenario, contact_sensing="ideal")
    result = run(scenario, coordination=False)
    p1 = plot_run(result, args.out / f"grasp_scenario{args.scenario}.png")
    p2 = plot_scene(result, args.out / f"fingers_scenario{args.scenario}.png")
    m = result.metrics
    print(
        f"phases {list(m.phases)}; object moved dx = {m.dx_cm:+.3f} cm, dy = {m.dy_cm:+.3f} cm; "
        f"wrote {p1} and {p2}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
