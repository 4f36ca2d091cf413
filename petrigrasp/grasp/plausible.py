"""Plausible values of a scenario: a number far outside what the bundled hands and their objects can be
still runs (the simulator takes it), so it is said, not refused: a warning naming the key, the value and
the range; ``--strict`` makes it an error (exit 2). The ranges are the scenario schema's
(docs/scenarios.md, "Plausible values"), wider than anything the paper's scenarios use and narrower than
the hard limits that stop a run from exhausting time or memory (``scenario.OBJECT_RANGES``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from petrigrasp.errors import InputError

# key -> (low, high, why); the object's keys hold for the planned object too
RANGES: dict[str, tuple[float, float, str]] = {
    "object.radius_cm": (0.5, 5.0, "a cylinder the 6.5 cm fingers of the bundled hands close on"),
    "object.mass_kg": (0.005, 2.0, "an object one hand lifts"),
    "object.k_F_N_per_m": (50.0, 1.0e5, "from foam to hard plastic on an elastomer pad"),
    "object.mu_static": (0.05, 2.0, "dry friction between a pad and an object"),
    "object.mu_dynamic": (0.05, 2.0, "dry friction between a pad and an object"),
    "gripper.sample_time_s": (0.001, 0.05, "a valve controller at 20 Hz to 1 kHz"),
}


class ImplausibleScenario(InputError):
    """``--strict``: a scenario value lies outside its plausible range (exit 2)."""


@dataclass(frozen=True)
class Implausible:
    """One value outside its plausible range."""

    key: str
    value: float
    low: float
    high: float
    why: str

    def __str__(self) -> str:
        return (
            f"{self.key} = {self.value:g} lies outside its plausible range {self.low:g} to {self.high:g} "
            f"({self.why})"
        )


def implausible(scenario: Any) -> list[Implausible]:
    """The values of ``scenario`` (a ``grasp.scenario.Scenario``) outside their plausible ranges: the
    object's, t_a, and every torque of the plan and the rules beyond what an actuator gives at the pump's
    stall pressure (max_pressure_Pa x actuator_displacement_m3_per_rad, eq. 16's virtual work)."""
    from petrigrasp.grasp.scenario import gripper_with, load_net_ref

    out: list[Implausible] = []

    def check(key: str, value: float | None, rng: tuple[float, float, str]) -> None:
        if value is not None and not rng[0] <= value <= rng[1]:
            out.append(Implausible(key, float(value), *rng))

    for prefix, obj in (("object", scenario.object), ("plan.object", scenario.planned_object)):
        for name in ("radius_cm", "mass_kg", "k_F_N_per_m", "mu_static", "mu_dynamic"):
            check(f"{prefix}.{name}", getattr(obj, name), RANGES[f"object.{name}"])
    check("gripper.sample_time_s", scenario.sample_time_s, RANGES["gripper.sample_time_s"])
    params = gripper_with(scenario.gripper, scenario.gripper_overrides)
    stall = float(params.pump.max_pressure_Pa * params.joint.actuator_displacement_m3_per_rad.max())
    torque = (
        -stall,
        stall,
        f"an actuator gives at most {stall:.3g} Nm at the pump's {params.pump.max_pressure_Pa / 1e5:g} bar",
    )
    for key, value in scenario.plan_timing:
        if key.endswith("_Nm"):
            check(f"plan.timing.{key}", value, torque)
    for section, ref in (("coordination", scenario.coordination), ("baseline", scenario.baseline)):
        if ref is None:
            continue
        _, rules = load_net_ref(ref)
        units = {p.name: p.unit for p in rules.params} if rules is not None else {}
        for key, value in ref.params:
            if units.get(key) == "Nm":
                check(f"{section}.params.{key}", value, torque)
    return out


def refuse_or_warn(where: str, found: list[Implausible], strict: bool) -> list[str]:
    """The warnings to print for ``found`` (one line each); with ``strict`` an ``ImplausibleScenario``."""
    if strict and found:
        more = f" (and {len(found) - 1} more)" if len(found) > 1 else ""
        raise ImplausibleScenario(f"{where}: {found[0]}{more}", hint="--strict refuses implausible values")
    return [f"petrigrasp: warning: {where}: {f}" for f in found]
