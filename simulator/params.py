"""Gripper parameter files (YAML or JSON) -> frozen, validated parameter objects.

Units are part of every key name (``radius_m``, ``max_pressure_Pa``); angles in files are in degrees
(``*_deg``) because that is how hands are specified, and are converted to radians here. Every error
names the key path (``fingers[1].joints[0].link_length_m: expected a positive number, got '6cm'``).
Per-joint quantities are stored as read-only numpy arrays in joint order, so the model can be vectorised.
"""

from __future__ import annotations

import difflib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ParameterError

DATA_DIR = Path(__file__).resolve().parent / "data"
BUNDLED = {"two-finger": DATA_DIR / "two_finger.yaml", "five-finger": DATA_DIR / "five_finger.yaml"}


def _ro(a: Any) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True)
class PumpParams:
    max_flow_m3_per_s: float
    max_pressure_Pa: float
    min_pressure_Pa: float


@dataclass(frozen=True)
class ValveBlockParams:
    compliance_m3_per_Pa: float
    nominal_volume_m3: float


@dataclass(frozen=True)
class ValveParams:
    mode: str  # "binary" | "pwm"
    flow_coefficient_m3_per_s_per_sqrt_Pa: np.ndarray  # per joint
    laminar_pressure_Pa: np.ndarray  # per joint


@dataclass(frozen=True)
class JointArrays:
    """Per-joint mechanics (eq. 13) and actuator (eq. 16) parameters, SI units, joint order."""

    inertia_kg_m2: np.ndarray
    damping_Nm_s_per_rad: np.ndarray
    return_preload_Nm: np.ndarray
    return_stiffness_Nm_per_rad: np.ndarray
    min_angle_rad: np.ndarray
    max_angle_rad: np.ndarray
    actuator_displacement_m3_per_rad: np.ndarray
    actuator_dead_volume_m3: np.ndarray
    actuator_compliance_m3_per_Pa: np.ndarray
    link_length_m: np.ndarray
    half_width_m: np.ndarray
    closing_direction: np.ndarray  # +1 or -1 per joint (its finger's)
    base_x_m: np.ndarray  # base of the joint's finger
    base_y_m: np.ndarray
    finger_index: np.ndarray


@dataclass(frozen=True)
class FingerParams:
    name: str
    base_xy_m: tuple[float, float]
    closing_direction: int
    half_width_m: float
    joint_indices: tuple[int, ...]


@dataclass(frozen=True)
class ContactParams:
    normal_damping_N_s_per_m: float
    mu_static: float
    mu_dynamic: float
    stick_velocity_m_per_s: float
    tangential_stiffness_N_per_m: float
    tangential_damping_N_s_per_m: float


@dataclass(frozen=True)
class SupportParams:
    enabled: bool
    mu_static: float
    mu_dynamic: float


@dataclass(frozen=True)
class PalmParams:
    enabled: bool
    y_m: float


@dataclass(frozen=True)
class WorldParams:
    gravity_normal_m_per_s2: float
    gravity_in_plane_m_per_s2: tuple[float, float]


@dataclass(frozen=True)
class ControllerParams:
    position_deadband_rad: float
    torque_deadband_Nm: float
    position_error_scale_rad: float
    torque_error_scale_Nm: float
    pump_min_command: float
    pump_proportional_gain: float
    pump_integral_gain_per_s: float
    pump_integral_limit: float
    pwm_full_scale_demand: float
    fuzzy_adaptation: bool
    pull_away_opens_only: bool = True


@dataclass(frozen=True)
class DetectionParams:
    on_threshold_Nm: float
    off_threshold_Nm: float
    debounce_samples: int
    limit_margin_rad: float
    per_finger: bool = False  # every joint reports its finger's contact (any of its joints detects)


@dataclass(frozen=True)
class IntegrationParams:
    method: str  # "rk4" | "scipy"
    max_step_s: float
    stability_safety: float


@dataclass(frozen=True)
class PlanParams:
    start_s: float
    close_speed_rad_per_s: float
    over_close_rad: float
    torque_ramp_s: float
    grasp_torque_Nm: float
    hold_s: float
    release_torque_Nm: float
    release_ramp_s: float
    open_speed_rad_per_s: float
    contact_preload_Nm: float = 0.0


@dataclass(frozen=True)
class GripperParams:
    name: str
    source: str
    sample_time_s: float
    joints: tuple[str, ...]
    fingers: tuple[FingerParams, ...]
    pump: PumpParams
    valve_block: ValveBlockParams
    valves: ValveParams
    joint: JointArrays
    chain: np.ndarray  # chain[l, j] = 1 iff joint j is link l's own joint or upstream of it
    contact: ContactParams
    support: SupportParams
    palm: PalmParams
    world: WorldParams
    controller: ControllerParams
    detection: DetectionParams
    integration: IntegrationParams
    plan: PlanParams

    @property
    def n_joints(self) -> int:
        return len(self.joints)

    @property
    def single_link_fingers(self) -> bool:
        """True when every finger has one joint: the chain is the identity and kinematics simplify."""
        return all(len(f.joint_indices) == 1 for f in self.fingers)


# ---------------------------------------------------------------------------------------------------
# Reading with key paths
# ---------------------------------------------------------------------------------------------------
_MISSING = object()


class _Reader:
    """A mapping being read; remembers its key path and which keys were used (unknown keys are errors)."""

    def __init__(self, data: Any, path: str) -> None:
        if not isinstance(data, Mapping):
            raise ParameterError(f"{path or '<root>'}: expected a mapping, got {_show(data)}")
        self.data = data
        self.path = path
        self.used: set[str] = set()

    def _p(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        self.used.add(key)
        if key in self.data:
            return self.data[key]
        if default is _MISSING:
            raise ParameterError(f"{self._p(key)}: missing")
        return default

    def has(self, key: str) -> bool:
        return key in self.data

    def num(self, key: str, default: Any = _MISSING, *, positive: bool = False, nonneg: bool = False,
            le: float | None = None, ge: float | None = None) -> float:
        v = self.raw(key, default)
        return check_number(v, self._p(key), positive=positive, nonneg=nonneg, le=le, ge=ge)

    def integer(self, key: str, default: Any = _MISSING, *, minimum: int = 0) -> int:
        v = self.raw(key, default)
        if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
            raise ParameterError(f"{self._p(key)}: expected an integer >= {minimum}, got {_show(v)}")
        return int(v)

    def boolean(self, key: str, default: Any = _MISSING) -> bool:
        v = self.raw(key, default)
        if not isinstance(v, bool):
            raise ParameterError(f"{self._p(key)}: expected true or false, got {_show(v)}")
        return v

    def choice(self, key: str, choices: tuple[str, ...], default: Any = _MISSING) -> str:
        v = self.raw(key, default)
        if v not in choices:
            raise ParameterError(f"{self._p(key)}: expected one of {', '.join(choices)}, got {_show(v)}")
        return str(v)

    def text(self, key: str, default: Any = _MISSING) -> str:
        v = self.raw(key, default)
        if not isinstance(v, str) or not v:
            raise ParameterError(f"{self._p(key)}: expected a non-empty string, got {_show(v)}")
        return v

    def vec2(self, key: str, default: Any = _MISSING) -> tuple[float, float]:
        v = self.raw(key, default)
        p = self._p(key)
        if not isinstance(v, list | tuple) or len(v) != 2:
            raise ParameterError(f"{p}: expected a list of two numbers, got {_show(v)}")
        return (check_number(v[0], f"{p}[0]"), check_number(v[1], f"{p}[1]"))

    def sub(self, key: str) -> _Reader:
        return _Reader(self.raw(key), self._p(key))

    def items(self, key: str) -> list[_Reader]:
        v = self.raw(key)
        if not isinstance(v, list) or not v:
            raise ParameterError(f"{self._p(key)}: expected a non-empty list, got {_show(v)}")
        return [_Reader(x, f"{self._p(key)}[{i}]") for i, x in enumerate(v)]

    def finish(self, extra_allowed: set[str] | None = None) -> None:
        allowed = self.used | (extra_allowed or set())
        for key in self.data:
            if key not in allowed:
                near = difflib.get_close_matches(str(key), sorted(allowed), n=1)
                hint = f" (did you mean {near[0]}?)" if near else ""
                raise ParameterError(f"{self._p(str(key))}: unknown key{hint}")


def _show(v: Any) -> str:
    s = repr(v)
    return s if len(s) <= 60 else s[:57] + "..."


def check_number(v: Any, path: str, *, positive: bool = False, nonneg: bool = False,
                 le: float | None = None, ge: float | None = None) -> float:
    """A finite real number with optional sign/bound constraints, or a ParameterError naming ``path``."""
    if isinstance(v, bool) or not isinstance(v, int | float):
        kind = "a positive number" if positive else "a number"
        raise ParameterError(f"{path}: expected {kind}, got {_show(v)}")
    x = float(v)
    if not math.isfinite(x):
        raise ParameterError(f"{path}: expected a finite number, got {x!r}")
    if positive and x <= 0:
        raise ParameterError(f"{path}: expected a positive number, got {_show(v)}")
    if nonneg and x < 0:
        raise ParameterError(f"{path}: expected a number >= 0, got {_show(v)}")
    if le is not None and x > le:
        raise ParameterError(f"{path}: expected a number <= {le}, got {_show(v)}")
    if ge is not None and x < ge:
        raise ParameterError(f"{path}: expected a number >= {ge}, got {_show(v)}")
    return x


# keys a joint may set itself or inherit from joint_defaults; (file key, positive?)
_JOINT_KEYS: dict[str, str] = {
    "inertia_kg_m2": "positive",
    "damping_Nm_s_per_rad": "nonneg",
    "return_preload_Nm": "nonneg",
    "return_stiffness_Nm_per_rad": "nonneg",
    "min_angle_deg": "any",
    "max_angle_deg": "any",
    "actuator_displacement_m3_per_rad": "positive",
    "actuator_dead_volume_m3": "positive",
    "actuator_compliance_m3_per_Pa": "positive",
}


def read_file(path: str | Path) -> dict[str, Any]:
    """Load a YAML or JSON parameter file into a dict (errors name the file)."""
    p, text = _read_text(path)
    return _parse_text(p, text)


def _read_text(path: str | Path) -> tuple[Path, str]:
    p = Path(path)
    if not p.exists() and str(path) in BUNDLED:
        p = BUNDLED[str(path)]
    try:
        return p, p.read_text(encoding="utf-8")
    except OSError as e:
        raise ParameterError(f"{path}: cannot read parameter file ({e.strerror})") from None


def _parse_text(p: Path, text: str) -> dict[str, Any]:
    try:
        data = json.loads(text) if p.suffix.lower() == ".json" else _yaml_load(text)
    except Exception as e:  # the parser's own message carries line and column
        raise ParameterError(f"{p}: not valid {'JSON' if p.suffix == '.json' else 'YAML'}: {e}") from None
    if not isinstance(data, dict):
        raise ParameterError(f"{p}: expected a mapping at the top level, got {_show(data)}")
    return data


def _yaml_load(text: str) -> Any:
    """yaml.safe_load, but with YAML 1.2 floats: PyYAML (YAML 1.1) reads ``6.0e5`` as a string."""
    import re

    import yaml  # pyyaml; only needed for YAML files

    class Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]  # libyaml's parser
        pass

    float_re = re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""", re.X)
    Loader.add_implicit_resolver("tag:yaml.org,2002:float", float_re, list("-+0123456789."))
    return yaml.load(text, Loader=Loader)


def load_params(source: str | Path | Mapping[str, Any] | GripperParams) -> GripperParams:
    """Validated parameters from a file path, a bundled name ("two-finger", "five-finger") or a dict."""
    if isinstance(source, GripperParams):
        return source
    if isinstance(source, Mapping):
        return parse_params(source, "<dict>")
    p, text = _read_text(source)
    key = (str(source), text)  # a sweep loads the same file for every run: its text is parsed once
    if key not in _LOADED:
        if len(_LOADED) >= 64:
            _LOADED.clear()
        _LOADED[key] = parse_params(_parse_text(p, text), str(source))
    return _LOADED[key]


_LOADED: dict[tuple[str, str], GripperParams] = {}  # frozen, so shared safely


def parse_params(data: Mapping[str, Any], source: str = "<dict>") -> GripperParams:
    root = _Reader(data, "")
    name = root.text("name", "gripper")
    t_a = root.num("sample_time_s", positive=True)

    r = root.sub("pump")
    pump = PumpParams(
        max_flow_m3_per_s=r.num("max_flow_m3_per_s", positive=True),
        max_pressure_Pa=r.num("max_pressure_Pa", positive=True),
        min_pressure_Pa=r.num("min_pressure_Pa", le=0.0),
    )
    r.finish()
    r = root.sub("valve_block")
    vb = ValveBlockParams(
        compliance_m3_per_Pa=r.num("compliance_m3_per_Pa", positive=True),
        nominal_volume_m3=r.num("nominal_volume_m3", positive=True),
    )
    r.finish()
    rv = root.sub("valves")
    valve_mode = rv.choice("mode", ("binary", "pwm"), "binary")
    kv_default = rv.num("flow_coefficient_m3_per_s_per_sqrt_Pa", positive=True)
    dpl_default = rv.num("laminar_pressure_Pa", positive=True)
    rv.finish()

    rd = root.sub("joint_defaults") if root.has("joint_defaults") else _Reader({}, "joint_defaults")
    defaults: dict[str, Any] = {}
    for key in _JOINT_KEYS:
        if rd.has(key):
            defaults[key] = rd.raw(key)
    rd.finish()

    fingers: list[FingerParams] = []
    joint_names: list[str] = []
    per_joint: dict[str, list[float]] = {k: [] for k in _JOINT_KEYS}
    link_len: list[float] = []
    half_w: list[float] = []
    closing: list[float] = []
    bx: list[float] = []
    by: list[float] = []
    f_idx: list[int] = []
    kv: list[float] = []
    dpl: list[float] = []
    finger_names: set[str] = set()
    for fi, rf in enumerate(root.items("fingers")):
        fname = rf.text("name")
        if fname in finger_names:
            raise ParameterError(f"{rf.path}.name: duplicate finger name {fname!r}")
        finger_names.add(fname)
        base = rf.vec2("base_xy_m")
        cd = rf.raw("closing_direction")
        if cd not in (1, -1) or isinstance(cd, bool):
            raise ParameterError(f"{rf.path}.closing_direction: expected 1 or -1, got {_show(cd)}")
        hw = rf.num("half_width_m", positive=True)
        indices: list[int] = []
        for rj in rf.items("joints"):
            jname = rj.text("name")
            if jname in joint_names:
                raise ParameterError(f"{rj.path}.name: duplicate joint name {jname!r}")
            indices.append(len(joint_names))
            joint_names.append(jname)
            link_len.append(rj.num("link_length_m", positive=True))
            for key, kind in _JOINT_KEYS.items():
                if rj.has(key):
                    v, p = rj.raw(key), f"{rj.path}.{key}"
                elif key in defaults:
                    v, p = defaults[key], f"joint_defaults.{key}"
                else:
                    raise ParameterError(f"{rj.path}.{key}: missing (and not in joint_defaults)")
                per_joint[key].append(
                    check_number(v, p, positive=kind == "positive", nonneg=kind == "nonneg"))
            kv.append(rj.num("valve_flow_coefficient_m3_per_s_per_sqrt_Pa", kv_default, positive=True))
            dpl.append(rj.num("valve_laminar_pressure_Pa", dpl_default, positive=True))
            lo, hi = per_joint["min_angle_deg"][-1], per_joint["max_angle_deg"][-1]
            if not lo < hi:
                raise ParameterError(f"{rj.path}: min_angle_deg ({lo}) must be below max_angle_deg ({hi})")
            half_w.append(hw)
            closing.append(float(cd))
            bx.append(base[0])
            by.append(base[1])
            f_idx.append(fi)
            rj.finish()
        rf.finish()
        fingers.append(FingerParams(fname, base, int(cd), hw, tuple(indices)))

    n = len(joint_names)
    chain = np.zeros((n, n))
    for f in fingers:
        for a, la in enumerate(f.joint_indices):
            for jb in f.joint_indices[: a + 1]:
                chain[la, jb] = 1.0
    chain.flags.writeable = False

    joint = JointArrays(
        inertia_kg_m2=_ro(per_joint["inertia_kg_m2"]),
        damping_Nm_s_per_rad=_ro(per_joint["damping_Nm_s_per_rad"]),
        return_preload_Nm=_ro(per_joint["return_preload_Nm"]),
        return_stiffness_Nm_per_rad=_ro(per_joint["return_stiffness_Nm_per_rad"]),
        min_angle_rad=_ro(np.radians(per_joint["min_angle_deg"])),
        max_angle_rad=_ro(np.radians(per_joint["max_angle_deg"])),
        actuator_displacement_m3_per_rad=_ro(per_joint["actuator_displacement_m3_per_rad"]),
        actuator_dead_volume_m3=_ro(per_joint["actuator_dead_volume_m3"]),
        actuator_compliance_m3_per_Pa=_ro(per_joint["actuator_compliance_m3_per_Pa"]),
        link_length_m=_ro(link_len),
        half_width_m=_ro(half_w),
        closing_direction=_ro(closing),
        base_x_m=_ro(bx),
        base_y_m=_ro(by),
        finger_index=np.array(f_idx, dtype=int),
    )
    joint.finger_index.flags.writeable = False
    valves = ValveParams(valve_mode, _ro(kv), _ro(dpl))

    r = root.sub("contact")
    contact = ContactParams(
        normal_damping_N_s_per_m=r.num("normal_damping_N_s_per_m", nonneg=True),
        mu_static=r.num("mu_static", nonneg=True),
        mu_dynamic=r.num("mu_dynamic", nonneg=True),
        stick_velocity_m_per_s=r.num("stick_velocity_m_per_s", positive=True),
        tangential_stiffness_N_per_m=r.num("tangential_stiffness_N_per_m", positive=True),
        tangential_damping_N_s_per_m=r.num("tangential_damping_N_s_per_m", nonneg=True),
    )
    if contact.mu_dynamic > contact.mu_static:
        raise ParameterError(f"contact.mu_dynamic: {contact.mu_dynamic} exceeds "
                             f"mu_static {contact.mu_static}")
    r.finish()
    r = root.sub("support")
    for gone in ("stiffness_N_per_m", "damping_N_s_per_m"):
        if gone in r.data:
            raise ParameterError(f"support.{gone}: not a parameter: the support is a rigid Coulomb contact "
                                 "(simulator/README.md, 'Model'); remove the key")
    support = SupportParams(
        enabled=r.boolean("enabled", True),
        mu_static=r.num("mu_static", nonneg=True),
        mu_dynamic=r.num("mu_dynamic", nonneg=True),
    )
    if support.mu_dynamic > support.mu_static:
        raise ParameterError(f"support.mu_dynamic: {support.mu_dynamic} exceeds "
                             f"mu_static {support.mu_static}")
    r.finish()
    r = root.sub("palm") if root.has("palm") else _Reader({}, "palm")
    palm = PalmParams(enabled=r.boolean("enabled", True), y_m=r.num("y_m", 0.0))
    r.finish()
    r = root.sub("world") if root.has("world") else _Reader({}, "world")
    world = WorldParams(
        gravity_normal_m_per_s2=r.num("gravity_normal_m_per_s2", 9.81, nonneg=True),
        gravity_in_plane_m_per_s2=r.vec2("gravity_in_plane_m_per_s2", [0.0, 0.0]),
    )
    r.finish()

    r = root.sub("controller")
    ctrl = ControllerParams(
        position_deadband_rad=math.radians(r.num("position_deadband_deg", nonneg=True)),
        torque_deadband_Nm=r.num("torque_deadband_Nm", nonneg=True),
        position_error_scale_rad=math.radians(r.num("position_error_scale_deg", positive=True)),
        torque_error_scale_Nm=r.num("torque_error_scale_Nm", positive=True),
        pump_min_command=r.num("pump_min_command", nonneg=True, le=1.0),
        pump_proportional_gain=r.num("pump_proportional_gain", nonneg=True),
        pump_integral_gain_per_s=r.num("pump_integral_gain_per_s", nonneg=True),
        pump_integral_limit=r.num("pump_integral_limit", nonneg=True, le=1.0),
        pwm_full_scale_demand=r.num("pwm_full_scale_demand", positive=True),
        fuzzy_adaptation=r.boolean("fuzzy_adaptation", False),
        pull_away_opens_only=r.boolean("pull_away_opens_only", True),
    )
    r.finish()
    r = root.sub("detection")
    det = DetectionParams(
        on_threshold_Nm=r.num("on_threshold_Nm", positive=True),
        off_threshold_Nm=r.num("off_threshold_Nm", nonneg=True),
        debounce_samples=r.integer("debounce_samples", minimum=1),
        limit_margin_rad=math.radians(r.num("limit_margin_deg", 1.0, nonneg=True)),
        per_finger=r.boolean("per_finger", False),
    )
    if det.off_threshold_Nm > det.on_threshold_Nm:
        raise ParameterError(
            f"detection.off_threshold_Nm: {det.off_threshold_Nm} exceeds "
            f"on_threshold_Nm {det.on_threshold_Nm}")
    r.finish()
    r = root.sub("integration") if root.has("integration") else _Reader({}, "integration")
    integ = IntegrationParams(
        method=r.choice("method", ("rk4", "scipy"), "rk4"),
        max_step_s=r.num("max_step_s", 0.005, positive=True),
        stability_safety=r.num("stability_safety", 2.0, positive=True, le=2.5),
    )
    r.finish()
    r = root.sub("plan") if root.has("plan") else _Reader({}, "plan")
    plan = PlanParams(
        start_s=r.num("start_s", 0.2, nonneg=True),
        close_speed_rad_per_s=math.radians(r.num("close_speed_deg_per_s", 40.0, positive=True)),
        over_close_rad=math.radians(r.num("over_close_deg", 8.0, nonneg=True)),
        torque_ramp_s=r.num("torque_ramp_s", 0.5, positive=True),
        grasp_torque_Nm=r.num("grasp_torque_Nm", 0.05, positive=True),
        hold_s=r.num("hold_s", 1.5, nonneg=True),
        release_torque_Nm=r.num("release_torque_Nm", -0.01, le=0.0),
        release_ramp_s=r.num("release_ramp_s", 0.1, positive=True),
        open_speed_rad_per_s=math.radians(r.num("open_speed_deg_per_s", 40.0, positive=True)),
        contact_preload_Nm=r.num("contact_preload_Nm", 0.0, nonneg=True),
    )
    if plan.contact_preload_Nm > plan.grasp_torque_Nm:
        raise ParameterError(f"plan.contact_preload_Nm: expected a number <= grasp_torque_Nm "
                             f"({plan.grasp_torque_Nm}), got {plan.contact_preload_Nm}")
    r.finish()
    root.finish()
    return GripperParams(
        name=name, source=source, sample_time_s=t_a, joints=tuple(joint_names), fingers=tuple(fingers),
        pump=pump, valve_block=vb, valves=valves, joint=joint, chain=chain, contact=contact,
        support=support, palm=palm, world=world, controller=ctrl, detection=det, integration=integ,
        plan=plan,
    )
