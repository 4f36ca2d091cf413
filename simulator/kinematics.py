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

import numpy as np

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
