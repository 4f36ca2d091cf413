"""The closed loop of Fig. 1 over the ``SampledPlant`` protocol: contact -> coordinator -> references ->
plant."""

from __future__ import annotations

import time

import numpy as np

from petrigrasp.errors import BudgetExceeded, InputError
from petrigrasp.grasp.coordinator import Coordinator
from petrigrasp.grasp.plant import SampledPlant
from petrigrasp.grasp.trace import RunTrace

# How often the time budget is looked at, and from which sample on the run's own pace predicts its end.
_BUDGET_EVERY = 16
_PREDICT_FROM = 32


def closed_loop(
    coordinator: Coordinator,
    plant: SampledPlant,
    k_max: int | None = None,
    time_budget_s: float | None = None,
) -> RunTrace:
    """Run samples k = 1..k_max (default: the plan length). At sample k the coordinator reads the
    contact C[k] and the estimated torques M_z[k] of the plant sample taken at k (the sample after
    reset for k = 1), and the plant holds the modified references for one t_a.

    ``time_budget_s``: ``BudgetExceeded`` once the run has taken longer, or as soon as its pace so far
    predicts twice as long (the pace of the first samples only roughly predicts the rest, which has
    contacts to integrate). The clock starts after the first sample, whose one-time costs (compiling or
    loading the plant's kernel: up to a minute on a fresh install) say nothing about the run's pace."""
    if tuple(plant.joints) != coordinator.joints:
        raise InputError(f"plant joints {tuple(plant.joints)} differ from the plan's {coordinator.joints}")
    if abs(plant.sample_time_s - coordinator.t_a_s) > 1e-12 * max(1.0, coordinator.t_a_s):
        raise InputError(f"plant samples every {plant.sample_time_s} s, the plan every {coordinator.t_a_s} s")
    k_max = coordinator.k_max if k_max is None else k_max
    if not 1 <= k_max <= coordinator.k_max:
        raise InputError(f"k_max must be in 1..{coordinator.k_max} (the plan length), got {k_max}")
    coordinator.reset()
    sample = plant.reset()
    started = 0.0
    for k in range(1, k_max + 1):
        refs = coordinator.step(
            np.asarray(sample.contact, dtype=bool),
            measured={"M_z": np.asarray(sample.torque_est_Nm, dtype=float)},
            t_s=float(sample.t_s),
            plant_sample=sample,
        )
        sample = plant.step(refs.phi_s, refs.M_s)
        if k == 1:
            started = time.perf_counter()
        elif time_budget_s is not None and k % _BUDGET_EVERY == 0:
            _within_budget(time.perf_counter() - started, k - 1, k_max - 1, time_budget_s)
    return coordinator.finish(final_plant=sample)


def _within_budget(elapsed: float, done: int, total: int, budget_s: float) -> None:
    """``done`` of the ``total`` samples after the first took ``elapsed``."""
    predicted = elapsed / done * total
    if elapsed > budget_s or (done >= _PREDICT_FROM and predicted > 2 * budget_s):
        raise BudgetExceeded(
            f"the run took {elapsed:.1f} s for samples 2 to {done + 1:,} of its {total + 1:,}, so about "
            f"{predicted:,.0f} s for all, more than its time budget of {budget_s:g} s",
            hint="raise --time-budget, or shorten the run (plan.duration_s)",
        )
