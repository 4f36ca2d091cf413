"""Compiled expressions give exactly what ``Expr.evaluate`` gives, conditions (undefined markers, indices
outside the plan) included: on every rule of the shipped nets, over random run states, and node by node."""

from __future__ import annotations

import random

import numpy as np
import pytest

from petrigrasp.dsl import load_grasp
from petrigrasp.model.compiled import Compiler
from petrigrasp.model.expr import Aggregate, Expr, SignalRef, Value
from petrigrasp.model.rules import Context, OutOfPlan, Undefined
from tests.paths import NETS

SHIPPED = sorted([*NETS.glob("*.pn"), *NETS.glob("variants/*.pn")])
K_MAX = 40


def _outcome(f, ctx: Context) -> tuple[str, Value | str]:
    try:
        return "value", f(ctx)
    except Undefined as exc:
        return "undefined", exc.marker
    except OutOfPlan as exc:
        return "out of plan", f"{exc.name}[{exc.index}]"


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_rule_of_the_shipped_nets_compiles_to_the_same_values(path) -> None:
    net, rules = load_grasp(path, joints=3)
    assert rules is not None
    rng = random.Random(path.name)
    params = rules.param_values()
    plan = {
        "phi_r": np.array([[rng.uniform(0, 1.5) for _ in range(3)] for _ in range(K_MAX)]),
        "M_r": np.array([[rng.uniform(-0.02, 0.05) for _ in range(3)] for _ in range(K_MAX)]),
    }
    compiler = Compiler(
        params=params,
        joints=net.joints,
        plan={n: a.tolist() for n, a in plan.items()},
        k_max=K_MAX,
        t_a_s=0.01,
    )
    exprs: list[Expr] = [m.condition for m in rules.markers] + [s.value for s in rules.signals]
    exprs += [e for p in rules.phases for e in (p.phi, p.M)]
    compiled = [compiler.compile(e) for e in exprs]
    for _ in range(200):

        def marker() -> int | None:
            return rng.choice([None, rng.randint(-5, K_MAX + 5)])

        ctx = Context(
            rng.randint(1, K_MAX),
            rng.randrange(3),
            net.joints,
            plan,
            K_MAX,
            0.01,
            params,
            {m.name: [marker() for _ in range(3)] for m in rules.markers if m.scope == "joint"},
            {m.name: marker() for m in rules.markers if m.scope == "global"},
            {s.name: rng.random() < 0.5 for s in net.signals},
            {p.name: rng.randint(0, 1) for p in net.places},
            {"M_z": np.array([rng.uniform(-0.01, 0.03) for _ in range(3)])},
            {"k": rng.randint(1, K_MAX)},
        )
        for e, f in zip(exprs, compiled, strict=True):
            assert _outcome(f, ctx) == _outcome(e.evaluate, ctx), str(e)


def test_an_aggregate_is_recomputed_for_new_or_grown_bindings() -> None:
    e = Aggregate("all", "C", (SignalRef("C[a]"), SignalRef("x")))
    f = Compiler(params={}, joints=(), plan={}, k_max=1, t_a_s=1.0).compile(e)
    signals: dict[str, Value] = {"C[a]": True, "x": False}
    ctx = Context(1, None, (), {}, 1, 1.0, {}, {}, {}, signals, {})
    assert f(ctx) is False
    ctx.signals = {"C[a]": True, "x": True}  # a new sample: new bindings
    assert f(ctx) is True
    grown: dict[str, Value] = {"C[a]": True}
    ctx.signals = grown
    with pytest.raises(Exception, match="signal 'x' has no value"):
        f(ctx)
    grown["x"] = True  # a computed signal added to the same sample's bindings
    assert f(ctx) is True
