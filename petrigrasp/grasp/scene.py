"""The hand's geometry for drawings of a run: its fingers as polylines at given joint angles, from the
scenario's gripper (the report layer draws them; only this layer meets the simulator)."""

from __future__ import annotations

from typing import Any

import numpy as np

from petrigrasp.grasp.scenario import Scenario


def finger_polylines(scenario: Scenario, phi_rad: Any) -> list[np.ndarray]:
    """Each finger of ``scenario``'s hand as an (n, 2) array of points in metres (palm at y = 0), base
    to tip, at the joint angles ``phi_rad`` (one per joint, the trace's column order)."""
    from petrigrasp.grasp.runner import probe_gripper

    gripper = probe_gripper(scenario)  # the numpy plant: its kinematics without compiling anything
    return [np.asarray(p, dtype=float) for p in gripper.finger_polylines(np.asarray(phi_rad, dtype=float))]
