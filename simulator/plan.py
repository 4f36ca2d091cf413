"""Ramp-shaped reference trajectories known in advance (paper section II: phi_r[k], M_r[k], k = 0..k_max-1).

Computed for the *planned* object (scenario 1: r = 1.5 cm at (0, 4.75) cm), per finger:
- contact angle phi_c: the smallest synergy angle lambda (all joints of the finger bent by lambda) at
  which a link of the finger touches the planned object (for one-link fingers the tangent angle
  alpha - asin((r + w) / d) of the base-to-centre line);
- phi_r: 0 until ``start_s``, then a ramp at ``close_speed`` up to phi_c + ``over_close`` (held): the
  over-closing must exceed the largest late-finger travel of Table II (4.7 deg for the forefinger in
  scenario 5 with the bundled geometry), or a late finger never reaches its object in position control;
- M_r: 0 until the planned contact instant t_c = start + phi_c / close_speed, then a ramp over
  ``torque_ramp_s`` from ``contact_preload_Nm`` to the finger's grasp torque (k_PC, eq. 1, is the first
  sample with M_r > 0, the same for any preload). The preload puts the ramp's start at the torque with
  which a waiting finger holds its contact (Table I's M_hold), so entering phase 3 does not unload a
  finger below what the contact detection can see (docs/scenarios.md);
- the grasp torques press the planned object with balanced forces: each finger pushes along the contact
  normal n at the point where it first touches the planned object, its joints with the torques of that
  force (tau = J^T f n, by virtual work: a distal joint whose link does not touch gets none, one close
  to the contact little); the fingers closing from one side press the object against those of the
  other, so the x components balance, shared equally within a side (f |n_x| = X / fingers on the
  side); all scaled so that the largest joint torque is ``grasp_torque_Nm``. Two opposed one-link
  fingers both get ``grasp_torque_Nm``; the five-finger thumb's base joint gets it and each finger
  opposing the thumb a quarter of the thumb's force. (Equal torques on all joints, the synergy's,
  curl a multi-link finger around the object and squeeze it into the palm.) A preload above a joint's
  grasp torque is cut to it;
- release at t_rel = max over fingers of t_c + torque_ramp_s + hold_s: M_r ramps over ``release_ramp_s``
  to ``release_torque_Nm`` (<= 0, pulls away) and phi_r ramps open at ``open_speed`` (k_PDE, eq. 2, is
  the first sample where phi_r decreases).
A finger that cannot touch the planned object does not participate: phi_r = M_r = 0 throughout.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from .contact_object import ObjectSpec, finger_contacts
from .errors import ParameterError
from .kinematics import Kinematics
from .params import GripperParams, PlanParams, check_number, load_params

MIN_NORMAL_X = 0.1  # a finger pressing nearly along the palm's normal gets at most 10 shares of its side


@dataclass(frozen=True)
class Plan:
    joints: tuple[str, ...]
    t_a_s: float
    t_s: np.ndarray  # [k]
    phi_r_rad: np.ndarray  # [k, joint]
    M_r_Nm: np.ndarray  # [k, joint]
    participating: np.ndarray  # bool per joint
    phi_contact_rad: np.ndarray  # planned contact angle per joint (NaN if not participating)
    t_contact_s: np.ndarray  # planned contact instant per joint (NaN if not participating)
    t_release_s: float
    k_PC: np.ndarray  # eq. 1 per joint (-1 if M_r never > 0)
    k_PDE: np.ndarray  # eq. 2 per joint (-1 if phi_r never decreases)
    timing: PlanParams
    grasp_torque_Nm: np.ndarray  # the plateau of M_r per joint (0 if not participating)

    @property
    def k_max(self) -> int:
        return int(self.t_s.size)


def contact_synergy_angle(
    params: GripperParams, obj: ObjectSpec, finger: int, tol_rad: float = 1e-9
) -> float | None:
    """Smallest lambda at which finger ``finger`` touches ``obj`` (None: never)."""
    kin = Kinematics(params)
    j = params.joint
    idx = np.array(params.fingers[finger].joint_indices)
    inv_L2 = 1.0 / np.array(j.link_length_m) ** 2
    r_eff = obj.radius_m + np.array(j.half_width_m)
    hi = float(np.max(j.max_angle_rad[idx]))

    def penetration(lam: float) -> float:
        phi = np.clip(np.full(params.n_joints, lam), j.min_angle_rad, j.max_angle_rad)
        P, e = kin.frames(phi)
        *_, delta = finger_contacts(P, e, inv_L2, r_eff, complex(obj.x_m, obj.y_m))
        return float(np.max(delta[idx]))

    if penetration(0.0) > 0.0:
        return 0.0
    grid = np.linspace(0.0, hi, 1801)  # 0.05 degree steps, then bisection
    # the scan over the grid in one pass; the first touching step is then confirmed point by point
    phi = np.clip(
        np.broadcast_to(grid, (params.n_joints, grid.size)),
        j.min_angle_rad[:, None],
        j.max_angle_rad[:, None],
    )
    P, e = kin.frames_many(phi)
    *_, delta = finger_contacts(P, e, inv_L2[:, None], r_eff[:, None], complex(obj.x_m, obj.y_m))
    touching = np.flatnonzero(delta[idx].max(axis=0) > 0.0)
    first = int(touching[0]) if touching.size else grid.size
    prev = float(grid[max(first - 2, 0)])
    for lam in grid[max(first - 1, 1) :]:
        if penetration(float(lam)) > 0.0:
            a, b = prev, float(lam)
            while b - a > tol_rad:
                m = 0.5 * (a + b)
                a, b = (a, m) if penetration(m) > 0.0 else (m, b)
            return b
        prev = float(lam)
    return None


def contact_torques(
    params: GripperParams, obj: ObjectSpec, finger: int, lam: float
) -> tuple[np.ndarray, float]:
    """For finger ``finger`` touching ``obj`` at synergy angle ``lam``: the joint torques that press the
    object with a unit normal force at the touching point (tau = J^T n, by virtual work; zero for joints
    beyond the touching link) and the x component of that force's direction."""
    kin = Kinematics(params)
    j = params.joint
    idx = list(params.fingers[finger].joint_indices)
    phi = np.zeros(params.n_joints)
    phi[idx] = lam
    P, e = kin.frames(np.clip(phi, j.min_angle_rad, j.max_angle_rad))
    r, nv, dist, delta = finger_contacts(
        P,
        e,
        1.0 / np.array(j.link_length_m) ** 2,
        obj.radius_m + np.array(j.half_width_m),
        complex(obj.x_m, obj.y_m),
    )
    link = idx[int(np.argmax(delta[idx]))]
    F = np.zeros(params.n_joints, dtype=complex)
    F[link] = nv[link] / max(float(dist[link]), 1e-12)  # along the normal, from the finger to the centre
    tau = kin.generalized_torque(F, r, P)
    return np.where(np.isin(np.arange(params.n_joints), idx), tau, 0.0), float(F[link].real)


def grasp_torques(
    params: GripperParams, obj: ObjectSpec, lam: np.ndarray, grasp_torque_Nm: float
) -> np.ndarray:
    """The plateau of M_r per joint (see the module doc): J^T f per finger with the sides balanced."""
    fingers = [(fi, f) for fi, f in enumerate(params.fingers) if not np.isnan(lam[f.joint_indices[0]])]
    count: dict[int, int] = {}
    for _, f in fingers:
        count[f.closing_direction] = count.get(f.closing_direction, 0) + 1
    out = np.zeros(params.n_joints)
    for fi, f in fingers:
        tau, n_x = contact_torques(params, obj, fi, float(lam[f.joint_indices[0]]))
        out += tau / (count[f.closing_direction] * max(abs(n_x), MIN_NORMAL_X))
    top = float(out.max()) if fingers else 0.0
    # rounded to 1 nNm so that mirror-image fingers get the very same torque
    return np.round(out * (grasp_torque_Nm / top), 9) if top > 0.0 else out


def _as_object(planned_object: Any) -> ObjectSpec:
    if isinstance(planned_object, ObjectSpec):
        return planned_object.validated("planned_object")
    if isinstance(planned_object, tuple | list) and len(planned_object) == 3:
        return ObjectSpec(*map(float, planned_object)).validated("planned_object")
    raise ParameterError(
        f"planned_object: expected an ObjectSpec or (radius_m, x_m, y_m), got {planned_object!r}"
    )


def plan_grasp(
    gripper_params: str | Path | Mapping[str, Any] | GripperParams,
    planned_object: Any,
    t_a_s: float | None = None,
    duration_s: float | None = None,
    max_duration_s: float | None = None,
    **timing: float,
) -> Plan:
    """The planned references for grasping ``planned_object``; see the module doc for the shape.

    ``timing`` overrides fields of the file's ``plan`` section (SI names of ``PlanParams``, e.g.
    ``over_close_rad=0.14``). ``duration_s`` defaults to 0.5 s after the fingers are open again; a
    shorter duration truncates the plan. A plan longer than ``max_duration_s`` is a ``ParameterError``
    before any array of it is allocated (its length follows from the timing alone).
    """
    params = load_params(gripper_params)
    obj = _as_object(planned_object)
    names = {f.name for f in fields(PlanParams)}
    for key, v in timing.items():
        if key not in names:
            raise ParameterError(f"plan.{key}: unknown timing parameter (known: {', '.join(sorted(names))})")
        check_number(v, f"plan.{key}")
    tp = replace(params.plan, **timing)
    t_a = params.sample_time_s if t_a_s is None else check_number(t_a_s, "t_a_s", positive=True)
    n = params.n_joints
    j = params.joint

    phi_c = np.full(n, np.nan)
    lam_end = np.zeros(n)
    for fi, f in enumerate(params.fingers):
        lam = contact_synergy_angle(params, obj, fi)
        if lam is None:
            continue
        for i in f.joint_indices:
            phi_c[i] = lam
            lam_end[i] = lam + tp.over_close_rad
    part = ~np.isnan(phi_c)
    t_c = np.where(part, tp.start_s + np.nan_to_num(phi_c) / tp.close_speed_rad_per_s, np.nan)
    t_rel = (float(np.nanmax(t_c)) if part.any() else tp.start_s) + tp.torque_ramp_s + tp.hold_s
    t_open = t_rel + float(lam_end.max()) / tp.open_speed_rad_per_s
    if duration_s is None:
        duration_s = t_open + 0.5
    duration_s = check_number(duration_s, "duration_s", positive=True)
    if max_duration_s is not None and duration_s > max_duration_s:
        raise ParameterError(
            f"the plan lasts {duration_s:,.1f} s (start, closing at close_speed, the torque "
            f"ramp, the hold and the opening), more than the {max_duration_s:g} s a run "
            "may last; shorten its phases or set a duration"
        )
    k_max = round(duration_s / t_a) + 1
    t = np.arange(k_max) * t_a

    T = t[:, None]
    closing = np.minimum(np.maximum(T - tp.start_s, 0.0) * tp.close_speed_rad_per_s, lam_end)
    opening = np.maximum(lam_end - np.maximum(T - t_rel, 0.0) * tp.open_speed_rad_per_s, 0.0)
    phi_r = np.where(t_rel > T, closing, np.minimum(closing, opening))
    phi_r = np.clip(phi_r, j.min_angle_rad, j.max_angle_rad) * part
    t_c0 = np.nan_to_num(t_c, nan=np.inf)
    ramp = np.clip((T - t_c0) / tp.torque_ramp_s, 0.0, 1.0)
    M_g = grasp_torques(params, obj, phi_c, tp.grasp_torque_Nm)
    M_0 = np.minimum(tp.contact_preload_Nm, M_g)
    rise = np.where(t_c0 < T, M_0 + (M_g - M_0) * ramp, 0.0)
    fall = np.clip((T - t_rel) / tp.release_ramp_s, 0.0, 1.0)
    M_r = np.where(t_rel > T, rise, M_g + (tp.release_torque_Nm - M_g) * fall)
    M_r = np.where(part, M_r, 0.0)

    def first(mask: np.ndarray) -> np.ndarray:
        out = np.full(n, -1, dtype=int)
        for i in range(n):
            hits = np.flatnonzero(mask[:, i])
            if hits.size:
                out[i] = int(hits[0])
        return out

    k_PC = first(M_r > 0.0)  # eq. 1
    dec = np.zeros_like(phi_r, dtype=bool)
    dec[1:] = phi_r[1:] < phi_r[:-1]
    k_PDE = first(dec)  # eq. 2
    for a in (t, phi_r, M_r, part, phi_c, t_c, k_PC, k_PDE, M_g):
        a.flags.writeable = False
    if not math.isfinite(t_rel):
        raise ParameterError("plan: release time is not finite")
    return Plan(params.joints, t_a, t, phi_r, M_r, part, phi_c, t_c, t_rel, k_PC, k_PDE, tp, M_g)
