"""Model-based contact detection and joint-torque estimation (the paper uses ref. [23]; no sensors).

From the measured joint angles and actuator pressures only, the free-motion model of eq. 13 says what
the actuator torque is spent on; the rest is the contact torque. Sampled angles cannot give the
acceleration reliably (the hydraulic mode rings at ~20 Hz, t_a = 10 ms), so the residual is the torque
balance integrated over the last sample interval (a discrete generalized-momentum observer):
    M_est[k] = [ t_a (G[k] + G[k-1]) / 2 - b (phi[k] - phi[k-1]) - J (w[k] - w[k-1]) ] / t_a,
    G = p_A D - (M_0 + k_el phi),   w[k] = (phi[k] - phi[k-1]) / t_a,
the mean contact torque of the interval (> 0 when pressing): the damping term is integrated exactly and
the inertia enters only through a velocity change, which J (tiny) makes harmless. In free motion it stays
within ~4 mNm even under full-range steps (the instantaneous form with a second difference: ~13 mNm).
Contact is declared when the residual has been above ``on_threshold_Nm`` for ``debounce_samples``
consecutive samples and released when it has been below ``off_threshold_Nm`` as long (hysteresis +
debouncing). Near the closed stop the stop's reaction is indistinguishable from contact, so the
residual is not used for detection within ``limit_margin_deg`` of it. Latency: a finger closing at the
plan's speed (40 deg/s) or faster is detected within DETECTION_LATENCY_SAMPLES of the first sample with
geometric contact; a slower, gentler touch is detected within debounce_samples + 1 samples of the first
sample whose true contact torque exceeds ``on_threshold_Nm`` (both tested).
With ``per_finger`` every joint reports its finger's contact: contact as soon as one of the finger's
joints detects it. A contact force loads every joint upstream of the touching link, the base joint with
the longest lever; a distal joint of a multi-link finger sees only forces on its own short link, close
to its axis (1-4 mNm in the five-finger grasp of the planned object, below any threshold its residual's
noise allows). The coordination asks whether the finger touches, so the finger's contact is what a
joint reports. The torque estimate stays per joint.
Ideal sensing (``contact_sensing="ideal"``) bypasses all this and reports the true contact and torque.
"""

from __future__ import annotations

import numpy as np

from .jit import kernel_of, njit
from .params import DetectionParams

DETECTION_LATENCY_SAMPLES = 4  # stated bound: detection within this many samples of the true contact


class ContactDetector:
    def __init__(
        self,
        params: DetectionParams,
        displacement: np.ndarray,
        preload: np.ndarray,
        stiffness: np.ndarray,
        damping: np.ndarray,
        inertia: np.ndarray,
        hi: np.ndarray,
        sample_time_s: float,
        finger_index: np.ndarray | None = None,
    ) -> None:
        self.p = params
        self.D = displacement
        self.M0 = preload
        self.k_el = stiffness
        self.b = damping
        self.J = inertia
        self.hi = hi
        self.t_a = sample_time_s
        self.finger = np.asarray(finger_index if finger_index is not None else np.arange(displacement.size))
        n = displacement.size
        self.contact = np.zeros(n, dtype=bool)
        self.count = np.zeros(n, dtype=int)
        self.phi_prev = np.zeros(n)
        self.w_prev = np.zeros(n)
        self.G_prev = np.zeros(n)

    def kernel_constants(self) -> tuple[object, ...]:
        """The model and thresholds in ``detect_kernel``'s argument order (after ``phi`` and ``p_A``)."""
        p = self.p
        return (
            self.D,
            self.M0,
            self.k_el,
            self.b,
            self.J,
            self.hi,
            p.on_threshold_Nm,
            p.off_threshold_Nm,
            p.debounce_samples,
            p.limit_margin_rad,
            self.t_a,
        )

    def kernel_state(self) -> list[np.ndarray]:
        """Copies of the state ``detect_kernel`` advances in place, in its argument order."""
        return [
            self.contact.copy(),
            self.count.copy(),
            self.phi_prev.copy(),
            self.w_prev.copy(),
            self.G_prev.copy(),
        ]

    def reset(self, phi: np.ndarray, p_A: np.ndarray) -> None:
        self.contact = np.zeros(phi.size, dtype=bool)
        self.count = np.zeros(phi.size, dtype=int)
        self.phi_prev = phi.copy()
        self.w_prev = np.zeros(phi.size)
        self.G_prev = p_A * self.D - (self.M0 + self.k_el * phi)

    def update(self, phi: np.ndarray, p_A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(contact, M_est) at this sample from the measured phi and p_A."""
        dphi = phi - self.phi_prev
        w = dphi / self.t_a
        G = p_A * self.D - (self.M0 + self.k_el * phi)
        M_est = 0.5 * (G + self.G_prev) - (self.b * dphi + self.J * (w - self.w_prev)) / self.t_a
        self.phi_prev = phi.copy()
        self.w_prev = w
        self.G_prev = G
        usable = phi < self.hi - self.p.limit_margin_rad
        r = np.where(usable, M_est, 0.0)
        # count consecutive samples that argue for the other state; switch after debounce_samples
        against = np.where(self.contact, r < self.p.off_threshold_Nm, r > self.p.on_threshold_Nm)
        self.count = np.where(against, self.count + 1, 0)
        switch = self.count >= self.p.debounce_samples
        self.contact = np.where(switch, ~self.contact, self.contact)
        self.count = np.where(switch, 0, self.count)
        if self.p.per_finger:
            touching = np.zeros(int(self.finger.max()) + 1, dtype=bool)
            np.logical_or.at(touching, self.finger, self.contact)
            return touching[self.finger], M_est
        return self.contact.copy(), M_est


@kernel_of(ContactDetector.update)
@njit
def detect_kernel(
    phi: np.ndarray,
    p_A: np.ndarray,
    D: np.ndarray,
    M0: np.ndarray,
    k_el: np.ndarray,
    b: np.ndarray,
    J: np.ndarray,
    hi: np.ndarray,
    on: float,
    off: float,
    debounce: int,
    margin: float,
    t_a: float,
    contact: np.ndarray,
    count: np.ndarray,
    phi_prev: np.ndarray,
    w_prev: np.ndarray,
    G_prev: np.ndarray,
    M_est: np.ndarray,
) -> None:
    """``ContactDetector.update`` compiled: the detector's state arrays (contact, count, phi_prev, w_prev,
    G_prev) in place, M_est filled."""
    for j in range(phi.size):
        dphi = phi[j] - phi_prev[j]
        w = dphi / t_a
        G = p_A[j] * D[j] - (M0[j] + k_el[j] * phi[j])
        m = 0.5 * (G + G_prev[j]) - (b[j] * dphi + J[j] * (w - w_prev[j])) / t_a
        M_est[j] = m
        phi_prev[j] = phi[j]
        w_prev[j] = w
        G_prev[j] = G
        r = m if phi[j] < hi[j] - margin else 0.0
        against = r < off if contact[j] else r > on
        count[j] = count[j] + 1 if against else 0
        if count[j] >= debounce:
            contact[j] = not contact[j]
            count[j] = 0


@kernel_of(ContactDetector.update)
@njit
def finger_contact_kernel(contact: np.ndarray, finger: np.ndarray, out: np.ndarray) -> None:
    """The per-finger report of ``ContactDetector.update`` compiled: out[j] is whether any joint of joint
    j's finger (``finger`` the finger index per joint) detects contact."""
    touching = np.zeros(finger.max() + 1, dtype=np.bool_)
    for j in range(contact.size):
        touching[finger[j]] = touching[finger[j]] or contact[j]
    for j in range(contact.size):
        out[j] = touching[finger[j]]
