"""Value equality for the frozen results that hold numpy arrays (references, traces, series, runs).

A dataclass's generated ``==`` compares field tuples, and a tuple holding arrays asks each array for one
truth value, which raises. ``ArrayValue`` compares such fields by value instead, arrays with
``numpy.array_equal`` (NaN equal to NaN), so two runs with the same numbers are equal and a run is
never "ambiguous". Such values are not hashable: arrays are mutable in principle.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np


def same(a: Any, b: Any) -> bool:
    """Deep value equality over arrays, sequences, mappings and dataclasses."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape:
            return False
        try:
            return bool(np.array_equal(a, b, equal_nan=True))
        except TypeError:  # not numbers: NaN does not arise
            return bool(np.array_equal(a, b))
    if isinstance(a, tuple | list) and isinstance(b, tuple | list):
        return type(a) is type(b) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if dataclasses.is_dataclass(a) and not isinstance(a, type):  # the simulator's plan, say
        return type(a) is type(b) and all(
            same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a) if f.compare
        )
    return bool(a == b)


class ArrayValue:
    """Mixin for ``@dataclass(frozen=True, eq=False)`` classes with array fields: ``==`` by value."""

    __hash__ = None  # type: ignore[assignment]

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return all(
            same(getattr(self, f.name), getattr(other, f.name))
            for f in dataclasses.fields(self)  # type: ignore[arg-type]
            if f.compare
        )
