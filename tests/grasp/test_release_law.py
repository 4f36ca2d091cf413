"""The controller's release law (simulator/controller.py): with a pull-away torque reference (M_ref < 0,
Table I phases 4 and 5) the position loop may open a joint but never close it onto the object."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from simulator.controller import Controller
from simulator.params import load_params


def _controller(opens_only: bool) -> Controller:
    p = load_params("two-finger")
    ctrl = replace(p.controller, pull_away_opens_only=opens_only)
    return Controller(ctrl, "binary", p.sample_time_s, np.zeros(2), np.full(2, math.pi / 2))


def test_pull_away_never_closes() -> None:
    # no contact, both references 3 deg beyond the finger (phase 5 starting at phi_r[k_RC]), M_ref < 0
    phi, ref = np.radians([16.6, 16.6]), np.radians([19.6, 19.6])
    no_contact, M_rel = np.zeros(2, dtype=bool), np.array([-0.01, -0.01])
    cmd = _controller(True).command(phi, np.zeros(2), no_contact, ref, M_rel)
    assert cmd.u_P == 0.0
    assert not cmd.u_V.any()  # waits: valves shut, pump off
    # the same demand with M_ref = 0 (phase 1) closes: e = 3 deg / 10 deg = 0.3 > the 0.05 dead band
    cmd = _controller(True).command(phi, np.zeros(2), no_contact, ref, np.zeros(2))
    assert cmd.u_P > 0.0
    assert cmd.u_V.tolist() == [1.0, 1.0]
    # and the old law closed under a pull-away reference too
    assert _controller(False).command(phi, np.zeros(2), no_contact, ref, M_rel).u_P > 0.0


def test_pull_away_still_opens() -> None:
    # reference 3 deg below the finger: it opens (pump out) whatever the torque reference
    phi, ref = np.radians([16.6, 16.6]), np.radians([13.6, 13.6])
    cmd = _controller(True).command(phi, np.zeros(2), np.zeros(2, dtype=bool), ref, np.array([-0.01, -0.01]))
    assert cmd.u_P < 0.0
    assert cmd.u_V.tolist() == [1.0, 1.0]
