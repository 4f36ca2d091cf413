"""Where the runs of a sweep execute: local processes, or a running dask.distributed cluster.

Both run a picklable top-level function over a list of tasks and hand back ``(index, result)`` pairs as
runs finish, so the caller can draw progress and still put the rows in grid order: the same grid gives
the same rows on either.

A cluster is named by its scheduler's address (``tcp://host:8786``); its workers must have this project
installed at the same version (they import the function by name). ``distributed`` is an optional
dependency (the ``cluster`` extra); without it a scheduler address is bad input with the command that
installs it.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from petrigrasp.errors import InputError

T = TypeVar("T")
R = TypeVar("R")


class ClusterError(InputError):
    """The cluster cannot be reached or used (exit 2: the address or the installation is wrong)."""


def local_workers(jobs: int | None, tasks: int) -> int:
    """How many local processes ``run_local`` uses for ``tasks`` tasks."""
    return max(1, min(jobs or os.cpu_count() or 1, tasks))


def run_local(fn: Callable[[T], R], tasks: Sequence[T], jobs: int | None = None) -> Iterator[tuple[int, R]]:
    """``fn`` over ``tasks`` on ``jobs`` local processes (default: all cores; 1: in this process)."""
    jobs = local_workers(jobs, len(tasks))
    if jobs == 1:
        for i, t in enumerate(tasks):
            yield i, fn(t)
        return
    from concurrent.futures import ProcessPoolExecutor, as_completed

    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(fn, t): i for i, t in enumerate(tasks)}
        for f in as_completed(futures):
            yield futures[f], f.result()


DEFAULT_CONNECT_S = 30.0  # how long a sweep waits for the scheduler (``--connect-timeout``)


def run_on_cluster(
    fn: Callable[[T], R],
    tasks: Sequence[T],
    address: str,
    timeout_s: float = DEFAULT_CONNECT_S,
    connecting: Callable[[str], None] | None = None,
) -> Iterator[tuple[int, R]]:
    """``fn`` over ``tasks`` on the dask.distributed cluster whose scheduler listens at ``address``;
    ``connecting(message)`` is told before the wait for the scheduler starts."""
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise ClusterError("--scheduler needs dask.distributed: pip install 'petrigrasp[cluster]'") from None
    if connecting is not None:
        connecting(
            f"connecting to the scheduler at {address} (waiting up to {timeout_s:g} s: --connect-timeout)"
        )
    try:
        client = Client(address, timeout=timeout_s)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ClusterError(
            f"--scheduler {address}: cannot reach the scheduler within {timeout_s:g} s ({exc})",
            hint="is 'dask scheduler' running there? --connect-timeout waits longer",
        ) from None
    try:
        futures = client.map(fn, list(tasks), pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        for f in as_completed(futures):
            yield index[f.key], f.result()
    finally:
        client.close()


def run_tasks(
    fn: Callable[[T], R],
    tasks: Sequence[T],
    *,
    jobs: int | None = None,
    scheduler: str | None = None,
    connect_timeout_s: float = DEFAULT_CONNECT_S,
    connecting: Callable[[str], None] | None = None,
) -> Iterator[tuple[int, Any]]:
    """On the cluster at ``scheduler`` if given, else on ``jobs`` local processes."""
    if scheduler is not None:
        return run_on_cluster(fn, tasks, scheduler, connect_timeout_s, connecting)
    return run_local(fn, tasks, jobs)
