"""A parameter file's mapping validated into ``GripperParams``; files parsed once per text."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from simulator.errors import ParameterError

from .reader import KeyReader, check_number, parse_text, read_text, shown
from .schema import (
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
    readonly,
)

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


def load_params(source: str | Path | Mapping[str, Any] | GripperParams) -> GripperParams:
    """Validated parameters from a file path, a bundled name ("two-finger", "five-finger") or a dict."""
    if isinstance(source, GripperParams):
        return source
    if isinstance(source, Mapping):
        return parse_params(source, "<dict>")
    p, text = read_text(source)
    key = (str(source), text)  # a sweep loads the same file for every run: its text is parsed once
    if key not in _LOADED:
        if len(_LOADED) >= 64:
            _LOADED.clear()
        _LOADED[key] = parse_params(parse_text(p, text), str(source))
    return _LOADED[key]


_LOADED: dict[tuple[str, str], GripperParams] = {}  # frozen, so shared safely


def parse_params(data: Mapping[str, Any], source: str = "<dict>") -> GripperParams:
    root = KeyReader(data, "")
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

    rd = root.sub("joint_defaults") if root.has("joint_defaults") else KeyReader({}, "joint_defaults")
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
            raise ParameterError(f"{rf.path}.closing_direction: expected 1 or -1, got {shown(cd)}")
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
                    check_number(v, p, positive=kind == "positive", nonneg=kind == "nonneg")
                )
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
        inertia_kg_m2=readonly(per_joint["inertia_kg_m2"]),
        damping_Nm_s_per_rad=readonly(per_joint["damping_Nm_s_per_rad"]),
        return_preload_Nm=readonly(per_joint["return_preload_Nm"]),
        return_stiffness_Nm_per_rad=readonly(per_joint["return_stiffness_Nm_per_rad"]),
        min_angle_rad=readonly(np.radians(per_joint["min_angle_deg"])),
        max_angle_rad=readonly(np.radians(per_joint["max_angle_deg"])),
        actuator_displacement_m3_per_rad=readonly(per_joint["actuator_displacement_m3_per_rad"]),
        actuator_dead_volume_m3=readonly(per_joint["actuator_dead_volume_m3"]),
        actuator_compliance_m3_per_Pa=readonly(per_joint["actuator_compliance_m3_per_Pa"]),
        link_length_m=readonly(link_len),
        half_width_m=readonly(half_w),
        closing_direction=readonly(closing),
        base_x_m=readonly(bx),
        base_y_m=readonly(by),
        finger_index=np.array(f_idx, dtype=int),
    )
    joint.finger_index.flags.writeable = False
    valves = ValveParams(valve_mode, readonly(kv), readonly(dpl))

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
        raise ParameterError(
            f"contact.mu_dynamic: {contact.mu_dynamic} exceeds mu_static {contact.mu_static}"
        )
    r.finish()
    r = root.sub("support")
    for gone in ("stiffness_N_per_m", "damping_N_s_per_m"):
        if gone in r.data:
            raise ParameterError(
                f"support.{gone}: not a parameter: the support is a rigid Coulomb contact "
                "(simulator/README.md, 'Model'); remove the key"
            )
    support = SupportParams(
        enabled=r.boolean("enabled", True),
        mu_static=r.num("mu_static", nonneg=True),
        mu_dynamic=r.num("mu_dynamic", nonneg=True),
    )
    if support.mu_dynamic > support.mu_static:
        raise ParameterError(
            f"support.mu_dynamic: {support.mu_dynamic} exceeds mu_static {support.mu_static}"
        )
    r.finish()
    r = root.sub("palm") if root.has("palm") else KeyReader({}, "palm")
    palm = PalmParams(enabled=r.boolean("enabled", True), y_m=r.num("y_m", 0.0))
    r.finish()
    r = root.sub("world") if root.has("world") else KeyReader({}, "world")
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
            f"on_threshold_Nm {det.on_threshold_Nm}"
        )
    r.finish()
    r = root.sub("integration") if root.has("integration") else KeyReader({}, "integration")
    integ = IntegrationParams(
        method=r.choice("method", ("rk4", "scipy"), "rk4"),
        max_step_s=r.num("max_step_s", 0.005, positive=True),
        stability_safety=r.num("stability_safety", 2.0, positive=True, le=2.5),
    )
    r.finish()
    r = root.sub("plan") if root.has("plan") else KeyReader({}, "plan")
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
        raise ParameterError(
            f"plan.contact_preload_Nm: expected a number <= grasp_torque_Nm "
            f"({plan.grasp_torque_Nm}), got {plan.contact_preload_Nm}"
        )
    r.finish()
    root.finish()
    return GripperParams(
        name=name,
        source=source,
        sample_time_s=t_a,
        joints=tuple(joint_names),
        fingers=tuple(fingers),
        pump=pump,
        valve_block=vb,
        valves=valves,
        joint=joint,
        chain=chain,
        contact=contact,
        support=support,
        palm=palm,
        world=world,
        controller=ctrl,
        detection=det,
        integration=integ,
        plan=plan,
    )
