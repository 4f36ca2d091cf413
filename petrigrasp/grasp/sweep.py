"""Sweeps: a grid of perturbed scenarios, each point run with and/or without coordination, on local
processes or a dask.distributed cluster (``grasp.executors``). ``sweep`` returns one row per run in grid
order, whatever order the workers finish in.
"""

from __future__ import annotations

import difflib
import itertools
import math
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from petrigrasp.errors import InputError, PetrigraspError
from petrigrasp.grasp.scenario import Scenario, ScenarioFile
from petrigrasp.grasp.variants import VariantCheck, VariantSpec

MAX_SWEEP_RUNS = 100_000
MAX_LIST_VALUES = 10_000
ROW_KEYS = (
    "phases",
    "complete",
    "phase3_not_reached",
    "feedback_kind",
    "false_alarm",
    "grasped",
    "held_s",
    "released",
    "moved_cm",
    "outcome",
    "n_uP",
    "n_uV",
    "dx_cm",
    "dy_cm",
    "slip_x_cm",
    "slip_y_cm",
    "Q_e",
    "Q_e_rms",
    "valve_open_s",
    "pump_reversals_per_s",
    "duration_s",
    "valid",
    "invalid_reason",
    "saturated",
    "lift",
)
VARIANT_PARAMS = "coordination.params."  # varied per variant (each variant's rules must declare it)


class SweepSpecError(InputError):
    """A ``--vary`` specification is malformed."""


@dataclass(frozen=True)
class Vary:
    """One varied scenario key and its grid values."""

    key: str
    values: tuple[float, ...]


def parse_vary(text: str, known: Collection[str] | None = None) -> Vary:
    """``KEY=START:STOP:N`` (N values from START to STOP inclusive; N = 1: START) or ``KEY=v1,v2,...``
    (those values, in that order). With ``known``, the sweepable keys, an unknown key is refused with the
    nearest known ones."""
    key, sep, spec = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise SweepSpecError(
            f"--vary {text!r}: expected KEY=START:STOP:N or KEY=v1,v2,..., e.g. object.x_cm=-0.5:0.5:11"
        )
    if known is not None:
        check_key(key, known, text)
    if "," in spec or ":" not in spec:
        return Vary(key, _values_list(text, spec))
    parts = spec.split(":")
    if len(parts) != 3:
        raise SweepSpecError(f"--vary {text!r}: expected START:STOP:N or v1,v2,... after '=', got {spec!r}")
    try:
        start, stop = float(parts[0]), float(parts[1])
    except ValueError:
        raise SweepSpecError(
            f"--vary {text!r}: START and STOP must be numbers, got {parts[0]!r}, {parts[1]!r}"
        ) from None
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


def _values_list(text: str, spec: str) -> tuple[float, ...]:
    items = [x.strip() for x in spec.split(",")]
    if len(items) > MAX_LIST_VALUES:
        raise SweepSpecError(f"--vary {text!r}: {len(items):,} values, more than {MAX_LIST_VALUES:,}")
    out = []
    for item in items:
        try:
            v = float(item)
        except ValueError:
            raise SweepSpecError(
                f"--vary {text!r}: expected numbers separated by commas, got {item!r}"
            ) from None
        if not math.isfinite(v):
            raise SweepSpecError(f"--vary {text!r}: values must be finite, got {item!r}")
        out.append(v)
    if len(set(out)) != len(out):
        raise SweepSpecError(f"--vary {text!r}: a value is given twice")
    return tuple(out)


def check_key(key: str, known: Collection[str], text: str | None = None) -> None:
    """``key`` is one of the ``known`` sweepable keys, else a ``SweepSpecError`` with the nearest."""
    if key in known:
        return
    shown = text if text is not None else key
    suffix = [k for k in sorted(known) if k.endswith("." + key)]
    near = suffix[:1] or difflib.get_close_matches(key, sorted(known), n=3, cutoff=0.6)
    family = key.split(".")[0]
    same = [k for k in sorted(known) if k.split(".")[0] == family]
    hint = (
        f"did you mean {', '.join(repr(n) for n in near)}?"
        if near
        else f"the sweepable keys under '{family}': {', '.join(same)}"
        if same
        else "sweepable: "
        + ", ".join(sorted({k.split(".")[0] + ".*" for k in known}))
        + " (petrigrasp sweep SCENARIO --list-keys prints them all)"
    )
    raise SweepSpecError(f"--vary {shown!r}: '{key}' is not a numeric key of the scenario", hint=hint)


def run_point(task: tuple[Any, dict[str, Any], bool, int, float | None]) -> dict[str, Any]:
    """One run of the grid (in a worker process): the row, or the error that stopped the run. ``task`` is
    (the point's scenario with its variant, the row's labels and point, the mode, the runs its worker
    makes, the run's time budget)."""
    from petrigrasp.grasp.runner import run

    sc, head, coordination, runs, budget = task
    row: dict[str, Any] = dict(head)
    try:
        # the variants' nets were checked before the first run
        d = run(sc, coordination, runs=runs, time_budget_s=budget, force=coordination).to_dict()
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
        raise SweepSpecError(
            f"the grid has {total:,} points, more than the sweep limit of "
            f"{MAX_SWEEP_RUNS:,} runs (a run takes about 0.15 s of one core)"
        )
    return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*(v.values for v in varies))]


def _typed(point: Mapping[str, float], known: Mapping[str, Any]) -> dict[str, Any]:
    """An integer key (``gripper.detection.debounce_samples``) gets integers where its values are whole."""
    return {
        k: int(v) if isinstance(known.get(k), int) and float(v).is_integer() else v for k, v in point.items()
    }


@dataclass(frozen=True)
class SweepRun:
    """What a sweep ran: rows in grid order (per point: every variant, then the baseline), the variants
    with their check verdicts (skipped ones included), and the varied keys."""

    rows: list[dict[str, Any]]
    variants: list[VariantCheck]
    skipped: list[VariantCheck]
    keys: list[str]


def _point_scenario(source: ScenarioFile, point: Mapping[str, Any]) -> Scenario:
    from petrigrasp.grasp.scenario import ScenarioError

    tree_leaves = {k: v for k, v in point.items() if not k.startswith(VARIANT_PARAMS)}
    try:
        return source.scenario(tree_leaves)
    except ScenarioError as exc:
        where = ", ".join(f"{k}={v:g}" for k, v in point.items())
        raise SweepSpecError(f"{source.main.name}: grid point {where}: {exc.message}") from None


def plan_sweep(
    scenario: str | Path | ScenarioFile,
    varies: Sequence[Vary],
    variants: Sequence[VariantSpec] = (),
    force: bool = False,
) -> tuple[list[tuple[dict[str, Any], list[Scenario]]], list[VariantCheck], list[VariantCheck], Scenario]:
    """Every point validated (with each variant applied) and every variant checked, before any run:
    ([(point, [scenario per variant that runs])], variants that run, variants skipped, the scenario)."""
    from petrigrasp.grasp.scenario import read_scenario_file, sweepable_keys
    from petrigrasp.grasp.variants import apply_variant, check_names, check_variant, own_variant

    source = scenario if isinstance(scenario, ScenarioFile) else read_scenario_file(scenario)
    base = source.scenario()
    known = sweepable_keys(source, base)
    for v in varies:  # variant parameters are checked against each variant's rules below
        if not v.key.startswith(VARIANT_PARAMS):
            check_key(v.key, known)
    specs = list(variants) or ([own_variant(base)] if base.coordination is not None else [])
    check_names(specs)
    points = [_typed(p, known) for p in grid(varies)]
    checks = [check_variant(apply_variant(base, spec)) for spec in specs]
    run_specs = [c.spec for c in checks if c.passed or force]
    ok = [c for c in checks if c.passed or force]
    skipped = [c for c in checks if not (c.passed or force)]
    planned = []
    for point in points:
        sc = _point_scenario(source, point)
        params = {
            k[len(VARIANT_PARAMS) :]: float(v) for k, v in point.items() if k.startswith(VARIANT_PARAMS)
        }
        planned.append((point, [apply_variant(sc, spec, params) for spec in run_specs] if specs else [sc]))
    return planned, ok, skipped, base


def run_sweep(
    scenario: str | Path | ScenarioFile,
    varies: Sequence[Vary],
    modes: Sequence[bool] = (True, False),
    jobs: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    scheduler: str | None = None,
    time_budget_s: float | None = None,
    variants: Sequence[VariantSpec] = (),
    force: bool = False,
    on_checked: Callable[[list[VariantCheck], list[VariantCheck]], None] | None = None,
    connect_timeout_s: float = 30.0,
    connecting: Callable[[str], None] | None = None,
    on_planned: Callable[[list[Scenario]], None] | None = None,
) -> SweepRun:
    """Run the grid under every variant (``modes`` holds True) and the uncoordinated baseline once per
    point (``modes`` holds False), on ``jobs`` local processes (default: all cores) or on the
    dask.distributed cluster at ``scheduler``; rows in grid order either way. Without ``variants``, the
    scenario's own net is the one variant. Every point is validated, every variant checked (one that
    fails is skipped unless ``force``) and, with ``time_budget_s`` (per run), every run's cost checked
    before the first run. ``progress(done, total)`` is called after every run."""
    from petrigrasp.grasp.executors import local_workers, run_tasks
    from petrigrasp.grasp.runner import check_budget
    from petrigrasp.grasp.variants import variant_labels

    planned, ok, skipped, base = plan_sweep(scenario, varies, variants, force)
    if on_checked is not None:
        on_checked(ok, skipped)
    if on_planned is not None:  # every point's scenario (a variant each), before any run
        on_planned([sc for _, scenarios in planned for sc in scenarios])
    keys = [v.key for v in varies]
    tasks_spec: list[tuple[Scenario, dict[str, Any], bool]] = []
    for point, scenarios in planned:
        if True in modes and base.coordination is not None and ok:
            for sc in scenarios:
                tasks_spec.append((sc, {**variant_labels(sc, True), "vary": point}, True))
        if False in modes:
            sc = scenarios[0]
            tasks_spec.append((sc, {**variant_labels(sc, False), "vary": point}, False))
    runs = len(tasks_spec)
    if runs > MAX_SWEEP_RUNS:
        raise SweepSpecError(f"--vary: {runs:,} runs exceed the limit of {MAX_SWEEP_RUNS:,}")
    # the runs each worker process makes (the simulator's kernel choice); a cluster's workers are
    # long-lived and load the compiled kernel once for every task they are given, of this sweep and others
    per_worker = runs if scheduler is not None else math.ceil(runs / local_workers(jobs, max(runs, 1)))
    if time_budget_s is not None:
        seen = set()
        for sc, _, _ in tasks_spec:  # the cost depends on the object's size, mass and stiffness, the
            o = sc.object  # gripper, t_a and the plan, not on the object's place or the net
            key = (
                o.radius_cm,
                o.mass_kg,
                o.k_F_N_per_m,
                sc.gripper_overrides,
                sc.sample_time_s,
                sc.duration_s,
                sc.plan_timing,
                sc.planned_object,
            )
            if key not in seen:
                seen.add(key)
                check_budget(sc, time_budget_s, None, per_worker)
    tasks = [(sc, head, mode, per_worker, time_budget_s) for sc, head, mode in tasks_spec]
    results: list[dict[str, Any] | None] = [None] * len(tasks)
    for done, (i, row) in enumerate(
        run_tasks(
            run_point,
            tasks,
            jobs=jobs,
            scheduler=scheduler,
            connect_timeout_s=connect_timeout_s,
            connecting=connecting,
        ),
        1,
    ):
        results[i] = row
        if progress:
            progress(done, len(tasks))
    return SweepRun([r for r in results if r is not None], ok, skipped, keys)


def sweep(
    scenario: str | Path | ScenarioFile,
    varies: Sequence[Vary],
    modes: Sequence[bool] = (True, False),
    jobs: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    scheduler: str | None = None,
    time_budget_s: float | None = None,
    variants: Sequence[VariantSpec] = (),
    force: bool = False,
) -> list[dict[str, Any]]:
    """The rows of ``run_sweep``."""
    return run_sweep(scenario, varies, modes, jobs, progress, scheduler, time_budget_s, variants, force).rows
