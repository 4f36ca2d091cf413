"""Progress lines on standard error: shown only on a terminal, redrawn at most ten times a second, and
cleared before the report is printed, so a report never starts in the middle of a progress line."""

from __future__ import annotations

import sys
import time


class ProgressLine:
    """One line on stderr, rewritten in place; ``clear()`` erases it (call it before printing a report).

    ``delay_s``: nothing is shown before the work has taken that long (quick work stays silent).
    """

    def __init__(self, enabled: bool = True, delay_s: float = 0.0) -> None:
        self.enabled = enabled and sys.stderr is not None and sys.stderr.isatty()
        self.started = time.monotonic()
        self.delay_s = delay_s
        self._last = 0.0
        self._width = 0

    def show(self, text: str, force: bool = False) -> None:
        now = time.monotonic()
        if not self.enabled or now - self.started < self.delay_s or (not force and now - self._last < 0.1):
            return
        self._last = now
        print("\r" + text.ljust(self._width), end="", file=sys.stderr, flush=True)
        self._width = len(text)

    def clear(self) -> None:
        if self.enabled and self._width:
            print("\r" + " " * self._width + "\r", end="", file=sys.stderr, flush=True)
            self._width = 0


def resident_mib() -> float | None:
    """The process's resident memory now (Linux ``/proc/self/statm``), else its peak so far, in MiB."""
    import os

    try:
        with open("/proc/self/statm", "rb") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError, AttributeError):
        pass
    try:
        import resource
    except ImportError:  # not on this platform
        return None
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux, bytes on macOS
    return peak / 2**20 if sys.platform == "darwin" else peak / 2**10


def exploration(line: ProgressLine):
    """A ``progress(states, depth)`` callback for the explorers: states, depth, rate and memory."""

    def progress(states: int, depth: int) -> None:
        if not line.enabled:
            return
        elapsed = max(time.monotonic() - line.started, 1e-9)
        mib = resident_mib()
        memory = "" if mib is None else f", {mib:,.0f} MiB"
        line.show(f"  exploring: {states:,} states, depth {depth}, {states / elapsed:,.0f} states/s{memory}")

    return progress


def counter(line: ProgressLine, what: str, width: int = 30):
    """A ``progress(done, total)`` callback: ``  sweep  123/400  31%  [#####.....]  eta 12 s``."""

    def progress(done: int, total: int) -> None:
        frac = done / total if total else 1.0
        elapsed = time.monotonic() - line.started
        eta = elapsed / frac - elapsed if frac > 0 else 0.0
        bar = "#" * round(frac * width)
        line.show(
            f"  {what} {done:>6}/{total}  {frac:4.0%}  [{bar.ljust(width, '.')}]  eta {eta:5.0f} s",
            force=done >= total,
        )

    return progress
