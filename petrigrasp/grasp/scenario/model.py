"""The frozen result of a scenario file: the objects in Table II units, the nets with their parameters,
the scenario, and the ranges every value is held to."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from petrigrasp.errors import InputError, did_you_mean
from petrigrasp.grasp.metrics import Outcome
from petrigrasp.grasp.scenario.hand import gripper_with, start_overlap
from petrigrasp.grasp.validity import ValidityLimits


class ScenarioError(InputError):
    """A scenario file is missing, unreadable or invalid (exit code 2)."""


class UnknownRules(InputError):
    """A rules block asked for by name that the net's file does not hold."""


# -- the schema (docs/scenarios.md) -------------------------------------------------------------------
OBJECT_KEYS = {"radius_cm", "x_cm", "y_cm", "mass_kg", "k_F_N_per_m", "mu_static", "mu_dynamic"}
# A run is a simulation of seconds at a controller rate of Hz to kHz; outside these a typo is likelier
# than an intent, and the run would exhaust memory or time.
T_A_RANGE_S = (1e-4, 1.0)
DURATION_RANGE_S = (0.0, 600.0)
PLAN_TIMING_KEYS = {
    "start_s",
    "close_speed_deg_per_s",
    "over_close_deg",
    "torque_ramp_s",
    "grasp_torque_Nm",
    "hold_s",
    "release_torque_Nm",
    "release_ramp_s",
    "open_speed_deg_per_s",
    "contact_preload_Nm",
}
OUTCOME_KEYS = {f.name for f in fields(Outcome)}  # the thresholds of the physical verdict
VALIDITY_KEYS = {f.name for f in fields(ValidityLimits)}  # the limits of a valid run


# -- the frozen result -------------------------------------------------------------------------------
@dataclass(frozen=True)
class ObjectCm:
    """A cylinder in Table II units (cm); mass, stiffness and friction default to the simulator's."""

    radius_cm: float
    x_cm: float
    y_cm: float
    mass_kg: float | None = None
    k_F_N_per_m: float | None = None
    mu_static: float | None = None
    mu_dynamic: float | None = None

    def overrides(self) -> dict[str, float]:
        return {
            k: v
            for k, v in (
                ("mass_kg", self.mass_kg),
                ("k_F_N_per_m", self.k_F_N_per_m),
                ("mu_static", self.mu_static),
                ("mu_dynamic", self.mu_dynamic),
            )
            if v is not None
        }


@dataclass(frozen=True)
class NetRef:
    """A coordination (or observer) net and its rules, with parameter overrides in SI units."""

    path: Path
    net_name: str | None = None
    rules: str | None = None
    params: tuple[tuple[str, float], ...] = ()
    participating: tuple[str, ...] | None = None
    joints: tuple[str, ...] | None = None  # ``over``: the template instantiated over these (None: as written)

    @property
    def params_dict(self) -> dict[str, float]:
        return dict(self.params)


@dataclass(frozen=True)
class Scenario:
    name: str
    source: Path | None
    description: str
    paper_scenario: int | None
    gripper: str  # a bundled name or an absolute path
    contact_sensing: str
    sample_time_s: float | None
    planned_object: ObjectCm
    object: ObjectCm
    duration_s: float | None
    plan_timing: tuple[tuple[str, float], ...]  # SI names of simulator.params.PlanParams
    coordination: NetRef | None  # None: 'none', only the baseline runs
    baseline: NetRef
    K_R_rad_per_Nm: float
    files: tuple[Path, ...] = field(default=(), compare=False)  # this file and every file it includes
    outcome: Outcome = field(default_factory=Outcome)
    variant: str = ""  # the name ``--variant`` gave ``coordination`` ("": the scenario's own net)
    gripper_overrides: tuple[tuple[str, Any], ...] = ()  # gripper-file keys the scenario sets (dotted)

    @property
    def gripper_source(self) -> Any:
        """What the simulator loads: the gripper's name or file, or its parameters with the scenario's
        overrides applied."""
        return gripper_with(self.gripper, self.gripper_overrides) if self.gripper_overrides else self.gripper

    validity: ValidityLimits = field(default_factory=ValidityLimits)

    @property
    def stem(self) -> str:
        """The scenario file's stem (rows are labelled by it), else its name."""
        return self.source.stem if self.source is not None else self.name

    def input_files(self) -> tuple[Path, ...]:
        """Every file the scenario reads: itself, what it includes, its nets and the gripper file; an
        output must be none of them."""
        nets = [ref.path for ref in (self.coordination, self.baseline) if ref is not None]
        gripper = [Path(self.gripper)] if Path(self.gripper).is_absolute() else []
        return (*self.files, *nets, *gripper)

    def with_object(self, **changes: float) -> Scenario:
        """A copy with fields of the real object replaced (``x_cm=0.3``), as ``sweep --vary`` does."""
        from dataclasses import replace

        unknown = sorted(set(changes) - OBJECT_KEYS)
        if unknown:
            raise ScenarioError(
                f"object.{unknown[0]}: unknown key", hint=did_you_mean(unknown[0], sorted(OBJECT_KEYS))
            )
        obj = replace(self.object, **changes)
        for key in sorted(changes):
            value = changes[key]
            # positions may be negative, friction coefficients zero, sizes and stiffness neither
            kind = (
                "finite"
                if key in ("x_cm", "y_cm")
                else "non-negative"
                if key.startswith("mu_")
                else "positive"
            )
            if (
                not math.isfinite(value)
                or (kind == "positive" and value <= 0)
                or (kind == "non-negative" and value < 0)
            ):
                raise ScenarioError(f"object.{key}: expected a {kind} number, got {value:g}")
            lo, hi = OBJECT_RANGES[key]
            if not lo <= value <= hi:
                raise ScenarioError(f"object.{key}: expected a number from {lo:g} to {hi:g}, got {value:g}")
        problem = start_overlap(self.gripper, obj, self.gripper_overrides)
        if problem:
            raise ScenarioError(f"object: {problem}")
        return replace(
            self,
            object=obj,
            name=f"{self.name}[" + ", ".join(f"{k}={v:g}" for k, v in sorted(changes.items())) + "]",
        )


# What a hand-sized object can be: beyond these a value is a typo, and the simulation would run away.
OBJECT_RANGES: dict[str, tuple[float, float]] = {
    "radius_cm": (0.0, 50.0),
    "x_cm": (-100.0, 100.0),
    "y_cm": (-100.0, 100.0),
    "mass_kg": (0.0, 100.0),
    "k_F_N_per_m": (0.0, 1e7),
    "mu_static": (0.0, 10.0),
    "mu_dynamic": (0.0, 10.0),
}
