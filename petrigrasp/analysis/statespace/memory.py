"""Memory: buffers that grow in place, and the glibc allocator tuned for one large exploration.

Memory is written once: edges and keys go into buffers that grow in place (large ones are private
anonymous maps grown by ``mremap``, ``Buffer``) and are never concatenated. Fresh pages are what
costs most on small VMs, so the rest of the process reuses freed memory instead of unmapping it
(``tune_allocator``) and hands it back between phases (``trim_heap``); a block that grows, such as
the visited set's arrays, is mapped on its own (``mapped``) so that it can grow by ``mremap`` too.

Why a module: this is the one place that knows about ``mmap`` and glibc's ``mallopt``; the analyses
after the exploration call ``trim_heap`` from here, and everything else only appends rows.
"""

from __future__ import annotations

import contextlib
import mmap
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

_ALLOCATOR_TUNED = False
_LIBC = None  # glibc, once ``tune_allocator`` has turned mmap off
_M_MMAP_MAX = -4
_MMAP_ABOVE = 32 << 20  # glibc's largest mmap threshold; blocks from here on are mapped (``mapped``)


class Buffer:
    """Rows appended to an array that grows in place (``width`` None: a 1-D array).

    Small buffers are numpy arrays grown by ``ndarray.resize``. From ``_MMAP_ABOVE`` bytes on, a buffer
    is a private anonymous ``mmap`` of its own, grown by ``mmap.resize`` (``mremap``): the pages move,
    nothing is copied, and the capacity not yet written is not resident (``ndarray.resize`` would
    zero it, i.e. touch it: the last doubling of a large edge array makes its whole new capacity
    resident at once; benchmarks/README.md has MAPK's figure). ``final()`` trims the map to the rows
    written, again without a copy. So the edge arrays are written once and never copied.
    """

    def __init__(self, dtype: type, width: int | None = None, cap: int = 4096) -> None:
        self.width = width
        self.dtype = np.dtype(dtype)
        self.data: np.ndarray = np.empty(self._shape(cap), dtype=dtype)
        self.n = 0
        self._map: mmap.mmap | None = None

    def _shape(self, rows: int) -> tuple[int, ...]:
        return (rows,) if self.width is None else (rows, self.width)

    def _row_bytes(self) -> int:
        return self.dtype.itemsize * (self.width or 1)

    def extend(self, block: np.ndarray) -> None:
        k = block.shape[0]
        if self.n + k > self.data.shape[0]:
            self._grow(max(2 * self.data.shape[0], self.n + k))
        self.data[self.n : self.n + k] = block
        self.n += k

    def _grow(self, rows: int) -> None:
        nbytes = rows * self._row_bytes()
        if self._map is None and nbytes < _MMAP_ABOVE:
            self.data.resize(self._shape(rows), refcheck=False)
            return
        old = self.data
        if self._map is not None:
            self.data = np.empty(self._shape(0), dtype=self.dtype)
            del old  # the map can only be resized once no array exports it
            try:
                self._map.resize(nbytes)
                self.data = self._view(rows)
                return
            except BufferError:  # a caller still holds a view of the rows: a new map, one copy
                old = self._view(len(self._map) // self._row_bytes())
        fresh = mmap.mmap(-1, nbytes, flags=mmap.MAP_PRIVATE)
        self._map, self.data = fresh, self._view(rows, fresh)
        self.data[: self.n] = old[: self.n]

    def _view(self, rows: int, m: mmap.mmap | None = None) -> np.ndarray:
        buf = self._map if m is None else m
        assert buf is not None
        return np.frombuffer(buf, dtype=self.dtype, count=rows * (self.width or 1)).reshape(self._shape(rows))

    def view(self) -> np.ndarray:
        return self.data[: self.n]

    def final(self) -> np.ndarray:
        if self._map is None:
            self.data.resize(self._shape(self.n), refcheck=False)
            out = self.data
        elif self.n == 0:  # (a map cannot shrink to nothing)
            out = np.empty(self._shape(0), dtype=self.dtype)
        else:
            self.data = np.empty(self._shape(0), dtype=self.dtype)
            with contextlib.suppress(BufferError):  # a view is still held: the capacity stays mapped
                self._map.resize(self.n * self._row_bytes())
            out = self._view(self.n)
        self.data, self._map = np.empty(self._shape(0), dtype=self.dtype), None
        return out


def tune_allocator() -> None:
    """Let glibc keep freed memory for reuse instead of unmapping it (once per process; no-op elsewhere).

    Why: on small VMs the first touch of a fresh page is what costs most (more than the arithmetic),
    and by default glibc serves every large numpy array with a fresh ``mmap`` and returns it on free,
    so each BFS level and each analysis pass pays the page faults again. With mmap off and trimming
    raised, large blocks come from the heap and are reused (benchmarks/README.md has the figures for
    the 2.5-million-state Kanban check). The cost is that the process keeps its peak heap until it exits,
    the right trade for a command-line run (``trim_heap`` hands it back between phases). The
    explorer's own large buffers are maps anyway (``Buffer``, ``SortedSet``): they grow, and are kept.
    """
    global _ALLOCATOR_TUNED, _LIBC
    if _ALLOCATOR_TUNED:
        return
    _ALLOCATOR_TUNED = True
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6")
        m_trim_threshold, m_top_pad, m_mmap_threshold = -1, -2, -3
        libc.mallopt(_M_MMAP_MAX, 0)
        libc.mallopt(m_trim_threshold, 1 << 30)
        libc.mallopt(m_top_pad, 64 << 20)
        libc.mallopt(m_mmap_threshold, _MMAP_ABOVE)
        _LIBC = libc
    except (OSError, AttributeError):  # not glibc
        pass


def trim_heap() -> None:
    """Return the heap's free memory to the system (``malloc_trim``), once ``tune_allocator`` has made
    glibc keep it: between phases whose temporaries the next phase would not reuse."""
    if _LIBC is not None:
        _LIBC.malloc_trim(0)


@contextmanager
def mapped(nbytes: int) -> Iterator[None]:
    """Around one allocation or ``realloc`` of ``nbytes``: let glibc map it (the default for large blocks,
    which ``tune_allocator`` turned off), so that it grows by ``mremap`` and is unmapped when freed."""
    if _LIBC is None or nbytes < _MMAP_ABOVE:
        yield
        return
    _LIBC.mallopt(_M_MMAP_MAX, 1 << 16)
    try:
        yield
    finally:
        _LIBC.mallopt(_M_MMAP_MAX, 0)
