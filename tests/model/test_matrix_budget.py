"""The dense arc matrices are budgeted (limits.MAX_MATRIX_CELLS): a large net is a budget error with
its figures, exit code 3, not gigabytes of zeros."""

from __future__ import annotations

import pytest

from petrigrasp.analysis.check import run_check
from petrigrasp.errors import BudgetExceeded
from petrigrasp.limits import MAX_MATRIX_CELLS
from petrigrasp.model.net import Net, Place


def _chain(places: int, transitions: int) -> Net:
    return Net.build(
        "big",
        [Place(f"p{i}", 1 if i == 0 else 0) for i in range(places)],
        [{"name": f"t{i}", "inputs": {f"p{i}": 1}, "outputs": {f"p{i + 1}": 1}} for i in range(transitions)],
    )


def test_a_net_within_the_budget_has_its_matrices() -> None:
    net = _chain(101, 100)
    assert net.pre.shape == (100, 101)
    assert int(net.pre.sum()) == 100
    assert int(net.post.sum()) == 100


def test_a_net_beyond_the_budget_is_refused_with_its_figures() -> None:
    places, transitions = 4001, 3000
    assert places * transitions > MAX_MATRIX_CELLS
    net = _chain(places, transitions)
    with pytest.raises(BudgetExceeded, match="3,000 transitions x 4,001 places") as info:
        _ = net.pre
    assert info.value.exit_code == 3
    with pytest.raises(BudgetExceeded, match="arc matrices"):
        run_check(net)
