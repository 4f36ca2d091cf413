"""A synthetic ramp plan whose markers and references can be computed by hand (integer values, exact).

k = 1..30 (the paper counts samples from 1; row k - 1 of the arrays):
  phi_r[k] = k - 1 for k <= 11 (0..10), 10 for 11 <= k <= 20, 10 - (k - 20) for k >= 21 (9..0)
  M_r[k]   = 0 for k <= 7, k - 7 for 8 <= k <= 12 (1..5), 5 for 13 <= k <= 20, 5 - 2 (k - 20) for k >= 21
so k_PC = 8 (eq. 1: first M_r > 0) and k_PDE = 21 (eq. 2: phi_r[21] = 9 < phi_r[20] = 10) for every joint.
M_hold = 0.5, M_release = -0.25, t_a = 0.1 s, t_wait = 1.0 s = 10 samples.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from petrigrasp.dsl import load_grasp
from petrigrasp.grasp import Coordinator
from petrigrasp.model import Net
from petrigrasp.model.rules import Rules

ROOT = Path(__file__).resolve().parents[2]
K_MAX = 30
PARAMS = {"M_hold": 0.5, "M_release": -0.25}


def ramp_phi(k: int) -> float:
    return float(k - 1 if k <= 11 else 10 if k <= 20 else 10 - (k - 20))


def ramp_M(k: int) -> float:
    return float(0 if k <= 7 else k - 7 if k <= 12 else 5 if k <= 20 else 5 - 2 * (k - 20))


def plan(n_joints: int) -> tuple[np.ndarray, np.ndarray]:
    phi = np.array([[ramp_phi(k)] * n_joints for k in range(1, K_MAX + 1)])
    M = np.array([[ramp_M(k)] * n_joints for k in range(1, K_MAX + 1)])
    return phi, M


def load_paper_net() -> tuple[Net, Rules]:
    net, rules = load_grasp(ROOT / "nets" / "grasp.pn")
    assert rules is not None
    return net, rules


def make(net: Net, rules: Rules, joints: tuple[str, ...] | None = None, **kw: object) -> Coordinator:
    joints = joints or net.joints
    phi, M = plan(len(joints))
    return Coordinator(net, rules, phi, M, joints, 0.1, kw.pop("params", PARAMS), **kw)  # type: ignore[arg-type]


def run(c: Coordinator, contact: Callable[[int], tuple[bool, ...]]) -> list:
    """Drive k = 1..K_MAX with contact(k) -> tuple of bools; return the References."""
    return [c.step(contact(k)) for k in range(1, K_MAX + 1)]
