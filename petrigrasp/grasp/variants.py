"""Coordination variants: another net and its rules put in a scenario's place, with identical physics and
plan, so that ``compare`` and ``sweep`` can run every point under each of them (docs/scenarios.md,
"Variants").

A variant is ``NAME=NET.pn[:RULES]`` on the command line. It takes the scenario's joints (``over`` or
``participating``) and those of the scenario's ``coordination.params`` that its rules declare by the same
name: a hold torque chosen against the object's friction is a property of the scenario, not of the net, so
two nets compared on a scenario hold with the same ``M_hold``. Parameters its rules do not declare are not
carried; parameters it declares that the scenario does not set keep the rules' defaults. Every variant's
net is checked with its rules before the first run (``check``).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from petrigrasp.errors import InputError, PetrigraspError, did_you_mean
from petrigrasp.grasp.scenario import NetRef, Scenario, UnknownRules, load_net_ref

BASELINE = "baseline"  # the variant name of the uncoordinated run (references unmodified, eqs. 18-19)
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_.-]*\Z")


class VariantError(InputError):
    """A ``--variant`` is malformed or its net cannot run the scenario (exit code 2)."""


@dataclass(frozen=True)
class VariantSpec:
    """``NAME=NET.pn[:RULES]``: a net file and its rules (None: the file's only or first rules block)."""

    name: str
    net: Path
    rules: str | None = None
    net_name: str | None = None  # which net of a file with several (the scenario's own ``net_name``)


@dataclass(frozen=True)
class VariantCheck:
    """A variant resolved for a scenario and its net's check verdict."""

    spec: VariantSpec
    net: str  # the net's name
    rules: str
    params: tuple[tuple[str, float], ...]  # the parameters the variant runs with (SI units)
    passed: bool
    result: Any = None  # the check result (``analysis.check``), for its report


def parse_variant(text: str) -> VariantSpec:
    """``NAME=NET.pn[:RULES]`` -> a ``VariantSpec``; the file must exist."""
    name, sep, rest = text.partition("=")
    name = name.strip()
    if not sep or not name or not rest:
        raise VariantError(
            f"--variant {text!r}: expected NAME=NET.pn[:RULES], e.g. "
            "lead=nets/variants/leader_follower.pn:lead"
        )
    if not _NAME.match(name):
        raise VariantError(
            f"--variant {text!r}: the name '{name}' must start with a letter or '_' and hold "
            "letters, digits, '_', '-' or '.' only (it labels rows, columns and panels)"
        )
    if name == "baseline":
        raise VariantError(f"--variant {text!r}: 'baseline' names the uncoordinated run; choose another name")
    if rest.lower().endswith(".pn"):
        path_text, rules = rest, ""
    else:
        path_text, _, rules = rest.rpartition(":")
    path = Path(path_text)
    if path.suffix.lower() != ".pn":
        raise VariantError(f"--variant {text!r}: expected a .pn net file, got '{path_text}'")
    if not path.is_file():
        raise VariantError(f"--variant {text!r}: no such net file '{path_text}'")
    return VariantSpec(name, path.resolve(), rules.strip() or None)


def check_names(specs: Sequence[VariantSpec]) -> None:
    seen: set[str] = set()
    for s in specs:
        if s.name in seen:
            raise VariantError(f"--variant: the name '{s.name}' is given twice; every variant needs its own")
        seen.add(s.name)


def own_variant(scenario: Scenario) -> VariantSpec:
    """The scenario's own coordination as a variant, named by its net's name."""
    ref = scenario.coordination
    if ref is None:
        raise VariantError(
            f"{scenario.source or scenario.name}: coordination: 'none'; give the nets to "
            "compare with --variant NAME=NET.pn[:RULES]"
        )
    net, _ = load_net_ref(ref)
    return VariantSpec(net.name, ref.path, ref.rules, ref.net_name)


def apply_variant(
    scenario: Scenario, spec: VariantSpec, params: Mapping[str, float] | None = None
) -> Scenario:
    """``scenario`` coordinated by ``spec``'s net and rules, with the scenario's parameters its rules
    declare and then ``params`` (``--vary coordination.params.NAME``; each must be declared)."""
    base = scenario.coordination
    joints_from = base if base is not None else scenario.baseline
    ref = NetRef(spec.net, spec.net_name, spec.rules, (), joints_from.participating, joints_from.joints)
    where = f"--variant {spec.name}"
    try:
        net, rules = load_net_ref(ref)
    except UnknownRules as exc:
        raise VariantError(f"{where}: {exc.message}", hint=exc.hint) from None
    except PetrigraspError as exc:
        raise VariantError(f"{where}: the net does not load:\n{exc.format()}") from None
    if rules is None:
        raise VariantError(f"{where}: '{spec.net.name}' has no rules block for net '{net.name}'")
    declared = [p.name for p in rules.params]
    values = {k: v for k, v in (base.params if base is not None else ()) if k in declared}
    for key, value in (params or {}).items():
        if key not in declared:
            raise VariantError(
                f"{where}: --vary coordination.params.{key}: rules '{rules.name}' of "
                f"{spec.net.name} declare no parameter '{key}'",
                hint=did_you_mean(key, declared) or f"declared: {', '.join(declared) or 'none'}",
            )
        values[key] = value
    try:
        rules.param_values(values)
    except PetrigraspError as exc:
        raise VariantError(f"{where}: {exc.message}") from None
    gripper_joints = scenario_joints(scenario)
    if ref.participating is None and gripper_joints is not None:
        missing = [j for j in net.joints if j not in gripper_joints]
        if missing:
            raise VariantError(
                f"{where}: the net's joints {', '.join(missing)} are not joints of the "
                f"gripper ({', '.join(gripper_joints)})"
            )
    elif ref.participating is not None and len(ref.participating) != len(net.joints):
        raise VariantError(
            f"{where}: net '{net.name}' has {len(net.joints)} joints, the scenario's "
            f"coordination coordinates {len(ref.participating)}"
        )
    ref = replace(ref, params=tuple(sorted(values.items())))
    return replace(scenario, coordination=ref, variant=spec.name)


def scenario_joints(scenario: Scenario) -> tuple[str, ...] | None:
    """The gripper's joints (from the parameters the scenario runs with)."""
    from petrigrasp.grasp.scenario import gripper_with

    return tuple(gripper_with(scenario.gripper, scenario.gripper_overrides).joints)


def check_variant(scenario: Scenario) -> VariantCheck:
    """The check verdict of the variant ``scenario`` runs with (``apply_variant``)."""
    from petrigrasp.grasp.checks import checked

    ref = scenario.coordination
    assert ref is not None
    net, rules = load_net_ref(ref)
    result = checked(net, rules)
    passed = result.exit_code == 0
    spec = VariantSpec(scenario.variant or net.name, ref.path, ref.rules, ref.net_name)
    return VariantCheck(spec, net.name, rules.name, ref.params, passed, result)


def variant_labels(scenario: Scenario, coordination: bool) -> dict[str, Any]:
    """The labels every row of a run carries: scenario (the file's stem), variant, net, net_file, rules."""
    ref = scenario.coordination if coordination else scenario.baseline
    assert ref is not None
    net, rules = load_net_ref(ref)
    name = (scenario.variant or net.name) if coordination else BASELINE
    return {
        "scenario": scenario.stem,
        "variant": name,
        "net": net.name,
        "net_file": shown_path(ref.path),
        "rules": rules.name if rules else None,
        "coordination": coordination,
    }


def shown_path(path: Path) -> str:
    """``path`` relative to the working directory when it lies below it (rows and titles stay short)."""
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)
