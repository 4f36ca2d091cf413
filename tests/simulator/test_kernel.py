"""The compiled plant against the numpy reference, piece by piece: one RK4 sample from states along
contact-rich runs (two and five fingers, stick and slip), the sample boundary (contact torque, contact,
normal force per link), the controller and the detector (per joint and per finger) on random inputs; and
the switch itself (names, auto's choice by plant work, numba loaded only for a compiled plant, the notice,
the cache directory, the digest that keys the cache)."""

from __future__ import annotations

import ast
import itertools
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from simulator import ObjectSpec, ParameterError, jit, load_gripper, plan_grasp
from simulator.controller import Controller

ROOT = Path(__file__).resolve().parents[2]
needs_numba = pytest.mark.skipif(not jit.load(), reason="numba does not import")


def _rel(got: np.ndarray, ref: np.ndarray, n: int) -> float:
    """Largest difference relative to the run's magnitude of each block of the state (angles, rates,
    volumes, block volume, pumped volume, object position, object velocity, springs and slip distances);
    rows are samples."""
    edges = [0, n, 2 * n, 3 * n, 3 * n + 1, 3 * n + 2, 3 * n + 4, 3 * n + 6, 4 * n + 8]
    return max(
        float(np.max(np.abs(got[:, i:j] - ref[:, i:j]))) / max(float(np.max(np.abs(ref[:, i:j]))), 1e-300)
        for i, j in itertools.pairwise(edges)
    )


def _friction(plant) -> tuple:
    return plant.slip_f.copy(), plant.mu_f.copy(), plant.slip_sup, plant.F_sup


def _set_friction(plant, state: tuple) -> None:
    plant.slip_f, plant.mu_f = state[0].copy(), state[1].copy()
    plant.slip_sup, plant.F_sup = state[2], state[3]


@needs_numba
@pytest.mark.parametrize(
    ("gripper", "obj", "k_end"),
    [
        ("two-finger", (2.25, 0.25, 4.75), 200),  # scenario 6: the forefinger first, the object pushed
        ("two-finger", (1.275, -0.25, 4.75), 200),  # scenario 5: slips on the support
        ("five-finger", (1.5, 0.0, 4.75), 120),
    ],
)
def test_one_sample_from_states_along_a_run(gripper, obj, k_end) -> None:
    """From the same state, inputs and friction state, one compiled sample equals one numpy sample to
    1e-12 of each state block's magnitude over the run, and leaves the same stick/slip state behind."""
    spec = ObjectSpec.from_cm(*obj)
    plan = plan_grasp(gripper, ObjectSpec.from_cm(1.5, 0.0, 4.75))
    g = load_gripper(gripper, obj=spec, kernel="compiled")
    plant, integ = g.plant, g.integrator
    g.reset()
    slips = 0
    gots, refs = [], []
    for k in range(k_end):
        s = g.step(plan.phi_r_rad[k], plan.M_r_Nm[k])
        if k % 5:
            continue
        x0 = g.state
        g_V = s.valve * plant.Kv
        before = _friction(plant)
        ref = integ._advance_rk4(x0, s.pump, g_V)
        after_ref = _friction(plant)
        _set_friction(plant, before)
        assert plant.compiled is not None
        got, ok = plant.compiled.advance(x0, s.pump, g_V, integ.n_sub, integ.h, 1e5, 1e3)
        assert ok
        gots.append(got)
        refs.append(ref)
        after = _friction(plant)
        assert np.array_equal(after[0], after_ref[0]), k
        assert after[2] == after_ref[2], k
        assert np.array_equal(after[1], after_ref[1]), k
        np.testing.assert_allclose(after[3], after_ref[3], rtol=1e-12, atol=1e-13)  # support friction
        i_ss = plant.i_ss  # the support's slip distance grows only while it slips (within the sample)
        slips += bool(after[0].any() or after[2] or (got[i_ss : i_ss + 2] > x0[i_ss : i_ss + 2]).any())
        _set_friction(plant, before)
        # the sample boundary too: springs relaxed in place, contact torque, contact, normal, friction force
        xa, xb = x0.copy(), x0.copy()
        plant.compiled, compiled = None, plant.compiled
        want = plant.sample_boundary(xa)
        plant.compiled = compiled
        _set_friction(plant, before)
        have = plant.sample_boundary(xb)
        assert np.allclose(xb, xa, rtol=1e-12, atol=0.0)
        np.testing.assert_allclose(have[0], want[0], rtol=1e-12, atol=1e-15)
        assert np.array_equal(have[1], want[1])
        np.testing.assert_allclose(have[2], want[2], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(have[3], want[3], rtol=1e-12, atol=1e-15)  # friction force per link
        _set_friction(plant, before)
    assert len(refs) == k_end // 5
    assert _rel(np.array(gots), np.array(refs), plant.n) < 1e-12
    if obj[1] == -0.25:
        assert slips > 0  # the comparison went through slipping contacts


@needs_numba
@pytest.mark.parametrize(("valve_mode", "fuzzy"), [("binary", False), ("pwm", True)])
def test_controller_kernel_matches_the_controller(two_finger_dict, valve_mode, fuzzy) -> None:
    from simulator import load_params
    from simulator.controller import command_kernel

    d = dict(two_finger_dict)
    d["controller"] = {**d["controller"], "fuzzy_adaptation": fuzzy}
    p = load_params(d)
    n = 5
    lo, hi = np.zeros(n), np.full(n, np.pi / 2)
    ref = Controller(p.controller, valve_mode, 0.01, lo, hi)
    ctl = Controller(p.controller, valve_mode, 0.01, lo, hi)
    c, state = ctl.packed(), np.zeros(2)
    rng = np.random.default_rng(7)
    for _ in range(400):
        phi = rng.choice([0.0, np.pi / 2, 0.3, 0.31], size=n) + rng.normal(0, 0.01, n) * rng.integers(0, 2, n)
        phi = np.clip(phi, lo, hi)
        phi_ref = phi + rng.normal(0, 0.1, n) * rng.integers(0, 2, n)
        M_ref = rng.choice([0.0, 0.05, -0.01], size=n)
        M_est = rng.normal(0.02, 0.03, n)
        contact = rng.integers(0, 2, n).astype(bool)
        want = ref.command(phi, M_est, contact, phi_ref, M_ref)
        u_V, mode, demand = np.zeros(n), np.zeros(n, dtype=bool), np.zeros(n)
        u_P = command_kernel(phi, M_est, contact, phi_ref, M_ref, lo, hi, c, state, u_V, mode, demand)
        assert u_P == pytest.approx(want.u_P, rel=1e-14, abs=1e-15)
        np.testing.assert_allclose(u_V, want.u_V, rtol=1e-14)
        assert np.array_equal(mode, want.torque_mode)
        np.testing.assert_allclose(demand, want.demand, rtol=1e-14)
        assert state[0] == pytest.approx(ref.integral, rel=1e-14, abs=1e-15)
        assert state[1] == ref.direction


@needs_numba
@pytest.mark.parametrize("gripper", ["two-finger", "five-finger"])
def test_detection_kernel_matches_the_detector(gripper) -> None:
    """The residual, the debounced per-joint state and the reported contact (the five-finger file sets
    ``per_finger``: each joint reports its finger's contact) equal the detector's on a random sequence."""
    from simulator import detection

    g = load_gripper(gripper, kernel="numpy")
    det, p = g.detector, g.detector.p
    assert p.per_finger == (gripper == "five-finger")
    n = det.D.size
    rng = np.random.default_rng(3)
    phi, p_A = np.zeros(n), np.zeros(n)
    det.reset(phi, p_A)
    state = det.kernel_state()
    finger = np.array(det.finger, dtype=np.int64)
    seen: set[bool] = set()
    widened = 0
    for k in range(500):
        phi = np.clip(phi + rng.normal(0, 0.01, n), 0.0, np.pi / 2)
        p_A = np.abs(p_A + rng.normal(0, 2e4, n)) * (k % 97 > 3)
        want_c, want_M = det.update(phi.copy(), p_A)
        M_est, got_c = np.zeros(n), np.zeros(n, dtype=bool)
        detection.detect_kernel(
            phi,
            p_A,
            *det.kernel_constants(),
            *state,
            M_est,
        )
        np.testing.assert_allclose(M_est, want_M, rtol=1e-13, atol=1e-16)
        assert np.array_equal(state[0], det.contact)
        assert np.array_equal(state[1], det.count)
        if p.per_finger:
            detection.finger_contact_kernel(state[0], finger, got_c)
        else:
            got_c[:] = state[0]
        assert np.array_equal(got_c, want_c), k
        # the report by finger, written out here: a joint touches when any joint of its finger does
        by_finger = np.array([state[0][finger == finger[j]].any() for j in range(n)])
        assert np.array_equal(want_c, by_finger if p.per_finger else state[0]), k
        widened += int(np.sum(want_c & ~state[0]))
        seen.update(bool(c) for c in want_c)
    assert seen == {True, False}  # the sequence switched the detector both ways
    assert (widened > 0) == p.per_finger  # joints that report their finger's contact, not their own


def test_every_module_with_a_kernel_is_in_the_digest() -> None:
    """The composed kernels' cache key covers every file that defines a compiled function (``@njit``, or a
    law's compiled twin, ``njit_law(law)``)."""
    with_kernels = set()
    for path in (ROOT / "simulator").glob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef) and any(
                isinstance(d, ast.Name) and d.id == "njit" for d in node.decorator_list
            ):
                with_kernels.add(path.name)
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "njit_law":
                with_kernels.add(path.name)
    assert with_kernels - set(jit.KERNEL_SOURCES) == set()
    assert {"kernel.py", "pump.py", "controller.py", "detection.py"} <= with_kernels


def test_kernel_names_are_checked(monkeypatch) -> None:
    with pytest.raises(ParameterError, match=r"kernel: expected one of compiled, numpy, auto, got 'fast'"):
        load_gripper("two-finger", kernel="fast")
    monkeypatch.setenv(jit.ENV, "gpu")
    with pytest.raises(ParameterError, match=r"SIMULATOR_KERNEL: expected one of compiled, numpy, auto, got"):
        load_gripper("two-finger")
    for name in ("samples", "runs"):
        for bad in (0, 2.5, True):
            kw: dict[str, Any] = {name: bad}
            with pytest.raises(ParameterError, match=rf"{name}: expected a positive integer, got {bad!r}"):
                load_gripper("two-finger", kernel="numpy", **kw)


@needs_numba
def test_auto_picks_the_kernel_by_the_plant_work_that_follows(monkeypatch) -> None:
    """auto: numpy for one two-finger grasp (2 joints x 374 samples x 2 RK4 steps = 1,496), compiled for
    two of them or a five-finger one (15 x 374 x 20); $SIMULATOR_KERNEL forces a path over auto, a name
    given by the caller beats it; Radau integrates with numpy whatever the work."""
    monkeypatch.delenv(jit.ENV, raising=False)

    def kernel(gripper="two-finger", **kw) -> str:
        g = load_gripper(gripper, **kw)
        assert (g.plant.compiled is not None) == (g.kernel == "compiled")
        return g.kernel

    assert load_gripper("two-finger").integrator.n_sub == 2
    assert jit.plant_work(2, 374, 2, 1) < jit.AUTO_WORK < jit.plant_work(2, 374, 2, 2)
    assert kernel() == "numpy"
    assert kernel(runs=2) == "compiled"
    assert kernel(samples=jit.AUTO_WORK // 4) == "numpy"
    assert kernel(samples=jit.AUTO_WORK // 4 + 1) == "compiled"
    assert kernel("five-finger") == "compiled"
    assert kernel("five-finger", integration_method="scipy") == "numpy"
    monkeypatch.setenv(jit.ENV, "compiled")
    assert kernel() == "compiled"
    assert kernel(kernel="numpy") == "numpy"
    monkeypatch.setenv(jit.ENV, "numpy")
    assert kernel("five-finger") == "numpy"
    assert kernel(kernel="compiled") == "compiled"
    monkeypatch.setenv(jit.ENV, "auto")
    assert kernel() == "numpy"
    assert kernel(runs=12) == "compiled"


def test_the_planned_kernel_is_auto_s_choice_without_numba(monkeypatch) -> None:
    """What a run's cost estimate assumes: auto's choice by the work, $SIMULATOR_KERNEL over it, a name
    over both, and nothing imported (numba marked unavailable: the plan still names compiled)."""
    monkeypatch.delenv(jit.ENV, raising=False)
    monkeypatch.setattr(jit, "_tried", True)
    monkeypatch.setattr(jit, "_numba", None)
    assert jit.planned_kernel("auto", jit.AUTO_WORK) == "numpy"
    assert jit.planned_kernel("auto", jit.AUTO_WORK + 1) == "compiled"
    monkeypatch.setenv(jit.ENV, "compiled")
    assert jit.planned_kernel("auto", 1) == "compiled"
    assert jit.planned_kernel("numpy", 10**9) == "numpy"
    monkeypatch.setenv(jit.ENV, "numpy")
    assert jit.planned_kernel("auto", 10**9) == "numpy"
    monkeypatch.setenv(jit.ENV, "fast")
    with pytest.raises(ParameterError, match=jit.ENV):
        jit.planned_kernel("auto", 1)


def test_without_numba_auto_runs_numpy_and_compiled_is_refused(monkeypatch, capsys) -> None:
    monkeypatch.delenv(jit.ENV, raising=False)
    monkeypatch.setattr(jit, "_tried", True)
    monkeypatch.setattr(jit, "_numba", None)
    monkeypatch.setattr(jit, "UNAVAILABLE", "numba does not import (test)")
    monkeypatch.setattr(jit, "_notified", False)
    with pytest.raises(ParameterError, match=r"kernel: the compiled kernel is unavailable: numba does not"):
        load_gripper("two-finger", kernel="compiled")
    assert load_gripper("two-finger").kernel == "numpy"
    assert capsys.readouterr().err == ""  # auto wanted numpy anyway: nothing to say
    assert load_gripper("two-finger", runs=100).kernel == "numpy"
    load_gripper("five-finger")
    assert capsys.readouterr().err == "simulator: numpy kernel (numba does not import (test))\n"


def _python_without_kernel_choice(code: str, timeout: float) -> subprocess.CompletedProcess[str]:
    """``code`` in a fresh interpreter with the kernel left to auto (no $SIMULATOR_KERNEL)."""
    env = {k: v for k, v in os.environ.items() if k != jit.ENV}
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, env=env, timeout=timeout
    )


def test_without_numba_the_numpy_kernel_runs_with_a_one_line_notice() -> None:
    code = (
        "import sys; sys.modules['numba'] = None\n"
        "from simulator import load_gripper\n"
        "import numpy as np\n"
        "g = load_gripper('two-finger', runs=10); g.reset(); g.step(np.zeros(2), np.zeros(2))\n"
        "load_gripper('five-finger')\n"
        "print(g.plant.compiled is None)\n"
    )
    done = _python_without_kernel_choice(code, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "True"
    assert done.stderr.splitlines() == [
        "simulator: numpy kernel (numba does not import (import of numba halted; None in sys.modules))"
    ]


@needs_numba
def test_numba_is_imported_only_for_a_compiled_plant() -> None:
    """One two-finger grasp runs on numpy without importing numba (its import and load would cost more
    than the run); the first compiled plant loads it and binds the compiled kernels."""
    code = (
        "import sys\n"
        "import numpy as np\n"
        "from simulator import kernel, load_gripper\n"
        "g = load_gripper('two-finger'); g.reset(); g.step(np.zeros(2), np.zeros(2))\n"
        "print(g.kernel, 'numba' in sys.modules, hasattr(kernel.sample, 'py_func'))\n"
        "g = load_gripper('five-finger'); g.reset(); g.step(np.zeros(15), np.zeros(15))\n"
        "print(g.kernel, 'numba' in sys.modules, hasattr(kernel.sample, 'py_func'))\n"
    )
    done = _python_without_kernel_choice(code, timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == ["numpy False False", "compiled True True"]
    assert done.stderr == ""


def test_cache_directory_falls_back_to_the_user_cache(monkeypatch, tmp_path) -> None:
    pycache = str(Path(jit.__file__).resolve().parent / "__pycache__")
    monkeypatch.setattr(jit, "_writable", lambda path: path != pycache and not path.startswith(pycache))
    monkeypatch.setenv("NUMBA_CACHE_DIR", "")  # recorded, so what the test sets is undone afterwards
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    monkeypatch.setenv("PETRIGRASP_CACHE_DIR", str(tmp_path))
    assert jit._cache_available()
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path / "numba")
    monkeypatch.setenv("NUMBA_CACHE_DIR", "/somewhere/the/user/chose")  # never overridden
    assert jit._cache_available()
    assert os.environ["NUMBA_CACHE_DIR"] == "/somewhere/the/user/chose"
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    monkeypatch.setattr(jit, "_writable", lambda path: False)
    assert not jit._cache_available()
    assert "NUMBA_CACHE_DIR" not in os.environ
