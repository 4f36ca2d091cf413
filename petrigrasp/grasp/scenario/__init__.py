"""Scenario files (YAML) -> a frozen, fully validated ``Scenario`` (docs/design.md, "Reading of the paper").

A scenario names the gripper parameter file, the planned object (the plan is computed for it), the real
object (Table II), the coordination net and rules, the baseline's observer net, t_a, the duration and the
weight K_R of eq. 19. Shared parts live in files a scenario ``include``s (paths relative to the including
file); the including file's keys override the included ones, mappings merge key by key.

Every error names the file, the key path, what was expected and what was found::

    scenarios/bad.yaml: object.radius_cm: expected a positive number, got '1.5cm'
    scenarios/bad.yaml:4: object.radus_cm: unknown key (did you mean 'radius_cm'?)

The schema, every key with its meaning and range, is in docs/scenarios.md.
"""

from __future__ import annotations

from petrigrasp.grasp.scenario.hand import GRIPPER_SECTIONS, gripper_with, start_overlap
from petrigrasp.grasp.scenario.model import (
    DURATION_RANGE_S,
    OBJECT_RANGES,
    T_A_RANGE_S,
    NetRef,
    ObjectCm,
    Scenario,
    ScenarioError,
    UnknownRules,
)
from petrigrasp.grasp.scenario.nets import load_net_ref
from petrigrasp.grasp.scenario.source import ScenarioFile, load_scenario, read_scenario_file, sweepable_keys
from petrigrasp.grasp.scenario.tree import set_leaf
from petrigrasp.grasp.scenario.validate import parse_scenario

__all__ = [
    "DURATION_RANGE_S",
    "GRIPPER_SECTIONS",
    "OBJECT_RANGES",
    "T_A_RANGE_S",
    "NetRef",
    "ObjectCm",
    "Scenario",
    "ScenarioError",
    "ScenarioFile",
    "UnknownRules",
    "gripper_with",
    "load_net_ref",
    "load_scenario",
    "parse_scenario",
    "read_scenario_file",
    "set_leaf",
    "start_overlap",
    "sweepable_keys",
]
