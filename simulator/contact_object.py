"""The deformable cylinder of Table II and its contacts: fingers, support surface, palm.

Normal force (radial, from penetration): the cylinder of radius r and a finger link (a capsule of radius
w around its segment) overlap by delta = r + w - dist(centre, segment); F_n = max(0, k_F delta + d
d(delta)/dt) along the line from the closest segment point to the centre. Clipping at zero keeps the
contact from pulling, and the damper only dissipates, so the contact is passive.

Friction at a finger (static and dynamic, stick-slip): the finger pad and the soft object are elastic in
shear, and their surfaces obey Coulomb's law; in series, a spring k_t (the bodies' shear compliance) and a
slider (the interface). The spring's elongation s is the pad's and object's tangential deformation; the
slider's position, the anchor, is where the surfaces stick. The force is F_t = -clip(k_t s + c_t v_t,
+-mu F_n), v_t the relative sliding speed; each contact is either sticking (mu = mu_s) or slipping (mu =
mu_d): it breaks away when the force it must carry exceeds mu_s F_n and sticks again when its sliding speed
falls below ``stick_velocity_m_per_s`` (updated every integration step). Sticking, ds/dt = v_t: the
object moves with the pad by the deformation, s = F_t / k_t, and no more (no creep). Slipping, the anchor
moves with the slip: s stops growing while the force is saturated and still loading (ds/dt = 0), and at
every integration step's start s is mapped back to |k_t s| <= mu F_n (``reanchor``, the return map of
elasto-plasticity: exact for the rate-independent slider, so the stiff limit of the interface is never
integrated), so a sliding pad carries mu_d F_n in its deformation and, when it sticks again, springs back
by that deformation only; a contact that opens (F_n = 0) holds no deformation. Both only remove stored
energy. A load between mu_d F_n and mu_s F_n gives stick-slip.

Basis of k_t (``contact.tangential_stiffness_N_per_m``, 500 N/m): it is the bodies' elastic shear
compliance, not the interface's presliding (which is micrometres, Armstrong-Helouvry et al. 1994, and in
series with it negligible). For an elastic contact the tangential stiffness is a fixed fraction of the
normal one, k_t / k_n = 2 (1 - nu) / (2 - nu) (Mindlin, J. Appl. Mech. 16, 1949; Johnson, Contact
Mechanics, 1985, section 7.2): 2/3 for a rubber-like nu = 0.5, 0.82 for a foam-like nu = 0.3, i.e. 330-410
N/m for the default object's k_F = 500 N/m, a body that squeezes 2 mm at 1 N; the elastomer pad adds its
own shear compliance in series (a fingertip's apparent tangential stiffness grows with the normal force,
Pataky, Latash and Zatsiorsky, J. Biomech. 38, 2005). And Mindlin's Hertzian contact slides fully at a
tangential travel of 1.5 mu delta_n (nu = 0.5, delta_n the normal indentation): 1.6 mm at the grasp's 0.9 N
(delta_n 1.8 mm), where this law's k_t gives mu_s F_n / k_t = 1.1 mm. A millimetre of tangential
travel before sliding is therefore the elasticity of a body this soft, of the same order as its normal
squeeze, and the normal and tangential compliance are kept consistent (a rigid tangential contact on a
2 mm-soft normal one would not be).

The support (the surface the cylinder stands on, gravity normal to the plane, F_n = m g) is a Coulomb
contact in its rigid limit (``support_friction``): sticking, the object stays exactly where it is (the
friction supplies whatever holds it, up to mu_s F_n); beyond that it breaks away, and slipping, mu_d F_n
opposes its velocity until an integration step reverses the velocity: there it stops and sticks
again (the stop is applied after the step, so the discontinuity of the force at zero speed never enters
a step). A real contact yields elastically before it slides (a
presliding displacement of micrometres: Armstrong-Helouvry, Dupont and Canudas de Wit, Automatica 30(7)
1994, section 2), i.e. a bristle of stiffness k_b = mu_s F_n / x_b with x_b ~ 1 um, 245,000 N/m for the
50 g object; its mode sqrt(k_b / m) ~ 2,200 rad/s is far faster than anything the hand does, so the law
takes its quasi-static limit (the micrometre of deflection is not resolved in the position) instead of
integrating the stiff term with ever smaller steps. No spring stores energy, so a released object
stays where it slid and does not ring. The object only translates; spin about its axis is not modelled
(the support friction torque is taken to prevent it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .errors import ParameterError
from .jit import kernel_of, njit, njit_law
from .params import check_number


@dataclass(frozen=True)
class ObjectSpec:
    """A cylinder in the world frame WKS (Table II gives radius and position in cm; here SI)."""

    radius_m: float
    x_m: float
    y_m: float
    mass_kg: float = 0.05  # ESTIMATE: a 3 cm plastic cylinder with some filling
    k_F_N_per_m: float = 500.0  # ESTIMATE: soft (foam-like) object, 2 mm squeeze at 1 N
    normal_damping_N_s_per_m: float | None = None  # None: the gripper file's contact value
    mu_static: float | None = None  # finger-object friction; None: the gripper file's value
    mu_dynamic: float | None = None

    @classmethod
    def from_cm(cls, radius_cm: float, x_cm: float, y_cm: float, **kw: float) -> ObjectSpec:
        """Table II units: radius and position in cm."""
        return cls(radius_cm / 100.0, x_cm / 100.0, y_cm / 100.0, **kw)

    def validated(self, path: str = "object") -> ObjectSpec:
        check_number(self.radius_m, f"{path}.radius_m", positive=True)
        check_number(self.x_m, f"{path}.x_m")
        check_number(self.y_m, f"{path}.y_m")
        check_number(self.mass_kg, f"{path}.mass_kg", positive=True)
        check_number(self.k_F_N_per_m, f"{path}.k_F_N_per_m", positive=True)
        for name in ("normal_damping_N_s_per_m", "mu_static", "mu_dynamic"):
            v = getattr(self, name)
            if v is not None:
                check_number(v, f"{path}.{name}", nonneg=True)
        if self.mu_static is not None and self.mu_dynamic is not None and self.mu_dynamic > self.mu_static:
            raise ParameterError(f"{path}.mu_dynamic: {self.mu_dynamic} exceeds mu_static {self.mu_static}")
        return self

    def moved(self, x_m: float, y_m: float) -> ObjectSpec:
        return replace(self, x_m=x_m, y_m=y_m)


@dataclass(frozen=True)
class FrictionLaw:
    mu_static: float
    mu_dynamic: float
    stick_velocity_m_per_s: float
    stiffness_N_per_m: float
    damping_N_s_per_m: float


def finger_contacts(
    P: np.ndarray, e: np.ndarray, inv_L2: np.ndarray, r_eff: np.ndarray, o: complex
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Closest point Q = P + r on each link segment (start P, vector e; complex) to the object centre o.

    Returns r (the contact point relative to the link's joint), the vector nv from Q to the centre, its
    length dist and the penetration r_eff - dist.
    """
    d = o - P
    t = (d * e.conjugate()).real * inv_L2
    r = np.minimum(np.maximum(t, 0.0), 1.0) * e
    nv = d - r
    dist = np.abs(nv)
    return r, nv, dist, r_eff - dist


def contact_forces(
    nv: np.ndarray,
    dist: np.ndarray,
    delta: np.ndarray,
    vr: np.ndarray,
    s: np.ndarray,
    mu: np.ndarray,
    k_F: float,
    d_F: float,
    law: FrictionLaw,
) -> tuple[np.ndarray, ...]:
    """Force F on the object from each link (complex), and F_n, the trial friction force f, the sliding
    speed v_t and ds/dt of the friction spring.

    ``vr`` is the object's velocity relative to the finger point at Q (complex); ``mu`` the friction
    coefficient of each contact (mu_s while it sticks, mu_d while it slips). Links without contact give
    zero force and ds/dt = 0.
    """
    touching = delta > 0.0
    un = nv / np.maximum(dist, 1e-12)
    proj = vr * un.conjugate()  # real: separation speed (-d delta/dt), imag: sliding speed along i*un
    vt = proj.imag
    Fn = np.maximum(k_F * delta - d_F * proj.real, 0.0) * touching
    cap = mu * Fn
    f = law.stiffness_N_per_m * s + law.damping_N_s_per_m * vt
    Ft = np.minimum(np.maximum(f, -cap), cap)
    # saturated and still loading: plastic slip, the spring stops growing
    ds = np.where(touching & ((np.abs(f) < cap) | (f * vt <= 0.0)), vt, 0.0)
    return (Fn - 1j * Ft) * un, Fn, f, vt, ds


def update_slip(
    slipping: np.ndarray, Fn: np.ndarray, f: np.ndarray, vt: np.ndarray, law: FrictionLaw
) -> np.ndarray:
    """Stick/slip state of each contact: a sticking contact breaks away when the friction it must carry
    exceeds mu_s F_n; a slipping one sticks again when its sliding speed falls below the stick velocity.
    No contact: sticking."""
    breakaway = ~slipping & (np.abs(f) > law.mu_static * Fn)
    restick = slipping & (np.abs(vt) < law.stick_velocity_m_per_s)
    return (slipping | breakaway) & ~restick & (Fn > 0.0)


def reanchor(s: np.ndarray, Fn: np.ndarray, mu: np.ndarray, k_t: float) -> np.ndarray:
    """The return map of the spring-slider: each contact's elongation limited to what its friction holds,
    |k_t s| <= mu F_n (mu_s sticking, mu_d slipping); the excess is slip, so the anchor moves by it. A
    contact without normal force (F_n = 0) holds no deformation."""
    s_max = mu * Fn / k_t
    return np.minimum(np.maximum(s, -s_max), s_max)


def slip_direction(vx: float, vy: float, px: float, py: float) -> tuple[float, float]:
    """The unit direction a slipping support slides in: the velocity's (vx, vy), or at rest the push's
    (px, py)."""
    speed = math.hypot(vx, vy)
    if speed > 0.0:
        return vx / speed, vy / speed
    push = math.hypot(px, py)
    return (px / push, py / push) if push > 0.0 else (0.0, 0.0)


def support_friction(
    fx: float, fy: float, ux: float, uy: float, slipping: bool, normal: float, mu_s: float, mu_d: float
) -> tuple[float, float, float]:
    """The support's friction on the object given (fx, fy), every other in-plane force on it (fingers,
    palm, in-plane weight), and the sliding direction (ux, uy) fixed at the integration step's start:
    (F_x, F_y, |f|). Sticking (the object at rest) it supplies what keeps the object in place, up to
    mu_s F_n; slipping, mu_d F_n against the sliding direction (a constant force over the step, so the
    step never integrates across the force's jump at zero speed). |f| is the push, for the stick/slip
    update."""
    push = math.hypot(fx, fy)
    if slipping:
        return -mu_d * normal * ux, -mu_d * normal * uy, push
    cap = mu_s * normal
    k = 1.0 if push <= cap else cap / push
    return -fx * k, -fy * k, push


def palm_force(oy: float, voy: float, radius: float, palm_y: float, k_F: float, d_F: float) -> float:
    """Normal force of the palm (line y = palm_y) on the object, +y; frictionless."""
    delta = radius - (oy - palm_y)
    if delta <= 0.0:
        return 0.0
    return max(k_F * delta - d_F * voy, 0.0)


# ---- compiled kernels ---------------------------------------------------------------------------------
# the laws on floats, one body each for both paths
slip_direction_kernel = njit_law(slip_direction)
support_friction_kernel = njit_law(support_friction)
palm_force_kernel = njit_law(palm_force)


# the vectorised laws restated one link or one contact at a time, planar vectors as (x, y)
@kernel_of(finger_contacts)
@njit
def finger_contacts_kernel(
    Px: np.ndarray,
    Py: np.ndarray,
    ex: np.ndarray,
    ey: np.ndarray,
    inv_L2: np.ndarray,
    r_eff: np.ndarray,
    ox: float,
    oy: float,
    rx: np.ndarray,
    ry: np.ndarray,
    nx: np.ndarray,
    ny: np.ndarray,
    dist: np.ndarray,
    delta: np.ndarray,
) -> float:
    """``finger_contacts`` compiled: fills r, nv, dist and the penetration delta; returns max delta."""
    deepest = -math.inf
    for lk in range(Px.size):
        dx = ox - Px[lk]
        dy = oy - Py[lk]
        t = (dx * ex[lk] + dy * ey[lk]) * inv_L2[lk]
        t = min(max(t, 0.0), 1.0)
        rx[lk] = t * ex[lk]
        ry[lk] = t * ey[lk]
        nx[lk] = dx - rx[lk]
        ny[lk] = dy - ry[lk]
        dist[lk] = math.hypot(nx[lk], ny[lk])
        delta[lk] = r_eff[lk] - dist[lk]
        deepest = max(deepest, delta[lk])
    return deepest


@kernel_of(contact_forces)
@njit
def contact_force_kernel(
    nx: float,
    ny: float,
    dist: float,
    delta: float,
    vrx: float,
    vry: float,
    s: float,
    mu: float,
    k_F: float,
    d_F: float,
    k_t: float,
    c_t: float,
) -> tuple[float, float, float, float, float, float]:
    """``contact_forces`` of one link: (F_x, F_y, F_n, trial friction f, sliding speed v_t, ds/dt)."""
    touching = delta > 0.0
    d = max(dist, 1e-12)
    ux = nx / d
    uy = ny / d
    vn = vrx * ux + vry * uy  # separation speed (-d delta/dt)
    vt = vry * ux - vrx * uy  # sliding speed along i*un
    Fn = max(k_F * delta - d_F * vn, 0.0) if touching else 0.0
    cap = mu * Fn
    f = k_t * s + c_t * vt
    Ft = min(max(f, -cap), cap)
    ds = vt if touching and (abs(f) < cap or f * vt <= 0.0) else 0.0  # else plastic slip
    return Fn * ux + Ft * uy, Fn * uy - Ft * ux, Fn, f, vt, ds


@kernel_of(update_slip)
@njit
def update_slip_kernel(
    slipping: bool, Fn: float, f: float, vt: float, mu_static: float, stick_velocity: float
) -> bool:
    """``update_slip`` of one contact, compiled."""
    breakaway = not slipping and abs(f) > mu_static * Fn
    restick = slipping and abs(vt) < stick_velocity
    return (slipping or breakaway) and not restick and Fn > 0.0


@kernel_of(reanchor)
@njit
def reanchor_kernel(s: float, Fn: float, mu: float, k_t: float) -> float:
    """``reanchor`` of one contact, compiled."""
    s_max = mu * Fn / k_t
    return min(max(s, -s_max), s_max)
