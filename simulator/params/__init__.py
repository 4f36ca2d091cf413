"""Gripper parameter files (YAML or JSON) -> frozen, validated parameter objects.

Units are part of every key name (``radius_m``, ``max_pressure_Pa``); angles in files are in degrees
(``*_deg``) because that is how hands are specified, and are converted to radians here. Every error
names the key path (``fingers[1].joints[0].link_length_m: expected a positive number, got '6cm'``).
Per-joint quantities are stored as read-only numpy arrays in joint order, so the model can be vectorised.
"""

from __future__ import annotations

from .parse import load_params, parse_params
from .reader import check_number, read_file
from .schema import (
    BUNDLED,
    DATA_DIR,
    ContactParams,
    ControllerParams,
    DetectionParams,
    FingerParams,
    GripperParams,
    IntegrationParams,
    JointArrays,
    PalmParams,
    PlanParams,
    PumpParams,
    SupportParams,
    ValveBlockParams,
    ValveParams,
    WorldParams,
)

__all__ = [
    "BUNDLED",
    "DATA_DIR",
    "ContactParams",
    "ControllerParams",
    "DetectionParams",
    "FingerParams",
    "GripperParams",
    "IntegrationParams",
    "JointArrays",
    "PalmParams",
    "PlanParams",
    "PumpParams",
    "SupportParams",
    "ValveBlockParams",
    "ValveParams",
    "WorldParams",
    "check_number",
    "load_params",
    "parse_params",
    "read_file",
]
