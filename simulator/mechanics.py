"""Finger mechanics (eq. 13): joint accelerations with damping, elastic return and hard joint limits.

J phi'' = p_A D - (M_0 + k_el phi) - b phi' + tau_contact (tau_contact < 0 when the object pushes back).
The joint limits (0 and 90 degrees for this hand) are rigid stops, not stiff springs: a joint resting on
a stop and pushed into it gets zero acceleration (the stop's reaction does no work), and a joint that
arrives at a stop during an integration step is put back on it with its inward velocity removed (a
perfectly inelastic impact, which can only dissipate). So the limits hold exactly and cost no step size.
"""

from __future__ import annotations

import numpy as np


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
