"""Finger mechanics (eq. 13): joint accelerations with damping, elastic return and hard joint limits.

J phi'' = p_A D - (M_0 + k_el phi) - b phi' + tau_contact (tau_contact < 0 when the object pushes back).
The joint limits (0 and 90 degrees for this hand) are rigid stops, not stiff springs: a joint resting on
a stop and pushed into it gets zero acceleration (the stop's reaction does no work), and a joint that
arrives at a stop during an integration step is put back on it with its inward velocity removed (a
perfectly inelastic impact, which can only dissipate). So the limits hold exactly and cost no step size.
"""

from __future__ import annotations

import numpy as np

from .jit import kernel_of, njit


def stop_reaction(alpha: np.ndarray, at_lo: np.ndarray, at_hi: np.ndarray) -> np.ndarray:
    """phi'' with the stop reaction: a joint resting on a limit and pushed into it does not accelerate."""
    return np.where((at_lo & (alpha < 0.0)) | (at_hi & (alpha > 0.0)), 0.0, alpha)


def resting_on_stops(phi: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Masks of joints on their lower/upper stop, or None if no joint is (the common case, cheap)."""
    at_lo = phi <= lo
    at_hi = phi >= hi
    if at_lo.any() or at_hi.any():
        return at_lo, at_hi
    return None


def project_limits(phi: np.ndarray, omega: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> bool:
    """In place: put joints that passed a limit back on it and remove their outward velocity.

    Returns True if anything changed.
    """
    below = phi < lo
    above = phi > hi
    if not (below.any() or above.any()):
        return False
    phi[below] = lo[below]
    phi[above] = hi[above]
    omega[below] = np.maximum(omega[below], 0.0)
    omega[above] = np.minimum(omega[above], 0.0)
    return True


@kernel_of(stop_reaction)
@njit
def stop_reaction_kernel(alpha: float, at_lo: bool, at_hi: bool) -> float:
    """``stop_reaction`` of one joint, compiled."""
    return 0.0 if (at_lo and alpha < 0.0) or (at_hi and alpha > 0.0) else alpha


@kernel_of(resting_on_stops)
@njit
def resting_on_stops_kernel(
    phi: np.ndarray, lo: np.ndarray, hi: np.ndarray, at_lo: np.ndarray, at_hi: np.ndarray
) -> bool:
    """``resting_on_stops`` compiled: fills the masks, True if any joint rests on a stop."""
    any_stop = False
    for j in range(lo.size):
        at_lo[j] = phi[j] <= lo[j]
        at_hi[j] = phi[j] >= hi[j]
        any_stop = any_stop or at_lo[j] or at_hi[j]
    return any_stop


@kernel_of(project_limits)
@njit
def project_limits_kernel(phi: np.ndarray, omega: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
    """``project_limits`` compiled (in place)."""
    for j in range(lo.size):
        if phi[j] < lo[j]:
            phi[j] = lo[j]
            omega[j] = max(omega[j], 0.0)
        elif phi[j] > hi[j]:
            phi[j] = hi[j]
            omega[j] = min(omega[j], 0.0)
