"""The merged tree validated into a ``Scenario``: every key, type and range, with the file, line and key
path of every error."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from petrigrasp.errors import InputError, PetrigraspError, did_you_mean
from petrigrasp.grasp.metrics import Outcome
from petrigrasp.grasp.scenario.hand import GRIPPER_SECTIONS, gripper_with, start_overlap
from petrigrasp.grasp.scenario.includes import Origin
from petrigrasp.grasp.scenario.model import (
    DURATION_RANGE_S,
    OBJECT_KEYS,
    OBJECT_RANGES,
    OUTCOME_KEYS,
    PLAN_TIMING_KEYS,
    T_A_RANGE_S,
    VALIDITY_KEYS,
    NetRef,
    ObjectCm,
    Scenario,
    ScenarioError,
    UnknownRules,
)
from petrigrasp.grasp.scenario.nets import load_net_ref
from petrigrasp.grasp.scenario.tree import describe, flatten
from petrigrasp.grasp.validity import ValidityLimits
from petrigrasp.grasp.yamlfile import check_file


class _Validator:
    """Validator over the merged tree; errors name the file the key came from and its line."""

    def __init__(self, origins: dict[str, Origin], main: Path) -> None:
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

    def keys(
        self, data: Any, path: str, allowed: set[str], required: frozenset[str] | set[str] = frozenset()
    ) -> dict:
        if not isinstance(data, Mapping):
            raise self.fail(path, f"expected a mapping, got {describe(data)}")
        for key in data:
            if key not in allowed:
                full = f"{path}.{key}" if path else key
                raise self.fail(
                    full,
                    "unknown key",
                    did_you_mean(key, sorted(allowed)) or f"known keys: {', '.join(sorted(allowed))}",
                )
        for key in sorted(required):
            if key not in data:
                raise self.fail(path, f"missing key '{key}'")
        return dict(data)

    def number(
        self,
        value: Any,
        path: str,
        *,
        positive: bool = False,
        nonneg: bool = False,
        within: tuple[float, float] | None = None,
    ) -> float:
        kind = "a positive number" if positive else "a non-negative number" if nonneg else "a number"
        if isinstance(value, bool) or not isinstance(value, int | float):
            hint = ""
            if isinstance(value, str):
                try:
                    float(value)
                    hint = " (YAML 1.1 reads an exponent without a sign as text: write 1.0e+9, not 1.0e9)"
                except ValueError:
                    pass
            raise self.fail(path, f"expected {kind}, got {describe(value)}{hint}")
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
            raise self.fail(path, f"expected text, got {describe(value)}")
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


def _object(v: _Validator, data: Any, path: str) -> ObjectCm:
    d = v.keys(data, path, OBJECT_KEYS, {"radius_cm", "x_cm", "y_cm"})
    opt = {}
    for key, kw in (
        ("mass_kg", {"positive": True}),
        ("k_F_N_per_m", {"positive": True}),
        ("mu_static", {"nonneg": True}),
        ("mu_dynamic", {"nonneg": True}),
    ):
        if key in d:
            opt[key] = v.number(d[key], f"{path}.{key}", within=OBJECT_RANGES[key], **kw)
    if "mu_static" in opt and "mu_dynamic" in opt and opt["mu_dynamic"] > opt["mu_static"]:
        raise v.fail(
            f"{path}.mu_dynamic", f"expected at most mu_static ({opt['mu_static']}), got {opt['mu_dynamic']}"
        )
    return ObjectCm(
        v.number(d["radius_cm"], f"{path}.radius_cm", positive=True, within=OBJECT_RANGES["radius_cm"]),
        v.number(d["x_cm"], f"{path}.x_cm", within=OBJECT_RANGES["x_cm"]),
        v.number(d["y_cm"], f"{path}.y_cm", within=OBJECT_RANGES["y_cm"]),
        **opt,
    )


def _over(v: _Validator, raw: Any, path: str, fingers: Mapping[str, tuple[str, ...]]) -> tuple[str, ...]:
    """``over``: 'gripper' (every joint) or finger / joint names -> the joints, in gripper order."""
    joints = tuple(j for js in fingers.values() for j in js)
    if raw == "gripper":
        return joints
    if not isinstance(raw, list) or not raw or not all(isinstance(x, str) for x in raw):
        raise v.fail(path, f"expected 'gripper' or a list of finger or joint names, got {describe(raw)}")
    chosen: set[str] = set()
    for name in raw:
        if name in fingers:
            chosen.update(fingers[name])
        elif name in joints:
            chosen.add(name)
        else:
            raise v.fail(
                path,
                f"'{name}' is neither a finger nor a joint of the gripper",
                did_you_mean(name, [*fingers, *joints]) or f"fingers: {', '.join(fingers)}",
            )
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
            raise v.fail(
                f"{path}.params",
                f"expected a mapping of parameter names to numbers, got {describe(d['params'])}",
            )
        for k, val in d["params"].items():
            params[k] = v.number(val, f"{path}.params.{k}")
    over = None
    if "over" in d:
        if "participating" in d:
            raise v.fail(
                f"{path}.over",
                "give either 'over' (the net's joints are the gripper's) or "
                "'participating' (plan joints for the net's own joints), not both",
            )
        if fingers is None:
            raise v.fail(f"{path}.over", "needs the gripper's joints")
        over = _over(v, d["over"], f"{path}.over", fingers)
    part = None
    if "participating" in d:
        raw = d["participating"]
        if not isinstance(raw, list) or not raw or not all(isinstance(x, str) for x in raw):
            raise v.fail(f"{path}.participating", f"expected a list of joint names, got {describe(raw)}")
        if joints is not None:
            for x in raw:
                if x not in joints:
                    raise v.fail(
                        f"{path}.participating",
                        f"unknown joint '{x}'",
                        did_you_mean(x, joints) or f"the gripper's joints: {', '.join(joints)}",
                    )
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
        raise v.fail(
            f"{path}.over",
            f"net '{net.name}' is not a template over joints J, so 'over' cannot instantiate it",
        )
    if rules is None:
        raise v.fail(f"{path}.net", f"'{file.name}' has no rules block for net '{net.name}'")
    known = [p.name for p in rules.params]
    for k in params:
        if k not in known:
            raise v.fail(
                f"{path}.params.{k}",
                f"unknown parameter of rules '{rules.name}'",
                did_you_mean(k, known) or f"declared: {', '.join(known) or 'none'}",
            )
    try:
        rules.param_values(params)
    except PetrigraspError as exc:
        raise v.fail(f"{path}.params", exc.message) from None
    if part is not None and len(part) != len(net.joints):
        raise v.fail(
            f"{path}.participating",
            f"expected {len(net.joints)} joints (the net's {', '.join(net.joints)}), got {len(part)}",
        )
    if part is None and joints is not None:
        missing = [j for j in net.joints if j not in joints]
        if missing:
            raise v.fail(
                path,
                f"the net's joints {', '.join(missing)} are not joints of the gripper "
                f"({', '.join(joints)}); instantiate the net over the gripper's with 'over: "
                "gripper' (or name fingers), or map them with 'participating'",
            )
    return ref


def _gripper(
    v: _Validator, data: Any
) -> tuple[str, str, float | None, dict[str, tuple[str, ...]], tuple[tuple[str, Any], ...]]:
    d = v.keys(
        data, "gripper", {"parameters", "contact_sensing", "sample_time_s", *GRIPPER_SECTIONS}, {"parameters"}
    )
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
                raise v.fail(
                    f"gripper.{section}",
                    f"expected a mapping of the gripper file's '{section}' keys, got {describe(d[section])}",
                )
            overrides += flatten(d[section], f"{section}.")
    if overrides:
        try:
            params = gripper_with(gripper, tuple(sorted(overrides)))
        except ParameterError as exc:  # its message starts with the key path inside the gripper file
            text = str(exc)
            path, sep, rest = text.partition(": ")
            raise v.fail(f"gripper.{path}" if sep else "gripper", rest if sep else text) from None
    sensing = d.get("contact_sensing", "model")
    if sensing not in ("model", "ideal"):
        raise v.fail(
            "gripper.contact_sensing",
            f"expected 'model' or 'ideal', got {describe(sensing)}",
            did_you_mean(str(sensing), ["model", "ideal"]),
        )
    t_a = (
        v.number(d["sample_time_s"], "gripper.sample_time_s", positive=True, within=T_A_RANGE_S)
        if "sample_time_s" in d
        else None
    )
    fingers = {f.name: tuple(params.joints[i] for i in f.joint_indices) for f in params.fingers}
    return gripper, sensing, t_a, fingers, tuple(sorted(overrides))


def _timing(v: _Validator, data: Any) -> tuple[tuple[str, float], ...]:
    if data is None:
        return ()
    d = v.keys(data, "plan.timing", PLAN_TIMING_KEYS)
    out = []
    for k, val in d.items():
        num = v.number(val, f"plan.timing.{k}", nonneg=not k.endswith("_Nm"))
        if k.endswith("_deg") or k.endswith("_deg_per_s"):
            out.append((k.replace("_deg", "_rad"), math.radians(num)))
        else:
            out.append((k, num))
    return tuple(sorted(out))


def parse_scenario(
    data: Mapping[str, Any], origins: dict[str, Origin], main: Path, files: tuple[Path, ...] = ()
) -> Scenario:
    v = _Validator(origins, main)
    top = {
        "name",
        "description",
        "paper_scenario",
        "gripper",
        "plan",
        "object",
        "coordination",
        "baseline",
        "metrics",
        "outcome",
        "validity",
    }
    d = v.keys(data, "", top, {"gripper", "plan", "object", "baseline", "metrics"})
    name = v.text(d["name"], "name") if "name" in d else main.stem
    description = d.get("description")
    description = "" if description is None else description
    if not isinstance(description, str):
        raise v.fail("description", f"expected text, got {describe(description)}")
    paper = None
    if "paper_scenario" in d:
        p = d["paper_scenario"]
        if isinstance(p, bool) or not isinstance(p, int) or not 1 <= p <= 6:
            raise v.fail("paper_scenario", f"expected an integer 1..6 (Table II), got {describe(p)}")
        paper = p
    gripper, sensing, t_a, fingers, gripper_overrides = _gripper(v, d["gripper"])
    plan = v.keys(d["plan"], "plan", {"object", "duration_s", "timing"}, {"object"})
    planned = _object(v, plan["object"], "plan.object")
    duration = (
        v.number(plan["duration_s"], "plan.duration_s", positive=True, within=DURATION_RANGE_S)
        if plan.get("duration_s") is not None
        else None
    )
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
    return Scenario(
        name,
        main,
        description,
        paper,
        gripper,
        sensing,
        t_a,
        planned,
        obj,
        duration,
        timing,
        coordination,
        baseline,
        k_r,
        files,
        _outcome(v, d.get("outcome")),
        gripper_overrides=gripper_overrides,
        validity=_validity(v, d.get("validity")),
    )


def _outcome(v: _Validator, data: Any) -> Outcome:
    if data is None:
        return Outcome()
    d = v.keys(data, "outcome", OUTCOME_KEYS)
    out: dict[str, Any] = {}
    for k, val in d.items():
        if k == "lift_probe":
            if not isinstance(val, bool):
                raise v.fail("outcome.lift_probe", f"expected true or false, got {describe(val)}")
            out[k] = val
        else:
            out[k] = v.number(val, f"outcome.{k}", positive=True)
    return Outcome(**out)


def _validity(v: _Validator, data: Any) -> ValidityLimits:
    if data is None:
        return ValidityLimits()
    d = v.keys(data, "validity", VALIDITY_KEYS)
    return ValidityLimits(**{k: v.number(val, f"validity.{k}", positive=True) for k, val in d.items()})
