"""The compiled plant: the right-hand side of dynamics.Plant (eqs. 13-16 with the object), the RK4 step
over a whole sample (all sub-steps, the stick/slip updates and the joint stops inside one call), the sample
boundary, and Gripper.step as one call (controller, sample, boundary, measurement, detection), composed
from the kernels beside each component (pump, valves, actuator, mechanics, kinematics, contact_object,
controller, detection).

It is the numpy path's arithmetic, reordered only where numpy's vector calls group it differently
(tests/simulator/test_kernel.py and tests/grasp/test_kernel_paths.py bound the difference). The
parameters are packed once per plant into ``pj`` (a row per per-joint quantity, named by ``PJ``), ``ps``
(the scalars, named by ``PS``) and ``links`` (kinematics.chain_bounds). The state stays its owners': the
Plant's friction state (``slip_f``, ``mu_f``, ``slip_sup``, ``F_sup``), the Controller's integral and
direction and the ContactDetector's arrays are read and written back around each call, so both paths share
one state and one reset.
"""

from __future__ import annotations

import math
from enum import auto
from typing import TYPE_CHECKING, Any

import numpy as np

from .actuator import (
    actuator_pressure_kernel,
    block_pressure_kernel,
    chamber_pressure_kernel,
    valve_block_pressure_kernel,
)
from .contact_object import (
    contact_force_kernel,
    finger_contacts_kernel,
    palm_force_kernel,
    reanchor_kernel,
    slip_direction_kernel,
    support_friction_kernel,
    update_slip_kernel,
)
from .controller import command_kernel
from .detection import detect_kernel, finger_contact_kernel
from .jit import SOURCE_DIGEST, Fields, composed, njit
from .kinematics import chain_bounds, frames_kernel, generalized_torque_kernel, point_velocity_kernel
from .mechanics import project_limits_kernel, resting_on_stops_kernel, stop_reaction_kernel
from .pump import pump_flow_kernel
from .valves import valve_flow_kernel

if TYPE_CHECKING:
    from .controller import Controller
    from .detection import ContactDetector
    from .dynamics import Plant
    from .integrator import Integrator


class PJ(Fields):
    """Rows of ``pj``, one value per joint."""

    D = auto()
    INV_CA = auto()
    P_DEAD = auto()
    DPL2 = auto()
    M0 = auto()
    K_EL = auto()
    B = auto()
    INV_J = auto()
    LO = auto()
    HI = auto()
    S = auto()
    L = auto()
    BX = auto()
    BY = auto()
    INV_L2 = auto()
    R_EFF = auto()
    V0 = auto()
    C_A = auto()
    J_ = auto()
    KV = auto()


class PS(Fields):
    """Entries of ``ps``, the plant's scalars."""

    VB0 = auto()
    INV_CVB = auto()
    C_VB = auto()
    Q_MAX = auto()
    P_MAX = auto()
    P_MIN = auto()
    HAS_OBJ = auto()
    K_F = auto()
    D_F = auto()
    MU_S = auto()
    MU_D = auto()
    V_STICK = auto()
    K_T = auto()
    C_T = auto()
    INV_M = auto()
    G_X = auto()
    G_Y = auto()
    SUP_N = auto()
    SUP_MU_S = auto()
    SUP_MU_D = auto()
    MASS = auto()
    PALM_ON = auto()
    PALM_Y = auto()
    RADIUS = auto()
    SERIAL = auto()


N_PJ = len(PJ)
N_PS = len(PS)


class W(Fields):
    """Rows of the per-joint workspace ``w``."""

    PX = auto()
    PY = auto()
    EX = auto()
    EY = auto()
    RX = auto()
    RY = auto()
    NX = auto()
    NY = auto()
    DIST = auto()
    DELTA = auto()
    VX = auto()
    VY = auto()
    FX = auto()
    FY = auto()
    TAU = auto()
    GT = auto()
    FN = auto()
    F = auto()
    VT = auto()


class FO(Fields):
    """Rows of gripper_step's float outputs ``fo``."""

    PHI = auto()
    OMEGA = auto()
    TORQUE = auto()
    M_EST = auto()
    VALVE = auto()
    P_A = auto()
    PHI_REF = auto()
    M_REF = auto()
    FORCE = auto()
    FRICTION = auto()


class BO(Fields):
    """Rows of gripper_step's boolean outputs ``bo``."""

    CONTACT = auto()
    TRUE = auto()
    MODE = auto()


class CFG(Fields):
    """Entries of gripper_step's constants ``cfg``."""

    IDEAL = auto()
    ON = auto()
    OFF = auto()
    DEBOUNCE = auto()
    MARGIN = auto()
    T_A = auto()
    N_SUB = auto()
    H = auto()
    OMEGA_MAX = auto()
    SPEED_MAX = auto()
    PER_FINGER = auto()


N_W = len(W)
N_FO = len(FO)
N_BO = len(BO)
N_CFG = len(CFG)


def pack(plant: Plant) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(pj, ps, links: kinematics.chain_bounds) of a plant, filled field by field by name (the object's
    fields stay zero without an object)."""
    p = plant.params
    j = p.joint
    kin = plant.kin
    joint: dict[PJ, Any] = {
        PJ.D: plant.D,
        PJ.INV_CA: plant.inv_C_A,
        PJ.P_DEAD: plant.p_dead,
        PJ.DPL2: plant.dpl2,
        PJ.M0: plant.M0,
        PJ.K_EL: plant.k_el,
        PJ.B: plant.b,
        PJ.INV_J: plant.inv_J,
        PJ.LO: plant.lo,
        PJ.HI: plant.hi,
        PJ.S: kin.s,
        PJ.L: j.link_length_m,
        PJ.BX: j.base_x_m,
        PJ.BY: j.base_y_m,
        PJ.INV_L2: plant.inv_L2,
        PJ.V0: plant.V0,
        PJ.C_A: plant.C_A,
        PJ.J_: plant.J,
        PJ.KV: plant.Kv,
    }
    scalar: dict[PS, Any] = {
        PS.VB0: plant.VB0,
        PS.INV_CVB: plant.inv_C_VB,
        PS.C_VB: plant.C_VB,
        PS.Q_MAX: p.pump.max_flow_m3_per_s,
        PS.P_MAX: p.pump.max_pressure_Pa,
        PS.P_MIN: p.pump.min_pressure_Pa,
        PS.SERIAL: kin.serial,
    }
    if plant.obj is not None:
        law, sl = plant.law, plant.support_law
        joint[PJ.R_EFF] = plant.r_eff
        scalar.update(
            {
                PS.HAS_OBJ: 1.0,
                PS.K_F: plant.k_F,
                PS.D_F: plant.d_F,
                PS.MU_S: law.mu_static,
                PS.MU_D: law.mu_dynamic,
                PS.V_STICK: law.stick_velocity_m_per_s,
                PS.K_T: law.stiffness_N_per_m,
                PS.C_T: law.damping_N_s_per_m,
                PS.INV_M: plant.inv_m,
                PS.G_X: plant.g_x,
                PS.G_Y: plant.g_y,
                PS.SUP_N: plant.support_normal,
                PS.SUP_MU_S: sl.mu_static,
                PS.SUP_MU_D: sl.mu_dynamic,
                PS.MASS: plant.obj.mass_kg,
                PS.PALM_ON: plant.palm_enabled,
                PS.PALM_Y: plant.palm_y,
                PS.RADIUS: plant.obj.radius_m,
            }
        )
    pj = np.zeros((N_PJ, plant.n))
    for row, values in joint.items():
        pj[row] = values
    ps = np.zeros(N_PS)
    for field, value in scalar.items():
        ps[field] = value
    return pj, ps, chain_bounds(np.asarray(p.chain))


@composed
@njit
def rhs(
    x: np.ndarray,
    u_P: float,
    g_V: np.ndarray,
    at_lo: np.ndarray,
    at_hi: np.ndarray,
    pj: np.ndarray,
    ps: np.ndarray,
    links: np.ndarray,
    mu_f: np.ndarray,
    sup: np.ndarray,
    out: np.ndarray,
    w: np.ndarray,
    aux: np.ndarray,
) -> bool:
    """x' = f(x, u) into ``out`` (Plant.derivative with the stop masks; sup = [slipping, friction x, y,
    slip direction x, y]); fills the friction rows of ``w`` and aux = (the push on the support, object
    speed, the support's friction x, y, object velocity x, y, push x, y) for the stick/slip update.
    Returns whether any link touches the object."""
    n = pj.shape[1]
    i_vb = 3 * n
    i_obj = i_vb + 2
    i_sf = i_vb + 6
    i_ss = 4 * n + 6
    p_VB = block_pressure_kernel(x[i_vb], ps[PS.VB0], ps[PS.INV_CVB])  # eq. 16
    q_valves = 0.0
    tau = w[W.TAU]
    for j in range(n):
        phi = x[j]
        p_A = chamber_pressure_kernel(
            x[2 * n + j], phi, pj[PJ.D, j], pj[PJ.INV_CA, j], pj[PJ.P_DEAD, j]
        )  # eq. 16
        q = valve_flow_kernel(g_V[j], p_VB - p_A, pj[PJ.DPL2, j])  # eq. 15
        out[2 * n + j] = q
        q_valves += q
        # eq. 13, no contact
        tau[j] = p_A * pj[PJ.D, j] - pj[PJ.M0, j] - pj[PJ.K_EL, j] * phi - pj[PJ.B, j] * x[n + j]
    q_pump = pump_flow_kernel(u_P, p_VB, ps[PS.Q_MAX], ps[PS.P_MAX], ps[PS.P_MIN])  # eq. 14
    touching = False
    if ps[PS.HAS_OBJ] != 0.0:
        serial = ps[PS.SERIAL] != 0.0
        ox, oy, vx, vy = x[i_obj], x[i_obj + 1], x[i_obj + 2], x[i_obj + 3]
        frames_kernel(
            x[:n], pj[PJ.S], pj[PJ.L], pj[PJ.BX], pj[PJ.BY], links, serial, w[W.PX], w[W.PY], w[W.EX], w[W.EY]
        )
        deepest = finger_contacts_kernel(
            w[W.PX],
            w[W.PY],
            w[W.EX],
            w[W.EY],
            pj[PJ.INV_L2],
            pj[PJ.R_EFF],
            ox,
            oy,
            w[W.RX],
            w[W.RY],
            w[W.NX],
            w[W.NY],
            w[W.DIST],
            w[W.DELTA],
        )
        fx = 0.0
        fy = 0.0
        if deepest > 0.0:
            touching = True
            point_velocity_kernel(
                w[W.RX], w[W.RY], x[n : 2 * n], w[W.PX], w[W.PY], pj[PJ.S], links, serial, w[W.VX], w[W.VY]
            )
            for lk in range(n):
                if w[W.DELTA, lk] <= 0.0:  # no force, and a contact without F_n cannot slip
                    w[W.FX, lk] = w[W.FY, lk] = w[W.FN, lk] = w[W.F, lk] = w[W.VT, lk] = 0.0
                    out[i_sf + lk] = 0.0
                    continue
                Fx, Fy, Fn, f, vt, ds = contact_force_kernel(
                    w[W.NX, lk],
                    w[W.NY, lk],
                    w[W.DIST, lk],
                    w[W.DELTA, lk],
                    vx - w[W.VX, lk],
                    vy - w[W.VY, lk],
                    x[i_sf + lk],
                    mu_f[lk],
                    ps[PS.K_F],
                    ps[PS.D_F],
                    ps[PS.K_T],
                    ps[PS.C_T],
                )
                w[W.FX, lk], w[W.FY, lk], w[W.FN, lk], w[W.F, lk], w[W.VT, lk] = Fx, Fy, Fn, f, vt
                out[i_sf + lk] = ds
                fx += Fx
                fy += Fy
            generalized_torque_kernel(
                w[W.FX], w[W.FY], w[W.RX], w[W.RY], w[W.PX], w[W.PY], pj[PJ.S], links, serial, w[W.GT]
            )
            for j in range(n):
                tau[j] -= w[W.GT, j]  # the object's reaction on the finger
        else:
            for lk in range(n):
                out[i_sf + lk] = 0.0
                w[W.FN, lk] = w[W.F, lk] = w[W.VT, lk] = 0.0
        out[i_ss] = out[i_ss + 1] = 0.0  # the slip distance grows in advance, after the step
        if ps[PS.PALM_ON] != 0.0:
            fy += palm_force_kernel(oy, vy, ps[PS.RADIUS], ps[PS.PALM_Y], ps[PS.K_F], ps[PS.D_F])
        push = 0.0
        sfx = sfy = 0.0
        ax = fx * ps[PS.INV_M] + ps[PS.G_X]
        ay = fy * ps[PS.INV_M] + ps[PS.G_Y]
        pfx = fx + ps[PS.G_X] * ps[PS.MASS]
        pfy = fy + ps[PS.G_Y] * ps[PS.MASS]
        slip_sup = sup[0] != 0.0
        if ps[PS.SUP_N] > 0.0:
            sfx, sfy, push = support_friction_kernel(
                pfx, pfy, sup[3], sup[4], slip_sup, ps[PS.SUP_N], ps[PS.SUP_MU_S], ps[PS.SUP_MU_D]
            )
            if not slip_sup and push <= ps[PS.SUP_MU_S] * ps[PS.SUP_N]:
                ax = ay = 0.0  # held in place
            else:
                ax = (fx + sfx) * ps[PS.INV_M] + ps[PS.G_X]
                ay = (fy + sfy) * ps[PS.INV_M] + ps[PS.G_Y]
        out[i_obj] = vx
        out[i_obj + 1] = vy
        out[i_obj + 2] = ax
        out[i_obj + 3] = ay
        aux[0] = push
        aux[1] = math.hypot(vx, vy)
        aux[2] = sfx
        aux[3] = sfy
        aux[4] = vx
        aux[5] = vy
        aux[6] = pfx
        aux[7] = pfy
    else:
        for i in range(i_obj, x.size):
            out[i] = 0.0
    for j in range(n):
        out[j] = x[n + j]
        out[n + j] = stop_reaction_kernel(tau[j] * pj[PJ.INV_J, j], at_lo[j], at_hi[j])  # eq. 13
    out[i_vb] = q_pump - q_valves  # eq. 14
    out[i_vb + 1] = q_pump  # pump bookkeeping
    return touching


@composed
@njit
def update_slip(
    touching: bool,
    w: np.ndarray,
    aux: np.ndarray,
    ps: np.ndarray,
    slip_f: np.ndarray,
    mu_f: np.ndarray,
    sup: np.ndarray,
    x: np.ndarray,
) -> bool:
    """Plant.update_slip: the support's break-away and slip direction (sup as in ``advance``), the
    stick/slip of each finger contact from the last ``rhs`` and the return map of its spring in x
    (``reanchor_kernel``); True if anything changed."""
    changed = False
    sup[1] = aux[2]
    sup[2] = aux[3]
    if ps[PS.SUP_N] > 0.0 and sup[0] == 0.0 and (aux[0] > ps[PS.SUP_MU_S] * ps[PS.SUP_N] or aux[1] > 0.0):
        sup[0] = 1.0
        changed = True
    if sup[0] != 0.0:  # the direction for this step: friction is constant over it
        sup[3], sup[4] = slip_direction_kernel(aux[4], aux[5], aux[6], aux[7])
        cap = ps[PS.SUP_MU_D] * ps[PS.SUP_N]
        sup[1] = -cap * sup[3]
        sup[2] = -cap * sup[4]
        changed = True
    if ps[PS.HAS_OBJ] == 0.0:
        return changed
    i_sf = 3 * slip_f.size + 6
    for lk in range(slip_f.size):
        Fn = w[W.FN, lk] if touching else 0.0
        if touching:
            new = update_slip_kernel(slip_f[lk], Fn, w[W.F, lk], w[W.VT, lk], ps[PS.MU_S], ps[PS.V_STICK])
        else:
            new = False  # no contact: sticking
        if new != slip_f[lk]:
            slip_f[lk] = new
            mu_f[lk] = ps[PS.MU_D] if new else ps[PS.MU_S]
            changed = True
        s = reanchor_kernel(x[i_sf + lk], Fn, mu_f[lk], ps[PS.K_T])
        if s != x[i_sf + lk]:
            x[i_sf + lk] = s
            changed = True
    return changed


@composed
@njit
def advance(
    x: np.ndarray,
    u_P: float,
    g_V: np.ndarray,
    n_sub: int,
    h: float,
    pj: np.ndarray,
    ps: np.ndarray,
    links: np.ndarray,
    slip_f: np.ndarray,
    mu_f: np.ndarray,
    sup: np.ndarray,
    omega_max: float,
    speed_max: float,
) -> bool:
    """n_sub classical RK4 steps of size h in place (Integrator._advance_rk4), each followed by the
    support's stop (sup = [slipping, friction force x, y, slip direction x, y]); True if the state is
    finite and within the runaway bounds (|omega| <= omega_max, object speeds <= speed_max)."""
    n = pj.shape[1]
    size = x.size
    lo, hi = pj[PJ.LO], pj[PJ.HI]
    w = np.empty((N_W, n))
    k = np.empty((5, size))
    k1, k2, k3, k4, xt = k[0], k[1], k[2], k[3], k[4]
    at_lo = np.empty(n, dtype=np.bool_)
    at_hi = np.empty(n, dtype=np.bool_)
    h2 = 0.5 * h
    h6 = h / 6.0
    i_obj = 3 * n + 2
    i_ss = 4 * n + 6
    aux = np.zeros(8)
    support = ps[PS.HAS_OBJ] != 0.0 and ps[PS.SUP_N] > 0.0
    for _ in range(n_sub):
        resting_on_stops_kernel(x[:n], lo, hi, at_lo, at_hi)
        ox0, oy0, vx0, vy0 = x[i_obj], x[i_obj + 1], x[i_obj + 2], x[i_obj + 3]
        touching = rhs(x, u_P, g_V, at_lo, at_hi, pj, ps, links, mu_f, sup, k1, w, aux)
        if update_slip(touching, w, aux, ps, slip_f, mu_f, sup, x):  # the new friction from here on
            rhs(x, u_P, g_V, at_lo, at_hi, pj, ps, links, mu_f, sup, k1, w, aux)
        slip_sup = sup[0] != 0.0
        for i in range(size):
            xt[i] = x[i] + h2 * k1[i]
        rhs(xt, u_P, g_V, at_lo, at_hi, pj, ps, links, mu_f, sup, k2, w, aux)
        for i in range(size):
            xt[i] = x[i] + h2 * k2[i]
        rhs(xt, u_P, g_V, at_lo, at_hi, pj, ps, links, mu_f, sup, k3, w, aux)
        for i in range(size):
            xt[i] = x[i] + h * k3[i]
        rhs(xt, u_P, g_V, at_lo, at_hi, pj, ps, links, mu_f, sup, k4, w, aux)
        for i in range(size):
            x[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
        if support:  # Plant.support_stop
            vx1, vy1 = x[i_obj + 2], x[i_obj + 3]
            if slip_sup and aux[0] <= ps[PS.SUP_MU_S] * ps[PS.SUP_N]:
                s0 = vx0 * sup[3] + vy0 * sup[4]
                s1 = vx1 * sup[3] + vy1 * sup[4]
                if s0 > 0.0 and s1 < 0.0:
                    tau = h * s0 / (s0 - s1)
                    x[i_obj] = ox0 + 0.5 * vx0 * tau
                    x[i_obj + 1] = oy0 + 0.5 * vy0 * tau
                    x[i_obj + 2] = 0.0
                    x[i_obj + 3] = 0.0
                    sup[0] = 0.0
                elif math.hypot(vx1, vy1) < ps[PS.V_STICK]:
                    x[i_obj + 2] = 0.0
                    x[i_obj + 3] = 0.0
                    sup[0] = 0.0
            x[i_ss] += abs(x[i_obj] - ox0)
            x[i_ss + 1] += abs(x[i_obj + 1] - oy0)
        project_limits_kernel(x[:n], x[n : 2 * n], lo, hi)
    for i in range(size):
        if not math.isfinite(x[i]):
            return False
    for j in range(n):
        if abs(x[n + j]) > omega_max:
            return False
    i = 3 * n + 4
    return abs(x[i]) <= speed_max and abs(x[i + 1]) <= speed_max


@composed
@njit
def boundary(
    x: np.ndarray,
    pj: np.ndarray,
    ps: np.ndarray,
    links: np.ndarray,
    slip_f: np.ndarray,
    mu_f: np.ndarray,
    torque: np.ndarray,
    joint_contact: np.ndarray,
    Fn: np.ndarray,
    Ft: np.ndarray,
) -> None:
    """Plant.sample_boundary(x, reset_springs=True) into torque, joint_contact, Fn and Ft (zero on
    entry)."""
    if ps[PS.HAS_OBJ] == 0.0:
        return
    n = pj.shape[1]
    serial = ps[PS.SERIAL] != 0.0
    i_obj = 3 * n + 2
    i_sf = 3 * n + 6
    w = np.empty((N_W, n))
    frames_kernel(
        x[:n], pj[PJ.S], pj[PJ.L], pj[PJ.BX], pj[PJ.BY], links, serial, w[W.PX], w[W.PY], w[W.EX], w[W.EY]
    )
    deepest = finger_contacts_kernel(
        w[W.PX],
        w[W.PY],
        w[W.EX],
        w[W.EY],
        pj[PJ.INV_L2],
        pj[PJ.R_EFF],
        x[i_obj],
        x[i_obj + 1],
        w[W.RX],
        w[W.RY],
        w[W.NX],
        w[W.NY],
        w[W.DIST],
        w[W.DELTA],
    )
    delta = w[W.DELTA]
    for lk in range(n):  # relax the springs of links not in contact, limit the others to mu_s F_n
        if delta[lk] > 0.0:
            s_max = ps[PS.MU_S] * ps[PS.K_F] * delta[lk] / ps[PS.K_T]
            x[i_sf + lk] = min(max(x[i_sf + lk], -s_max), s_max)
        else:
            x[i_sf + lk] = 0.0
            if slip_f[lk]:
                slip_f[lk] = False
                mu_f[lk] = ps[PS.MU_S]
    if deepest <= 0.0:
        return
    point_velocity_kernel(
        w[W.RX], w[W.RY], x[n : 2 * n], w[W.PX], w[W.PY], pj[PJ.S], links, serial, w[W.VX], w[W.VY]
    )
    for lk in range(n):
        Fx, Fy, fn, f, _vt, _ds = contact_force_kernel(
            w[W.NX, lk],
            w[W.NY, lk],
            w[W.DIST, lk],
            delta[lk],
            x[i_obj + 2] - w[W.VX, lk],
            x[i_obj + 3] - w[W.VY, lk],
            x[i_sf + lk],
            mu_f[lk],
            ps[PS.K_F],
            ps[PS.D_F],
            ps[PS.K_T],
            ps[PS.C_T],
        )
        w[W.FX, lk], w[W.FY, lk] = Fx, Fy
        Fn[lk] = fn
        cap = mu_f[lk] * fn
        Ft[lk] = min(max(f, -cap), cap)
    generalized_torque_kernel(
        w[W.FX], w[W.FY], w[W.RX], w[W.RY], w[W.PX], w[W.PY], pj[PJ.S], links, serial, torque
    )
    for j in range(n):  # a joint is in contact when its link or one downstream of it touches
        for lk in range(n):
            if delta[lk] > 0.0 and (lk == j or (serial and j <= lk <= links[1, j])):
                joint_contact[j] = True


@composed
@njit
def gripper_step(
    x: np.ndarray,
    phi_ref: np.ndarray,
    M_ref: np.ndarray,
    M_est: np.ndarray,
    contact: np.ndarray,
    pj: np.ndarray,
    ps: np.ndarray,
    links: np.ndarray,
    slip_f: np.ndarray,
    mu_f: np.ndarray,
    st: np.ndarray,
    c: np.ndarray,
    cfg: np.ndarray,
    det_contact: np.ndarray,
    count: np.ndarray,
    phi_prev: np.ndarray,
    w_prev: np.ndarray,
    G_prev: np.ndarray,
    finger: np.ndarray,
    fo: np.ndarray,
    bo: np.ndarray,
) -> tuple[int, float, float]:
    """Gripper.step compiled: controller (eq. 17), one sample of the plant, the sample boundary, the
    measurement and contact detection. In place: x; st = [support slipping, support friction force x, y,
    slip direction x, y, controller integral, pump direction]; the detector state (det_contact, count,
    phi_prev, w_prev, G_prev); M_est and contact (the controller's inputs, then the new measurement:
    with per-finger detection each joint reports its finger's contact, ``finger`` the finger index per
    joint). cfg holds the constants (fields CFG).
    Fills the rows FO of fo and BO of bo (zero on entry) and returns (status, u_P, p_VB): status 0, or
    1 for a non-finite reference (nothing changed), 2 for a state that failed the finite/runaway check."""
    n = pj.shape[1]
    for j in range(n):
        if not (math.isfinite(phi_ref[j]) and math.isfinite(M_ref[j])):
            return 1, 0.0, 0.0
    u_V = fo[FO.VALVE]
    demand = np.empty(n)
    u_P = command_kernel(
        x[:n], M_est, contact, phi_ref, M_ref, pj[PJ.LO], pj[PJ.HI], c, st[5:7], u_V, bo[BO.MODE], demand
    )
    g_V = np.empty(n)
    for j in range(n):
        g_V[j] = u_V[j] * pj[PJ.KV, j]
    if not advance(
        x,
        u_P,
        g_V,
        int(cfg[CFG.N_SUB]),
        cfg[CFG.H],
        pj,
        ps,
        links,
        slip_f,
        mu_f,
        st[0:5],
        cfg[CFG.OMEGA_MAX],
        cfg[CFG.SPEED_MAX],
    ):
        return 2, u_P, 0.0
    boundary(x, pj, ps, links, slip_f, mu_f, fo[FO.TORQUE], bo[BO.TRUE], fo[FO.FORCE], fo[FO.FRICTION])
    p_A = fo[FO.P_A]
    for j in range(n):
        p_A[j] = actuator_pressure_kernel(
            x[2 * n + j], x[j], pj[PJ.V0, j], pj[PJ.D, j], pj[PJ.C_A, j]
        )  # eq. 16
    p_VB = valve_block_pressure_kernel(x[3 * n], ps[PS.VB0], ps[PS.C_VB])  # eq. 16
    if cfg[CFG.IDEAL] != 0.0:  # ideal sensing: the true contact and torque
        for j in range(n):
            contact[j] = bo[BO.TRUE, j]
            M_est[j] = fo[FO.TORQUE, j]
    else:
        detect_kernel(
            x[:n],
            p_A,
            pj[PJ.D],
            pj[PJ.M0],
            pj[PJ.K_EL],
            pj[PJ.B],
            pj[PJ.J_],
            pj[PJ.HI],
            cfg[CFG.ON],
            cfg[CFG.OFF],
            int(cfg[CFG.DEBOUNCE]),
            cfg[CFG.MARGIN],
            cfg[CFG.T_A],
            det_contact,
            count,
            phi_prev,
            w_prev,
            G_prev,
            M_est,
        )
        if cfg[CFG.PER_FINGER] != 0.0:
            finger_contact_kernel(det_contact, finger, contact)
        else:
            for j in range(n):
                contact[j] = det_contact[j]
    for j in range(n):
        fo[FO.PHI, j] = x[j]
        fo[FO.OMEGA, j] = x[n + j]
        fo[FO.M_EST, j] = M_est[j]
        fo[FO.PHI_REF, j] = phi_ref[j]
        fo[FO.M_REF, j] = M_ref[j]
        bo[BO.CONTACT, j] = contact[j]
    return 0, u_P, p_VB


def _entry_points(digest: str):
    """The cached entry points; ``digest`` (SOURCE_DIGEST) is part of their cache key, so an edit of any
    kernel they call is a new entry (numba's own key covers this file only). They call only module-level
    functions: a compiled function held in a closure would enter the key with an identity that changes
    from process to process."""

    @composed
    @njit
    def advance_sample(x, u_P, g_V, n_sub, h, pj, ps, links, slip_f, mu_f, sup, omega_max, speed_max):
        return len(digest) > 0 and advance(
            x, u_P, g_V, n_sub, h, pj, ps, links, slip_f, mu_f, sup, omega_max, speed_max
        )

    @composed
    @njit
    def sample_boundary(x, pj, ps, links, slip_f, mu_f, torque, joint_contact, Fn, Ft):
        if len(digest) > 0:
            boundary(x, pj, ps, links, slip_f, mu_f, torque, joint_contact, Fn, Ft)

    @composed
    @njit
    def sample(
        x,
        phi_ref,
        M_ref,
        M_est,
        contact,
        pj,
        ps,
        links,
        slip_f,
        mu_f,
        st,
        c,
        cfg,
        det_contact,
        count,
        phi_prev,
        w_prev,
        G_prev,
        finger,
        fo,
        bo,
    ):
        if len(digest) == 0:
            return 1, 0.0, 0.0
        return gripper_step(
            x,
            phi_ref,
            M_ref,
            M_est,
            contact,
            pj,
            ps,
            links,
            slip_f,
            mu_f,
            st,
            c,
            cfg,
            det_contact,
            count,
            phi_prev,
            w_prev,
            G_prev,
            finger,
            fo,
            bo,
        )

    return advance_sample, sample_boundary, sample


advance_sample, sample_boundary, sample = _entry_points(SOURCE_DIGEST)


class CompiledPlant:
    """The compiled kernels bound to one Plant's packed parameters and friction state."""

    def __init__(self, plant: Plant) -> None:
        self.plant = plant
        self.pj, self.ps, self.links = pack(plant)
        n = plant.n
        self._sup = np.zeros(5)
        self._no_object = (np.zeros(n, dtype=bool), np.zeros(n))  # never written without an object

    def _friction_state(self) -> tuple[np.ndarray, np.ndarray]:
        p = self.plant
        if p.obj is None:
            return self._no_object
        self._sup[0] = 1.0 if p.slip_sup else 0.0
        self._sup[1], self._sup[2] = p.F_sup
        self._sup[3], self._sup[4] = p.slip_dir
        return p.slip_f, p.mu_f

    def _store_support(self) -> None:
        p = self.plant
        if p.obj is not None:
            p.slip_sup = bool(self._sup[0] != 0.0)
            p.F_sup = (float(self._sup[1]), float(self._sup[2]))
            p.slip_dir = (float(self._sup[3]), float(self._sup[4]))

    def advance(
        self,
        x: np.ndarray,
        u_P: float,
        g_V: np.ndarray,
        n_sub: int,
        h: float,
        omega_max: float,
        speed_max: float,
    ) -> tuple[np.ndarray, bool]:
        """(the state after n_sub RK4 steps, a new array; whether it is finite and within the bounds)."""
        x = x.copy()
        slip_f, mu_f = self._friction_state()
        ok = advance_sample(
            x,
            float(u_P),
            g_V,
            n_sub,
            h,
            self.pj,
            self.ps,
            self.links,
            slip_f,
            mu_f,
            self._sup,
            omega_max,
            speed_max,
        )
        self._store_support()
        return x, ok

    def sample_boundary(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Plant.sample_boundary(x) (reset_springs=True), compiled."""
        n = self.plant.n
        torque, joint_contact, Fn, Ft = np.zeros(n), np.zeros(n, dtype=bool), np.zeros(n), np.zeros(n)
        slip_f, mu_f = self._friction_state()
        sample_boundary(x, self.pj, self.ps, self.links, slip_f, mu_f, torque, joint_contact, Fn, Ft)
        return torque, joint_contact, Fn, Ft


class CompiledSampler:
    """Gripper.step as one compiled call (``gripper_step``), bound to a gripper's plant, integrator,
    controller and detector; their state stays theirs (read and written back around each call)."""

    def __init__(
        self,
        compiled: CompiledPlant,
        integrator: Integrator,
        controller: Controller,
        detector: ContactDetector,
        ideal: bool,
        omega_max: float,
        speed_max: float,
    ) -> None:
        self.compiled = compiled
        self.controller = controller
        self.detector = detector
        self.c = controller.packed()
        d = detector.p
        cfg = np.zeros(N_CFG)
        cfg[CFG.IDEAL], cfg[CFG.ON], cfg[CFG.OFF] = ideal, d.on_threshold_Nm, d.off_threshold_Nm
        cfg[CFG.DEBOUNCE], cfg[CFG.MARGIN] = d.debounce_samples, d.limit_margin_rad
        cfg[CFG.T_A], cfg[CFG.PER_FINGER] = detector.t_a, d.per_finger
        cfg[CFG.N_SUB], cfg[CFG.H] = integrator.n_sub, integrator.h
        cfg[CFG.OMEGA_MAX], cfg[CFG.SPEED_MAX] = omega_max, speed_max
        self.cfg = cfg
        self.st = np.zeros(7)
        self.n = compiled.plant.n
        self.finger = np.array(detector.finger, dtype=np.int64)  # writable: one compiled signature

    def step(
        self, x: np.ndarray, phi_ref: np.ndarray, M_ref: np.ndarray, M_est: np.ndarray, contact: np.ndarray
    ) -> tuple[int, np.ndarray, float, float, np.ndarray, np.ndarray]:
        """(status, the new state, u_P, p_VB, fo, bo); ``M_est`` and ``contact`` (the last measurement)
        are updated in place; see ``gripper_step``."""
        cp, ctl, det, st, n = self.compiled, self.controller, self.detector, self.st, self.n
        plant = cp.plant
        x = x.copy()
        fo = np.zeros((N_FO, n))
        bo = np.zeros((N_BO, n), dtype=bool)
        if plant.obj is None:
            slip_f, mu_f = cp._no_object
        else:
            slip_f, mu_f = plant.slip_f, plant.mu_f
            st[0], st[1], st[2] = plant.slip_sup, plant.F_sup[0], plant.F_sup[1]
            st[3], st[4] = plant.slip_dir
        st[5], st[6] = ctl.integral, ctl.direction
        status, u_P, p_VB = sample(
            x,
            phi_ref,
            M_ref,
            M_est,
            contact,
            cp.pj,
            cp.ps,
            cp.links,
            slip_f,
            mu_f,
            st,
            self.c,
            self.cfg,
            det.contact,
            det.count,
            det.phi_prev,
            det.w_prev,
            det.G_prev,
            self.finger,
            fo,
            bo,
        )
        if plant.obj is not None:
            plant.slip_sup, plant.F_sup = bool(st[0] != 0.0), (float(st[1]), float(st[2]))
            plant.slip_dir = (float(st[3]), float(st[4]))
        ctl.integral, ctl.direction = float(st[5]), int(st[6])
        return status, x, u_P, p_VB, fo, bo
