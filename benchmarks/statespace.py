#!/usr/bin/env python3
"""State-space benchmark: ``petrigrasp check`` against pm4py, SNAKES and a plain Python BFS.

For each Model Checking Contest net in ``tests/data/mcc`` this times whole processes (start-up, imports,
PNML parsing, exploration, output), each in its own child process:

* ours: ``petrigrasp check NET --format json --max-states N`` (the console script next to this
  interpreter, else ``python -m petrigrasp.cli``);
* pm4py: ``peers/pm4py_rg.py`` (``construct_reachability_graph``);
* SNAKES: ``peers/snakes_sg.py`` (``StateGraph.build``);
* plain BFS: ``peers/plain_bfs.py`` (tuples, a set and a deque), on Kanban-PT-00005 and the chain.

Then the same for the generated shapes of ``shapes.py`` (a chain of 50,001 states, a Peterson-like mutual
exclusion, Dijkstra's token ring of 11 machines, a MAPK-like cascade of 6.6 million states), written as
PNML into a temporary directory and checked against ``shapes.EXPECTED``; pm4py runs on those up to
1,000,000 states, SNAKES only on the contest nets.

Each run goes through a small launcher process (``LAUNCHER``) that forks the command, waits for it and
reports its wall time (``time.perf_counter`` from the fork to the reaping) and its peak memory
(``ru_maxrss`` from ``os.wait4``: the largest resident set of the process or of any descendant it
waited for). Why a launcher: Linux counts a process's resident set before its ``exec`` in its
``ru_maxrss``, so a child forked straight from this script, which holds what it parsed of the earlier
runs' output (three million-firing witnesses after the long chain: 550 MiB), would report that as its
own peak. Every tool's state and edge counts are checked against ``oracle.csv``: a wrong count is a
FAIL, never a speed-up. The targets (docs/design.md, "Targets"): at least 10x pm4py on every net it
finishes, 50x SNAKES where SNAKES takes at least 5 s, on Kanban-PT-00005 at least 15x the plain BFS with
a peak under 1 GiB, the chain no slower than the plain BFS, the MAPK-like cascade under 1 GiB. Bytes per
state is the peak resident set of the whole process divided by the states.

It reports; it does not gate: the exit status is 0 unless the command line is misused (2).
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import json
import os
import shlex
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
DEFAULT_MCC = REPO / "tests" / "data" / "mcc"
PEERS = HERE / "peers"
sys.path.insert(0, str(HERE))
import shapes  # noqa: E402  (the generated nets, beside this script)

BIG_STATES = 1_000_000  # nets above this run once, and without the pm4py and SNAKES peers by default
LONG_RUN_S = 30.0  # a run longer than this is not repeated
MAX_STATES = 100_000_000  # --max-states passed to petrigrasp check (the benchmark must not hit a budget)
# net -> minimum speed-up over the plain BFS (both chains: a deep, narrow space no slower; on the short one
# the process start dominates both sides, so the long one is where the search itself is compared)
PLAIN_BFS_NETS = {"Kanban-PT-00005": 15.0, "Chain-50000": 1.0, "Chain-1000000": 1.0}
PEAK_CAPPED = ("Kanban-PT-00005", "MAPK-like")  # nets whose peak must stay under PEAK_CAP_MIB

# The targets of docs/design.md ("Targets"): minimum speed-up over each peer, and the peak-memory cap.
TARGET_PM4PY = 10.0
TARGET_SNAKES = 50.0
SNAKES_MIN_S = 5.0  # the SNAKES target applies where SNAKES takes at least this long
PEAK_CAP_MIB = 1024.0


@dataclass
class Oracle:
    model: str
    states: int
    edges: int


@dataclass
class Run:
    """One child process: its wall time, peak RSS, exit code and output."""

    wall_s: float
    peak_mib: float
    returncode: int | None
    timed_out: bool
    stdout: str
    stderr: str


@dataclass
class Result:
    """The median of the repeated runs of one tool on one net, and what it counted."""

    tool: str
    status: str  # "ok", "timeout", "error", "skipped", "unavailable"
    wall_s: float | None = None
    peak_mib: float | None = None
    states: int | None = None
    edges: int | None = None
    runs: int = 0
    message: str = ""
    extra: dict[str, object] = field(default_factory=dict)

    def counts_ok(self, oracle: Oracle) -> bool:
        return self.states == oracle.states and self.edges == oracle.edges

    def finished_right(self, oracle: Oracle) -> bool:
        return self.status == "ok" and self.counts_ok(oracle)


# argv: REPORT CMD...; forks CMD, waits, writes "wall_s maxrss_kib exit_code" to REPORT, exits like CMD
LAUNCHER = """
import os, sys, time
start = time.perf_counter()
pid = os.fork()
if pid == 0:
    try:
        os.execvp(sys.argv[2], sys.argv[2:])
    except OSError as exc:
        print(f"{sys.argv[2]}: {exc.strerror}", file=sys.stderr)
    os._exit(127)
_pid, status, usage = os.wait4(pid, 0)
end = time.perf_counter()
code = os.waitstatus_to_exitcode(status)
with open(sys.argv[1], "w") as f:
    f.write(f"{end - start} {usage.ru_maxrss} {code}")
sys.exit(code if code >= 0 else 128 - code)
"""


def run_once(cmd: list[str], timeout: float) -> Run:
    """Run ``cmd`` under ``LAUNCHER`` in a new session; kill its process group after ``timeout`` seconds."""
    with (
        tempfile.TemporaryFile() as out,
        tempfile.TemporaryFile() as err,
        tempfile.NamedTemporaryFile("r", suffix=".run") as report,
    ):
        proc = subprocess.Popen(
            [sys.executable, "-c", LAUNCHER, report.name, *cmd],
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=err,
            start_new_session=True,
        )
        try:
            proc.wait(timeout)
            timed_out = False
        except subprocess.TimeoutExpired:
            timed_out = True
            with contextlib.suppress(ProcessLookupError):  # it may have ended just now
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        fields = report.read().split()
        out.seek(0)
        err.seek(0)
        wall, peak_kib, code = (
            (float(fields[0]), float(fields[1]), int(fields[2]))
            if len(fields) == 3
            else (float(timeout), 0.0, proc.returncode)
        )
        return Run(
            wall_s=wall,
            peak_mib=peak_kib / 1024.0,  # KiB on Linux
            returncode=None if timed_out else code,
            timed_out=timed_out,
            stdout=out.read().decode("utf-8", "replace"),
            stderr=err.read().decode("utf-8", "replace"),
        )


def last_json_object(text: str) -> dict[str, object] | None:
    """The last line of ``text`` that parses as a JSON object, or the whole text as one."""
    for candidate in [text, *reversed(text.strip().splitlines())]:
        try:
            value = json.loads(candidate)
        except ValueError:
            continue
        if isinstance(value, dict):
            return value
    return None


def parse_counts(tool: str, data: dict[str, object]) -> tuple[int | None, int | None]:
    """States and edges from a tool's JSON (ours nests them under ``state_space``)."""
    src = data.get("state_space", data) if tool == "ours" else data
    if not isinstance(src, dict):
        return None, None
    states, edges = src.get("states"), src.get("edges")
    return (states if isinstance(states, int) else None, edges if isinstance(edges, int) else None)


def last_line(text: str, limit: int = 100) -> str:
    lines = [ln.strip() for ln in text.strip().splitlines() if ln.strip()]
    line = lines[-1] if lines else ""
    return line if len(line) <= limit else line[: limit - 3] + "..."


def measure(
    tool: str, cmd: list[str], repeat: int, timeout: float, ok_codes: tuple[int, ...], warmup: int = 0
) -> Result:
    """Run ``cmd`` up to ``repeat`` times after ``warmup`` runs that are not counted; the median wall
    time, the largest peak, the counts.

    Why a warm-up: a start right after another tool's run is slower on this VM (pm4py leaves 150-200 MB
    of freed memory and cold caches behind): ``petrigrasp check`` of Philosophers took 0.153 s (median
    of 8) right after a pm4py run and 0.127 s right after one of its own. That decides a ratio near its
    target, and every tool gets the same warm-up, so it favours none.
    """
    counted: Run | None = None
    for _ in range(warmup):
        first = run_once(cmd, timeout)
        if first.timed_out or first.wall_s > LONG_RUN_S:
            counted = first  # long enough that start-up does not matter: it is the measurement
            break
    walls: list[float] = []
    peaks: list[float] = []
    counts: tuple[int | None, int | None] = (None, None)
    extra: dict[str, object] = {}
    for i in range(repeat):
        run = counted if i == 0 and counted is not None else run_once(cmd, timeout)
        if run.timed_out:
            return Result(
                tool,
                "timeout",
                wall_s=run.wall_s,
                peak_mib=run.peak_mib,
                runs=len(walls) + 1,
                message=f"killed after {timeout:g} s",
            )
        data = last_json_object(run.stdout)
        if run.returncode not in ok_codes or data is None:
            msg = last_line(run.stderr) or last_line(run.stdout) or "no output"
            return Result(
                tool,
                "error",
                wall_s=run.wall_s,
                peak_mib=run.peak_mib,
                runs=len(walls) + 1,
                message=f"exit {run.returncode}: {msg}",
            )
        this = parse_counts(tool, data)
        if walls and this != counts:
            return Result(tool, "error", message=f"counts changed between runs: {counts} then {this}")
        counts = this
        extra = {k: v for k, v in data.items() if k in ("markings", "firings", "successor_pairs", "build_s")}
        walls.append(run.wall_s)
        peaks.append(run.peak_mib)
        if run.wall_s > LONG_RUN_S:
            break
    return Result(
        tool,
        "ok",
        wall_s=statistics.median(walls),
        peak_mib=max(peaks),
        states=counts[0],
        edges=counts[1],
        runs=len(walls),
        extra=extra,
    )


def ours_command() -> list[str]:
    script = Path(sys.executable).parent / "petrigrasp"
    if script.exists():
        return [str(script)]
    found = shutil.which("petrigrasp")
    return [found] if found else [sys.executable, "-m", "petrigrasp.cli"]


def compile_ours() -> str | None:
    """Write the bytecode of the petrigrasp package this checkout holds, as pip does for installed
    packages such as the peers. An editable install leaves it as source, and with PYTHONDONTWRITEBYTECODE
    set (as on this machine) every run of ours would compile it again, 30 ms that the peers never pay."""
    package = REPO / "petrigrasp"
    if not package.is_dir():
        return None
    import compileall

    if not compileall.compile_dir(str(package), quiet=1):
        print(f"NOTE: compiling {package} failed (see above); ours is timed compiling on every start")
        return None
    return str(package.relative_to(REPO))


def ours_available(cmd: list[str]) -> tuple[bool, str]:
    """Whether ``petrigrasp check`` exists: ``check --help`` must exit 0 and mention ``--format``."""
    try:
        probe = subprocess.run([*cmd, "check", "--help"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return False, str(exc)
    if probe.returncode == 0 and "--format" in probe.stdout + probe.stderr:
        return True, ""
    return False, f"exit {probe.returncode}: {last_line(probe.stderr) or last_line(probe.stdout)}"


def load_oracle(mcc: Path) -> dict[str, Oracle]:
    with open(mcc / "oracle.csv", newline="", encoding="utf-8") as fh:
        return {
            row["model"]: Oracle(row["model"], int(row["states"]), int(row["rg_edges"]))
            for row in csv.DictReader(fh)
        }


def select_nets(names: list[str] | None, available: list[str]) -> list[str]:
    """Nets in oracle order, then the generated shapes; a name may be any unambiguous prefix (``Kanban``)."""
    if not names:
        return available
    chosen: list[str] = []
    for name in names:
        hits = [m for m in available if m == name] or [m for m in available if m.startswith(name)]
        if len(hits) != 1:
            what = "matches no net" if not hits else f"is ambiguous ({', '.join(hits)})"
            raise SystemExit(f"statespace.py: --nets {name} {what}; nets: {', '.join(available)}")
        if hits[0] not in chosen:
            chosen.append(hits[0])
    return chosen


def fmt_time(r: Result | None) -> str:
    if r is None or r.status == "skipped":
        return "-"
    if r.status == "ok" and r.wall_s is not None:
        return f"{r.wall_s:.3f}" if r.wall_s < 10 else f"{r.wall_s:.1f}"
    return {"timeout": "timeout", "error": "error", "unavailable": "n/a"}.get(r.status, r.status)


def speedup(ours: Result | None, peer: Result | None, oracle: Oracle) -> tuple[str, float | None]:
    """Ratio peer/ours as text, and its value when both finished with the right counts."""
    if ours is None or peer is None or ours.status != "ok" or ours.wall_s is None:
        return "-", None
    if peer.status == "timeout" and peer.wall_s is not None:
        return f">{peer.wall_s / ours.wall_s:.0f}x", None
    if peer.status != "ok" or peer.wall_s is None:
        return "-", None
    ratio = peer.wall_s / ours.wall_s
    text = f"{ratio:.1f}x" if ratio < 100 else f"{ratio:.0f}x"
    if not peer.counts_ok(oracle) or not ours.counts_ok(oracle):
        return text + "!", None
    return text, ratio


def verdicts(net: Oracle, res: dict[str, Result]) -> list[str]:
    """PASS/FAIL per target that applies to this net."""
    ours = res.get("ours")
    if ours is None or ours.status == "unavailable":
        return ["n/a (no petrigrasp check)"]
    if ours.status != "ok":
        return [f"FAIL ours {ours.status}"]
    out: list[str] = []
    if not ours.counts_ok(net):
        out.append("FAIL counts")
    snakes = res.get("snakes")
    snakes_target = snakes is not None and snakes.wall_s is not None and snakes.wall_s >= SNAKES_MIN_S
    for tool, target in (
        ("pm4py", TARGET_PM4PY),
        ("snakes", TARGET_SNAKES if snakes_target else None),
        ("plain", PLAIN_BFS_NETS.get(net.model)),
    ):
        _text, ratio = speedup(ours, res.get(tool), net)
        if ratio is not None and target is not None:
            out.append(f"{'PASS' if ratio >= target and ours.counts_ok(net) else 'FAIL'} {tool}>={target:g}x")
    if net.model in PEAK_CAPPED and ours.peak_mib is not None:
        out.append(f"{'PASS' if ours.peak_mib < PEAK_CAP_MIB else 'FAIL'} peak<1GiB")
    ran = [r for t, r in res.items() if t != "ours" and r.status != "skipped"]
    return out or ["(no peer finished)" if ran else "(no peers run)"]


def print_table(rows: list[list[str]], header: list[str]) -> None:
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    numeric = set(range(1, len(header) - 1))

    def line(cells: list[str]) -> str:
        pairs = enumerate(zip(cells, widths, strict=True))
        return "  ".join(c.rjust(w) if i in numeric else c.ljust(w) for i, (c, w) in pairs).rstrip()

    print(line(header))
    print("  ".join("-" * w for w in widths))
    for r in rows:
        print(line(r))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--repeat",
        type=int,
        default=None,
        help="runs per tool and net, median reported (default 5; 1 on nets over "
        f"{BIG_STATES:,} states; a run over {LONG_RUN_S:g} s is not repeated)",
    )
    ap.add_argument(
        "--warmup",
        type=int,
        default=None,
        help="uncounted runs per tool and net before the timed ones (default 1; 0 on nets over "
        f"{BIG_STATES:,} states)",
    )
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per run before it is killed (300)")
    ap.add_argument("--nets", nargs="+", metavar="NAME", help="nets to run (model names or unique prefixes)")
    ap.add_argument("--skip-peers", action="store_true", help="time petrigrasp check only")
    ap.add_argument(
        "--all-peers",
        action="store_true",
        help=f"also run pm4py and SNAKES on nets over {BIG_STATES:,} states (they time out)",
    )
    ap.add_argument("--mcc", type=Path, default=DEFAULT_MCC, help=f"directory of the nets ({DEFAULT_MCC})")
    ap.add_argument(
        "--ours",
        metavar="CMD",
        help="command standing for `petrigrasp` (default: the console "
        "script next to this Python, else python -m petrigrasp.cli)",
    )
    ap.add_argument("--no-shapes", action="store_true", help="only the contest nets, no generated shapes")
    ap.add_argument("--json", type=Path, metavar="FILE", help="also write all results as JSON to FILE")
    args = ap.parse_args(argv)
    if args.repeat is not None and args.repeat < 1:
        ap.error("--repeat must be at least 1")
    if args.warmup is not None and args.warmup < 0:
        ap.error("--warmup must be at least 0")
    if args.timeout <= 0:
        ap.error("--timeout must be positive")
    if not (args.mcc / "oracle.csv").exists():
        ap.error(f"no oracle.csv in {args.mcc}")
    oracle = load_oracle(args.mcc)
    paths = {m: args.mcc / f"{m}.pnml" for m in oracle if (args.mcc / f"{m}.pnml").exists()}
    generated = [] if args.no_shapes else list(shapes.EXPECTED)
    oracle.update({m: Oracle(m, *shapes.EXPECTED[m]) for m in generated})
    try:
        nets = select_nets(args.nets, [*paths, *generated])
    except SystemExit as exc:
        print(exc, file=sys.stderr)
        return 2
    workdir = tempfile.TemporaryDirectory(prefix="petrigrasp-shapes-")
    for m in nets:
        if m in generated:
            paths[m] = shapes.write(m, Path(workdir.name))

    ours_cmd = shlex.split(args.ours) if args.ours else ours_command()
    compiled = compile_ours()
    have_ours, why = ours_available(ours_cmd)
    print(
        f"state-space benchmark: {len(nets)} nets from {args.mcc}, timeout {args.timeout:g} s, "
        f"{os.cpu_count()} CPUs, Python {sys.version.split()[0]}"
    )
    if not have_ours:
        print(
            f"NOTE: `petrigrasp check` is not available yet ({' '.join(ours_cmd)} check --help: {why});"
            " timing the peers only."
        )
    if compiled:
        print(f"compiled the bytecode of {compiled} (pip does that for the peers when it installs them)")
    py = [sys.executable, "-W", "ignore"]
    ok_ours = (0, 1)  # 1 = a property violated (e.g. a deadlock), still a complete answer
    all_results: dict[str, dict[str, Result]] = {}
    for model in nets:
        net = oracle[model]
        path = str(paths[model])
        big = net.states > BIG_STATES
        repeat = args.repeat if args.repeat is not None else (1 if big else 5)
        warmup = args.warmup if args.warmup is not None else (0 if big else 1)
        res: dict[str, Result] = {}
        print(f"  {model} ({net.states:,} states) ...", end="", flush=True)
        if have_ours:
            cmd = [*ours_cmd, "check", path, "--format", "json", "--max-states", str(MAX_STATES)]
            res["ours"] = measure("ours", cmd, repeat, args.timeout, ok_ours, warmup)
        else:
            res["ours"] = Result("ours", "unavailable")
        if not args.skip_peers:
            for tool, script, wanted in (
                ("pm4py", "pm4py_rg.py", not big or args.all_peers),
                ("snakes", "snakes_sg.py", (not big or args.all_peers) and model not in generated),
                ("plain", "plain_bfs.py", model in PLAIN_BFS_NETS),
            ):
                if wanted:
                    res[tool] = measure(
                        tool, [*py, str(PEERS / script), path], repeat, args.timeout, (0,), warmup
                    )
                elif tool == "pm4py" or (tool == "snakes" and model not in generated):
                    why = f"over {BIG_STATES:,} states (use --all-peers)"
                    res[tool] = Result(tool, "skipped", message=why)
        print(" " + ", ".join(f"{r.tool} {fmt_time(r)}" for r in res.values() if r.status != "skipped"))
        all_results[model] = res

    header = [
        "net",
        "states",
        "ours (s)",
        "pm4py (s)",
        "ratio",
        "SNAKES (s)",
        "ratio",
        "plain BFS (s)",
        "ratio",
        "peak MiB",
        "B/state",
        "targets",
    ]
    rows: list[list[str]] = []
    problems: list[str] = []
    for model, res in all_results.items():
        net = oracle[model]
        ours = res.get("ours")
        row = [model, f"{net.states:,}", fmt_time(ours)]
        for tool in ("pm4py", "snakes", "plain"):
            row += [fmt_time(res.get(tool)), speedup(ours, res.get(tool), net)[0]]
        peak = ours.peak_mib if ours is not None and ours.status == "ok" else None
        per_state = "-" if peak is None else f"{peak * 2**20 / net.states:.0f}"
        row += ["-" if peak is None else f"{peak:.0f}", per_state, ", ".join(verdicts(net, res))]
        rows.append(row)
        for r in res.values():
            if r.status == "ok" and not r.counts_ok(net):
                problems.append(
                    f"{model}: {r.tool} counted {r.states} states / {r.edges} edges, "
                    f"oracle {net.states} / {net.edges}"
                )
            elif r.status in ("error", "timeout"):
                problems.append(f"{model}: {r.tool} {r.status}: {r.message}")
    print()
    print_table(rows, header)
    print()
    print(
        "Times are whole-process wall clock (median of the runs), ratio = peer / ours; '>Nx' = the peer "
        "was killed at the timeout, 'x!' = a count differs from oracle.csv (no speed-up credited)."
    )
    peer_peaks = []
    for model, res in all_results.items():
        peaks = [
            f"{r.tool} {r.peak_mib:.0f}"
            for r in res.values()
            if r.tool != "ours" and r.status == "ok" and r.peak_mib is not None
        ]
        if peaks:
            peer_peaks.append(f"{model}: {', '.join(peaks)}")
    if peer_peaks:
        print("Peer peak RSS (MiB): " + "; ".join(peer_peaks))
    if problems:
        print("Count mismatches, errors and timeouts:")
        for p in problems:
            print("  " + p)
    else:
        print("All finished tools match oracle.csv (states and edges).")
    if args.json:
        dump = {m: {t: r.__dict__ for t, r in res.items()} for m, res in all_results.items()}
        args.json.write_text(json.dumps(dump, indent=2) + "\n", encoding="utf-8")
    workdir.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
