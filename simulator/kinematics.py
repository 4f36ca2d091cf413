"""Planar serial fingers: link frames, contact-point velocities and generalized contact torques.

Points and vectors of the plane are complex numbers z = x + i y (one numpy call per operation instead
of two, which matters for small hands where numpy's per-call cost dominates).
Each joint j drives one link; a finger is a chain of links from its base on the palm. The absolute angle
of link l is theta_l = sum of the joint angles at and upstream of l (``chain``). At theta = 0 a link
points along +y (open hand); closing turns it toward the hand centre: ``closing_direction`` s = +1 turns
toward +x (thumb, on the -x side), s = -1 toward -x. Link vector e_l = L_l (s sin theta + i cos theta)
= i L_l exp(-i s theta). A point Q moving with the finger has velocity sum_j (-i s omega_j)(Q - P_j)
(P_j: joint j), and a force F acting on the finger at Q has the generalized torque
tau_j = F . dQ/dphi_j = s Im(conj(F) (Q - P_j)) (virtual work).
Inertia is lumped per joint (eq. 13 with a diagonal mass matrix): the fingers are light and slow, and the
coupling terms would not change which finger touches first.
"""

from __future__ import annotations

import math

import numpy as np

from .jit import kernel_of, njit
from .params import GripperParams


class Kinematics:
    """Vectorised forward kinematics of all fingers (links in joint order)."""

    def __init__(self, params: GripperParams) -> None:
        j = params.joint
        self.n = params.n_joints
        self.serial = not params.single_link_fingers
        self.s = np.array(j.closing_direction)
        self.iL = 1j * np.array(j.link_length_m)
        self.mis = -1j * self.s  # d(Q)/d(phi) = -i s (Q - P)
        self.base = np.array(j.base_x_m) + 1j * np.array(j.base_y_m)
        self.chain = np.array(params.chain)
        self.strict = self.chain - np.eye(self.n)  # links strictly upstream of l
        self.chain_T = self.chain.T.copy()
        self.fingers = params.fingers

    def frames(self, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Start point P of every link (= its joint) and its link vector e, complex."""
        if self.serial:
            e = self.iL * np.exp(self.mis * (self.chain @ phi))
            return self.base + self.strict @ e, e
        return self.base, self.iL * np.exp(self.mis * phi)

    def frames_many(self, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``frames`` of many configurations at once: ``phi`` is (n_joints, G), P and e are (n_joints, G)."""
        iL, mis, base = self.iL[:, None], self.mis[:, None], self.base[:, None]
        if self.serial:
            e = iL * np.exp(mis * (self.chain @ phi))
            return base + self.strict @ e, e
        return np.broadcast_to(base, phi.shape), iL * np.exp(mis * phi)

    def point_velocity(self, r: np.ndarray, omega: np.ndarray, P: np.ndarray) -> np.ndarray:
        """Velocity of the finger material point at Q_l = P_l + r_l (one point per link), complex."""
        if not self.serial:
            return self.mis * omega * r
        Q = P + r
        return self.mis * ((self.chain @ omega) * Q - self.chain @ (omega * P))

    def generalized_torque(self, F: np.ndarray, r: np.ndarray, P: np.ndarray) -> np.ndarray:
        """Joint torques of forces F (complex) acting on the fingers at Q_l = P_l + r_l:
        tau_j = F . dQ/dphi_j."""
        if not self.serial:
            return self.s * (F.conjugate() * r).imag
        Q = P + r
        cT = self.chain_T
        return self.s * (cT @ (F.conjugate() * Q) - (cT @ F).conjugate() * P).imag

    def polylines(self, phi: np.ndarray) -> list[np.ndarray]:
        """Per finger, the (m_i + 1, 2) points base, joints..., tip; for drawing."""
        P, e = self.frames(np.asarray(phi, dtype=float))
        out = []
        for f in self.fingers:
            idx = list(f.joint_indices)
            pts = [P[i] for i in idx] + [P[idx[-1]] + e[idx[-1]]]
            out.append(np.array([(z.real, z.imag) for z in pts]))
        return out


# ---- compiled kernels: the same geometry with planar vectors as (x, y) arrays --------------------------
# A finger's joints are consecutive, base first (params.parse_params), so the chain of link l is the joints
# first[l]..l and the links downstream of joint j are j..last[j]: ``chain_bounds`` gives both.
def chain_bounds(chain: np.ndarray) -> np.ndarray:
    """[first, last] per joint (int rows) of a chain matrix; ValueError if a chain is not consecutive."""
    n = chain.shape[0]
    out = np.zeros((2, n), dtype=np.int64)
    for lk in range(n):
        js = np.flatnonzero(chain[lk])
        ls = np.flatnonzero(chain[:, lk])
        if (
            js[-1] != lk
            or not np.array_equal(js, np.arange(js[0], lk + 1))
            or not np.array_equal(ls, np.arange(lk, ls[-1] + 1))
        ):
            raise ValueError(f"chain of link {lk} is not a consecutive run of joints ending at it")
        out[0, lk], out[1, lk] = js[0], ls[-1]
    return out


@kernel_of(Kinematics.frames)
@njit
def frames_kernel(
    phi: np.ndarray,
    s: np.ndarray,
    L: np.ndarray,
    base_x: np.ndarray,
    base_y: np.ndarray,
    bounds: np.ndarray,
    serial: bool,
    Px: np.ndarray,
    Py: np.ndarray,
    ex: np.ndarray,
    ey: np.ndarray,
) -> None:
    """``Kinematics.frames`` compiled: fills P (link start) and e (link vector) per link."""
    n = phi.size
    for lk in range(n):
        th = phi[lk]
        if serial:
            th = 0.0
            for j in range(bounds[0, lk], lk + 1):
                th += phi[j]
        ex[lk] = L[lk] * (s[lk] * math.sin(th))  # e = i L exp(-i s theta)
        ey[lk] = L[lk] * math.cos(th)
    for lk in range(n):
        px = base_x[lk]
        py = base_y[lk]
        if serial:
            for j in range(bounds[0, lk], lk):  # links strictly upstream
                px += ex[j]
                py += ey[j]
        Px[lk] = px
        Py[lk] = py


@kernel_of(Kinematics.point_velocity)
@njit
def point_velocity_kernel(
    rx: np.ndarray,
    ry: np.ndarray,
    omega: np.ndarray,
    Px: np.ndarray,
    Py: np.ndarray,
    s: np.ndarray,
    bounds: np.ndarray,
    serial: bool,
    vx: np.ndarray,
    vy: np.ndarray,
) -> None:
    """``Kinematics.point_velocity`` compiled: sum_j (-i s omega_j)(Q - P_j) at Q_l = P_l + r_l."""
    for lk in range(rx.size):
        if serial:
            w = 0.0
            ax = 0.0
            ay = 0.0
            for j in range(bounds[0, lk], lk + 1):
                w += omega[j]
                ax += omega[j] * Px[j]
                ay += omega[j] * Py[j]
            zx = w * (Px[lk] + rx[lk]) - ax
            zy = w * (Py[lk] + ry[lk]) - ay
        else:
            zx = omega[lk] * rx[lk]
            zy = omega[lk] * ry[lk]
        vx[lk] = s[lk] * zy  # -i s z
        vy[lk] = -s[lk] * zx


@kernel_of(Kinematics.generalized_torque)
@njit
def generalized_torque_kernel(
    Fx: np.ndarray,
    Fy: np.ndarray,
    rx: np.ndarray,
    ry: np.ndarray,
    Px: np.ndarray,
    Py: np.ndarray,
    s: np.ndarray,
    bounds: np.ndarray,
    serial: bool,
    tau: np.ndarray,
) -> None:
    """``Kinematics.generalized_torque`` compiled: tau_j = F . dQ/dphi_j over the links downstream of j."""
    for j in range(rx.size):
        if serial:
            a = 0.0
            sx = 0.0
            sy = 0.0
            for lk in range(j, bounds[1, j] + 1):
                a += Fx[lk] * (Py[lk] + ry[lk]) - Fy[lk] * (Px[lk] + rx[lk])
                sx += Fx[lk]
                sy += Fy[lk]
            tau[j] = s[j] * (a - (sx * Py[j] - sy * Px[j]))
        else:
            tau[j] = s[j] * (Fx[j] * ry[j] - Fy[j] * rx[j])
