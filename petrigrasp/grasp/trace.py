"""What a coordinated run did, sample by sample: frozen records plus array views for metrics and plots."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from petrigrasp.grasp.values import ArrayValue
from petrigrasp.model.expr import Value

PHASE3_NOT_REACHED = "phase3_not_reached"  # the paper's feedback to the superior level


@dataclass(frozen=True)
class Event:
    """Something the superior level is told: ``kind`` is ``PHASE3_NOT_REACHED`` (the net marked its
    failure place, or the run ended without all joints in phase 3)."""

    k: int
    kind: str
    message: str


@dataclass(frozen=True)
class SampleRecord:
    """Sample k (counted from 1, as the paper): inputs, the net's step, and the modified references."""

    k: int
    t_s: float
    contact: tuple[bool, ...]  # C[k], participating joints
    signals: tuple[Value, ...]  # every net signal, in the net's order (contact and computed)
    phases: tuple[int, ...]  # phase number per participating joint after the step (1-5 in Fig. 2)
    phase_places: tuple[str, ...]  # the phase place family of each participating joint
    fired: tuple[str, ...]  # transitions fired in this sample, in order
    marking: tuple[int, ...]
    phi_s: tuple[float, ...]  # all joints; non-participating ones keep phi_r
    M_s: tuple[float, ...]
    defined: tuple[tuple[str, str | None, int], ...] = ()  # markers defined at this sample: (name, joint, k)
    plant: Any = field(default=None, compare=False, repr=False)  # the plant sample C[k] was read from


@dataclass(frozen=True, eq=False)
class RunTrace(ArrayValue):
    joints: tuple[str, ...]  # every joint of the plan, column order of phi_s / M_s
    participating: tuple[str, ...]  # the plan joints the net coordinates
    net_joints: tuple[str, ...]  # their names in the net (same order)
    signal_names: tuple[str, ...]
    place_names: tuple[str, ...]
    records: tuple[SampleRecord, ...]
    events: tuple[Event, ...]
    markers: Mapping[str, int | tuple[int | None, ...] | None]  # global: int/None; per joint: a tuple
    phi_r: np.ndarray = field(repr=False)  # the plan (k_max, joints)
    M_r: np.ndarray = field(repr=False)
    t_a_s: float = 0.0
    final_plant: Any = field(default=None, compare=False, repr=False)

    def __len__(self) -> int:
        return len(self.records)

    # -- array views (samples x joints) -----------------------------------------------------------
    @cached_property
    def k(self) -> np.ndarray:
        return _ro(np.array([r.k for r in self.records], dtype=np.int64))

    @cached_property
    def t_s(self) -> np.ndarray:
        return _ro(np.array([r.t_s for r in self.records], dtype=float))

    @cached_property
    def phases(self) -> np.ndarray:
        return _ro(np.array([r.phases for r in self.records], dtype=np.int64).reshape(len(self), -1))

    @cached_property
    def contact(self) -> np.ndarray:
        return _ro(np.array([r.contact for r in self.records], dtype=bool).reshape(len(self), -1))

    @cached_property
    def phi_s(self) -> np.ndarray:
        return _ro(np.array([r.phi_s for r in self.records], dtype=float).reshape(len(self), -1))

    @cached_property
    def M_s(self) -> np.ndarray:
        return _ro(np.array([r.M_s for r in self.records], dtype=float).reshape(len(self), -1))

    def signal(self, name: str) -> np.ndarray:
        i = self.signal_names.index(name)
        return _ro(np.array([r.signals[i] for r in self.records]))

    def plant_series(self, attribute: str) -> np.ndarray:
        """``attribute`` of the plant sample each record read (``phi_rad``, ``pump``, ...), stacked."""
        return _ro(np.array([np.asarray(getattr(r.plant, attribute)) for r in self.records]))

    # -- answers --------------------------------------------------------------------------------------
    def phases_reached(self) -> tuple[int, ...]:
        """The phases any participating joint was in, sorted (Tables III/IV, column 'Phases')."""
        return tuple(sorted({int(p) for r in self.records for p in r.phases}))

    def marker(self, name: str, joint: str | None = None) -> int | None:
        v = self.markers[name]
        if isinstance(v, tuple):
            if joint is None:
                raise KeyError(f"marker '{name}' is per joint; name the joint")
            names = self.net_joints if joint in self.net_joints else self.participating
            return v[names.index(joint)]
        return v

    @property
    def failed(self) -> bool:
        return any(e.kind == PHASE3_NOT_REACHED for e in self.events)

    def firings(self) -> list[tuple[int, str]]:
        return [(r.k, t) for r in self.records for t in r.fired]


def _ro(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a
