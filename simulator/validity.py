"""What a run's geometry and references ask of the model beyond what it represents.

The model stays defined there (its penalty forces give an answer) but the answer no longer describes a
hand: a finger deep inside a soft object (a penalty contact is a small-deformation law), fingers passing
through each other or through the palm (no finger-finger or finger-palm contact is modelled), an object
squeezed out of the fingers' reach, a torque beyond what the actuator can produce at the pump's stall
pressure. This module measures each per sample; which amount makes a run invalid is the application's
threshold.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .contact_object import ObjectSpec, finger_contacts
from .kinematics import Kinematics
from .params import GripperParams


@dataclass(frozen=True)
class RunGeometry:
    """Per sample k of a run (rows of the angle and position series it was computed from)."""

    penetration_m: np.ndarray  # [k, link] overlap of the object with each link's capsule (>= 0)
    palm_penetration_m: np.ndarray  # [k] overlap of the object with the palm (>= 0; 0 without palm)
    finger_clearance_m: np.ndarray  # [k] smallest gap between capsules of opposed fingers (< 0: overlap)
    below_palm_m: np.ndarray  # [k] deepest point of any link's axis below the palm line (> 0: through it)
    reach_excess_m: np.ndarray  # [k, finger] object centre beyond the finger's reach (> 0: out of reach)
    finger_names: tuple[str, ...]


def _segment_distance(a0: complex, a1: complex, b0: complex, b1: complex) -> float:
    """Distance between the segments a0-a1 and b0-b1 of the plane (0 if they cross)."""

    def cross(u: complex, v: complex) -> float:
        return (u.conjugate() * v).imag

    da, db = a1 - a0, b1 - b0
    d1, d2 = cross(da, b0 - a0), cross(da, b1 - a0)
    d3, d4 = cross(db, a0 - b0), cross(db, a1 - b0)
    if d1 * d2 < 0.0 and d3 * d4 < 0.0:
        return 0.0

    def point(p: complex, s0: complex, s1: complex) -> float:
        e = s1 - s0
        L2 = abs(e) ** 2
        t = 0.0 if L2 == 0.0 else min(max(((p - s0) * e.conjugate()).real / L2, 0.0), 1.0)
        return abs(p - (s0 + t * e))

    return min(point(a0, b0, b1), point(a1, b0, b1), point(b0, a0, a1), point(b1, a0, a1))


def run_geometry(
    params: GripperParams, obj: ObjectSpec, phi_rad: np.ndarray, object_xy_m: np.ndarray
) -> RunGeometry:
    """The geometry of a run from its joint angles [k, joint] and object centres [k, 2].

    Opposed fingers are those of opposite closing directions: fingers on one side share a base line in
    this planar projection (the five-finger file's four fingers overlap each other by construction), so
    only the two sides can meet. The reach of a finger is the length of its chain plus its half width and
    the object's radius, from its base."""
    kin = Kinematics(params)
    j = params.joint
    phi = np.asarray(phi_rad, dtype=float)
    xy = np.asarray(object_xy_m, dtype=float).reshape(-1, 2)
    n_k = phi.shape[0]
    w = np.array(j.half_width_m)
    r_eff = obj.radius_m + w
    inv_L2 = 1.0 / np.array(j.link_length_m) ** 2
    fingers = params.fingers
    reach = np.array(
        [sum(j.link_length_m[i] for i in f.joint_indices) + f.half_width_m + obj.radius_m for f in fingers]
    )
    bases = np.array([kin.base[f.joint_indices[0]] for f in fingers])
    pairs = [
        (a, b)
        for ia, fa in enumerate(fingers)
        for fb in fingers[ia + 1 :]
        if fa.closing_direction != fb.closing_direction
        for a in fa.joint_indices
        for b in fb.joint_indices
    ]
    pen = np.zeros((n_k, params.n_joints))
    clearance = np.full(n_k, np.inf)
    below = np.zeros(n_k)
    for k in range(n_k):
        P, e = kin.frames(phi[k])
        o = complex(xy[k, 0], xy[k, 1])
        *_, delta = finger_contacts(P, e, inv_L2, r_eff, o)
        pen[k] = np.maximum(delta, 0.0)
        for a, b in pairs:
            gap = _segment_distance(P[a], P[a] + e[a], P[b], P[b] + e[b]) - w[a] - w[b]
            clearance[k] = min(clearance[k], gap)
        if params.palm.enabled:
            below[k] = max(0.0, float(params.palm.y_m - np.minimum(P.imag, (P + e).imag).min()))
    palm = (
        np.maximum(obj.radius_m - (xy[:, 1] - params.palm.y_m), 0.0) if params.palm.enabled else np.zeros(n_k)
    )
    excess = np.abs((xy[:, 0] + 1j * xy[:, 1])[:, None] - bases[None, :]) - reach[None, :]
    return RunGeometry(pen, palm, clearance, below, excess, tuple(f.name for f in fingers))


def torque_capacity_Nm(params: GripperParams, phi_rad: np.ndarray) -> np.ndarray:
    """The largest contact torque each joint can hold at rest at angle phi (eqs. 13, 16): the chamber at
    the pump's stall pressure p_max (valves only dissipate, so the controller cannot raise a chamber
    above the block, nor the block above p_max) less the elastic return, p_max D - M_0 - k_el phi."""
    j = params.joint
    phi = np.asarray(phi_rad, dtype=float)
    return (
        params.pump.max_pressure_Pa * np.array(j.actuator_displacement_m3_per_rad)
        - np.array(j.return_preload_Nm)
        - np.array(j.return_stiffness_Nm_per_rad) * phi
    )
