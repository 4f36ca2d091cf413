"""Results holding arrays compare by value instead of raising."""

from __future__ import annotations

import numpy as np
import pytest

from petrigrasp.grasp.coordinator import References
from petrigrasp.grasp.values import same


def test_references_compare_by_value() -> None:
    a = References(3, np.array([0.1, 0.2]), np.array([0.0, np.nan]), (1, 2))
    b = References(3, np.array([0.1, 0.2]), np.array([0.0, np.nan]), (1, 2))
    assert a == b
    assert b == a
    assert a != References(3, np.array([0.1, 0.3]), np.array([0.0, np.nan]), (1, 2))
    assert a != References(3, np.array([0.1, 0.2, 0.0]), np.array([0.0, np.nan, 0.0]), (1, 2))
    with pytest.raises(TypeError):
        hash(a)


@pytest.mark.parametrize(
    ("a", "b", "equal"),
    [
        ({"x": np.zeros(2)}, {"x": np.zeros(2)}, True),
        ({"x": np.zeros(2)}, {"y": np.zeros(2)}, False),
        ((np.ones(1), "s"), (np.ones(1), "s"), True),
        ((np.ones(1),), [np.ones(1)], False),
        (np.array(["a", "b"]), np.array(["a", "b"]), True),
    ],
)
def test_same(a, b, equal: bool) -> None:
    assert same(a, b) is equal


def test_runs_with_the_same_numbers_are_equal() -> None:
    from petrigrasp.grasp.runner import run
    from petrigrasp.grasp.scenario import load_scenario
    from tests.paths import SCENARIOS

    sc = load_scenario(SCENARIOS / "scenario-2.yaml")
    a, b = run(sc, True, k_max=40), run(sc, True, k_max=40)
    assert a == b
    assert a.trace == b.trace  # the wall-clock times differ; they are not part of the value
    assert a != run(sc, False, k_max=40)
