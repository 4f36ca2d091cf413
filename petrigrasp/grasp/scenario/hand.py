"""The gripper a scenario runs: its parameter file with the scenario's overrides of its sections, and
what an object interpenetrates of the open hand (the simulator's geometry)."""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING, Any

from petrigrasp.grasp.scenario.tree import set_leaf

if TYPE_CHECKING:  # pragma: no cover - annotations only
    from petrigrasp.grasp.scenario.model import ObjectCm


def start_overlap(gripper: str, obj: ObjectCm, overrides: tuple[tuple[str, Any], ...] = ()) -> str | None:
    """What ``obj`` interpenetrates with the hand of ``gripper`` open, as a sentence; None if it starts
    clear. An object inside a finger or the palm at the start is wedged or blasted away by the contact
    forces in the first sample, not grasped: bad input."""
    from simulator import ObjectSpec, start_overlaps

    params = gripper_with(gripper, overrides)
    found = start_overlaps(params, ObjectSpec.from_cm(obj.radius_cm, obj.x_cm, obj.y_cm))
    if not found:
        return None
    multi = {f.name for f in params.fingers if len(f.joint_indices) > 1}
    parts = [
        f"the palm by {o.depth_m * 100:.2f} cm"
        if o.part is None
        else f"the open {o.solid}"
        + (f" (link {o.part})" if o.solid in multi else "")
        + f" by {o.depth_m * 100:.2f} cm"
        for o in found
    ]
    return (
        f"the object (radius {obj.radius_cm:g} cm at ({obj.x_cm:g}, {obj.y_cm:g}) cm) overlaps "
        f"{', '.join(parts[:-1]) + ' and ' + parts[-1] if len(parts) > 1 else parts[0]} at the start; "
        "it must start clear of the open hand"
    )


# Sections of a gripper parameter file a scenario may override key by key under ``gripper:``
# (simulator/README.md lists their keys); ``plan`` is the scenario's own ``plan.timing``.
GRIPPER_SECTIONS = (
    "pump",
    "valve_block",
    "valves",
    "joint_defaults",
    "contact",
    "support",
    "palm",
    "world",
    "controller",
    "detection",
    "integration",
)


@lru_cache(maxsize=64)
def gripper_with(gripper: str, overrides: tuple[tuple[str, Any], ...]) -> Any:
    """The gripper parameters of ``gripper`` (a bundled name or a file) with ``overrides`` (dotted paths
    into the file, in the file's units) applied; a ``simulator.ParameterError`` names the key."""
    import copy

    from simulator import load_params
    from simulator.params import BUNDLED, parse_params, read_file

    if not overrides:
        return load_params(gripper)
    data = copy.deepcopy(read_file(BUNDLED.get(gripper, gripper)))
    for path, value in overrides:
        set_leaf(data, path, value)
    return parse_params(data, gripper)
