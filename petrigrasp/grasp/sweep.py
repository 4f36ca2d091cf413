"""Sweeps: a grid of perturbed scenarios, each point run with and/or without coordination, on local
processes or a dask.distributed cluster (``grasp.executors``). ``sweep`` returns one row per run in grid
order, whatever order the workers finish in.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from petrigrasp.errors import InputError, PetrigraspError, did_you_mean

if TYPE_CHECKING:  # pragma: no cover - annotations only
    from petrigrasp.grasp.scenario import Scenario

MAX_SWEEP_RUNS = 100_000
SWEEP_KEYS = ("object.radius_cm", "object.x_cm", "object.y_cm", "object.mass_kg", "object.k_F_N_per_m",
              "object.mu_static", "object.mu_dynamic")
ROW_KEYS = ("phases", "complete", "phase3_not_reached", "false_alarm", "grasped", "held_s", "released",
            "moved_cm", "outcome", "n_uP", "n_uV", "dx_cm", "dy_cm", "slip_x_cm", "slip_y_cm", "Q_e",
            "duration_s", "valid", "invalid_reason", "saturated", "lift")


class SweepSpecError(InputError):
    """A ``--vary`` specification is malformed."""


@dataclass(frozen=True)
class Vary:
    """One varied scenario key and its grid values."""

    key: str
    values: tuple[float, ...]


def parse_vary(text: str) -> Vary:
    """``KEY=START:STOP:N`` -> N values from START to STOP inclusive (N = 1: START)."""
    key, sep, spec = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise SweepSpecError(f"--vary {text!r}: expected KEY=START:STOP:N, e.g. object.x_cm=-0.5:0.5:11")
    if key not in SWEEP_KEYS:
        short = f"object.{key}" if f"object.{key}" in SWEEP_KEYS else None
        raise SweepSpecError(f"--vary {text!r}: unknown key '{key}'",
                             hint=(f"did you mean '{short}'?" if short else did_you_mean(key, SWEEP_KEYS))
                             or f"known: {', '.join(SWEEP_KEYS)}")
    parts = spec.split(":")
    if len(parts) != 3:
        raise SweepSpecError(f"--vary {text!r}: expected START:STOP:N after '=', got {spec!r}")
    try:
        start, stop = float(parts[0]), float(parts[1])
    except ValueError:
        raise SweepSpecError(f"--vary {text!r}: START and STOP must be numbers, got {parts[0]!r}, "
                             f"{parts[1]!r}") from None
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise SweepSpecError(f"--vary {text!r}: START and STOP must be finite")
    try:
        n = int(parts[2])
    except ValueError:
        raise SweepSpecError(f"--vary {text!r}: N must be a positive integer, got {parts[2]!r}") from None
    if n < 1:
        raise SweepSpecError(f"--vary {text!r}: N must be a positive integer, got {n}")
    if n > MAX_SWEEP_RUNS:
        raise SweepSpecError(f"--vary {text!r}: N = {n:,} exceeds the sweep limit of {MAX_SWEEP_RUNS:,} runs")
    values = (start,) if n == 1 else tuple(start + (stop - start) * i / (n - 1) for i in range(n))
    return Vary(key, tuple(round(v, 12) for v in values))


def run_point(task: tuple[Any, dict[str, float], bool, int, float | None]) -> dict[str, Any]:
    """One grid point (runs in a worker process): the row, or the error that stopped the run.
    ``task`` is (the scenario with the point's object, the point, the mode, the runs its worker makes,
    the run's time budget)."""
    from petrigrasp.grasp.runner import run

    sc, vary, coordination, runs, budget = task
    row: dict[str, Any] = {"vary": vary, "coordination": coordination}
    try:
        d = run(sc, coordination, runs=runs, time_budget_s=budget).to_dict()
        row.update({k: d[k] for k in ROW_KEYS})
        row["error"] = None
    except PetrigraspError as exc:
        row["error"] = exc.message
        row["complete"] = False
    return row


def grid(varies: Sequence[Vary]) -> list[dict[str, float]]:
    """The product of every ``Vary``, first key slowest."""
    keys = [v.key for v in varies]
    if len(set(keys)) != len(keys):
        raise SweepSpecError(f"--vary: a key is given twice ({', '.join(keys)})")
    total = math.prod(len(v.values) for v in varies)
    if total > MAX_SWEEP_RUNS:
        raise SweepSpecError(f"the grid has {total:,} points, more than the sweep limit of "
                             f"{MAX_SWEEP_RUNS:,} runs (a run takes about 0.15 s of one core)")
    return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*(v.values for v in varies))]


def _variant(scenario: Any, point: dict[str, float]) -> Any:
    from petrigrasp.grasp.scenario import ScenarioError

    try:
        return scenario.with_object(**{k.split(".", 1)[1]: v for k, v in point.items()})
    except ScenarioError as exc:
        where = ", ".join(f"{k}={v:g}" for k, v in point.items())
        raise SweepSpecError(f"{scenario.source or scenario.name}: grid point {where}: {exc.message}"
                             ) from None


def sweep(scenario: str | Path | Scenario, varies: Sequence[Vary], modes: Sequence[bool],
          jobs: int | None = None, progress: Callable[[int, int], None] | None = None,
          scheduler: str | None = None, time_budget_s: float | None = None) -> list[dict[str, Any]]:
    """Run the grid in each mode on ``jobs`` local processes (default: all cores), or on the
    dask.distributed cluster at ``scheduler``; rows in grid order either way. ``scenario`` is a file or
    one already loaded. Every point is validated and, with ``time_budget_s`` (per run), its cost
    checked before the first run. ``progress(done, total)`` is called after every run."""
    from petrigrasp.grasp.executors import local_workers, run_tasks
    from petrigrasp.grasp.runner import check_budget, make_plan
    from petrigrasp.grasp.scenario import Scenario, load_scenario

    points = grid(varies)
    runs = len(points) * len(modes)
    if runs > MAX_SWEEP_RUNS:
        raise SweepSpecError(f"--vary: {runs:,} runs exceed the limit of {MAX_SWEEP_RUNS:,}")
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    variants = [_variant(scenario, point) for point in points]  # every point validated before the first run
    # the runs each worker process makes (the simulator's kernel choice); a cluster's workers are
    # long-lived and load the compiled kernel once for every task they are given, of this sweep and others
    per_worker = runs if scheduler is not None else math.ceil(runs / local_workers(jobs, runs))
    if time_budget_s is not None:
        plan = make_plan(scenario)  # the plan is the planned object's: one for the grid
        seen = set()
        for sc in variants:  # the cost depends on the object's size, mass and stiffness, not its place
            o = sc.object
            key = (o.radius_cm, o.mass_kg, o.k_F_N_per_m)
            if key not in seen:
                seen.add(key)
                check_budget(sc, time_budget_s, plan, per_worker)
    tasks = [(sc, point, mode, per_worker, time_budget_s)
             for sc, point in zip(variants, points, strict=True) for mode in modes]
    results: list[dict[str, Any] | None] = [None] * len(tasks)
    for done, (i, row) in enumerate(run_tasks(run_point, tasks, jobs=jobs, scheduler=scheduler), 1):
        results[i] = row
        if progress:
            progress(done, len(tasks))
    return [r for r in results if r is not None]
