"""A sweep on a dask.distributed cluster gives the rows of the same sweep on local processes."""

from __future__ import annotations

import pytest

from petrigrasp.grasp.executors import ClusterError, run_on_cluster
from petrigrasp.grasp.sweep import parse_vary, sweep
from tests.paths import SCENARIOS

distributed = pytest.importorskip("distributed")
TIMING = {"duration_s"}  # wall-clock times differ from run to run, nothing else may


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as c:
        yield c


def _rows(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in TIMING} for r in rows]


def test_the_cluster_gives_the_local_rows_in_grid_order(cluster) -> None:
    varies = [parse_vary("object.x_cm=-0.1:0.1:2")]
    seen: list[tuple[int, int]] = []
    remote = sweep(
        SCENARIOS / "scenario-1.yaml",
        varies,
        [True, False],
        scheduler=cluster.scheduler_address,
        progress=lambda done, total: seen.append((done, total)),
    )
    local = sweep(SCENARIOS / "scenario-1.yaml", varies, [True, False], jobs=1)
    assert _rows(remote) == _rows(local)
    assert [(r["vary"]["object.x_cm"], r["coordination"]) for r in remote] == [
        (-0.1, True),
        (-0.1, False),
        (0.1, True),
        (0.1, False),
    ]
    assert seen == [(1, 4), (2, 4), (3, 4), (4, 4)]
    assert all(r["error"] is None for r in remote)


def test_an_unreachable_scheduler_is_bad_input() -> None:
    with pytest.raises(ClusterError, match="cannot reach the scheduler"):
        list(run_on_cluster(abs, [1], "tcp://127.0.0.1:9", timeout_s=1.0))
