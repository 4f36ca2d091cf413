"""Reading a scenario file: read, merge, validate; and the tree ``sweep --vary`` changes leaf by leaf."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from petrigrasp.grasp.scenario.hand import GRIPPER_SECTIONS
from petrigrasp.grasp.scenario.includes import Origin, resolve_includes
from petrigrasp.grasp.scenario.model import (
    OBJECT_KEYS,
    OUTCOME_KEYS,
    PLAN_TIMING_KEYS,
    VALIDITY_KEYS,
    Scenario,
    ScenarioError,
)
from petrigrasp.grasp.scenario.nets import load_net_ref
from petrigrasp.grasp.scenario.tree import flatten, set_leaf
from petrigrasp.grasp.scenario.validate import parse_scenario


def load_scenario(path: str | Path) -> Scenario:
    """Read, merge (``include``) and validate a scenario file; ``ScenarioError`` names file and key path."""
    return read_scenario_file(path).scenario()


@dataclass(frozen=True, eq=False)
class ScenarioFile:
    """A scenario file read and merged with what it includes, not yet validated: the tree that
    ``sweep --vary`` changes leaf by leaf before each point is validated as a file would be."""

    tree: Mapping[str, Any]
    origins: Mapping[str, Origin]
    main: Path
    files: tuple[Path, ...]

    def scenario(self, leaves: Mapping[str, Any] | None = None) -> Scenario:
        """The validated scenario, with the dotted ``leaves`` set first (``{"object.x_cm": 0.3}``); an
        error in a set leaf names it as given on the command line (``--vary object.x_cm``)."""
        import copy

        if not leaves:
            return parse_scenario(self.tree, dict(self.origins), self.main, self.files)
        tree = copy.deepcopy(dict(self.tree))
        origins = dict(self.origins)
        for key, value in leaves.items():
            try:
                set_leaf(tree, key, value)
            except KeyError:
                raise ScenarioError(
                    f"--vary {key}: '{key.rpartition('.')[0]}' is not a mapping in {self.main}"
                ) from None
            head = key
            while head:  # a problem of the mapping holding it (an overlap of the object) is the --vary's
                origins[head] = Origin(Path("--vary"), None)
                head = head.rpartition(".")[0]
        sc = parse_scenario(tree, origins, self.main, self.files)
        from dataclasses import replace

        return replace(sc, name=f"{sc.name}[" + ", ".join(f"{k}={_show(v)}" for k, v in leaves.items()) + "]")


def _show(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def read_scenario_file(path: str | Path) -> ScenarioFile:
    """Read a scenario file and merge its includes (``ScenarioFile``); not yet validated."""
    p = Path(path)
    if not p.exists():
        raise ScenarioError(f"{p}: no such scenario file")
    if p.suffix.lower() in (".pn", ".pnml", ".net"):
        raise ScenarioError(
            f"{p}: a net file, not a scenario (a .yaml file that names the gripper, the "
            "objects and the nets)",
            hint=f"check the net with 'petrigrasp check {p}'; a "
            "scenario runs it as its coordination.net (scenarios/scenario-1.yaml)",
        )
    origins: dict[str, Origin] = {}
    files: list[Path] = []
    merged = resolve_includes(p, (), origins, files)
    return ScenarioFile(merged, origins, p.resolve(), tuple(files))


def _numeric(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def sweepable_keys(source: ScenarioFile, scenario: Scenario) -> dict[str, Any]:
    """Every numeric leaf ``--vary`` can set, with its value in this scenario (None: the default of the
    simulator or the rules applies), in the units of the scenario file: the object and the planned
    object, the plan's timing and duration, the rules' parameters, the gripper's sample time and every
    number of its parameter file's sections, K_R and the verdict's thresholds."""
    from simulator.params import read_file

    found: dict[str, Any] = {}
    tree = source.tree
    for path, value in flatten(tree, ""):
        if _numeric(value) and path != "paper_scenario":
            found[path] = value
    for obj in ("object", "plan.object"):
        for key in sorted(OBJECT_KEYS):
            found.setdefault(f"{obj}.{key}", None)
    found.setdefault("plan.duration_s", None)
    for key in sorted(PLAN_TIMING_KEYS):
        found.setdefault(f"plan.timing.{key}", None)
    for section, ref in (("coordination", scenario.coordination), ("baseline", scenario.baseline)):
        if ref is not None:
            _, rules = load_net_ref(ref)
            for param in rules.params:
                found.setdefault(f"{section}.params.{param.name}", None)
    found.setdefault("gripper.sample_time_s", None)
    for path, value in flatten(read_file(scenario.gripper), ""):
        section = path.partition(".")[0]
        if section in GRIPPER_SECTIONS and _numeric(value):
            found.setdefault(f"gripper.{path}", value)
    for key in sorted(OUTCOME_KEYS):
        if key != "lift_probe":  # a switch, not a number
            found.setdefault(f"outcome.{key}", None)
    for key in sorted(VALIDITY_KEYS):
        found.setdefault(f"validity.{key}", None)
    return found
