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

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from functools import lru_cache
from pathlib import Path
from typing import Any

from petrigrasp.errors import InputError, PetrigraspError, did_you_mean
from petrigrasp.grasp.metrics import Outcome
from petrigrasp.grasp.validity import ValidityLimits
from petrigrasp.grasp.yamlfile import LineDict, check_file, read_yaml


class ScenarioError(InputError):
    """A scenario file is missing, unreadable or invalid (exit code 2)."""


class UnknownRules(InputError):
    """A rules block asked for by name that the net's file does not hold."""


# -- the schema (docs/scenarios.md) -------------------------------------------------------------------
_OBJECT_KEYS = {"radius_cm", "x_cm", "y_cm", "mass_kg", "k_F_N_per_m", "mu_static", "mu_dynamic"}
# A run is a simulation of seconds at a controller rate of Hz to kHz; outside these a typo is likelier
# than an intent, and the run would exhaust memory or time.
T_A_RANGE_S = (1e-4, 1.0)
DURATION_RANGE_S = (0.0, 600.0)
_PLAN_TIMING_KEYS = {"start_s", "close_speed_deg_per_s", "over_close_deg", "torque_ramp_s", "grasp_torque_Nm",
                     "hold_s", "release_torque_Nm", "release_ramp_s", "open_speed_deg_per_s",
                     "contact_preload_Nm"}
_OUTCOME_KEYS = {f.name for f in fields(Outcome)}  # the thresholds of the physical verdict
_VALIDITY_KEYS = {f.name for f in fields(ValidityLimits)}  # the limits of a valid run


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
        return {k: v for k, v in (("mass_kg", self.mass_kg), ("k_F_N_per_m", self.k_F_N_per_m),
                                  ("mu_static", self.mu_static), ("mu_dynamic", self.mu_dynamic))
                if v is not None}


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

        unknown = sorted(set(changes) - _OBJECT_KEYS)
        if unknown:
            raise ScenarioError(f"object.{unknown[0]}: unknown key",
                                hint=did_you_mean(unknown[0], sorted(_OBJECT_KEYS)))
        obj = replace(self.object, **changes)
        for key in sorted(changes):
            value = changes[key]
            # positions may be negative, friction coefficients zero, sizes and stiffness neither
            kind = "finite" if key in ("x_cm", "y_cm") else "non-negative" if key.startswith("mu_") \
                else "positive"
            if not math.isfinite(value) or (kind == "positive" and value <= 0) or (
                    kind == "non-negative" and value < 0):
                raise ScenarioError(f"object.{key}: expected a {kind} number, got {value:g}")
            lo, hi = OBJECT_RANGES[key]
            if not lo <= value <= hi:
                raise ScenarioError(f"object.{key}: expected a number from {lo:g} to {hi:g}, got {value:g}")
        problem = start_overlap(self.gripper, obj, self.gripper_overrides)
        if problem:
            raise ScenarioError(f"object: {problem}")
        return replace(self, object=obj, name=f"{self.name}[" + ", ".join(
            f"{k}={v:g}" for k, v in sorted(changes.items())) + "]")


def _read_yaml(path: Path) -> Any:
    return read_yaml(path, "scenario file", ScenarioError)


# -- merging includes, remembering where each key came from -----------------------------------------
@dataclass
class _Origin:
    file: Path
    line: int | None


NET_SECTIONS = ("coordination", "baseline")  # the keys that name a net, its rules and their params


def _net_file(section: Mapping[str, Any], origin: _Origin | None, fallback: Path) -> Path | None:
    net = section.get("net")
    if not isinstance(net, str):
        return None
    return ((origin.file if origin else fallback).parent / net).resolve()


def _inherit_net_section(base: dict[str, Any], over: Mapping[str, Any], origins: dict[str, _Origin],
                         file: Path, path: str) -> None:
    """How an including file's net section combines with the included one's (docs/scenarios.md,
    "Includes"): another ``net`` file starts from that file's own rules and their defaults (the included
    ``rules``, ``net_name`` and ``params`` are dropped); other ``rules`` start from their own defaults
    (the included ``params`` are dropped); ``params: {}`` or ``params: null`` means none inherited.
    Parameters belong to the rules that declare them: carried into other rules they would be refused or,
    worse, mean something else."""
    if "net" in over and _net_file(over, _Origin(file, None), file) != _net_file(
            base, origins.get(f"{path}.net"), file):
        for key in ("rules", "net_name", "params"):
            base.pop(key, None)
    elif "rules" in over and over["rules"] != base.get("rules"):
        base.pop("params", None)
    if "params" in over and not over["params"]:
        base.pop("params", None)


def _merge(base: dict[str, Any], over: Mapping[str, Any], origins: dict[str, _Origin], file: Path,
           prefix: str = "", known: dict[str, _Origin] | None = None) -> None:
    """Merge ``over`` (read from ``file``) into ``base`` key by key, recording origins; ``known``: where
    the keys of ``base`` came from (default ``origins``)."""
    lines = getattr(over, "lines", {})
    for key, value in over.items():
        path = f"{prefix}{key}"
        if (not prefix and key in NET_SECTIONS and isinstance(value, Mapping)
                and isinstance(base.get(key), dict)):
            _inherit_net_section(base[key], value, origins if known is None else known, file, path)
        origins[path] = _Origin(file, lines.get(key))
        if isinstance(value, Mapping) and isinstance(base.get(key), dict):
            _merge(base[key], value, origins, file, path + ".")
        else:
            base[key] = _plain(value)
            if isinstance(value, Mapping):
                _record(value, origins, file, path + ".")


def _record(value: Mapping[str, Any], origins: dict[str, _Origin], file: Path, prefix: str) -> None:
    lines = getattr(value, "lines", {})
    for key, v in value.items():
        origins[f"{prefix}{key}"] = _Origin(file, lines.get(key))
        if isinstance(v, Mapping):
            _record(v, origins, file, f"{prefix}{key}.")


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value


def _resolve_includes(path: Path, stack: tuple[Path, ...], origins: dict[str, _Origin],
                      files: list[Path]) -> dict[str, Any]:
    path = path.resolve() if path.exists() else path
    if path in stack:
        chain = " -> ".join(str(p) for p in (*stack, path))
        raise ScenarioError(f"{path}: include: the files include each other ({chain})")
    data = _read_yaml(path)
    files.append(path)
    if data is None:
        data = LineDict()
        data.lines = {}
    if not isinstance(data, Mapping):
        raise ScenarioError(f"{path}: expected a mapping of keys at the top level, got "
                            f"{_describe(data)}")
    merged: dict[str, Any] = {}
    inc = data.get("include")
    if inc is not None:
        line = getattr(data, "lines", {}).get("include")
        where = f"{path}:{line}" if line else str(path)
        items = inc if isinstance(inc, list) else [inc]
        for item in items:
            if not isinstance(item, str) or not item:
                raise ScenarioError(f"{where}: include: expected a file name or a list of file names, got "
                                    f"{_describe(item)}")
            target = (path.parent / item)
            if not target.exists():
                raise ScenarioError(f"{where}: include: no such file '{item}' (looked for {target})")
            try:
                sub = _resolve_includes(target, (*stack, path), origins, files)
            except ScenarioError as exc:
                if target.is_file():  # a problem inside it: the message names it
                    raise
                raise ScenarioError(f"{where}: include '{item}': {exc.message}") from None
            _merge(merged, sub, {}, target, known=origins)  # the recursion recorded their origins
    own = LineDict({k: v for k, v in data.items() if k != "include"})
    own.lines = getattr(data, "lines", {})
    _merge(merged, own, origins, path)
    return merged


# -- validation --------------------------------------------------------------------------------------
def _describe(value: Any) -> str:
    if isinstance(value, str):
        return repr(value)
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"{str(value).lower()} (a boolean)"
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return repr(value)


class _Validator:
    """Validator over the merged tree; errors name the file the key came from and its line."""

    def __init__(self, origins: dict[str, _Origin], main: Path) -> None:
        self.origins = origins
        self.main = main

    def fail(self, path: str, message: str, hint: str | None = None) -> ScenarioError:
        probe = path
        origin = None
        while probe:
            origin = self.origins.get(probe)
            if origin is not None:
                break
            probe = probe.rpartition(".")[0]
        if origin is None:
            where = str(self.main)
        else:
            where = f"{origin.file}:{origin.line}" if origin.line else str(origin.file)
        text = f"{where}: {path}: {message}" if path else f"{where}: {message}"
        if hint:
            text += f" ({hint})"
        return ScenarioError(text)

    def keys(self, data: Any, path: str, allowed: set[str], required: frozenset[str] | set[str] = frozenset()
             ) -> dict:
        if not isinstance(data, Mapping):
            raise self.fail(path, f"expected a mapping, got {_describe(data)}")
        for key in data:
            if key not in allowed:
                full = f"{path}.{key}" if path else key
                raise self.fail(full, "unknown key", did_you_mean(key, sorted(allowed))
                                or f"known keys: {', '.join(sorted(allowed))}")
        for key in sorted(required):
            if key not in data:
                raise self.fail(path, f"missing key '{key}'")
        return dict(data)

    def number(self, value: Any, path: str, *, positive: bool = False, nonneg: bool = False,
               within: tuple[float, float] | None = None) -> float:
        kind = "a positive number" if positive else "a non-negative number" if nonneg else "a number"
        if isinstance(value, bool) or not isinstance(value, int | float):
            hint = ""
            if isinstance(value, str):
                try:
                    float(value)
                    hint = " (YAML 1.1 reads an exponent without a sign as text: write 1.0e+9, not 1.0e9)"
                except ValueError:
                    pass
            raise self.fail(path, f"expected {kind}, got {_describe(value)}{hint}")
        v = float(value)
        if not math.isfinite(v):
            raise self.fail(path, f"expected a finite number, got {value!r}")
        if (positive and v <= 0) or (nonneg and v < 0):
            raise self.fail(path, f"expected {kind}, got {value!r}")
        if within is not None and not within[0] <= v <= within[1]:
            raise self.fail(path, f"expected a number from {within[0]:g} to {within[1]:g}, got {value!r}")
        return v

    def text(self, value: Any, path: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(path, f"expected text, got {_describe(value)}")
        return value

    def file(self, value: Any, path: str, suffixes: tuple[str, ...] = ()) -> Path:
        name = self.text(value, path)
        origin = self.origins.get(path)
        base = origin.file.parent if origin is not None else self.main.parent
        target = (base / name).resolve()
        if not target.exists():
            raise self.fail(path, f"no such file '{name}' (looked for {target})")
        if target.is_dir():
            raise self.fail(path, f"'{name}' is a directory, not a file (looked for {target})")
        if not target.is_file():
            raise self.fail(path, f"'{name}' is not a regular file (a device, FIFO or socket); refused")
        if suffixes and target.suffix.lower() not in suffixes:
            raise self.fail(path, f"expected a {' or '.join(suffixes)} file, got '{name}'")
        return target


# What a hand-sized object can be: beyond these a value is a typo, and the simulation would run away.
OBJECT_RANGES: dict[str, tuple[float, float]] = {
    "radius_cm": (0.0, 50.0), "x_cm": (-100.0, 100.0), "y_cm": (-100.0, 100.0), "mass_kg": (0.0, 100.0),
    "k_F_N_per_m": (0.0, 1e7), "mu_static": (0.0, 10.0), "mu_dynamic": (0.0, 10.0)}


def _object(v: _Validator, data: Any, path: str) -> ObjectCm:
    d = v.keys(data, path, _OBJECT_KEYS, {"radius_cm", "x_cm", "y_cm"})
    opt = {}
    for key, kw in (("mass_kg", {"positive": True}), ("k_F_N_per_m", {"positive": True}),
                    ("mu_static", {"nonneg": True}), ("mu_dynamic", {"nonneg": True})):
        if key in d:
            opt[key] = v.number(d[key], f"{path}.{key}", within=OBJECT_RANGES[key], **kw)
    if "mu_static" in opt and "mu_dynamic" in opt and opt["mu_dynamic"] > opt["mu_static"]:
        raise v.fail(f"{path}.mu_dynamic", f"expected at most mu_static ({opt['mu_static']}), got "
                     f"{opt['mu_dynamic']}")
    return ObjectCm(v.number(d["radius_cm"], f"{path}.radius_cm", positive=True,
                             within=OBJECT_RANGES["radius_cm"]),
                    v.number(d["x_cm"], f"{path}.x_cm", within=OBJECT_RANGES["x_cm"]),
                    v.number(d["y_cm"], f"{path}.y_cm", within=OBJECT_RANGES["y_cm"]), **opt)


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
    parts = [f"the palm by {o.depth_m * 100:.2f} cm" if o.part is None else
             f"the open {o.solid}" + (f" (link {o.part})" if o.solid in multi else "") +
             f" by {o.depth_m * 100:.2f} cm" for o in found]
    return (f"the object (radius {obj.radius_cm:g} cm at ({obj.x_cm:g}, {obj.y_cm:g}) cm) overlaps "
            f"{', '.join(parts[:-1]) + ' and ' + parts[-1] if len(parts) > 1 else parts[0]} at the start; "
            "it must start clear of the open hand")


@lru_cache(maxsize=32)
def _load_net(path: Path, mtime: float, net_name: str | None, joints: tuple[str, ...] | None
              ) -> tuple[Any, Any]:
    from petrigrasp.dsl import load_grasp

    return load_grasp(path, joints=joints, net=net_name)


def load_net_ref(ref: NetRef) -> tuple[Any, Any]:
    """The (net, rules) a ``NetRef`` names; parsed once per file version."""
    from petrigrasp.dsl import load_document

    net, rules = _load_net(ref.path, ref.path.stat().st_mtime, ref.net_name, ref.joints)
    if ref.rules is not None and (rules is None or rules.name != ref.rules):
        doc = load_document(ref.path, ref.joints)
        match = [r for r in doc.rules if r.name == ref.rules]
        if not match:
            declared = [r.name for r in doc.rules]
            raise UnknownRules(f"{ref.path}: no rules '{ref.rules}' (it declares: "
                               f"{', '.join(declared) or 'none'})",
                               hint=did_you_mean(ref.rules, declared))
        rules = match[0]
    return net, rules


def _over(v: _Validator, raw: Any, path: str, fingers: Mapping[str, tuple[str, ...]]) -> tuple[str, ...]:
    """``over``: 'gripper' (every joint) or finger / joint names -> the joints, in gripper order."""
    joints = tuple(j for js in fingers.values() for j in js)
    if raw == "gripper":
        return joints
    if not isinstance(raw, list) or not raw or not all(isinstance(x, str) for x in raw):
        raise v.fail(path, f"expected 'gripper' or a list of finger or joint names, got {_describe(raw)}")
    chosen: set[str] = set()
    for name in raw:
        if name in fingers:
            chosen.update(fingers[name])
        elif name in joints:
            chosen.add(name)
        else:
            raise v.fail(path, f"'{name}' is neither a finger nor a joint of the gripper",
                         did_you_mean(name, [*fingers, *joints])
                         or f"fingers: {', '.join(fingers)}")
    if len(raw) != len(set(raw)):
        raise v.fail(path, "a name is given twice")
    return tuple(j for j in joints if j in chosen)


def _net_ref(v: _Validator, data: Any, path: str, fingers: Mapping[str, tuple[str, ...]] | None) -> NetRef:
    from petrigrasp.dsl import UnknownNet

    d = v.keys(data, path, {"net", "net_name", "rules", "params", "over", "participating"}, {"net"})
    joints = None if fingers is None else tuple(j for js in fingers.values() for j in js)
    file = v.file(d["net"], f"{path}.net", (".pn",))
    net_name = v.text(d["net_name"], f"{path}.net_name") if "net_name" in d else None
    rules_name = v.text(d["rules"], f"{path}.rules") if "rules" in d else None
    params: dict[str, float] = {}
    if "params" in d and d["params"] is not None:
        if not isinstance(d["params"], Mapping):
            raise v.fail(f"{path}.params", f"expected a mapping of parameter names to numbers, got "
                         f"{_describe(d['params'])}")
        for k, val in d["params"].items():
            params[k] = v.number(val, f"{path}.params.{k}")
    over = None
    if "over" in d:
        if "participating" in d:
            raise v.fail(f"{path}.over", "give either 'over' (the net's joints are the gripper's) or "
                         "'participating' (plan joints for the net's own joints), not both")
        if fingers is None:
            raise v.fail(f"{path}.over", "needs the gripper's joints")
        over = _over(v, d["over"], f"{path}.over", fingers)
    part = None
    if "participating" in d:
        raw = d["participating"]
        if not isinstance(raw, list) or not raw or not all(isinstance(x, str) for x in raw):
            raise v.fail(f"{path}.participating", f"expected a list of joint names, got {_describe(raw)}")
        if joints is not None:
            for x in raw:
                if x not in joints:
                    raise v.fail(f"{path}.participating", f"unknown joint '{x}'",
                                 did_you_mean(x, joints) or f"the gripper's joints: {', '.join(joints)}")
        if len(set(raw)) != len(raw):
            twice = next(x for x in raw if raw.count(x) > 1)
            raise v.fail(f"{path}.participating", f"joint '{twice}' is listed twice")
        part = tuple(raw)
    ref = NetRef(file, net_name, rules_name, tuple(sorted(params.items())), part, over)
    # the net and its rules must load, and the parameters must be theirs
    try:
        net, rules = load_net_ref(ref)
    except UnknownNet as exc:  # blamed on the key that names it, not on the file of the net
        raise v.fail(f"{path}.net_name", f"{file.name}: {exc.message}", exc.hint) from None
    except UnknownRules as exc:
        raise v.fail(f"{path}.rules", exc.message, exc.hint) from None
    except PetrigraspError as exc:
        raise v.fail(f"{path}.net", f"the net does not load:\n{exc.format()}") from None
    if over is not None and tuple(net.joints) != over:
        raise v.fail(f"{path}.over", f"net '{net.name}' is not a template over joints J, so 'over' cannot "
                     "instantiate it")
    if rules is None:
        raise v.fail(f"{path}.net", f"'{file.name}' has no rules block for net '{net.name}'")
    known = [p.name for p in rules.params]
    for k in params:
        if k not in known:
            raise v.fail(f"{path}.params.{k}", f"unknown parameter of rules '{rules.name}'",
                         did_you_mean(k, known) or f"declared: {', '.join(known) or 'none'}")
    try:
        rules.param_values(params)
    except PetrigraspError as exc:
        raise v.fail(f"{path}.params", exc.message) from None
    if part is not None and len(part) != len(net.joints):
        raise v.fail(f"{path}.participating", f"expected {len(net.joints)} joints (the net's "
                     f"{', '.join(net.joints)}), got {len(part)}")
    if part is None and joints is not None:
        missing = [j for j in net.joints if j not in joints]
        if missing:
            raise v.fail(path, f"the net's joints {', '.join(missing)} are not joints of the gripper "
                         f"({', '.join(joints)}); instantiate the net over the gripper's with 'over: "
                         "gripper' (or name fingers), or map them with 'participating'")
    return ref


# Sections of a gripper parameter file a scenario may override key by key under ``gripper:``
# (simulator/README.md lists their keys); ``plan`` is the scenario's own ``plan.timing``.
GRIPPER_SECTIONS = ("pump", "valve_block", "valves", "joint_defaults", "contact", "support", "palm", "world",
                    "controller", "detection", "integration")


def _flatten(data: Mapping[str, Any], prefix: str) -> list[tuple[str, Any]]:
    out: list[tuple[str, Any]] = []
    for key, value in data.items():
        if isinstance(value, Mapping):
            out += _flatten(value, f"{prefix}{key}.")
        else:
            out.append((f"{prefix}{key}", _plain(value)))
    return out


def set_leaf(tree: dict[str, Any], path: str, value: Any) -> None:
    """Set the dotted ``path`` of a nested mapping, creating the mappings on the way."""
    *heads, last = path.split(".")
    node = tree
    for h in heads:
        node = node.setdefault(h, {})
        if not isinstance(node, dict):
            raise KeyError(path)
    node[last] = value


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


def _gripper(v: _Validator, data: Any) -> tuple[str, str, float | None, dict[str, tuple[str, ...]],
                                        tuple[tuple[str, Any], ...]]:
    d = v.keys(data, "gripper", {"parameters", "contact_sensing", "sample_time_s", *GRIPPER_SECTIONS},
               {"parameters"})
    from simulator import BUNDLED, ParameterError

    raw = v.text(d["parameters"], "gripper.parameters")
    gripper = raw if raw in BUNDLED else str(v.file(raw, "gripper.parameters", (".yaml", ".yml", ".json")))
    try:
        if gripper != raw:  # the simulator parses the file: within the limits every YAML input keeps
            check_file(gripper, "gripper parameter file")
        params = gripper_with(gripper, ())
    except InputError as exc:  # positioned in the gripper file when the problem is there
        where = f"{exc.span}: {exc.message}" if exc.span else exc.message
        raise v.fail("gripper.parameters", where) from None
    except ParameterError as exc:
        raise v.fail("gripper.parameters", f"invalid gripper parameter file: {exc}") from None
    overrides: list[tuple[str, Any]] = []
    for section in GRIPPER_SECTIONS:
        if section in d:
            if not isinstance(d[section], Mapping):
                raise v.fail(f"gripper.{section}", f"expected a mapping of the gripper file's "
                             f"'{section}' keys, got {_describe(d[section])}")
            overrides += _flatten(d[section], f"{section}.")
    if overrides:
        try:
            params = gripper_with(gripper, tuple(sorted(overrides)))
        except ParameterError as exc:  # its message starts with the key path inside the gripper file
            text = str(exc)
            path, sep, rest = text.partition(": ")
            raise v.fail(f"gripper.{path}" if sep else "gripper", rest if sep else text) from None
    sensing = d.get("contact_sensing", "model")
    if sensing not in ("model", "ideal"):
        raise v.fail("gripper.contact_sensing", f"expected 'model' or 'ideal', got {_describe(sensing)}",
                     did_you_mean(str(sensing), ["model", "ideal"]))
    t_a = v.number(d["sample_time_s"], "gripper.sample_time_s", positive=True, within=T_A_RANGE_S) \
        if "sample_time_s" in d else None
    fingers = {f.name: tuple(params.joints[i] for i in f.joint_indices) for f in params.fingers}
    return gripper, sensing, t_a, fingers, tuple(sorted(overrides))


def _timing(v: _Validator, data: Any) -> tuple[tuple[str, float], ...]:
    if data is None:
        return ()
    d = v.keys(data, "plan.timing", _PLAN_TIMING_KEYS)
    out = []
    for k, val in d.items():
        num = v.number(val, f"plan.timing.{k}", nonneg=not k.endswith("_Nm"))
        if k.endswith("_deg") or k.endswith("_deg_per_s"):
            out.append((k.replace("_deg", "_rad"), math.radians(num)))
        else:
            out.append((k, num))
    return tuple(sorted(out))


def parse_scenario(data: Mapping[str, Any], origins: dict[str, _Origin], main: Path,
                   files: tuple[Path, ...] = ()) -> Scenario:
    v = _Validator(origins, main)
    top = {"name", "description", "paper_scenario", "gripper", "plan", "object", "coordination", "baseline",
           "metrics", "outcome", "validity"}
    d = v.keys(data, "", top, {"gripper", "plan", "object", "baseline", "metrics"})
    name = v.text(d["name"], "name") if "name" in d else main.stem
    description = d.get("description")
    description = "" if description is None else description
    if not isinstance(description, str):
        raise v.fail("description", f"expected text, got {_describe(description)}")
    paper = None
    if "paper_scenario" in d:
        p = d["paper_scenario"]
        if isinstance(p, bool) or not isinstance(p, int) or not 1 <= p <= 6:
            raise v.fail("paper_scenario", f"expected an integer 1..6 (Table II), got {_describe(p)}")
        paper = p
    gripper, sensing, t_a, fingers, gripper_overrides = _gripper(v, d["gripper"])
    plan = v.keys(d["plan"], "plan", {"object", "duration_s", "timing"}, {"object"})
    planned = _object(v, plan["object"], "plan.object")
    duration = v.number(plan["duration_s"], "plan.duration_s", positive=True, within=DURATION_RANGE_S) \
        if plan.get("duration_s") is not None else None
    timing = _timing(v, plan.get("timing"))
    obj = _object(v, d["object"], "object")
    for key, o in (("plan.object", planned), ("object", obj)):
        problem = start_overlap(gripper, o, gripper_overrides)
        if problem:
            raise v.fail(key, problem)
    coord_raw = d.get("coordination")
    if coord_raw is None:
        raise v.fail("", "missing key 'coordination' (a net, or 'none' for the baseline only)")
    coordination = None if coord_raw == "none" else _net_ref(v, coord_raw, "coordination", fingers)
    baseline = _net_ref(v, d["baseline"], "baseline", fingers)
    metrics = v.keys(d["metrics"], "metrics", {"K_R_rad_per_Nm"}, {"K_R_rad_per_Nm"})
    k_r = v.number(metrics["K_R_rad_per_Nm"], "metrics.K_R_rad_per_Nm", positive=True)
    return Scenario(name, main, description, paper, gripper, sensing, t_a, planned, obj, duration, timing,
                    coordination, baseline, k_r, files, _outcome(v, d.get("outcome")),
                    gripper_overrides=gripper_overrides, validity=_validity(v, d.get("validity")))


def _outcome(v: _Validator, data: Any) -> Outcome:
    if data is None:
        return Outcome()
    d = v.keys(data, "outcome", _OUTCOME_KEYS)
    out: dict[str, Any] = {}
    for k, val in d.items():
        if k == "lift_probe":
            if not isinstance(val, bool):
                raise v.fail("outcome.lift_probe", f"expected true or false, got {_describe(val)}")
            out[k] = val
        else:
            out[k] = v.number(val, f"outcome.{k}", positive=True)
    return Outcome(**out)


def _validity(v: _Validator, data: Any) -> ValidityLimits:
    if data is None:
        return ValidityLimits()
    d = v.keys(data, "validity", _VALIDITY_KEYS)
    return ValidityLimits(**{k: v.number(val, f"validity.{k}", positive=True) for k, val in d.items()})


def load_scenario(path: str | Path) -> Scenario:
    """Read, merge (``include``) and validate a scenario file; ``ScenarioError`` names file and key path."""
    return read_scenario_file(path).scenario()


@dataclass(frozen=True, eq=False)
class ScenarioFile:
    """A scenario file read and merged with what it includes, not yet validated: the tree that
    ``sweep --vary`` changes leaf by leaf before each point is validated as a file would be."""

    tree: Mapping[str, Any]
    origins: Mapping[str, _Origin]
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
                raise ScenarioError(f"--vary {key}: '{key.rpartition('.')[0]}' is not a mapping in "
                                    f"{self.main}") from None
            head = key
            while head:  # a problem of the mapping holding it (an overlap of the object) is the --vary's
                origins[head] = _Origin(Path("--vary"), None)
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
        raise ScenarioError(f"{p}: a net file, not a scenario (a .yaml file that names the gripper, the "
                            "objects and the nets)", hint=f"check the net with 'petrigrasp check {p}'; a "
                            "scenario runs it as its coordination.net (scenarios/scenario-1.yaml)")
    origins: dict[str, _Origin] = {}
    files: list[Path] = []
    merged = _resolve_includes(p, (), origins, files)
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
    for path, value in _flatten(tree, ""):
        if _numeric(value) and path != "paper_scenario":
            found[path] = value
    for obj in ("object", "plan.object"):
        for key in sorted(_OBJECT_KEYS):
            found.setdefault(f"{obj}.{key}", None)
    found.setdefault("plan.duration_s", None)
    for key in sorted(_PLAN_TIMING_KEYS):
        found.setdefault(f"plan.timing.{key}", None)
    for section, ref in (("coordination", scenario.coordination), ("baseline", scenario.baseline)):
        if ref is not None:
            _, rules = load_net_ref(ref)
            for param in rules.params:
                found.setdefault(f"{section}.params.{param.name}", None)
    found.setdefault("gripper.sample_time_s", None)
    for path, value in _flatten(read_file(scenario.gripper), ""):
        section = path.partition(".")[0]
        if section in GRIPPER_SECTIONS and _numeric(value):
            found.setdefault(f"gripper.{path}", value)
    for key in sorted(_OUTCOME_KEYS):
        if key != "lift_probe":  # a switch, not a number
            found.setdefault(f"outcome.{key}", None)
    for key in sorted(_VALIDITY_KEYS):
        found.setdefault(f"validity.{key}", None)
    return found
