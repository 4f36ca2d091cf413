"""Time integration over one sample with the inputs held (eq. 17); restarted at every sample.

Two methods:
- ``rk4`` (default): classical fixed-step Runge-Kutta, h = t_a / n_sub. The step is the smaller of
  ``integration.max_step_s`` and ``stability_safety / lambda_max``, where lambda_max is an upper estimate of
  the fastest rate of the linearised model (damping/inertia, hydraulic and contact stiffness/inertia,
  valve conductance/compliance, object contact/mass); RK4 is stable to h lambda ~ 2.8. Joint limits are
  enforced after every step (mechanics.project_limits). RK4 keeps the linear fluid invariant
  V_VB + sum V_A - V_pumped exactly (to round-off). tests/simulator/test_integration.py shows it agrees
  with scipy's Radau at tight tolerance. With a compiled plant (``Plant.compiled``, kernel.py) the same
  scheme runs as one compiled call per sample.
- ``scipy``: scipy.integrate.solve_ivp (Radau, rtol 1e-8) per sample; the reference, ~50x slower.
Any non-finite or runaway state raises SimulationError naming the state variable and the time.
"""

from __future__ import annotations

import math

import numpy as np

from .dynamics import Plant
from .errors import SimulationError
from .mechanics import project_limits, resting_on_stops

# beyond these magnitudes the state has run away (a blow-up that has not reached inf yet)
RUNAWAY_OMEGA_RAD_S = 1.0e5
RUNAWAY_SPEED_M_S = 1.0e3


def stiffness_rate(plant: Plant) -> float:
    """Upper estimate of |lambda| of the fastest mode, 1/s (see the module doc)."""
    p = plant.params
    j = p.joint
    # distance from each joint to its finger tip: contacts can act that far out
    tip = plant.kin.chain_T @ np.array(j.link_length_m)
    J = np.array(j.inertia_kg_m2)
    k_hyd = plant.D**2 / plant.C_A + plant.k_el
    rates = [float(np.max(plant.b / J))]
    G0 = plant.Kv / np.sqrt(np.sqrt(plant.dpl2))  # valve conductance in the laminar region
    rates.append(float(np.max(G0 * (plant.inv_C_A + plant.inv_C_VB)) + np.sum(G0) * plant.inv_C_VB))
    if plant.obj is not None:
        d_t = plant.law.damping_N_s_per_m
        k_t = plant.law.stiffness_N_per_m
        # the normal force acts with lever arm up to the tip; the tangential one nearly along the link
        # (lever ~ the half width), so only the normal stiffness/damping load the joint
        rates.append(float(np.max((plant.b + plant.d_F * tip**2) / J)))
        rates.append(float(np.max(np.sqrt((k_hyd + plant.k_F * tip**2) / J))))
        nf = len(p.fingers)
        # the support is a Coulomb contact in its rigid limit (no spring): no rate of its own
        rates.append((nf * (plant.d_F + d_t) + plant.d_F) * plant.inv_m)
        rates.append(math.sqrt((nf * (plant.k_F + k_t) + plant.k_F) * plant.inv_m))
    else:
        rates.append(float(np.max(np.sqrt(k_hyd / J))))
    return max(rates)


class Integrator:
    """Advances the plant state by one sample t_a with constant inputs."""

    def __init__(self, plant: Plant, sample_time_s: float) -> None:
        self.plant = plant
        self.t_a = sample_time_s
        ip = plant.params.integration
        self.method = ip.method
        self.rate = stiffness_rate(plant)
        h = min(ip.max_step_s, ip.stability_safety / self.rate, sample_time_s)
        self.n_sub = max(1, math.ceil(sample_time_s / h - 1e-9))
        self.h = sample_time_s / self.n_sub
        self.names = plant.layout.names(plant.params.joints)
        n = plant.n
        self._n = n

    def advance(self, x: np.ndarray, t0: float, u_P: float, g_V: np.ndarray) -> np.ndarray:
        """The state at t0 + t_a (a new array)."""
        compiled = self.plant.compiled
        if self.method == "rk4" and compiled is not None:
            x, ok = compiled.advance(x, u_P, g_V, self.n_sub, self.h, RUNAWAY_OMEGA_RAD_S, RUNAWAY_SPEED_M_S)
            if not ok:
                self.check(x, t0 + self.t_a)  # names the state
                raise SimulationError(f"t = {t0 + self.t_a:.6g} s: the state failed its check")
            return x
        x = self._advance_scipy(x, t0, u_P, g_V) if self.method == "scipy" else self._advance_rk4(x, u_P, g_V)
        self.check(x, t0 + self.t_a)
        return x

    def _advance_rk4(self, x: np.ndarray, u_P: float, g_V: np.ndarray) -> np.ndarray:
        f = self.plant.derivative
        h = self.h
        h2 = 0.5 * h
        h6 = h / 6.0
        n = self._n
        lo, hi = self.plant.lo, self.plant.hi
        x = x.copy()
        plant = self.plant
        i = plant.i_obj
        for _ in range(self.n_sub):
            st = resting_on_stops(x[:n], lo, hi)
            obj0 = tuple(x[i : i + 4].tolist())
            k1, aux = f(x, u_P, g_V, st, True)
            if plant.update_slip(aux, x):  # friction changed at this step's start: use the new one
                k1 = f(x, u_P, g_V, st)[0]
            k2 = f(x + h2 * k1, u_P, g_V, st)[0]
            k3 = f(x + h2 * k2, u_P, g_V, st)[0]
            k4, aux4 = f(x + h * k3, u_P, g_V, st, True)
            x += h6 * (k1 + 2.0 * (k2 + k3) + k4)
            # a slipping support whose friction reversed or stopped the object sticks again
            plant.support_stop(x, obj0, aux4[3] if aux4 is not None else 0.0, h)
            project_limits(x[:n], x[n : 2 * n], lo, hi)
        return x

    def _advance_scipy(self, x: np.ndarray, t0: float, u_P: float, g_V: np.ndarray) -> np.ndarray:
        from scipy.integrate import solve_ivp

        f = self.plant.derivative
        scale = np.abs(x) + 1.0
        n = self._n
        # absolute tolerances by kind: rad, rad/s, m^3, m, m/s
        atol = np.full(x.size, 1e-9)
        atol[2 * n : 3 * n + 2] = 1e-15
        # the friction's discrete state moves at the RK4 steps' boundaries, as in _advance_rk4, so the two
        # methods integrate one model and differ by their integration error only
        y = x.copy()
        i = self.plant.i_obj
        for m in range(self.n_sub):
            st = resting_on_stops(y[:n], self.plant.lo, self.plant.hi)
            obj0 = tuple(y[i : i + 4].tolist())
            self.plant.update_slip(f(y, u_P, g_V, st, True)[1], y)
            t = t0 + m * self.h
            sol = solve_ivp(
                lambda _t, z, st=st: f(z, u_P, g_V, st)[0],
                (t, t + self.h),
                y,
                method="Radau",
                rtol=1e-8,
                atol=np.minimum(atol, 1e-9 * scale),
            )
            if not sol.success:
                raise SimulationError(f"t = {t:.6g} s: solve_ivp failed: {sol.message}")
            y = sol.y[:, -1].copy()
            aux = f(y, u_P, g_V, st, True)[1]
            self.plant.support_stop(y, obj0, aux[3] if aux is not None else 0.0, self.h)
            project_limits(y[:n], y[n : 2 * n], self.plant.lo, self.plant.hi)
        return y

    def check_finite(self, x: np.ndarray, t: float) -> None:
        """SimulationError naming the first non-finite state variable."""
        if not np.isfinite(x).all():
            i = int(np.flatnonzero(~np.isfinite(x))[0])
            raise SimulationError(
                f"t = {t:.6g} s: state {self.names[i]} is {float(x[i])!r} (integration failed)"
            )

    def check(self, x: np.ndarray, t: float) -> None:
        """SimulationError naming the first non-finite or runaway state variable."""
        n = self._n
        self.check_finite(x, t)
        om = np.abs(x[n : 2 * n])
        if om.max() > RUNAWAY_OMEGA_RAD_S:
            i = n + int(np.argmax(om))
            raise SimulationError(
                f"t = {t:.6g} s: state {self.names[i]} = {x[i]:.3g} ran away (integration unstable)"
            )
        i = self.plant.i_obj + 2
        if abs(x[i]) > RUNAWAY_SPEED_M_S or abs(x[i + 1]) > RUNAWAY_SPEED_M_S:
            k = i if abs(x[i]) > abs(x[i + 1]) else i + 1
            raise SimulationError(
                f"t = {t:.6g} s: state {self.names[k]} = {x[k]:.3g} ran away (integration unstable)"
            )
