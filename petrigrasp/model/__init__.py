"""The net model: immutable nets and markings, expressions, and pure firing semantics."""

from petrigrasp.model.expr import (
    TRUE,
    Aggregate,
    Arith,
    BoolOp,
    Compare,
    Const,
    Expr,
    Not,
    PlaceRef,
    Scope,
    SignalRef,
)
from petrigrasp.model.net import Marking, Net, Place, Signal, SignalRule, Transition
from petrigrasp.model.semantics import StepResult, enabled, enabled_transitions, fire, fire_sequence, step

__all__ = [
    "TRUE", "Aggregate", "Arith", "BoolOp", "Compare", "Const", "Expr", "Marking", "Net", "Not",
    "Place", "PlaceRef", "Scope", "Signal", "SignalRef", "SignalRule", "StepResult", "Transition",
    "enabled", "enabled_transitions", "fire", "fire_sequence", "step",
]
