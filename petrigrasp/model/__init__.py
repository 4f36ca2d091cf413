"""The net model: immutable nets and markings, expressions, and pure firing semantics.

The names below are loaded on first use, so that a P/T net read from PNML does not import the
expression and semantics modules (the command line's start-up time counts on small nets).
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover - the names as type checkers and editors should see them
    from petrigrasp.model.expr import (
        TRUE,
        Aggregate,
        Arith,
        BoolOp,
        Compare,
        Cond,
        Const,
        Expr,
        Neg,
        Not,
        PlaceRef,
        Scope,
        SignalRef,
        UnboundValue,
    )
    from petrigrasp.model.net import Marking, Net, Place, Signal, SignalRule, Transition
    from petrigrasp.model.semantics import StepResult, enabled, enabled_transitions, fire, fire_sequence, step

_WHERE = {
    **dict.fromkeys(
        (
            "TRUE",
            "Aggregate",
            "Arith",
            "BoolOp",
            "Compare",
            "Cond",
            "Const",
            "Expr",
            "Neg",
            "Not",
            "PlaceRef",
            "Scope",
            "SignalRef",
            "UnboundValue",
        ),
        "expr",
    ),
    **dict.fromkeys(("Marking", "Net", "Place", "Signal", "SignalRule", "Transition"), "net"),
    **dict.fromkeys(
        ("StepResult", "enabled", "enabled_transitions", "fire", "fire_sequence", "step"), "semantics"
    ),
}
__all__ = [
    "TRUE",
    "Aggregate",
    "Arith",
    "BoolOp",
    "Compare",
    "Cond",
    "Const",
    "Expr",
    "Marking",
    "Neg",
    "Net",
    "Not",
    "Place",
    "PlaceRef",
    "Scope",
    "Signal",
    "SignalRef",
    "SignalRule",
    "StepResult",
    "Transition",
    "UnboundValue",
    "enabled",
    "enabled_transitions",
    "fire",
    "fire_sequence",
    "step",
]


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module 'petrigrasp.model' has no attribute {name!r}")
    value = getattr(import_module(f"petrigrasp.model.{_WHERE[name]}"), name)
    globals()[name] = value  # the next lookup is a plain attribute
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE))
