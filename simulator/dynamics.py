"""The coupled hydraulic-mechanical plant (eqs. 13-16) with the object: state layout, derivative, energy.

State vector x (n joints, one link per joint):
    phi[n], omega[n]      joint angles and rates (eq. 13)
    V_A[n]                fluid volume in each actuator (eq. 15)
    V_VB                  fluid volume in the valve block (eq. 14)
    V_P                   volume delivered by the pump so far (bookkeeping only, dV_P/dt = V_P-dot)
    ox, oy, vx, vy        object position and velocity in the plane (WKS)
    s_f[n]                tangential deformation of each finger link contact's pad and object (the
                          friction spring's elongation; mapped back to |k_t s| <= mu F_n at each step)
    l_x, l_y              the distance the support contact has slipped along x and along y (path length)
Inputs held constant over a sample (eq. 17): u_P and the valve conductances u_V K_v.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .actuator import actuator_pressure, block_pressure, chamber_pressure, valve_block_pressure
from .contact_object import (
    FrictionLaw,
    ObjectSpec,
    contact_forces,
    finger_contacts,
    palm_force,
    reanchor,
    slip_direction,
    support_friction,
    update_slip,
)
from .errors import ParameterError
from .kinematics import Kinematics
from .mechanics import stop_reaction
from .params import GripperParams
from .pump import pump_flow
from .valves import valve_flow

if TYPE_CHECKING:
    from .kernel import CompiledPlant


@dataclass(frozen=True)
class Layout:
    """Slices of the state vector, and a name for every entry (for error messages)."""

    n: int

    @property
    def size(self) -> int:
        return 4 * self.n + 8

    def names(self, joints: tuple[str, ...]) -> list[str]:
        n = self.n
        out = [f"phi_rad[{j}]" for j in joints] + [f"omega_rad_per_s[{j}]" for j in joints]
        out += [f"V_A_m3[{j}]" for j in joints] + ["V_VB_m3", "V_pumped_m3"]
        out += ["object_x_m", "object_y_m", "object_vx_m_per_s", "object_vy_m_per_s"]
        out += [f"friction_spring_m[{j}]" for j in joints] + ["support_slip_x_m", "support_slip_y_m"]
        assert len(out) == 4 * n + 8
        return out


class Plant:
    """The continuous-time model x' = f(x, u) of gripper and object, vectorised over joints; after
    ``compile()`` also as compiled kernels (``compiled``, kernel.py)."""

    def __init__(self, params: GripperParams, obj: ObjectSpec | None) -> None:
        self.params = params
        self.obj = obj
        n = self.n = params.n_joints
        self.layout = Layout(n)
        j = params.joint
        self.kin = Kinematics(params)
        self.D = np.array(j.actuator_displacement_m3_per_rad)
        self.V0 = np.array(j.actuator_dead_volume_m3)
        self.C_A = np.array(j.actuator_compliance_m3_per_Pa)
        self.inv_C_A = 1.0 / self.C_A
        self.p_dead = self.V0 / self.C_A
        self.VB0 = params.valve_block.nominal_volume_m3
        self.C_VB = params.valve_block.compliance_m3_per_Pa
        self.inv_C_VB = 1.0 / self.C_VB
        self.Kv = np.array(params.valves.flow_coefficient_m3_per_s_per_sqrt_Pa)
        self.dpl2 = np.array(params.valves.laminar_pressure_Pa) ** 2
        self.M0 = np.array(j.return_preload_Nm)
        self.k_el = np.array(j.return_stiffness_Nm_per_rad)
        self.b = np.array(j.damping_Nm_s_per_rad)
        self.J = np.array(j.inertia_kg_m2)
        self.inv_J = 1.0 / self.J
        self.lo = np.array(j.min_angle_rad)
        self.hi = np.array(j.max_angle_rad)
        self.inv_L2 = 1.0 / np.array(j.link_length_m) ** 2
        self.pump = params.pump
        self.palm_enabled = params.palm.enabled
        self.palm_y = params.palm.y_m
        c = params.contact
        sp = params.support
        if obj is not None:
            self.r_eff = obj.radius_m + np.array(j.half_width_m)
            self.k_F = obj.k_F_N_per_m
            self.d_F = (
                c.normal_damping_N_s_per_m
                if obj.normal_damping_N_s_per_m is None
                else obj.normal_damping_N_s_per_m
            )
            self.law = FrictionLaw(
                c.mu_static if obj.mu_static is None else obj.mu_static,
                c.mu_dynamic if obj.mu_dynamic is None else obj.mu_dynamic,
                c.stick_velocity_m_per_s,
                c.tangential_stiffness_N_per_m,
                c.tangential_damping_N_s_per_m,
            )
            if self.law.mu_dynamic > self.law.mu_static:
                raise ParameterError(
                    f"object: finger friction mu_dynamic {self.law.mu_dynamic} exceeds "
                    f"mu_static {self.law.mu_static}"
                )
            self.m = obj.mass_kg
            self.inv_m = 1.0 / obj.mass_kg
            self.support_law = FrictionLaw(sp.mu_static, sp.mu_dynamic, c.stick_velocity_m_per_s, 0.0, 0.0)
            self.support_normal = obj.mass_kg * params.world.gravity_normal_m_per_s2 if sp.enabled else 0.0
            self.g_x, self.g_y = params.world.gravity_in_plane_m_per_s2
        i = 3 * n
        self.i_VB, self.i_VP, self.i_obj = i, i + 1, i + 2
        self.reset_slip()
        self.i_sf = i + 6
        self.i_ss = 4 * n + 6
        self.compiled: CompiledPlant | None = None

    def compile(self) -> None:
        """Run on the compiled kernels from now on (numba loaded: jit.load)."""
        from .kernel import CompiledPlant

        self.compiled = CompiledPlant(self)

    # -----------------------------------------------------------------------------------------------
    def reset_slip(self) -> None:
        """All contacts sticking (discrete friction state; see contact_object)."""
        self.slip_f = np.zeros(self.n, dtype=bool)
        self.slip_sup = False
        self.F_sup = (0.0, 0.0)  # the support's friction force at the last integration step's start
        self.slip_dir = (0.0, 0.0)  # the direction the support slides in over the current step
        if self.obj is not None:
            self.mu_f = np.full(self.n, self.law.mu_static)

    def update_slip(self, aux: tuple | None, x: np.ndarray) -> bool:
        """Stick/slip update of the finger contacts from the auxiliary output of ``derivative`` at the state
        ``x``, then their return map (``reanchor``: the springs of x limited in place to what the new
        friction holds); True if anything changed; the support breaks away here and sticks again in
        ``support_stop``."""
        if aux is None:
            return False
        Fn, f, vt, push, speed, F_sup, v_xy, push_xy = aux
        self.F_sup = F_sup
        changed = False
        if (
            self.support_normal > 0.0
            and not self.slip_sup
            and (push > self.support_law.mu_static * self.support_normal or speed > 0.0)
        ):
            self.slip_sup = changed = True  # breaks away, or it moves: a moving object slips
        if self.slip_sup:  # the direction for this step: friction is constant over it
            self.slip_dir = slip_direction(v_xy[0], v_xy[1], push_xy[0], push_xy[1])
            cap = self.support_law.mu_dynamic * self.support_normal
            self.F_sup = (-cap * self.slip_dir[0], -cap * self.slip_dir[1])
            changed = True
        sf = x[self.i_sf : self.i_sf + self.n]
        if Fn is None:  # no finger contact: nothing sticks, no pad stays deformed
            if self.slip_f.any():
                self.slip_f = np.zeros(self.n, dtype=bool)
                self.mu_f = np.full(self.n, self.law.mu_static)
                changed = True
            if sf.any():
                sf[:] = 0.0
                changed = True
            return changed
        new_f = update_slip(self.slip_f, Fn, f, vt, self.law)
        if (new_f != self.slip_f).any():
            self.slip_f = new_f
            self.mu_f = np.where(new_f, self.law.mu_dynamic, self.law.mu_static)
            changed = True
        s_new = reanchor(sf, Fn, self.mu_f, self.law.stiffness_N_per_m)
        if (s_new != sf).any():
            sf[:] = s_new
            changed = True
        return changed

    def initial_state(self) -> np.ndarray:
        """Fingers open on their stops, no fluid beyond the chambers' volume at 0 bar, object at rest."""
        n = self.n
        x = np.zeros(self.layout.size)
        x[:n] = np.clip(0.0, self.lo, self.hi)
        x[2 * n : 3 * n] = self.V0 + self.D * x[:n]
        x[self.i_VB] = self.VB0
        if self.obj is not None:
            x[self.i_obj] = self.obj.x_m
            x[self.i_obj + 1] = self.obj.y_m
        return x

    def pressures(self, x: np.ndarray) -> tuple[np.ndarray, float]:
        n = self.n
        p_A = actuator_pressure(x[2 * n : 3 * n], x[:n], self.V0, self.D, self.C_A)
        return p_A, valve_block_pressure(x[self.i_VB], self.VB0, self.C_VB)

    def derivative(
        self,
        x: np.ndarray,
        u_P: float,
        g_V: np.ndarray,
        stops: tuple[np.ndarray, np.ndarray] | None = None,
        want_aux: bool = False,
    ) -> tuple[np.ndarray, tuple | None]:
        """x' = f(x, u): eqs. 13-16 plus the object; ``g_V`` = u_V * K_v per valve.

        ``stops`` = (at lower stop, at upper stop) masks of the joints resting on a limit at the start of
        the integration step (None: no joint is); their stop reaction is applied (mechanics.py).
        With ``want_aux`` also returns what the stick/slip update needs (else None).
        """
        n = self.n
        phi = x[:n]
        om = x[n : 2 * n]
        p_A = chamber_pressure(x[2 * n : 3 * n], phi, self.D, self.inv_C_A, self.p_dead)  # eq. 16
        tail = x[self.i_VB : self.i_sf].tolist()  # V_VB, V_P, ox, oy, vx, vy as Python floats (fast scalars)
        p_VB = block_pressure(tail[0], self.VB0, self.inv_C_VB)  # eq. 16
        Q_V = valve_flow(g_V, p_VB - p_A, self.dpl2)  # eq. 15
        Q_P = pump_flow(u_P, p_VB, self.pump)  # eq. 14
        tau = p_A * self.D - self.M0 - self.k_el * phi - self.b * om  # eq. 13 without contact
        out = np.empty_like(x)
        aux = None
        if self.obj is not None:
            i = self.i_obj
            ox, oy, vx, vy = tail[2:6]
            Fn: np.ndarray | None
            f: np.ndarray | None
            vt: np.ndarray | None
            P, e = self.kin.frames(phi)
            r, nv, dist, delta = finger_contacts(P, e, self.inv_L2, self.r_eff, complex(ox, oy))
            if delta.max() > 0.0:
                vq = self.kin.point_velocity(r, om, P)
                F, Fn, f, vt, ds = contact_forces(
                    nv,
                    dist,
                    delta,
                    complex(vx, vy) - vq,
                    x[self.i_sf : self.i_sf + n],
                    self.mu_f,
                    self.k_F,
                    self.d_F,
                    self.law,
                )
                tau = tau - self.kin.generalized_torque(F, r, P)  # reaction on the finger
                Fs = complex(F.sum())
                fx, fy = Fs.real, Fs.imag
                out[self.i_sf : self.i_sf + n] = ds
            else:
                fx = fy = 0.0
                Fn = f = vt = None
                out[self.i_sf : self.i_sf + n] = 0.0
            out[self.i_ss : self.i_ss + 2] = 0.0  # the slip distance grows in support_stop
            if self.palm_enabled:
                fy += palm_force(oy, vy, self.obj.radius_m, self.palm_y, self.k_F, self.d_F)
            push = 0.0
            sfx = sfy = 0.0
            ax, ay = fx * self.inv_m + self.g_x, fy * self.inv_m + self.g_y
            if self.support_normal > 0.0:
                sl = self.support_law
                ux, uy = self.slip_dir
                sfx, sfy, push = support_friction(
                    fx + self.g_x * self.m,
                    fy + self.g_y * self.m,
                    ux,
                    uy,
                    self.slip_sup,
                    self.support_normal,
                    sl.mu_static,
                    sl.mu_dynamic,
                )
                if not self.slip_sup and push <= sl.mu_static * self.support_normal:
                    ax = ay = 0.0  # held in place: the constraint force does no work
                else:
                    ax, ay = (fx + sfx) * self.inv_m + self.g_x, (fy + sfy) * self.inv_m + self.g_y
            out[i : i + 4] = (vx, vy, ax, ay)
            if want_aux:
                aux = (
                    Fn,
                    f,
                    vt,
                    push,
                    math.hypot(vx, vy),
                    (sfx, sfy),
                    (vx, vy),
                    (fx + self.g_x * self.m, fy + self.g_y * self.m),
                )
        else:
            out[self.i_obj :] = 0.0
        out[:n] = om
        alpha = tau * self.inv_J  # eq. 13
        out[n : 2 * n] = alpha if stops is None else stop_reaction(alpha, stops[0], stops[1])
        out[2 * n : 3 * n] = Q_V  # eq. 15
        out[self.i_VB : self.i_obj] = (Q_P - float(Q_V.sum()), Q_P)  # eq. 14; pump bookkeeping
        return out, aux

    # -----------------------------------------------------------------------------------------------
    def _geometry(self, x: np.ndarray) -> tuple[np.ndarray, ...]:
        n = self.n
        i = self.i_obj
        P, e = self.kin.frames(x[:n])
        r, nv, dist, delta = finger_contacts(P, e, self.inv_L2, self.r_eff, complex(x[i], x[i + 1]))
        return P, r, nv, dist, delta

    def contact_state(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """True contact torque per joint (>0: the finger presses the object), contact per joint, F_n per link
        and the friction force F_t per link (on the object, along the contact tangent i*n; |F_t| <= mu F_n).

        A joint is in contact when its own link or a link downstream of it touches the object.
        """
        return self.sample_boundary(x, reset_springs=False)

    def support_stop(
        self, x: np.ndarray, obj0: tuple[float, float, float, float], push: float, h: float
    ) -> None:
        """After an integration step that took the object from ``obj0`` (x, y, vx, vy) to ``x``, with
        ``push`` the in-plane force on it at the step's last stage, h the step: where static friction
        holds the push, a slipping support whose friction reversed the velocity along the sliding
        direction stops the object where it came to rest (the velocity taken linear over the step), one
        slowed below the stick velocity stops where it is, and it sticks again (in place); the slip
        distance l_x, l_y grows by the step's displacement."""
        if self.obj is None or self.support_normal <= 0.0:
            return
        i, j = self.i_obj, self.i_ss
        sl = self.support_law
        vx, vy = x[i + 2], x[i + 3]
        if self.slip_sup and push <= sl.mu_static * self.support_normal:
            s0 = obj0[2] * self.slip_dir[0] + obj0[3] * self.slip_dir[1]
            s1 = vx * self.slip_dir[0] + vy * self.slip_dir[1]
            if s0 > 0.0 and s1 < 0.0:  # reversed within the step: it stopped at tau, the velocity ~linear
                tau = h * s0 / (s0 - s1)
                x[i] = obj0[0] + 0.5 * obj0[2] * tau
                x[i + 1] = obj0[1] + 0.5 * obj0[3] * tau
                x[i + 2] = x[i + 3] = 0.0
                self.slip_sup = False
            elif math.hypot(vx, vy) < sl.stick_velocity_m_per_s:
                x[i + 2] = x[i + 3] = 0.0
                self.slip_sup = False
        x[j] += abs(x[i] - obj0[0])
        x[j + 1] += abs(x[i + 1] - obj0[1])

    def sample_boundary(
        self, x: np.ndarray, reset_springs: bool = True
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """At a sample boundary: optionally (in place) relax the friction springs of links not in contact to
        zero and limit every spring to what static friction can hold (both only remove stored energy);
        then return ``contact_state``. One geometry evaluation serves both."""
        if reset_springs and self.compiled is not None:
            return self.compiled.sample_boundary(x)
        n = self.n
        zeros = np.zeros(n)
        if self.obj is None:
            return zeros, np.zeros(n, dtype=bool), zeros, zeros
        i = self.i_obj
        P, r, nv, dist, delta = self._geometry(x)
        touching = delta > 0.0
        any_touch = bool(touching.any())
        if reset_springs:
            sf = x[self.i_sf : self.i_sf + n]
            if any_touch:
                s_max = self.law.mu_static * self.k_F * np.maximum(delta, 0.0) / self.law.stiffness_N_per_m
                sf[:] = np.where(touching, np.minimum(np.maximum(sf, -s_max), s_max), 0.0)
            else:
                sf[:] = 0.0
            if self.slip_f.any():
                self.slip_f &= touching
                self.mu_f = np.where(self.slip_f, self.law.mu_dynamic, self.law.mu_static)
        if not any_touch:
            return zeros, touching, zeros, zeros
        vq = self.kin.point_velocity(r, x[n : 2 * n], P)
        F, Fn, f, *_ = contact_forces(
            nv,
            dist,
            delta,
            complex(x[i + 2], x[i + 3]) - vq,
            x[self.i_sf : self.i_sf + n],
            self.mu_f,
            self.k_F,
            self.d_F,
            self.law,
        )
        torque = self.kin.generalized_torque(F, r, P)
        joint_contact = touching if not self.kin.serial else (self.kin.chain_T @ touching.astype(float)) > 0.0
        cap = self.mu_f * Fn
        return torque, joint_contact, Fn, np.minimum(np.maximum(f, -cap), cap)

    def energy(self, x: np.ndarray) -> float:
        """Stored + kinetic energy, J (for the passivity tests). Friction springs count while in contact."""
        n = self.n
        phi, om = x[:n], x[n : 2 * n]
        p_A, p_VB = self.pressures(x)
        e = 0.5 * float(np.sum(self.J * om * om))
        e += float(np.sum(self.M0 * phi + 0.5 * self.k_el * phi * phi))
        e += 0.5 * float(np.sum(self.C_A * p_A * p_A)) + 0.5 * self.C_VB * p_VB * p_VB
        if self.obj is not None:
            i = self.i_obj
            ox, oy, vx, vy = x[i : i + 4]
            m = self.obj.mass_kg
            e += 0.5 * m * (vx * vx + vy * vy) - m * (self.g_x * ox + self.g_y * oy)
            delta = self._geometry(x)[-1]
            touching = delta > 0.0
            sf = x[self.i_sf : self.i_sf + n]
            e += 0.5 * self.k_F * float(np.sum(np.where(touching, delta * delta, 0.0)))
            e += 0.5 * self.law.stiffness_N_per_m * float(np.sum(np.where(touching, sf * sf, 0.0)))
            if self.params.palm.enabled:
                dp = self.obj.radius_m - (oy - self.params.palm.y_m)
                if dp > 0.0:
                    e += 0.5 * self.k_F * dp * dp
        return e
