"""The plant as the coordinator sees it (paper Fig. 1: robot gripper + object, with controller and
contact detection inside). The bundled simulator satisfies these protocols structurally; nothing here
imports it (tests/test_layering.py).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class PlantSample(Protocol):
    """One sample of the plant at t = k * t_a; arrays are per joint in ``SampledPlant.joints`` order."""

    @property
    def t_s(self) -> float: ...
    @property
    def phi_rad(self) -> np.ndarray: ...  # joint angles phi
    @property
    def torque_Nm(self) -> np.ndarray: ...  # joint torques M (true)
    @property
    def torque_est_Nm(self) -> np.ndarray: ...  # estimated contact torques M_z (model-based, [23])
    @property
    def contact(self) -> np.ndarray: ...  # detected contact C, bool
    @property
    def contact_true(self) -> np.ndarray: ...  # contact in the simulation, bool
    @property
    def contact_force_N(self) -> np.ndarray: ...  # normal force of each joint's link on the object (true)
    @property
    def valve(self) -> np.ndarray: ...  # valve positions u_V
    @property
    def pump(self) -> float: ...  # pump pulse width and direction u_P
    @property
    def pressure_Pa(self) -> np.ndarray: ...  # actuator pressures p_A
    @property
    def object_xy_m(self) -> np.ndarray: ...  # object position in the world frame (WKS)
    @property
    def mode(self) -> np.ndarray: ...  # per joint: position or torque control


@runtime_checkable
class SampledPlant(Protocol):
    """A sampled plant: ``reset`` gives the sample at k = 0; ``step`` holds the references for one t_a
    (zero-order hold, eq. 17) and returns the next sample."""

    @property
    def joints(self) -> tuple[str, ...]: ...
    @property
    def sample_time_s(self) -> float: ...
    def reset(self) -> PlantSample: ...
    def step(self, phi_ref_rad: np.ndarray, torque_ref_Nm: np.ndarray) -> PlantSample: ...
