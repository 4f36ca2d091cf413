"""The gripper as a sampled plant: ``reset()``, ``step(phi_ref, torque_ref)`` -> ``Sample``.

One call of ``step`` is one controller sample (eq. 17): the controller reads the measurements of the
previous sample (angles, pressures, detected contact and estimated torque) and the references, computes
u_P and u_V, holds them for t_a while the plant is integrated (restarted each sample), then the new
state is measured and contact detection runs. The returned Sample holds the state at the end of the
sample and the commands that were held during it. Everything is deterministic: the same parameters and
inputs give the same trajectory bit for bit.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from .contact_object import ObjectSpec
from .controller import POSITION, TORQUE, Controller
from .detection import ContactDetector
from .dynamics import Plant
from .errors import ParameterError, SimulationError
from .integrator import RUNAWAY_OMEGA_RAD_S, RUNAWAY_SPEED_M_S, Integrator
from .jit import plant_work, resolve_kernel
from .kernel import BO, FO, CompiledSampler
from .params import GripperParams, check_number, load_params
from .validity import RunGeometry, run_geometry, torque_capacity_Nm

_new = object.__new__
DEFAULT_SAMPLES = 374  # one grasp of the bundled plan: 3.74 s at t_a = 10 ms (plan.py)


def _count(value: Any, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ParameterError(f"{name}: expected a positive integer, got {value!r}")
    return int(value)


def _ro(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


@dataclass(frozen=True)
class Sample:
    """Measured and commanded quantities at one sample; arrays are per joint in ``Gripper.joints`` order."""

    k: int
    t_s: float
    phi_rad: np.ndarray
    omega_rad_per_s: np.ndarray
    torque_Nm: np.ndarray  # true contact torque (> 0: the finger presses the object)
    torque_est_Nm: np.ndarray  # model-based estimate (the true one with ideal sensing)
    contact: np.ndarray  # detected contact (bool)
    contact_true: np.ndarray  # geometric contact (bool): the joint's own link or a link beyond it touches
    contact_force_N: np.ndarray  # normal force between the joint's own link and the object (>= 0)
    valve: np.ndarray  # u_V held during the sample: 0/1, or PWM duty
    pump: float  # u_P held during the sample, signed pulse width in [-1, 1]
    pressure_Pa: np.ndarray  # actuator pressures p_A (gauge)
    pressure_vb_Pa: float  # valve-block pressure p_VB
    object_xy_m: np.ndarray  # (2,) object centre; NaN-free zeros if there is no object
    mode: np.ndarray  # "position" / "torque" per joint, as held during the sample
    phi_ref_rad: np.ndarray  # the references this sample was computed for
    torque_ref_Nm: np.ndarray
    volume_pumped_m3: float  # cumulative fluid volume delivered by the pump
    # the contacts' friction, per link in joint order (link j moves with joint j), and the support's
    friction_force_N: np.ndarray  # tangential force of link j on the object; |F_t| <= mu F_n
    slipping: np.ndarray  # link j's contact slips (mu_d) rather than sticks (mu_s); False without contact
    support_force_N: np.ndarray  # (2,) the support's friction on the object at the last RK4 step's start
    support_slip_m: np.ndarray  # (2,) the distance the support contact has slipped along x and along y
    support_slipping: bool  # the support contact slips (mu_d)


@dataclass(frozen=True)
class Trace:
    """A run stacked over samples: arrays [k, joint] (k = 0 is the reset state)."""

    joints: tuple[str, ...]
    t_s: np.ndarray
    phi_rad: np.ndarray
    torque_Nm: np.ndarray
    torque_est_Nm: np.ndarray
    contact: np.ndarray
    contact_true: np.ndarray
    contact_force_N: np.ndarray
    valve: np.ndarray
    pump: np.ndarray
    pressure_Pa: np.ndarray
    pressure_vb_Pa: np.ndarray
    object_xy_m: np.ndarray
    mode: np.ndarray
    phi_ref_rad: np.ndarray
    torque_ref_Nm: np.ndarray
    friction_force_N: np.ndarray
    slipping: np.ndarray
    support_force_N: np.ndarray
    support_slipping: np.ndarray
    support_slip_m: np.ndarray

    @classmethod
    def from_samples(cls, joints: tuple[str, ...], samples: list[Sample]) -> Trace:
        def st(name: str) -> np.ndarray:
            return np.array([getattr(s, name) for s in samples])

        return cls(
            joints,
            st("t_s"),
            st("phi_rad"),
            st("torque_Nm"),
            st("torque_est_Nm"),
            st("contact"),
            st("contact_true"),
            st("contact_force_N"),
            st("valve"),
            st("pump"),
            st("pressure_Pa"),
            st("pressure_vb_Pa"),
            st("object_xy_m"),
            st("mode"),
            st("phi_ref_rad"),
            st("torque_ref_Nm"),
            st("friction_force_N"),
            st("slipping"),
            st("support_force_N"),
            st("support_slipping"),
            st("support_slip_m"),
        )

    def first_contact(self, detected: bool = True) -> dict[str, int | None]:
        """Per joint, the first sample k with contact (detected or true), or None."""
        c = self.contact if detected else self.contact_true
        out: dict[str, int | None] = {}
        for i, name in enumerate(self.joints):
            hits = np.flatnonzero(c[:, i])
            out[name] = int(hits[0]) if hits.size else None
        return out


class Gripper:
    """The simulated hand with one object (or none); see the module doc for the sampling contract."""

    def __init__(
        self,
        params: GripperParams,
        obj: ObjectSpec | None = None,
        contact_sensing: str = "model",
        kernel: str = "auto",
        samples: int = DEFAULT_SAMPLES,
        runs: int = 1,
    ) -> None:
        if contact_sensing not in ("model", "ideal"):
            raise ParameterError(f"contact_sensing: expected 'model' or 'ideal', got {contact_sensing!r}")
        samples, runs = _count(samples, "samples"), _count(runs, "runs")
        self.params = params
        self.object = obj.validated() if obj is not None else None
        self.contact_sensing = contact_sensing
        self.plant = Plant(params, self.object)
        self.integrator = Integrator(self.plant, params.sample_time_s)
        p = self.plant
        # Radau runs the numpy right-hand side whatever the kernel: no plant work for auto to weigh
        rk4 = self.integrator.method == "rk4"
        work = plant_work(p.n, samples, self.integrator.n_sub, runs) if rk4 else 0
        self.kernel = resolve_kernel(kernel, work)
        if self.kernel == "compiled":
            p.compile()
        self.controller = Controller(params.controller, params.valves.mode, params.sample_time_s, p.lo, p.hi)
        self.detector = ContactDetector(
            params.detection,
            p.D,
            p.M0,
            p.k_el,
            p.b,
            p.J,
            p.hi,
            params.sample_time_s,
            params.joint.finger_index,
        )
        self._mode_names = np.array([POSITION, TORQUE])
        self._sampler = None  # step() as one compiled call (kernel.py), where the plant is compiled
        if p.compiled is not None and rk4:
            self._sampler = CompiledSampler(
                p.compiled,
                self.integrator,
                self.controller,
                self.detector,
                contact_sensing == "ideal",
                RUNAWAY_OMEGA_RAD_S,
                RUNAWAY_SPEED_M_S,
            )
        self.reset()

    # ---- the interface the coordination layer uses -------------------------------------------------
    @property
    def joints(self) -> tuple[str, ...]:
        return self.params.joints

    @property
    def sample_time_s(self) -> float:
        return self.params.sample_time_s

    @property
    def fingers(self) -> dict[str, tuple[str, ...]]:
        """Each finger's joints, base first."""
        return {f.name: tuple(self.joints[i] for i in f.joint_indices) for f in self.params.fingers}

    def reset(self) -> Sample:
        """Back to k = 0: fingers open, 0 bar, object at its spec position at rest."""
        self.k = 0
        self.x = self.plant.initial_state()
        self.plant.reset_slip()
        n = self.plant.n
        self.controller.reset()
        self.detector.reset(self.x[:n], self.plant.pressures(self.x)[0])
        self._contact = np.zeros(n, dtype=bool)
        self._M_est = np.zeros(n)
        self._last = self._measure(0.0, np.zeros(n), np.zeros(n, dtype=bool), self.x[:n].copy(), np.zeros(n))
        return self._last

    def step(self, phi_ref_rad: np.ndarray, torque_ref_Nm: np.ndarray) -> Sample:
        """One controller sample with references (phi_ref, M_ref) held over t_a (eq. 17)."""
        if self._sampler is not None:
            return self._step_compiled(phi_ref_rad, torque_ref_Nm)
        phi_ref = self._vector(phi_ref_rad, "phi_ref_rad")
        M_ref = self._vector(torque_ref_Nm, "torque_ref_Nm")
        n = self.plant.n
        cmd = self.controller.command(self.x[:n].copy(), self._M_est, self._contact, phi_ref, M_ref)
        return self._advance(cmd.u_P, cmd.u_V, cmd.torque_mode, phi_ref, M_ref)

    def step_open_loop(self, pump: float, valves: np.ndarray) -> Sample:
        """One sample with u_P and u_V given directly (tests, identification); the controller is bypassed."""
        u_P = check_number(pump, "pump")
        if not -1.0 <= u_P <= 1.0:
            raise SimulationError(f"pump: u_P must lie in [-1, 1], got {u_P}")
        u_V = self._vector(valves, "valves")
        if ((u_V < 0.0) | (u_V > 1.0)).any():
            raise SimulationError(f"valves: u_V must lie in [0, 1], got {u_V}")
        n = self.plant.n
        last = self._last
        return self._advance(u_P, u_V, np.zeros(n, dtype=bool), last.phi_ref_rad, last.torque_ref_Nm)

    def run(self, phi_r_rad: np.ndarray, M_r_Nm: np.ndarray) -> Trace:
        """Reset, then step through references [k, joint] (row k is used for the sample k -> k+1)."""
        phi_r = np.asarray(phi_r_rad, dtype=float)
        M_r = np.asarray(M_r_Nm, dtype=float)
        samples = [self.reset()]
        for k in range(phi_r.shape[0] - 1):
            samples.append(self.step(phi_r[k], M_r[k]))
        return Trace.from_samples(self.joints, samples)

    # ---- state access (tests, checkpoints) -------------------------------------------------------
    @property
    def state(self) -> np.ndarray:
        return self.x.copy()

    @property
    def state_names(self) -> list[str]:
        return self.integrator.names

    def set_state(self, x: np.ndarray) -> None:
        """Replace the plant state (same layout as ``state``); non-finite entries raise, naming them."""
        x = np.array(x, dtype=float)
        if x.shape != self.x.shape:
            raise SimulationError(f"state: expected shape {self.x.shape}, got {x.shape}")
        self.integrator.check_finite(x, self.k * self.sample_time_s)
        self.x = x
        self.plant.reset_slip()

    def energy_J(self) -> float:
        return self.plant.energy(self.x)

    def fluid_volumes(self) -> tuple[float, float, float]:
        """(sum V_A, V_VB, V_pumped) in m^3: sum V_A + V_VB - V_pumped is conserved."""
        n = self.plant.n
        x = self.x
        return float(x[2 * n : 3 * n].sum()), float(x[self.plant.i_VB]), float(x[self.plant.i_VP])

    def effective_object(self) -> ObjectSpec | None:
        """The object as it runs: every default resolved (normal damping and finger friction from the
        gripper file's ``contact`` section where the spec leaves them None)."""
        p = self.plant
        if self.object is None:
            return None
        return replace(
            self.object,
            normal_damping_N_s_per_m=p.d_F,
            mu_static=p.law.mu_static,
            mu_dynamic=p.law.mu_dynamic,
        )

    def change_world(self, support_enabled: bool, gravity_in_plane_m_per_s2: tuple[float, float]) -> None:
        """From the next sample on, the object stands on the support or not, and gravity in the hand's
        plane is the one given (a branch of a run: the lift probe takes the support away and turns
        gravity into the plane). The state is kept."""
        p = self.plant
        if p.obj is None:
            raise SimulationError("change_world: the gripper has no object")
        g_x = check_number(gravity_in_plane_m_per_s2[0], "gravity_in_plane_m_per_s2[0]")
        g_y = check_number(gravity_in_plane_m_per_s2[1], "gravity_in_plane_m_per_s2[1]")
        g_n = self.params.world.gravity_normal_m_per_s2
        p.support_normal = p.obj.mass_kg * g_n if support_enabled else 0.0
        p.g_x, p.g_y = g_x, g_y
        p.slip_sup, p.F_sup = False, (0.0, 0.0)
        if p.compiled is not None:  # the packed parameters hold the world: pack them again
            p.compile()
            if self._sampler is not None:
                assert p.compiled is not None
                self._sampler = CompiledSampler(
                    p.compiled,
                    self.integrator,
                    self.controller,
                    self.detector,
                    self.contact_sensing == "ideal",
                    RUNAWAY_OMEGA_RAD_S,
                    RUNAWAY_SPEED_M_S,
                )

    def run_geometry(self, phi_rad: np.ndarray, object_xy_m: np.ndarray) -> RunGeometry:
        """What a run's angles [k, joint] and object centres [k, 2] do to the geometry (validity.py)."""
        if self.object is None:
            raise SimulationError("run_geometry: the gripper has no object")
        return run_geometry(self.params, self.object, phi_rad, object_xy_m)

    def torque_capacity_Nm(self, phi_rad: np.ndarray) -> np.ndarray:
        """The largest contact torque per joint at angle phi (validity.torque_capacity_Nm)."""
        return torque_capacity_Nm(self.params, phi_rad)

    def finger_polylines(self, phi_rad: np.ndarray | None = None) -> list[np.ndarray]:
        return self.plant.kin.polylines(self.x[: self.plant.n] if phi_rad is None else phi_rad)

    # ---- internals --------------------------------------------------------------------------------
    def _vector(self, v: Any, name: str) -> np.ndarray:
        a = np.asarray(v, dtype=float)
        n = self.plant.n
        if a.shape != (n,):
            raise SimulationError(
                f"{name}: expected {n} values (one per joint {self.joints}), got shape {a.shape}"
            )
        if not np.isfinite(a).all():
            i = int(np.flatnonzero(~np.isfinite(a))[0])
            t = self.k * self.sample_time_s
            raise SimulationError(f"{name}[{self.joints[i]}] is {float(a[i])!r} at t = {t:.6g} s")
        return a

    def _advance(
        self, u_P: float, u_V: np.ndarray, torque_mode: np.ndarray, phi_ref: np.ndarray, M_ref: np.ndarray
    ) -> Sample:
        t0 = self.k * self.sample_time_s
        x = self.integrator.advance(self.x, t0, u_P, u_V * self.plant.Kv)
        contact = self.plant.sample_boundary(x)  # friction springs reset, then the true contact state
        self.x = x
        self.k += 1
        self._last = self._measure(u_P, u_V, torque_mode, phi_ref, M_ref, contact)
        return self._last

    def _step_compiled(self, phi_ref_rad: np.ndarray, torque_ref_Nm: np.ndarray) -> Sample:
        """``step`` in one compiled call: the same controller, plant, boundary, measurement and detection."""
        n = self.plant.n
        phi_ref = np.array(phi_ref_rad, dtype=float)  # a fresh contiguous array: one compiled signature
        M_ref = np.array(torque_ref_Nm, dtype=float)
        if phi_ref.shape != (n,) or M_ref.shape != (n,):
            self._vector(phi_ref, "phi_ref_rad")  # raises, naming it
            self._vector(M_ref, "torque_ref_Nm")
        assert self._sampler is not None
        status, x, u_P, p_VB, fo, bo = self._sampler.step(self.x, phi_ref, M_ref, self._M_est, self._contact)
        t_a = self.params.sample_time_s
        if status == 1:  # a non-finite reference; nothing has changed
            self._vector(phi_ref, "phi_ref_rad")
            self._vector(M_ref, "torque_ref_Nm")
        if status == 2:
            self.integrator.check(x, (self.k + 1) * t_a)
            raise SimulationError(f"t = {(self.k + 1) * t_a:.6g} s: the state failed its check")
        self.x = x
        self.k += 1
        fo.flags.writeable = False
        bo.flags.writeable = False
        i = self.plant.i_obj
        # the fields set directly: the frozen dataclass's __init__ (one object.__setattr__ per field)
        # costs a fifth of a compiled step
        s = _new(Sample)
        s.__dict__.update(
            k=self.k,
            t_s=self.k * t_a,
            phi_rad=fo[FO.PHI],
            omega_rad_per_s=fo[FO.OMEGA],
            torque_Nm=fo[FO.TORQUE],
            torque_est_Nm=fo[FO.M_EST],
            contact=bo[BO.CONTACT],
            contact_true=bo[BO.TRUE],
            contact_force_N=fo[FO.FORCE],
            valve=fo[FO.VALVE],
            pump=float(u_P),
            pressure_Pa=fo[FO.P_A],
            pressure_vb_Pa=float(p_VB),
            object_xy_m=_ro(x[i : i + 2].copy()),
            mode=_ro(self._mode_names[bo[BO.MODE].view(np.uint8)]),
            phi_ref_rad=fo[FO.PHI_REF],
            torque_ref_Nm=fo[FO.M_REF],
            volume_pumped_m3=float(x[self.plant.i_VP]),
            friction_force_N=fo[FO.FRICTION],
            **self._support(x),
        )
        self._last = s
        return self._last

    def _measure(
        self,
        u_P: float,
        u_V: np.ndarray,
        torque_mode: np.ndarray,
        phi_ref: np.ndarray,
        M_ref: np.ndarray,
        contact_state: tuple | None = None,
    ) -> Sample:
        n = self.plant.n
        x = self.x
        phi = x[:n].copy()
        p_A, p_VB = self.plant.pressures(x)
        torque, contact_true, force, friction = (
            self.plant.contact_state(x) if contact_state is None else contact_state
        )
        if self.k == 0:
            contact, M_est = np.zeros(n, dtype=bool), np.zeros(n)
        elif self.contact_sensing == "ideal":
            contact, M_est = contact_true.copy(), torque.copy()
        else:
            contact, M_est = self.detector.update(phi, p_A)
        self._contact = contact
        self._M_est = M_est
        i = self.plant.i_obj
        return Sample(
            k=self.k,
            t_s=self.k * self.sample_time_s,
            phi_rad=_ro(phi),
            omega_rad_per_s=_ro(x[n : 2 * n].copy()),
            torque_Nm=_ro(torque),
            torque_est_Nm=_ro(np.array(M_est, dtype=float)),
            contact=_ro(np.array(contact, dtype=bool)),
            contact_true=_ro(contact_true),
            contact_force_N=_ro(np.array(force, dtype=float)),
            valve=_ro(np.array(u_V, dtype=float)),
            pump=float(u_P),
            pressure_Pa=_ro(p_A),
            pressure_vb_Pa=float(p_VB),
            object_xy_m=_ro(x[i : i + 2].copy()),
            mode=_ro(self._mode_names[np.asarray(torque_mode, dtype=int)]),
            phi_ref_rad=_ro(np.array(phi_ref, dtype=float)),
            torque_ref_Nm=_ro(np.array(M_ref, dtype=float)),
            volume_pumped_m3=float(x[self.plant.i_VP]),
            friction_force_N=_ro(np.array(friction, dtype=float)),
            **self._support(x),
        )

    def _support(self, x: np.ndarray) -> dict[str, Any]:
        """The friction state fields of a Sample the plant holds outside the state vector."""
        p = self.plant
        slipping = p.slip_f.copy() if p.obj is not None else np.zeros(p.n, dtype=bool)
        return {
            "slipping": _ro(slipping),
            "support_force_N": _ro(np.array(p.F_sup, dtype=float)),
            "support_slipping": bool(p.slip_sup),
            "support_slip_m": _ro(x[p.i_ss : p.i_ss + 2].copy()),
        }


def load_gripper(
    path_or_dict: str | Path | Mapping[str, Any] | GripperParams,
    obj: ObjectSpec | None = None,
    contact_sensing: str = "model",
    *,
    sample_time_s: float | None = None,
    valve_mode: str | None = None,
    integration_method: str | None = None,
    kernel: str = "auto",
    samples: int = DEFAULT_SAMPLES,
    runs: int = 1,
) -> Gripper:
    """A Gripper from a parameter file (YAML/JSON), a bundled name ("two-finger", "five-finger") or a dict.

    ``sample_time_s``, ``valve_mode`` ("binary"/"pwm") and ``integration_method`` ("rk4"/"scipy")
    override the file. ``kernel`` picks the plant's implementation (jit.py): "compiled", "numpy", or
    "auto" (default; $SIMULATOR_KERNEL forces either over it): compiled when the plant work that follows
    is worth numba's load, judged from ``samples`` (per run, default one grasp of the bundled plan) and
    ``runs`` (of this size in this process, this one included).
    """
    params = load_params(path_or_dict)
    if sample_time_s is not None:
        params = replace(params, sample_time_s=check_number(sample_time_s, "sample_time_s", positive=True))
    if valve_mode is not None:
        if valve_mode not in ("binary", "pwm"):
            raise ParameterError(f"valve_mode: expected 'binary' or 'pwm', got {valve_mode!r}")
        params = replace(params, valves=replace(params.valves, mode=valve_mode))
    if integration_method is not None:
        if integration_method not in ("rk4", "scipy"):
            raise ParameterError(f"integration_method: expected 'rk4' or 'scipy', got {integration_method!r}")
        params = replace(params, integration=replace(params.integration, method=integration_method))
    return Gripper(params, obj, contact_sensing, kernel, samples, runs)
