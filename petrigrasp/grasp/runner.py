"""One scenario, closed loop: the plan for the planned object, the gripper with the real object, and the
coordinator (with coordination: the scenario's coordination net and Table I rules; without: the baseline
net, whose rules pass the references through unmodified, eqs. 18-19, and only observe the phases).

This module and ``scenario`` are where the simulator meets the coordination layer (tests/test_layering.py).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from petrigrasp.errors import BudgetExceeded, InputError, PetrigraspError
from petrigrasp.grasp import Coordinator, RunTrace, closed_loop
from petrigrasp.grasp.checks import checked
from petrigrasp.grasp.metrics import Lift, Metrics, evaluate, series
from petrigrasp.grasp.scenario import NetRef, ObjectCm, Scenario, load_net_ref
from petrigrasp.grasp.validity import Validity, assess
from petrigrasp.grasp.values import ArrayValue
from petrigrasp.grasp.variants import BASELINE, shown_path

DEFAULT_TIME_BUDGET_S = 120.0  # per run, as check's exploration
# Lower bounds of what an integration step (per plant kernel) and a controller sample (net, rules,
# detection) cost: about a tenth of what they cost here (docs/scenarios.md, "Budgets"), so a run refused
# before it starts would take far longer than its budget on a faster machine too; the budget during the
# run stops the rest.
MIN_STEP_COST_S = {"numpy": 20e-6, "compiled": 0.1e-6}
MIN_SAMPLE_COST_S = 100e-6
MAX_PLAN_S = 600.0  # the longest run, as plan.duration_s


class SimulationFailed(PetrigraspError):
    """The simulator refused or diverged (a non-finite state); exit code 1 is not right for it: it is an
    input the model cannot take, so it stays a bad-input error (2) and names the scenario."""


@dataclass(frozen=True, eq=False)
class RunResult(ArrayValue):
    scenario: Scenario
    coordination: bool
    net: str  # the net that coordinated or observed
    rules: str
    trace: RunTrace
    metrics: Metrics
    wall_s: float = field(compare=False)  # wall-clock time of the closed loop: not part of the value
    plan: Any  # simulator.Plan
    fingers: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # the gripper's fingers -> joints
    variant: str = ""  # the coordination variant's name ("": the net's name; "baseline" without LC)
    net_file: str = ""  # the .pn file of ``net``
    object_run: Mapping[str, float] = field(default_factory=dict)  # the object's effective parameters
    validity: Validity | None = None  # whether the run stays within what the model represents

    @property
    def variant_name(self) -> str:
        """The label of this run's coordination: the variant's name, else the net's ("baseline" for the
        uncoordinated run)."""
        if self.variant:
            return self.variant
        return self.net if self.coordination else BASELINE

    @property
    def simulated_s(self) -> float:
        return len(self.trace) * self.trace.t_a_s

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``simulate`` (keys in docs/scenarios.md)."""
        m = self.metrics
        s = self.scenario
        return {
            "scenario": s.stem,
            "coordination": self.coordination,
            "paper_scenario": s.paper_scenario,
            "variant": self.variant_name,
            "net": self.net,
            "net_file": self.net_file,
            "rules": self.rules,
            "phases": list(m.phases),
            "complete": m.complete,
            "phase3_not_reached": m.phase3_not_reached,
            "feedback": m.feedback,
            "feedback_kind": m.feedback_kind,
            "n_uP": m.n_uP,
            "n_uV": m.n_uV,
            "dx_cm": round(m.dx_cm, 6),
            "dy_cm": round(m.dy_cm, 6),
            "slip_x_cm": round(m.slip_x_cm, 6),
            "slip_y_cm": round(m.slip_y_cm, 6),
            "Q_e": round(m.Q_e, 6),
            "Q_phi": round(m.Q_phi, 6),
            "Q_M": round(m.Q_M, 6),
            "Q_e_rms": round(m.Q_e_rms, 8),
            "valve_open_s": round(m.valve_open_s, 6),
            "pump_reversals_per_s": round(m.pump_reversals_per_s, 6),
            "K_R_rad_per_Nm": m.K_R_rad_per_Nm,
            "false_alarm": m.false_alarm,
            "grasped": m.grasped,
            "held_s": round(m.held_s, 6),
            "released": m.released,
            "lift": m.lift.to_dict() if m.lift is not None else None,
            "moved_cm": round(m.moved_cm, 6),
            "outcome": asdict(s.outcome),
            "samples": m.samples,
            "t_a_s": self.trace.t_a_s,
            "simulated_s": round(self.simulated_s, 6),
            "duration_s": round(self.wall_s, 4),
            **self._validity(),
            "object": dict(self.object_run)
            or {"radius_cm": s.object.radius_cm, "x_cm": s.object.x_cm, "y_cm": s.object.y_cm},
        }

    def _validity(self) -> dict[str, Any]:
        v = self.validity
        if v is None:
            return {}
        return {
            "valid": v.valid,
            "invalid_reason": v.invalid_reason,
            "saturated": [x.to_dict() for x in v.saturated],
            "max_penetration_fraction": round(v.max_penetration_fraction, 6),
            "validity": asdict(self.scenario.validity),
        }


def _object_spec(obj: ObjectCm) -> Any:
    from simulator import ObjectSpec

    return ObjectSpec.from_cm(obj.radius_cm, obj.x_cm, obj.y_cm, **obj.overrides())


def make_plan(scenario: Scenario) -> Any:
    """The ramp-shaped references for the planned object, known in advance (paper section II)."""
    from simulator import ParameterError, plan_grasp

    try:
        return plan_grasp(
            scenario.gripper_source,
            _object_spec(scenario.planned_object),
            scenario.sample_time_s,
            scenario.duration_s,
            max_duration_s=MAX_PLAN_S,
            **dict(scenario.plan_timing),
        )
    except ParameterError as exc:
        where = "plan.timing" if "the plan lasts" in str(exc) else "plan"
        raise InputError(
            f"{scenario.source or scenario.name}: {where}: {exc}"
            + (" (plan.duration_s)" if where == "plan.timing" else "")
        ) from None


@dataclass(frozen=True)
class Cost:
    """What a run computes: controller samples and integration steps per sample (the simulator's
    stability estimate: the stiffest mode of the plant sets the step)."""

    samples: int
    steps_per_sample: int
    kernel: str  # the plant kernel the run will use ("numpy" or "compiled")

    @property
    def least_s(self) -> float:
        """A lower bound of the run's time (``MIN_SAMPLE_COST_S``, ``MIN_STEP_COST_S``)."""
        return self.samples * (MIN_SAMPLE_COST_S + self.steps_per_sample * MIN_STEP_COST_S[self.kernel])


def check_budget(scenario: Scenario, time_budget_s: float | None, plan: Any = None, runs: int = 1) -> Cost:
    """The run's cost, refused (``BudgetExceeded``, exit 3) before the run when even its lower bound
    exceeds ``time_budget_s`` (None: no budget); the message names the keys that make it so. Nothing
    is compiled for it: the kernel is the one the simulator's auto choice will take for ``runs`` runs
    (``simulator.jit``), compiled wherever that is possible, since that is the faster."""
    from simulator.jit import planned_kernel, plant_work

    plan = make_plan(scenario) if plan is None else plan
    gripper = probe_gripper(scenario)
    n_sub = int(gripper.integrator.n_sub)
    rk4 = gripper.integrator.method == "rk4"  # as the gripper weighs it: Radau runs numpy whatever the kernel
    work = plant_work(len(gripper.joints), int(plan.k_max), n_sub, runs) if rk4 else 0
    cost = Cost(int(plan.k_max), n_sub, planned_kernel("auto", work))
    if time_budget_s is None or cost.least_s <= time_budget_s:
        return cost
    where = scenario.source or scenario.name
    lasts = "plan.duration_s" if scenario.duration_s is not None else "the plan's phases, plan.timing"
    samples = (
        f"{cost.samples:,} samples ({cost.samples * plan.t_a_s:g} s of {lasts} at "
        f"gripper.sample_time_s = {plan.t_a_s:g} s)"
    )
    raise BudgetExceeded(
        f"{where}: the run needs {samples}, each of {cost.steps_per_sample:,} integration "
        f"steps ({_stiffest(scenario, cost.steps_per_sample)} sets the step): at least "
        f"{seconds(cost.least_s)}, more than the time budget of {seconds(time_budget_s)}",
        hint="raise --time-budget, or change the keys named",
    )


def seconds(x: float) -> str:
    """A duration with the digits that tell it apart: '374 s', '1,234 s', '0.0374 s', '0.001 s'."""
    return f"{x:,.0f} s" if x >= 100 else f"{x:.3g} s"


def _stiffest(scenario: Scenario, steps: int) -> str:
    """What sets the integration step, by the probes that remove one mode at a time: without the object
    the joints' own modes remain; with a far heavier object the object's own contact mode (k_F over its
    mass) is gone but the contact's stiffness at the joints (k_F over their inertia) stays."""
    without = probe_gripper(scenario, with_object=False).integrator.n_sub
    if steps <= 2 * without:
        return (
            "the gripper's joints (gripper.joint_defaults.inertia_kg_m2, damping_Nm_s_per_rad, "
            "return_stiffness_Nm_per_rad, actuator_compliance_m3_per_Pa)"
        )
    heavy = replace(scenario, object=replace(scenario.object, mass_kg=1e6))
    if steps > 2 * probe_gripper(heavy).integrator.n_sub:
        return "the object's contact (object.k_F_N_per_m over object.mass_kg)"
    return (
        "the object's contact stiffness at the joints (object.k_F_N_per_m over "
        "gripper.joint_defaults.inertia_kg_m2)"
    )


def probe_gripper(scenario: Scenario, with_object: bool = True) -> Any:
    """The scenario's gripper for its step count only: on the numpy plant, which loads nothing."""
    from simulator import ParameterError, load_gripper

    try:
        return load_gripper(
            scenario.gripper_source,
            obj=_object_spec(scenario.object) if with_object else None,
            contact_sensing=scenario.contact_sensing,
            sample_time_s=scenario.sample_time_s,
            kernel="numpy",
        )
    except ParameterError as exc:
        raise InputError(f"{scenario.source or scenario.name}: object: {exc}") from None


def make_gripper(scenario: Scenario, samples: int, runs: int = 1) -> Any:
    """The scenario's gripper with its real object; ``samples`` per run and ``runs`` (of this size in this
    process, this one included) tell the simulator the plant work that follows, from which it picks its
    kernel (simulator/README.md, "Compiled kernel")."""
    from simulator import ParameterError, load_gripper

    try:
        return load_gripper(
            scenario.gripper_source,
            obj=_object_spec(scenario.object),
            contact_sensing=scenario.contact_sensing,
            sample_time_s=scenario.sample_time_s,
            samples=samples,
            runs=runs,
        )
    except ParameterError as exc:
        raise InputError(f"{scenario.source or scenario.name}: object: {exc}") from None


def net_ref(scenario: Scenario, coordination: bool) -> NetRef:
    if coordination:
        if scenario.coordination is None:
            raise InputError(
                f"{scenario.source or scenario.name}: coordination: 'none'; this scenario runs "
                "without coordination only (--coordination off)"
            )
        return scenario.coordination
    return scenario.baseline


def run(
    scenario: Scenario,
    coordination: bool = True,
    k_max: int | None = None,
    plan: Any = None,
    force: bool = False,
    runs: int = 1,
    time_budget_s: float | None = DEFAULT_TIME_BUDGET_S,
) -> RunResult:
    """Run ``scenario`` closed loop for k_max samples (default: the whole plan), within
    ``time_budget_s`` (``check_budget`` before the run, ``closed_loop`` during it; None: none).

    A net that fails its checks is refused (``CoordinationRefused``, exit 1, with the check report)
    unless ``force``. ``runs``: how many runs like this one the process makes, this one included (the
    simulator's kernel choice, ``make_gripper``).
    """
    from simulator import SimulationError

    ref = net_ref(scenario, coordination)
    net, rules = load_net_ref(ref)
    check = checked(net, rules)
    plan = make_plan(scenario) if plan is None else plan
    if time_budget_s is not None:  # before the gripper, whose kernel may compile
        check_budget(scenario, time_budget_s, plan, runs)
    gripper = make_gripper(scenario, plan.k_max if k_max is None else max(1, k_max), runs)
    coord = Coordinator(
        net,
        rules,
        plan.phi_r_rad,
        plan.M_r_Nm,
        gripper.joints,
        gripper.sample_time_s,
        ref.params_dict,
        participating=ref.participating,
        check=check,
        force=force,
    )
    started = time.perf_counter()
    try:
        trace = closed_loop(coord, gripper, k_max, time_budget_s)
    except SimulationError as exc:
        raise SimulationFailed(
            f"{scenario.source or scenario.name} "
            f"({'with' if coordination else 'without'} coordination): {exc}"
        ) from None
    wall = time.perf_counter() - started
    obj = gripper.effective_object()
    weight = obj.mass_kg * gripper.params.world.gravity_normal_m_per_s2
    metrics = evaluate(
        trace,
        coordination,
        scenario.K_R_rad_per_Nm,
        scenario.outcome,
        gripper.fingers,
        load=(weight, obj.mu_static),
    )
    if scenario.outcome.lift_probe:
        metrics = metrics.with_lift(lift_probe(scenario, trace, metrics, gripper.kernel))
    validity = check_validity(trace, coordination, gripper, scenario)
    return RunResult(
        scenario,
        coordination,
        net.name,
        rules.name,
        trace,
        metrics,
        wall,
        plan,
        gripper.fingers,
        scenario.variant if coordination else "",
        shown_path(ref.path),
        object_parameters(gripper.effective_object()),
        validity,
    )


LIFT_DIRECTION = "+y"  # away from the palm, out through the fingertips: the palm cannot carry it
LIFT_RAMP_S = 0.1  # gravity comes in over this time, as in a lift, not as a step that rings the contacts


def lift_probe(scenario: Scenario, trace: RunTrace, metrics: Metrics, kernel: str) -> Lift:
    """The lift probe: a branch of the run from the middle of its longest hold (the main run is not
    touched). A second gripper replays the references the plant received up to that sample (the same
    kernel, so the same state), then the support is taken away and gravity, ramped in over
    ``LIFT_RAMP_S``, pulls the object along +y in the hand's plane for ``outcome.lift_s`` with the
    references held as they were at the snapshot (the controller keeps regulating). Held when the
    object's centre stays within ``outcome.lift_max_slip_mm`` of where it was."""
    from simulator import SimulationError, load_gripper

    o = scenario.outcome
    if metrics.hold_window is None:
        return Lift(False, None, LIFT_DIRECTION)
    start, length = metrics.hold_window
    snap = start + length // 2  # row of the trace: records[snap].plant is the state there
    t_a = trace.t_a_s
    probe_samples = max(1, round(o.lift_s / t_a))
    g = load_gripper(
        scenario.gripper_source,
        obj=_object_spec(scenario.object),
        contact_sensing=scenario.contact_sensing,
        sample_time_s=scenario.sample_time_s,
        kernel=kernel,
    )
    plants = [r.plant for r in trace.records]
    last = g.reset()
    for p in plants[1 : snap + 1]:  # sample i carries the references it was computed for
        last = g.step(p.phi_ref_rad, p.torque_ref_Nm)
    held_at = plants[max(snap, 1)]  # the references held at the snapshot
    g_world = g.params.world.gravity_normal_m_per_s2
    xy0 = np.asarray(last.object_xy_m)
    ramp = max(1, round(LIFT_RAMP_S / t_a))
    slip = 0.0
    try:
        for k in range(probe_samples):
            if k < ramp:
                g.change_world(False, (0.0, g_world * (k + 1) / ramp))
            s = g.step(held_at.phi_ref_rad, held_at.torque_ref_Nm)
            slip = max(slip, float(np.hypot(*(np.asarray(s.object_xy_m) - xy0))))
    except SimulationError:
        slip = math.inf
    slip_mm = slip * 1e3
    return Lift(slip_mm <= o.lift_max_slip_mm, slip_mm, LIFT_DIRECTION, round(float(last.t_s), 9))


def check_validity(trace: RunTrace, coordination: bool, gripper: Any, scenario: Scenario) -> Validity:
    """The run's validity (grasp.validity) from the plant samples it recorded."""
    s = series(trace, coordination)
    n = len(trace)
    geometry = gripper.run_geometry(s.phi, s.object_xy_m[:n])
    capacity = gripper.torque_capacity_Nm(s.phi)
    return assess(
        s, geometry, capacity, gripper.object.radius_m, trace.joints, trace.t_a_s, scenario.validity
    )


def object_parameters(obj: Any) -> dict[str, float]:
    """The JSON ``object``: every parameter of the object that ran (defaults resolved), Table II units
    for its size and place."""
    return {
        "radius_cm": round(obj.radius_m * 100.0, 9),
        "x_cm": round(obj.x_m * 100.0, 9),
        "y_cm": round(obj.y_m * 100.0, 9),
        "mass_kg": obj.mass_kg,
        "k_F_N_per_m": obj.k_F_N_per_m,
        "normal_damping_N_s_per_m": obj.normal_damping_N_s_per_m,
        "mu_static": obj.mu_static,
        "mu_dynamic": obj.mu_dynamic,
    }


def run_both(
    scenario: Scenario,
    k_max: int | None = None,
    force: bool = False,
    runs: int = 2,
    time_budget_s: float | None = DEFAULT_TIME_BUDGET_S,
) -> tuple[RunResult, RunResult]:
    """With and without coordination, on the same plan; ``runs`` as for ``run`` (these two included)."""
    plan = make_plan(scenario)
    return (
        run(scenario, True, k_max, plan, force, runs, time_budget_s),
        run(scenario, False, k_max, plan, force, runs, time_budget_s),
    )
