"""petrigrasp: a place/transition net engine and analyser, and grasp-phase coordination for compliant,
fluid-driven robot hands built on it.

The flat API below covers the library: read or parse a net, build one in code, fire, explore, check,
convert, and view nets and state spaces as networkx graphs. The names are loaded on first use, so
``import petrigrasp`` stays quick.

>>> import petrigrasp as pg
>>> net = pg.parse('''
... net mutex
...   place idle1 = 1, idle2 = 1, lock = 1, cs1, cs2
...   trans enter1: idle1, lock -> cs1
...   trans leave1: cs1 -> idle1, lock
...   trans enter2: idle2, lock -> cs2
...   trans leave2: cs2 -> idle2, lock
... end''')
>>> m = pg.fire(net, net.initial_marking, "enter1")
>>> net.marking_dict(m)
{'idle2': 1, 'cs1': 1}
>>> [net.transitions[t].name for t in pg.enabled_transitions(net, m)]
['leave1']
>>> space = pg.explore(net)
>>> space.n_states, space.n_edges
(3, 4)
>>> result = pg.check(net, require="live,safe")
>>> result.exit_code, result.live, result.deadlock.found
(0, True, False)
>>> print(pg.render(result, "json")[:1])
{
>>> g = pg.to_networkx(space)
>>> sorted(g.out_degree())
[(0, 2), (1, 1), (2, 1)]
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

if TYPE_CHECKING:  # pragma: no cover - the names as type checkers and editors see them
    from petrigrasp.analysis.check import run_check
    from petrigrasp.analysis.graphs import to_networkx
    from petrigrasp.analysis.result import CheckOptions, CheckResult, Violation, Witness
    from petrigrasp.analysis.sampled import SampledSpace, explore_sampled
    from petrigrasp.analysis.statespace import StateSpace, explore
    from petrigrasp.api import check, convert, load, parse, render, save
    from petrigrasp.errors import BudgetExceeded, InputError, PetrigraspError
    from petrigrasp.model import (
        Marking,
        Net,
        Place,
        Signal,
        SignalRule,
        Transition,
        enabled,
        enabled_transitions,
        fire,
        fire_sequence,
        step,
    )

_WHERE = {
    **dict.fromkeys(
        (
            "Marking",
            "Net",
            "Place",
            "Signal",
            "SignalRule",
            "Transition",
            "enabled",
            "enabled_transitions",
            "fire",
            "fire_sequence",
            "step",
        ),
        "petrigrasp.model",
    ),
    **dict.fromkeys(("check", "convert", "load", "parse", "render", "save"), "petrigrasp.api"),
    "explore": "petrigrasp.analysis.statespace",
    "StateSpace": "petrigrasp.analysis.statespace",
    "explore_sampled": "petrigrasp.analysis.sampled",
    "SampledSpace": "petrigrasp.analysis.sampled",
    "run_check": "petrigrasp.analysis.check",
    **dict.fromkeys(("CheckOptions", "CheckResult", "Violation", "Witness"), "petrigrasp.analysis.result"),
    "to_networkx": "petrigrasp.analysis.graphs",
    **dict.fromkeys(("BudgetExceeded", "InputError", "PetrigraspError"), "petrigrasp.errors"),
}
__all__ = [
    "BudgetExceeded",
    "CheckOptions",
    "CheckResult",
    "InputError",
    "Marking",
    "Net",
    "PetrigraspError",
    "Place",
    "SampledSpace",
    "Signal",
    "SignalRule",
    "StateSpace",
    "Transition",
    "Violation",
    "Witness",
    "check",
    "convert",
    "enabled",
    "enabled_transitions",
    "explore",
    "explore_sampled",
    "fire",
    "fire_sequence",
    "load",
    "parse",
    "render",
    "run_check",
    "save",
    "step",
    "to_networkx",
]


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module 'petrigrasp' has no attribute {name!r}")
    value = getattr(import_module(_WHERE[name]), name)
    globals()[name] = value  # the next lookup is a plain attribute
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE))
