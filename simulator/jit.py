"""The compiled path's switch: numba's ``njit`` with its on-disk cache, loaded only when a plant needs it.

Each component module defines its compiled kernels beside its numpy code, each with one source: a law
that computes the same on floats as on arrays is one plain-Python body, and its kernel is its compiled
twin (``njit_law``); a kernel that restates a vectorised reference in scalar loops is an ``@njit``
function registered with that reference (``@kernel_of``, checked on drawn inputs); ``kernel.py``
composes them (``@composed``) into the right-hand side and the RK4 step over a whole sample.
``unregistered`` names any compiled function that is none of these. Until a gripper asks for the
compiled plant, ``njit`` only records the function and numba is not imported: its import (about 0.55 s)
and first cached load (about 0.35 s) cost more than a whole numpy run of a two-finger grasp. ``load``
imports numba once and puts each kernel's dispatcher where the plain function was bound in the
simulator's modules, so the kernels that call each other find compiled callees.

Which path a gripper takes is ``resolve_kernel``'s answer: ``compiled`` or ``numpy`` by name;
``$SIMULATOR_KERNEL`` forces either over ``auto``; ``auto`` (the default) takes the compiled plant when
the plant work the caller announces (joints x samples x RK4 sub-steps x runs, ``plant_work``) exceeds
``AUTO_WORK``, the work whose numpy cost equals numba's load (measured basis in simulator/README.md),
and numpy otherwise; a compiled choice without numba falls back to numpy with a one-line notice.

numba caches compiled code next to the source (``__pycache__``). Where that is not writable and the user
has not set ``NUMBA_CACHE_DIR``, the cache goes to ``$PETRIGRASP_CACHE_DIR/numba`` (else
``$XDG_CACHE_HOME/petrigrasp/numba``, else ``~/.cache/petrigrasp/numba``: the project's user cache
directory, replicated here because the simulator never imports petrigrasp); where nothing is writable,
kernels compile in every process instead. numba's cache does not see edits of functions that a cached
function calls from other files, so the composed kernels carry ``SOURCE_DIGEST``, a digest of every
kernel source, which makes any such edit a new cache entry.
"""

from __future__ import annotations

import hashlib
import os
import sys
import types
from collections.abc import Callable
from enum import IntEnum
from pathlib import Path
from typing import Any, TypeVar

from .errors import ParameterError

KERNELS = ("compiled", "numpy", "auto")
ENV = "SIMULATOR_KERNEL"
# auto's threshold of plant work (joints x samples x RK4 sub-steps x runs), inside the measured
# break-even of numba's import and first cached load against what a unit of work costs the numpy plant
# more than the compiled one (simulator/README.md, "Compiled kernel"). One two-finger grasp of the
# bundled plan is 1,496 units, two of them 2,992
AUTO_WORK = 2800
_HERE = Path(__file__).resolve().parent
# the modules whose kernels the composed ones call (numba's cache keys only on the caller's own file)
KERNEL_SOURCES = (
    "jit.py",
    "pump.py",
    "valves.py",
    "actuator.py",
    "mechanics.py",
    "kinematics.py",
    "contact_object.py",
    "controller.py",
    "detection.py",
    "kernel.py",
)
SOURCE_DIGEST = hashlib.sha256(b"".join((_HERE / f).read_bytes() for f in KERNEL_SOURCES)).hexdigest()


class Fields(IntEnum):
    """Named rows of a packed array that kernels read (parameters, workspace, outputs): code indexes them
    by name only (a member's value is its position, so adding a name moves no reader or writer onto
    another's row); numba takes the members as integer constants. Members are ``auto()``."""

    @staticmethod
    def _generate_next_value_(name: str, start: int, count: int, last_values: list[Any]) -> int:
        return count


def _writable(path: str) -> bool:
    try:
        os.makedirs(path, exist_ok=True)
    except OSError:
        return False
    return os.access(path, os.W_OK)


def _cache_available() -> bool:
    """Whether numba can cache here; points NUMBA_CACHE_DIR at the user cache directory if it must."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return True  # the user's choice
    if _writable(str(_HERE / "__pycache__")):
        return True
    base = os.environ.get("PETRIGRASP_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "petrigrasp"
    )
    path = os.path.join(base, "numba")
    if _writable(path):
        os.environ["NUMBA_CACHE_DIR"] = path
        return True
    return False


def _import_numba() -> tuple[Any, bool, str | None]:
    """(the numba module or None, whether it can cache, why not)."""
    cache = _cache_available()  # before numba reads NUMBA_CACHE_DIR
    try:
        import numba
    except ImportError as exc:
        return None, False, f"numba does not import ({exc})"
    # numba looks for a BLAS (scipy.linalg) when it first loads a target; the kernels call none, and
    # importing scipy.linalg would cost more than loading every cached kernel together. The price: in this
    # process numba's own np.dot and linalg are unavailable, unless scipy.linalg was imported first
    blocked = "scipy.linalg.cython_blas" not in sys.modules
    if blocked:
        sys.modules["scipy.linalg.cython_blas"] = None  # type: ignore[assignment]
    try:
        import numba.np.arraymath
    finally:
        if blocked:
            del sys.modules["scipy.linalg.cython_blas"]
    return numba, cache, None


_numba: Any = None
_CACHE = False
_tried = False
UNAVAILABLE: str | None = None  # why numba did not load, once ``load`` has failed
_pending: list[Callable[..., Any]] = []  # kernels defined before numba was loaded
_notified = False
_compiled: list[Callable[..., Any]] = []  # every plain function ``njit`` was given, in order
_laws: dict[int, Callable[..., Any]] = {}  # id of a law's compiled twin -> the law
_composed: set[int] = set()  # ids of the composed kernels
PAIRS: list[tuple[Callable[..., Any], Callable[..., Any]]] = []  # (kernel, numpy reference), plain functions
F = TypeVar("F", bound=Callable[..., Any])


def plain(fn: Callable[..., Any]) -> Callable[..., Any]:
    """The plain Python function of a kernel, compiled (its dispatcher's ``py_func``) or not."""
    return getattr(fn, "py_func", fn)


def _dispatcher(fn: Callable[..., Any]) -> Callable[..., Any]:
    # IEEE semantics: no fastmath, division by zero gives inf/nan like numpy (so the integrator's finite
    # check still names the state)
    return _numba.njit(cache=_CACHE, error_model="numpy", nogil=True)(fn)


def njit(fn: Callable[..., Any]) -> Callable[..., Any]:
    """numba.njit, cached on disk where possible, once numba is loaded; until then ``fn`` itself,
    recorded for ``load``. Either way the kernel runs (as plain Python before ``load``)."""
    _compiled.append(fn)
    if _numba is not None:
        return _dispatcher(fn)
    _pending.append(fn)
    return fn


def njit_law(law: F) -> F:
    """The compiled twin of a plain-Python law: one body for both paths. ``njit`` gets a second function
    object with the law's code, globals and name, so ``load`` binds the dispatcher where the twin is bound
    (the ``*_kernel`` name) and the numpy path keeps calling the law itself."""
    twin = types.FunctionType(law.__code__, law.__globals__, law.__name__, law.__defaults__, law.__closure__)
    twin.__qualname__, twin.__doc__, twin.__kwdefaults__ = law.__qualname__, law.__doc__, law.__kwdefaults__
    _laws[id(twin)] = law
    return njit(twin)  # type: ignore[return-value]


def kernel_of(reference: Callable[..., Any]) -> Callable[[F], F]:
    """Registers the decorated kernel (applied above ``@njit``) as the compiled counterpart of the numpy
    ``reference`` it restates in scalar loops; tests/simulator/test_kernel_pairs.py checks every pair on
    drawn inputs."""

    def register(kernel: F) -> F:
        PAIRS.append((plain(kernel), reference))
        return kernel

    return register


def composed(kernel: F) -> F:
    """Marks the decorated kernel (applied above ``@njit``) as a composition of laws and registered
    kernels (kernel.py), checked against the numpy path on whole samples (tests/simulator/test_kernel.py)."""
    _composed.add(id(plain(kernel)))
    return kernel


def recorded() -> tuple[Callable[..., Any], ...]:
    """Every plain function given to ``njit`` so far (law twins, registered and composed kernels)."""
    return tuple(_compiled)


def law_of(kernel: Callable[..., Any]) -> Callable[..., Any] | None:
    """The law a compiled twin (``njit_law``) was made of, or None."""
    return _laws.get(id(plain(kernel)))


def unregistered() -> list[str]:
    """Every function given to ``njit`` that is neither a law's twin nor a registered pair's kernel nor a
    composed kernel, as module.qualname."""
    known = set(_laws) | {id(k) for k, _ in PAIRS} | _composed
    return [f"{fn.__module__}.{fn.__qualname__}" for fn in _compiled if id(fn) not in known]


def load() -> bool:
    """Import numba (once per process) and bind every kernel's dispatcher in place of the plain function
    in the simulator's modules; False (reason in ``UNAVAILABLE``) if numba does not import."""
    global _numba, _CACHE, _tried, UNAVAILABLE
    if not _tried:
        _tried = True
        _numba, _CACHE, UNAVAILABLE = _import_numba()
        if _numba is not None:
            swap = {id(fn): (fn, _dispatcher(fn)) for fn in _pending}
            _pending.clear()
            for name, module in list(sys.modules.items()):
                if not (name == __package__ or name.startswith(f"{__package__}.")):
                    continue
                for attr, value in list(vars(module).items()):
                    hit = swap.get(id(value))
                    if hit is not None and hit[0] is value:
                        setattr(module, attr, hit[1])
    return _numba is not None


def resolve_kernel(requested: str = "auto", work: int = 0) -> str:
    """ "compiled" or "numpy" for a plant of ``work`` (``plant_work``; see the module doc); ParameterError
    for an unknown name or an unavailable compiled kernel asked for by name."""
    name, named_by = _choice(requested, work)
    if name == "numpy" or load():
        return name
    if named_by is not None:
        raise ParameterError(f"{named_by}: the compiled kernel is unavailable: {UNAVAILABLE}")
    global _notified
    if not _notified:
        print(f"simulator: numpy kernel ({UNAVAILABLE})", file=sys.stderr)
        _notified = True
    return "numpy"


def planned_kernel(requested: str = "auto", work: int = 0) -> str:
    """The kernel ``resolve_kernel`` takes for ``work`` where numba imports, without importing it (a
    cost estimate before anything is compiled)."""
    return _choice(requested, work)[0]


def _choice(requested: str, work: int) -> tuple[str, str | None]:
    """The kernel asked for, and what named it (None: auto's choice by ``work``)."""
    name, where = requested, "kernel"
    if name not in KERNELS:
        raise ParameterError(f"kernel: expected one of {', '.join(KERNELS)}, got {name!r}")
    if name == "auto" and os.environ.get(ENV):
        name, where = os.environ[ENV], ENV
        if name not in KERNELS:
            raise ParameterError(f"{ENV}: expected one of {', '.join(KERNELS)}, got {name!r}")
    if name == "auto":
        return ("numpy" if work <= AUTO_WORK else "compiled"), None
    return name, where


def plant_work(joints: int, samples: int, sub_steps: int, runs: int) -> int:
    """auto's estimate of the plant work that follows: joints x samples x RK4 sub-steps x runs."""
    return joints * samples * sub_steps * runs
