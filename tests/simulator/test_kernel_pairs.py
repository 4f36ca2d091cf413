"""One source per simulator kernel: every ``njit`` function is a law's compiled twin (one body for both
paths, ``jit.njit_law``), a composed kernel of kernel.py (``jit.composed``, compared on whole samples in
test_kernel.py), or a kernel registered with the numpy reference it restates (``jit.kernel_of``); every
registered pair is checked here on drawn inputs, the kernel's plain Python body (the dispatcher's
``py_func`` once numba is loaded) against the reference, to 1e-12."""

from __future__ import annotations

import ast
import functools
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import simulator.gripper
import simulator.kernel  # every module with kernels imported: the registry is complete
from simulator import actuator, jit, load_gripper, load_params
from simulator.contact_object import FrictionLaw
from simulator.controller import Controller
from simulator.kinematics import Kinematics, chain_bounds
from simulator.params import BUNDLED, read_file

ROOT = Path(__file__).resolve().parents[2]
RTOL = 1e-12
Draw = Callable[[st.SearchStrategy[Any]], Any]
Case = Callable[[Draw], list[tuple[Any, Any]]]  # [(kernel's value, reference's value), ...]


def _num(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False, allow_subnormal=False)


def _arr(draw: Draw, n: int, lo: float, hi: float) -> np.ndarray:
    return np.array([draw(_num(lo, hi)) for _ in range(n)])


def _bools(draw: Draw, n: int) -> np.ndarray:
    return np.array([draw(st.booleans()) for _ in range(n)])


def _name(fn: Callable[..., Any]) -> str:
    return f"{fn.__module__}.{fn.__qualname__}"


CASES: dict[str, Case] = {}


def case(name: str) -> Callable[[Case], Case]:
    def add(fn: Case) -> Case:
        CASES[name] = fn
        return fn

    return add


def _kernel(name: str) -> Callable[..., Any]:
    return next(k for k, _ in jit.PAIRS if _name(k) == name)


def _reference(name: str) -> Callable[..., Any]:
    return next(r for k, r in jit.PAIRS if _name(k) == name)


# ---- contact_object ------------------------------------------------------------------------------------
@case("simulator.contact_object.finger_contacts_kernel")
def _finger_contacts(draw: Draw) -> list[tuple[Any, Any]]:
    n = draw(st.integers(1, 2))
    Px, Py = _arr(draw, n, -0.1, 0.1), _arr(draw, n, -0.1, 0.1)
    L, th = _arr(draw, n, 0.01, 0.1), _arr(draw, n, -np.pi, np.pi)
    ex, ey = L * np.sin(th), L * np.cos(th)
    inv_L2, r_eff = 1.0 / (L * L), _arr(draw, n, 0.005, 0.03)
    ox, oy = draw(_num(-0.1, 0.1)), draw(_num(-0.1, 0.1))
    r, nv, dist, delta = _reference("simulator.contact_object.finger_contacts_kernel")(
        Px + 1j * Py, ex + 1j * ey, inv_L2, r_eff, complex(ox, oy)
    )
    rx, ry, nx, ny, d, de = (np.empty(n) for _ in range(6))
    kernel = _kernel("simulator.contact_object.finger_contacts_kernel")
    deepest = kernel(Px, Py, ex, ey, inv_L2, r_eff, ox, oy, rx, ry, nx, ny, d, de)
    return [
        (rx, r.real),
        (ry, r.imag),
        (nx, nv.real),
        (ny, nv.imag),
        (d, dist),
        (de, delta),
        (deepest, delta.max()),
    ]


@case("simulator.contact_object.contact_force_kernel")
def _contact_forces(draw: Draw) -> list[tuple[Any, Any]]:
    n = draw(st.integers(1, 2))
    nx, ny = _arr(draw, n, -0.05, 0.05), _arr(draw, n, -0.05, 0.05)
    dist = np.hypot(nx, ny)
    delta, s = _arr(draw, n, -0.005, 0.005), _arr(draw, n, -0.005, 0.005)
    vrx, vry = _arr(draw, n, -0.5, 0.5), _arr(draw, n, -0.5, 0.5)
    mu = _arr(draw, n, 0.0, 1.5)
    k_F, d_F, k_t, c_t = draw(_num(10, 2000)), draw(_num(0, 10)), draw(_num(10, 2000)), draw(_num(0, 5))
    law = FrictionLaw(1.0, 0.5, 1e-3, k_t, c_t)
    F, Fn, f, vt, ds = _reference("simulator.contact_object.contact_force_kernel")(
        nx + 1j * ny, dist, delta, vrx + 1j * vry, s, mu, k_F, d_F, law
    )
    got = np.array(
        [
            _kernel("simulator.contact_object.contact_force_kernel")(
                nx[i], ny[i], dist[i], delta[i], vrx[i], vry[i], s[i], mu[i], k_F, d_F, k_t, c_t
            )
            for i in range(n)
        ]
    )
    return [
        (got[:, 0], F.real),
        (got[:, 1], F.imag),
        (got[:, 2], Fn),
        (got[:, 3], f),
        (got[:, 4], vt),
        (got[:, 5], ds),
    ]


@case("simulator.contact_object.update_slip_kernel")
def _update_slip(draw: Draw) -> list[tuple[Any, Any]]:
    n = draw(st.integers(1, 2))
    slipping, Fn = _bools(draw, n), _arr(draw, n, 0.0, 5.0) * _bools(draw, n)
    f, vt = _arr(draw, n, -5.0, 5.0), _arr(draw, n, -0.01, 0.01)
    law = FrictionLaw(draw(_num(0, 1.5)), 0.3, draw(_num(0, 0.01)), 500.0, 0.0)
    want = _reference("simulator.contact_object.update_slip_kernel")(slipping, Fn, f, vt, law)
    got = [
        _kernel("simulator.contact_object.update_slip_kernel")(
            bool(slipping[i]), Fn[i], f[i], vt[i], law.mu_static, law.stick_velocity_m_per_s
        )
        for i in range(n)
    ]
    return [(np.array(got), want)]


@case("simulator.contact_object.reanchor_kernel")
def _reanchor(draw: Draw) -> list[tuple[Any, Any]]:
    n = draw(st.integers(1, 2))
    s, Fn, mu = _arr(draw, n, -0.01, 0.01), _arr(draw, n, 0.0, 5.0), _arr(draw, n, 0.0, 1.5)
    k_t = draw(_num(10, 2000))
    want = _reference("simulator.contact_object.reanchor_kernel")(s, Fn, mu, k_t)
    got = [_kernel("simulator.contact_object.reanchor_kernel")(s[i], Fn[i], mu[i], k_t) for i in range(n)]
    return [(np.array(got), want)]


# ---- mechanics -----------------------------------------------------------------------------------------
@case("simulator.mechanics.stop_reaction_kernel")
def _stop_reaction(draw: Draw) -> list[tuple[Any, Any]]:
    n = draw(st.integers(1, 2))
    alpha, at_lo, at_hi = _arr(draw, n, -1e4, 1e4), _bools(draw, n), _bools(draw, n)
    want = _reference("simulator.mechanics.stop_reaction_kernel")(alpha, at_lo, at_hi)
    got = [
        _kernel("simulator.mechanics.stop_reaction_kernel")(alpha[i], bool(at_lo[i]), bool(at_hi[i]))
        for i in range(n)
    ]
    return [(np.array(got), want)]


def _joint_range(draw: Draw, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    lo = _arr(draw, n, -0.5, 0.5)
    hi = lo + _arr(draw, n, 0.0, 2.0)
    phi = np.array([draw(st.sampled_from([lo[i], hi[i]]) | _num(-1.0, 3.0)) for i in range(n)])
    return phi, lo, hi


@case("simulator.mechanics.resting_on_stops_kernel")
def _resting_on_stops(draw: Draw) -> list[tuple[Any, Any]]:
    n = draw(st.integers(1, 2))
    phi, lo, hi = _joint_range(draw, n)
    want = _reference("simulator.mechanics.resting_on_stops_kernel")(phi, lo, hi)
    at_lo, at_hi = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    got = _kernel("simulator.mechanics.resting_on_stops_kernel")(phi, lo, hi, at_lo, at_hi)
    pairs: list[tuple[Any, Any]] = [(got, want is not None)]
    if want is not None:
        pairs += [(at_lo, want[0]), (at_hi, want[1])]
    return pairs


@case("simulator.mechanics.project_limits_kernel")
def _project_limits(draw: Draw) -> list[tuple[Any, Any]]:
    n = draw(st.integers(1, 2))
    phi, lo, hi = _joint_range(draw, n)
    omega = _arr(draw, n, -10.0, 10.0)
    want_phi, want_omega = phi.copy(), omega.copy()
    _reference("simulator.mechanics.project_limits_kernel")(want_phi, want_omega, lo, hi)
    _kernel("simulator.mechanics.project_limits_kernel")(phi, omega, lo, hi)
    return [(phi, want_phi), (omega, want_omega)]


# ---- kinematics: the bundled hands (single-link fingers and serial chains) ------------------------------
@functools.cache
def _kinematics(gripper: str) -> tuple[Kinematics, tuple[Any, ...]]:
    """The hand's Kinematics and the kernels' geometry (s, L, base x, base y, chain bounds, serial)."""
    p = load_params(read_file(BUNDLED[gripper]))
    kin, j = Kinematics(p), p.joint
    return kin, (
        np.array(j.closing_direction, dtype=float),
        np.array(j.link_length_m),
        np.array(j.base_x_m),
        np.array(j.base_y_m),
        chain_bounds(np.asarray(p.chain)),
        kin.serial,
    )


def _frames(draw: Draw) -> tuple[Kinematics, np.ndarray, tuple[Any, ...], np.ndarray, np.ndarray]:
    kin, geo = _kinematics(draw(st.sampled_from(["two-finger", "five-finger"])))
    phi = _arr(draw, kin.n, 0.0, np.pi / 2)
    Px, Py, ex, ey = (np.empty(kin.n) for _ in range(4))
    _kernel("simulator.kinematics.frames_kernel")(phi, *geo, Px, Py, ex, ey)
    return kin, phi, geo, Px + 1j * Py, ex + 1j * ey


@case("simulator.kinematics.frames_kernel")
def _frames_case(draw: Draw) -> list[tuple[Any, Any]]:
    kin, phi, _geo, P, e = _frames(draw)
    want_P, want_e = _reference("simulator.kinematics.frames_kernel")(kin, phi)
    return [(P.real, want_P.real), (P.imag, want_P.imag), (e.real, want_e.real), (e.imag, want_e.imag)]


@case("simulator.kinematics.point_velocity_kernel")
def _point_velocity(draw: Draw) -> list[tuple[Any, Any]]:
    kin, _phi, geo, P, e = _frames(draw)
    t, omega = _arr(draw, kin.n, 0.0, 1.0), _arr(draw, kin.n, -5.0, 5.0)
    r = t * e
    want = _reference("simulator.kinematics.point_velocity_kernel")(kin, r, omega, P)
    vx, vy = np.empty(kin.n), np.empty(kin.n)
    kernel = _kernel("simulator.kinematics.point_velocity_kernel")
    kernel(r.real, r.imag, omega, P.real, P.imag, geo[0], geo[4], geo[5], vx, vy)
    return [(vx, want.real), (vy, want.imag)]


@case("simulator.kinematics.generalized_torque_kernel")
def _generalized_torque(draw: Draw) -> list[tuple[Any, Any]]:
    kin, _phi, geo, P, e = _frames(draw)
    r = _arr(draw, kin.n, 0.0, 1.0) * e
    F = _arr(draw, kin.n, -2.0, 2.0) + 1j * _arr(draw, kin.n, -2.0, 2.0)
    want = _reference("simulator.kinematics.generalized_torque_kernel")(kin, F, r, P)
    tau = np.empty(kin.n)
    _kernel("simulator.kinematics.generalized_torque_kernel")(
        F.real, F.imag, r.real, r.imag, P.real, P.imag, geo[0], geo[4], geo[5], tau
    )
    return [(tau, want)]


# ---- controller and detection --------------------------------------------------------------------------
@case("simulator.controller.command_kernel")
def _command(draw: Draw) -> list[tuple[Any, Any]]:
    d = read_file(BUNDLED["two-finger"])
    d["controller"] = {
        **d["controller"],
        "fuzzy_adaptation": draw(st.booleans()),
        "pull_away_opens_only": draw(st.booleans()),
    }
    p = load_params(d)
    n = draw(st.integers(1, 2))
    lo, hi = np.zeros(n), np.full(n, np.pi / 2)
    ctl = Controller(p.controller, draw(st.sampled_from(["binary", "pwm"])), 0.01, lo, hi)
    ctl.integral, ctl.direction = draw(_num(0.0, 0.5)), draw(st.sampled_from([-1, 0, 1]))
    state = np.array([ctl.integral, float(ctl.direction)])
    phi = np.array([draw(st.sampled_from([0.0, np.pi / 2]) | _num(0.0, np.pi / 2)) for _ in range(n)])
    phi_ref, M_est = _arr(draw, n, 0.0, np.pi / 2), _arr(draw, n, -0.1, 0.1)
    M_ref = np.array([draw(st.sampled_from([0.0, 0.05, -0.01]) | _num(-0.1, 0.1)) for _ in range(n)])
    contact = _bools(draw, n)
    c = ctl.packed()
    want = _reference("simulator.controller.command_kernel")(ctl, phi, M_est, contact, phi_ref, M_ref)
    u_V, mode, demand = np.zeros(n), np.zeros(n, dtype=bool), np.zeros(n)
    kernel = _kernel("simulator.controller.command_kernel")
    u_P = kernel(phi, M_est, contact, phi_ref, M_ref, lo, hi, c, state, u_V, mode, demand)
    return [
        (u_P, want.u_P),
        (u_V, want.u_V),
        (mode, want.torque_mode),
        (demand, want.demand),
        (state, np.array([ctl.integral, float(ctl.direction)])),
    ]


@functools.cache
def _detector_gripper(gripper: str) -> Any:
    return load_gripper(gripper, kernel="numpy")


def _detect(draw: Draw, gripper: str) -> tuple[Any, list[Any], Any, np.ndarray]:
    det = _detector_gripper(gripper).detector
    p, n = det.p, det.D.size
    phi = _arr(draw, n, 0.0, np.pi / 2)
    p_A = _arr(draw, n, 0.0, 3e5)
    det.reset(_arr(draw, n, 0.0, np.pi / 2), _arr(draw, n, 0.0, 3e5))
    det.w_prev = _arr(draw, n, -5.0, 5.0)
    det.contact = _bools(draw, n)
    det.count = np.array([draw(st.integers(0, p.debounce_samples - 1)) for _ in range(n)])
    state = det.kernel_state()
    M_est = np.zeros(n)
    _kernel("simulator.detection.detect_kernel")(
        phi,
        p_A,
        *det.kernel_constants(),
        *state,
        M_est,
    )
    want = _reference("simulator.detection.detect_kernel")(det, phi, p_A)
    return det, state, want, M_est


@case("simulator.detection.detect_kernel")
def _detect_case(draw: Draw) -> list[tuple[Any, Any]]:
    det, state, want, M_est = _detect(draw, "two-finger")
    return [
        (M_est, want[1]),
        (state[0], det.contact),
        (state[1], det.count),
        (state[2], det.phi_prev),
        (state[3], det.w_prev),
        (state[4], det.G_prev),
        (state[0], want[0]),
    ]


@case("simulator.detection.finger_contact_kernel")
def _finger_contact(draw: Draw) -> list[tuple[Any, Any]]:
    det, state, want, _M = _detect(draw, "five-finger")  # per_finger: each joint reports its finger
    assert det.p.per_finger
    out = np.zeros(det.D.size, dtype=bool)
    _kernel("simulator.detection.finger_contact_kernel")(state[0], np.array(det.finger, dtype=np.int64), out)
    return [(out, want[0])]


# ---- the tests -----------------------------------------------------------------------------------------
def _assert_pairs(pairs: list[tuple[Any, Any]]) -> None:
    for i, (got, want) in enumerate(pairs):
        got, want = np.asarray(got), np.asarray(want)
        if want.dtype == bool:
            assert np.array_equal(got, want), (i, got, want)
        else:
            np.testing.assert_allclose(got, want, rtol=RTOL, atol=1e-15, err_msg=f"output {i}")


PAIR_NAMES = sorted(_name(k) for k, _ in jit.PAIRS)


@pytest.mark.parametrize("name", PAIR_NAMES)
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_every_registered_kernel_equals_its_reference(name: str, data: st.DataObject) -> None:
    """The kernel's plain body against its numpy reference on drawn, physically sensible inputs."""
    _assert_pairs(CASES[name](data.draw))


def test_every_registered_pair_has_drawn_inputs() -> None:
    assert set(PAIR_NAMES) == set(CASES)
    assert len(PAIR_NAMES) == len(set(PAIR_NAMES))


def test_every_compiled_function_has_one_source() -> None:
    """Each ``njit`` function of the simulator is a law's twin, a composed kernel or a registered pair."""
    assert jit.unregistered() == []
    for fn in jit.recorded():
        law = jit.law_of(fn)
        if law is not None:  # the twin runs the law's own code: one body
            assert fn is not law
            assert fn.__code__ is law.__code__
    assert sum(jit.law_of(fn) is not None for fn in jit.recorded()) >= 10
    # and nothing escapes the record: every @njit or njit_law(...) in the package's source was recorded
    in_source = set()
    for path in (ROOT / "simulator").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef) and any(
                isinstance(d, ast.Name) and d.id == "njit" for d in node.decorator_list
            ):
                in_source.add(f"{path.stem}.{node.name}")
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "njit_law":
                in_source.add(f"{path.stem}.{ast.unparse(node.args[0])}")
    recorded = {f"{fn.__module__.rpartition('.')[2]}.{fn.__name__}" for fn in jit.recorded()}
    assert in_source <= recorded
    assert len(in_source) >= 30


def test_an_unregistered_kernel_is_reported(monkeypatch) -> None:
    """The check above fails on a new ``@njit`` that is not registered, and passes once it is."""
    monkeypatch.setattr(jit, "_compiled", list(jit._compiled))
    monkeypatch.setattr(jit, "_pending", list(jit._pending))
    monkeypatch.setattr(jit, "PAIRS", list(jit.PAIRS))
    fake = types.ModuleType("simulator.fake_component")
    exec("def stray_kernel(x):\n    return -x\n", fake.__dict__)
    monkeypatch.setattr(jit, "_numba", None)  # recorded, not compiled
    stray = jit.njit(fake.stray_kernel)
    assert jit.unregistered() == ["simulator.fake_component.stray_kernel"]
    jit.kernel_of(abs)(stray)
    assert jit.unregistered() == []


@settings(max_examples=200, deadline=None)
@given(
    V_A=_num(0.0, 1e-4),
    phi=_num(0.0, np.pi / 2),
    V0=_num(1e-7, 1e-5),
    D=_num(1e-7, 1e-5),
    C_A=_num(1e-12, 1e-9),
)
def test_both_forms_of_eq_16_agree(V_A: float, phi: float, V0: float, D: float, C_A: float) -> None:
    """The measured p_A and the right-hand side's (1 / C_A precomputed) differ by rounding only."""
    laws: Any = actuator  # the laws take scalars on the compiled path and arrays on the numpy one
    a = laws.actuator_pressure(V_A, phi, V0, D, C_A)
    b = laws.chamber_pressure(V_A, phi, D, 1.0 / C_A, V0 / C_A)
    scale = (abs(V_A) + abs(V0) + abs(D * phi)) / C_A
    assert abs(a - b) <= 1e-14 * scale
    assert actuator.valve_block_pressure(V_A, V0, C_A) == pytest.approx(
        actuator.block_pressure(V_A, V0, 1.0 / C_A), rel=1e-14, abs=1e-14 * (V_A + V0) / C_A
    )


def test_the_kernels_are_the_modules_twins() -> None:
    """The numpy path calls the laws themselves, not their compiled twins."""
    assert simulator.gripper is not None
    from simulator import contact_object, dynamics, pump

    assert dynamics.palm_force is contact_object.palm_force
    assert jit.law_of(contact_object.palm_force_kernel) is contact_object.palm_force
    assert jit.law_of(pump.pump_flow_kernel) is pump.pump_delivery


def test_the_packed_parameters_are_named_fields() -> None:
    """pj's rows and ps's entries are named (kernel.PJ, kernel.PS), as are the workspace, the outputs, the
    step's constants and the controller's parameters: one name per row, rows 0..n-1; a plant's packed
    arrays have exactly those rows, each field read by name."""
    from simulator import controller, kernel

    for fields, size in (
        (kernel.PJ, kernel.N_PJ),
        (kernel.PS, kernel.N_PS),
        (kernel.W, kernel.N_W),
        (kernel.FO, kernel.N_FO),
        (kernel.BO, kernel.N_BO),
        (kernel.CFG, kernel.N_CFG),
        (controller.CP, controller.N_C),
    ):
        assert issubclass(fields, jit.Fields)
        assert sorted(int(f) for f in fields) == list(range(size))
        assert len({f.name for f in fields}) == size
    g = load_gripper("two-finger", obj=simulator.ObjectSpec.from_cm(1.5, 0.0, 4.75), kernel="numpy")
    pj, ps, _links = kernel.pack(g.plant)
    assert pj.shape == (kernel.N_PJ, g.plant.n)
    assert ps.shape == (kernel.N_PS,)
    assert np.array_equal(pj[kernel.PJ.D], g.plant.D)
    assert np.array_equal(pj[kernel.PJ.KV], g.plant.Kv)
    assert ps[kernel.PS.HAS_OBJ] == 1.0
    assert g.plant.obj is not None
    assert ps[kernel.PS.RADIUS] == g.plant.obj.radius_m
    assert ps[kernel.PS.SERIAL] == g.plant.kin.serial
    assert ps[kernel.PS.C_VB] == g.plant.C_VB


# ---- the laws themselves, on both paths: the law and its compiled twin (where numba imports) -----------
def _both(module: types.ModuleType, law: str, twin: str) -> list[Callable[..., Any]]:
    """The law and the kernel bound in its module (the dispatcher once numba is loaded)."""
    jit.load()
    return [getattr(module, law), getattr(module, twin)]


@settings(max_examples=150, deadline=None)
@given(
    oy=_num(-0.05, 0.05),
    voy=_num(-1.0, 1.0),
    radius=_num(0.005, 0.03),
    palm_y=_num(-0.05, 0.05),
    k_F=_num(10, 2000),
    d_F=_num(0.0, 10.0),
)
def test_the_palm_pushes_and_damps_the_approach(oy, voy, radius, palm_y, k_F, d_F) -> None:
    from simulator import contact_object as co

    delta = radius - (oy - palm_y)
    for f in _both(co, "palm_force", "palm_force_kernel"):
        F = f(oy, voy, radius, palm_y, k_F, d_F)
        assert F >= 0.0
        if delta <= 0.0:
            assert F == 0.0
        elif voy < 0.0:  # moving into the palm: the damper adds to the spring
            assert k_F * delta <= F
        else:
            assert k_F * delta >= F


@settings(max_examples=150, deadline=None)
@given(
    fx=_num(-2.0, 2.0),
    fy=_num(-2.0, 2.0),
    th=_num(-np.pi, np.pi),
    slipping=st.booleans(),
    normal=_num(0.0, 1.0),
    mu_s=_num(0.0, 1.5),
    ratio=_num(0.0, 1.0),
)
def test_the_support_holds_up_to_mu_s_and_slides_against_its_direction(
    fx, fy, th, slipping, normal, mu_s, ratio
) -> None:
    from simulator import contact_object as co

    ux, uy, mu_d = np.cos(th), np.sin(th), mu_s * ratio
    push = np.hypot(fx, fy)
    for f in _both(co, "support_friction", "support_friction_kernel"):
        sfx, sfy, p = f(fx, fy, ux, uy, slipping, normal, mu_s, mu_d)
        assert p == pytest.approx(push, rel=1e-12, abs=1e-300)
        if slipping:
            want = (-mu_d * normal * ux, -mu_d * normal * uy)
            assert (sfx, sfy) == pytest.approx(want, rel=1e-12, abs=1e-15)
        elif push <= mu_s * normal:
            assert (sfx, sfy) == (-fx, -fy)  # held: cancels the push
        else:
            assert np.hypot(sfx, sfy) == pytest.approx(mu_s * normal, rel=1e-12)
            assert sfx * fx + sfy * fy <= 0.0


@settings(max_examples=150, deadline=None)
@given(
    u=_num(-1.0, 1.0),
    p_VB=_num(-2e5, 8e5),
    dp=_num(0.0, 1e5),
    q=_num(1e-7, 1e-4),
    p_max=_num(1e5, 1e6),
    p_min=_num(-1e5, 0.0),
)
def test_the_pump_delivers_in_its_direction_and_stalls_at_its_limits(u, p_VB, dp, q, p_max, p_min) -> None:
    from simulator import pump

    for f in _both(pump, "pump_delivery", "pump_flow_kernel"):
        Q = f(u, p_VB, q, p_max, p_min)
        assert Q * u >= 0.0
        assert abs(Q) <= abs(u) * q * (1 + 1e-15)
        if u > 0.0:
            assert f(u, p_VB + dp, q, p_max, p_min) <= Q  # less flow against more pressure
            assert f(u, p_max + dp, q, p_max, p_min) == 0.0
        elif u < 0.0 and p_min < 0.0:
            assert f(u, p_VB - dp, q, p_max, p_min) >= Q  # less suction against a lower pressure
        if u == 0.0:
            assert Q == 0.0


@settings(max_examples=150, deadline=None)
@given(g=_num(0.0, 1e-8), dp=_num(-6e5, 6e5), lam=_num(1.0, 1e9))
def test_a_valve_dissipates_and_is_odd(g, dp, lam) -> None:
    from simulator import valves

    for f in _both(valves, "valve_flow", "valve_flow_kernel"):
        Q = f(g, dp, lam)
        assert Q * dp >= 0.0
        assert f(g, -dp, lam) == -Q
        assert abs(Q) <= g * np.sqrt(abs(dp)) * (1 + 1e-12)


@settings(max_examples=150, deadline=None)
@given(vx=_num(-1.0, 1.0), vy=_num(-1.0, 1.0), px=_num(-1.0, 1.0), py=_num(-1.0, 1.0), moving=st.booleans())
def test_a_support_slides_along_its_velocity_or_its_push(vx, vy, px, py, moving) -> None:
    from simulator import contact_object as co

    if not moving:
        vx = vy = 0.0
    along = (vx, vy) if (vx, vy) != (0.0, 0.0) else (px, py)
    for f in _both(co, "slip_direction", "slip_direction_kernel"):
        ux, uy = f(vx, vy, px, py)
        if along == (0.0, 0.0):
            assert (ux, uy) == (0.0, 0.0)
            continue
        assert np.hypot(ux, uy) == pytest.approx(1.0, rel=1e-12)
        assert ux * along[0] + uy * along[1] > 0.0
        assert abs(ux * along[1] - uy * along[0]) <= 1e-12 * np.hypot(*along)


@settings(max_examples=100, deadline=None)
@given(e=_num(0.0, 3.0), de=_num(0.0, 1.0))
def test_the_fuzzy_gain_grows_from_half_to_one_and_a_half(e, de) -> None:
    from simulator import controller

    for f in _both(controller, "fuzzy_gain", "fuzzy_gain_kernel"):
        assert 0.5 <= f(e) <= 1.5
        assert f(0.0) == 0.5
        assert f(1.0 + e) == 1.5
        assert f(e + de) >= f(e) - 1e-15


@settings(max_examples=150, deadline=None)
@given(
    V0=_num(1e-7, 1e-5),
    D=_num(1e-7, 1e-5),
    C_A=_num(1e-12, 1e-9),
    phi=_num(0.0, np.pi / 2),
    dV=_num(1e-9, 1e-6),
)
def test_a_chamber_s_pressure_grows_with_its_fluid_and_falls_as_it_opens(V0, D, C_A, phi, dV) -> None:
    """eq. 16 in both forms, on both paths: zero at the geometric volume, (V_A - V_g) / C_A beyond it."""
    pairs: tuple[tuple[list[Callable[..., Any]], Any], ...] = (
        (_both(actuator, "actuator_pressure", "actuator_pressure_kernel"), (V0, D, C_A)),
        (_both(actuator, "chamber_pressure", "chamber_pressure_kernel"), None),
    )
    for laws, args in pairs:
        for g in laws:

            def p_A(V_A: float, angle: float, g: Callable[..., Any] = g, args: Any = args) -> float:
                if args is not None:
                    return g(V_A, angle, V0, D, C_A)
                return g(V_A, angle, D, 1.0 / C_A, V0 / C_A)

            V_g = V0 + D * phi
            scale = (V0 + D * phi) / C_A
            assert abs(p_A(V_g, phi)) <= 1e-14 * scale
            assert p_A(V_g + dV, phi) == pytest.approx(dV / C_A, rel=1e-6, abs=1e-13 * scale)
            assert p_A(V_g + dV, phi + 0.1) < p_A(V_g + dV, phi)
    for block in _both(actuator, "valve_block_pressure", "valve_block_pressure_kernel"):
        assert block(V0 + dV, V0, C_A) == pytest.approx(dV / C_A, rel=1e-6)
        assert block(V0, V0, C_A) == 0.0
    for block in _both(actuator, "block_pressure", "block_pressure_kernel"):
        assert block(V0 + dV, V0, 1.0 / C_A) == pytest.approx(dV / C_A, rel=1e-6)
        assert block(V0, V0, 1.0 / C_A) == 0.0
