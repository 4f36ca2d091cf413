"""The fuzz harness: what every command promises whatever it is fed, checked on one case at a time.

A ``Case`` is a command line over files it creates in a directory of its own (with copies of the
repository's ``nets/`` and ``scenarios/``, so scenarios find their nets). ``run_case`` runs it through
``petrigrasp.cli.main.main`` in this process under a time limit, or, for a case that could exhaust
memory or block (``isolated``), in a subprocess under a memory limit (``resource.setrlimit``) and a
timeout. ``check`` then asserts the promises:

- the exit code is one of the documented ones (0, 1, 2, 3) and one the case allows;
- no exception escapes ``main`` and no traceback is printed;
- nothing runs past the time limit (a hang);
- no input is changed or removed, whatever the command writes;
- no file appears but the declared outputs, no temporary file stays behind, and a run that fails on bad
  input (exit 2) writes nothing at all; every output written is whole (it parses as its format).
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import traceback
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from tests.paths import ROOT

DOCUMENTED = frozenset({0, 1, 2, 3})
BAD_INPUT = frozenset({2})
MEMORY_LIMIT_BYTES = 1 << 30  # a simulate run peaks at about 190 MB of address space
IN_PROCESS_HEADROOM_BYTES = 2 << 30  # an in-process case that allocates more fails, not the machine


class Fifo:
    """A named pipe with no writer, created in place of a file."""


@dataclass(frozen=True)
class Symlink:
    target: str


@dataclass(frozen=True)
class Sparse:
    """A file of ``size`` bytes that takes no disk space (a hole)."""

    size: int


FileSpec = bytes | str | Fifo | Symlink | Sparse | None  # None: an empty directory


@dataclass(frozen=True)
class Case:
    """One command line over ``files`` (relative paths -> content)."""

    id: str
    argv: tuple[str, ...]
    files: Mapping[str, FileSpec] = field(default_factory=dict)
    codes: frozenset[int] = DOCUMENTED  # exit codes this case allows
    outputs: tuple[str, ...] = ()  # files the command may write (relative paths)
    stdin: bytes = b""
    limit_s: float = 15.0
    expect: str | None = None  # a regular expression the standard error must contain
    isolated: bool = False  # in a subprocess under MEMORY_LIMIT_BYTES
    readonly: tuple[str, ...] = ()  # directories made read-only before the run
    stdout_path: str | None = None  # isolated runs only: standard output goes to this file (/dev/full)


@dataclass
class Outcome:
    code: int | None
    stdout: str
    stderr: str
    escaped: str | None = None  # the traceback of an exception that left main
    hung: bool = False
    before: dict[str, str] = field(default_factory=dict)
    after: dict[str, str] = field(default_factory=dict)


class _Hang(BaseException):
    """Raised by the alarm: a BaseException, so no ``except Exception`` of the code under test eats it."""


def prepare(case: Case, root: Path) -> None:
    for tree in ("nets", "scenarios"):
        shutil.copytree(ROOT / tree, root / tree)
    for rel, spec in case.files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        if spec is None:
            path.mkdir(exist_ok=True)
        elif isinstance(spec, Fifo):
            os.mkfifo(path)
        elif isinstance(spec, Symlink):
            os.symlink(spec.target, path)
        elif isinstance(spec, Sparse):
            with open(path, "wb") as f:
                f.truncate(spec.size)
        else:
            path.write_bytes(spec.encode() if isinstance(spec, str) else spec)
    for rel in case.readonly:
        os.chmod(root / rel, 0o555)


def snapshot(root: Path) -> dict[str, str]:
    """Every file under ``root`` -> a digest of its content (or its kind, for what cannot be read)."""
    out: dict[str, str] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            path = Path(dirpath) / name
            rel = str(path.relative_to(root))
            if path.is_symlink():
                out[rel] = "symlink:" + os.readlink(path)
            elif path.is_dir():
                out[rel] = "dir"
            elif path.is_file():
                out[rel] = hashlib.sha256(path.read_bytes()).hexdigest()
            else:
                out[rel] = "special"
    return out


def run_case(case: Case, root: Path) -> Outcome:
    prepare(case, root)
    before = snapshot(root)
    outcome = _run_isolated(case, root) if case.isolated else _run_in_process(case, root)
    for rel in case.readonly:
        os.chmod(root / rel, 0o755)
    outcome.before, outcome.after = before, snapshot(root)
    return outcome


def _run_in_process(case: Case, root: Path) -> Outcome:
    from petrigrasp.cli.main import main

    out, err = io.BytesIO(), io.BytesIO()
    stdout = io.TextIOWrapper(out, encoding="utf-8", write_through=True)
    stderr = io.TextIOWrapper(err, encoding="utf-8", write_through=True)
    stdin = io.TextIOWrapper(io.BytesIO(case.stdin), encoding="utf-8")

    def alarm(signum: int, frame: object) -> None:
        raise _Hang()

    code: int | None = None
    escaped = None
    hung = False
    cwd = os.getcwd()
    saved = sys.stdin, sys.stdout, sys.stderr
    previous = signal.signal(signal.SIGALRM, alarm)
    limits = resource.getrlimit(resource.RLIMIT_AS)
    try:
        cap = _address_space() + IN_PROCESS_HEADROOM_BYTES
        if limits[1] == resource.RLIM_INFINITY or cap < limits[1]:
            resource.setrlimit(resource.RLIMIT_AS, (cap, limits[1]))
        os.chdir(root)
        sys.stdin, sys.stdout, sys.stderr = stdin, stdout, stderr
        try:
            signal.setitimer(signal.ITIMER_REAL, case.limit_s)
            try:
                code = main(list(case.argv))
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
        except SystemExit as exc:  # argparse's usage errors
            code = exc.code if isinstance(exc.code, int) else 2
        except _Hang:
            hung = True
        except BaseException:  # the harness reports it as the failure it is
            escaped = traceback.format_exc()
    finally:
        resource.setrlimit(resource.RLIMIT_AS, limits)
        signal.signal(signal.SIGALRM, previous)
        sys.stdin, sys.stdout, sys.stderr = saved
        os.chdir(cwd)
        plt = sys.modules.get("matplotlib.pyplot")  # figures a case left open, if it drew any
        if plt is not None:
            plt.close("all")
    return Outcome(
        code,
        out.getvalue().decode("utf-8", "replace"),
        err.getvalue().decode("utf-8", "replace"),
        escaped,
        hung,
    )


def _address_space() -> int:
    """This process's virtual memory size in bytes."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    raise RuntimeError("no VmSize in /proc/self/status")  # pragma: no cover - Linux only


_ISOLATED = """
import resource, sys, json
limit = int(sys.argv[1])
resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
from petrigrasp.cli.main import main
sys.exit(main(json.loads(sys.argv[2])))
"""


def _run_isolated(case: Case, root: Path) -> Outcome:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    with contextlib.ExitStack() as stack:
        stdout = stack.enter_context(open(case.stdout_path, "wb")) if case.stdout_path else subprocess.PIPE
        try:
            command = [sys.executable, "-c", _ISOLATED, str(MEMORY_LIMIT_BYTES), json.dumps(case.argv)]
            r = subprocess.run(
                command,
                cwd=root,
                input=case.stdin,
                stdout=stdout,
                stderr=subprocess.PIPE,
                timeout=case.limit_s,
                env=env,
            )
        except subprocess.TimeoutExpired as exc:
            return Outcome(
                None,
                (exc.stdout or b"").decode("utf-8", "replace"),
                (exc.stderr or b"").decode("utf-8", "replace"),
                hung=True,
            )
    return Outcome(
        r.returncode, (r.stdout or b"").decode("utf-8", "replace"), r.stderr.decode("utf-8", "replace")
    )


# -- the promises -----------------------------------------------------------------------------------
def check(case: Case, outcome: Outcome, root: Path) -> None:
    """Assert every promise of the module docstring; the message says which one failed and how."""
    said = f"\n--- stderr ---\n{outcome.stderr[-3000:]}\n--- stdout ---\n{outcome.stdout[-1500:]}"
    assert not outcome.hung, f"hang: still running after {case.limit_s} s{said}"
    assert outcome.escaped is None, f"an exception escaped main:\n{outcome.escaped}{said}"
    assert "Traceback (most recent call last)" not in outcome.stderr, f"a traceback{said}"
    assert outcome.code in DOCUMENTED, f"undocumented exit code {outcome.code}{said}"
    assert outcome.code in case.codes, f"exit code {outcome.code}, expected one of {sorted(case.codes)}{said}"
    if case.expect is not None:
        assert re.search(case.expect, outcome.stderr), f"stderr does not say /{case.expect}/{said}"
    outputs = set(case.outputs)
    for rel, digest in outcome.before.items():
        if rel in outputs and outcome.code != 2:
            continue
        assert outcome.after.get(rel) == digest, f"input {rel} changed or removed (exit {outcome.code}){said}"
    new = sorted(set(outcome.after) - set(outcome.before))
    stray = [rel for rel in new if rel not in outputs and not _is_parent(rel, outputs)]
    assert not stray, f"files left behind that are not outputs: {stray}{said}"
    if outcome.code == 2:
        assert not new, f"bad input (exit 2), yet files were written: {new}{said}"
    for rel in outputs:
        if outcome.after.get(rel) not in (None, outcome.before.get(rel)):
            problem = whole(root / rel)
            assert problem is None, f"output {rel} is not whole: {problem}{said}"


def _is_parent(rel: str, outputs: set[str]) -> bool:
    return any(o.startswith(rel + os.sep) for o in outputs)


def whole(path: Path) -> str | None:
    """Why the file at ``path`` is not a complete file of the format its extension names (None: it is)."""
    data = path.read_bytes()
    ext = path.suffix.lower()
    try:
        if ext == ".png":
            if not (data.startswith(b"\x89PNG\r\n\x1a\n") and data[-12:-4] == b"\x00\x00\x00\x00IEND"):
                return "not a PNG from signature to IEND"
        elif ext == ".csv":
            rows = list(csv.reader(io.StringIO(data.decode("utf-8"))))
            if not rows or any(len(r) != len(rows[0]) for r in rows):
                return "rows of unequal length"
        elif ext == ".dot":
            text = data.decode("utf-8")
            if not (text.startswith("digraph") and text.rstrip().endswith("}")):
                return "not a digraph { ... }"
        elif ext == ".pnml":
            ET.fromstring(data)
        elif ext == ".json":
            json.loads(data)
        elif ext in (".pn", ".net"):
            from petrigrasp.io.convert import load_net

            with contextlib.redirect_stderr(io.StringIO()):
                load_net(path)
    except Exception as exc:
        return f"{type(exc).__name__}: {exc}"
    return None
