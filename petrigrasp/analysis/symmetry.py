"""Symmetry over joints: names indexed by joint (``grasp[thumb]``, ``C[forefinger]``), renamed by a
permutation of the joints, and the tests that a net, its observers or a set of queries read every joint
alike, so that the sampled state space may be explored up to joint symmetry (``analysis.sampled``).

A permutation is a mapping joint -> joint; a transposition and a cycle generate every permutation, so
invariance under those two is invariance under all. Expressions are compared in a canonical form: the
operands of ``and``/``or`` and of the aggregates ``all``/``any``/``count`` and the names of token sums
and ``fireable`` sorted, since those are symmetric in them.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import fields, replace

from petrigrasp.model.expr import Aggregate, BoolOp, Expr
from petrigrasp.model.formula import Fireable, TokenSum, rename
from petrigrasp.model.net import Net

BRACKET = re.compile(r"\[([^\[\]]+)\]")


def joint_of(name: str, joints: Sequence[str]) -> str | bool | None:
    """The joint a name belongs to, None if global, False if it names several joints."""
    found = {
        part.strip() for group in BRACKET.findall(name) for part in group.split(",") if part.strip() in joints
    }
    if len(found) > 1:
        return False
    return next(iter(found)) if found else None


def rename_joints(name: str, perm: Mapping[str, str]) -> str:
    """``name`` with the joints in its brackets renamed by ``perm``."""

    def sub(mt: re.Match) -> str:
        parts = [perm.get(p.strip(), p.strip()) for p in mt.group(1).split(",")]
        return "[" + ",".join(parts) + "]"

    return BRACKET.sub(sub, name)


def template_name(name: str, joints: Sequence[str]) -> str:
    """``name`` with every joint in its brackets replaced by ``*``: the template its instances share."""
    return BRACKET.sub(
        lambda mt: "[" + ",".join("*" if p.strip() in joints else p for p in mt.group(1).split(",")) + "]",
        name,
    )


def canonical(e: Expr) -> Expr:
    """``e`` with commutative operands and name lists sorted: expressions equal up to their order
    compare equal."""
    changes: dict[str, object] = {}
    for f in fields(e):  # type: ignore[arg-type]
        v = getattr(e, f.name)
        if isinstance(v, Expr):
            changes[f.name] = canonical(v)
        elif isinstance(v, tuple) and v and all(isinstance(x, Expr) for x in v):
            ops = [canonical(x) for x in v]
            commutes = isinstance(e, BoolOp | Aggregate)
            changes[f.name] = tuple(sorted(ops, key=repr)) if commutes else tuple(ops)
        elif isinstance(e, TokenSum | Fireable) and f.name == "names":
            changes[f.name] = tuple(sorted(v))
    return replace(e, **changes) if changes else e  # type: ignore[type-var]


def renamed(e: Expr, perm: Mapping[str, str]) -> Expr:
    """``e`` with every place, signal and transition name renamed by ``perm``, in canonical form."""
    return canonical(rename(e, lambda n: rename_joints(n, perm)))


def renamed_or_none(e: Expr | None, perm: Mapping[str, str]) -> Expr | None:
    return None if e is None else renamed(e, perm)


def invariant(formulas: Sequence[Expr], perms: Sequence[Mapping[str, str]]) -> bool:
    """Whether renaming by each of ``perms`` maps the set of ``formulas`` onto itself."""
    base = sorted(map(repr, (renamed(f, {}) for f in formulas)))
    return all(sorted(map(repr, (renamed(f, perm) for f in formulas))) == base for perm in perms)


def generators(joints: Sequence[str]) -> tuple[dict[str, str], dict[str, str]]:
    """A transposition and a cycle of ``joints`` (at least two): together they generate every permutation."""
    swap = {joints[0]: joints[1], joints[1]: joints[0]}
    cycle = {joints[i]: joints[(i + 1) % len(joints)] for i in range(len(joints))}
    return swap, cycle


def net_signature(net: Net, perm: Mapping[str, str]) -> tuple:
    """The net's places, transitions (arcs, guards, priorities), signals and environment with every name
    renamed by ``perm``, as sets: equal for two permutations iff both give the same net."""
    pn = [p.name for p in net.places]
    places = frozenset((rename_joints(p.name, perm), p.initial, p.capacity) for p in net.places)

    def arcs(a: tuple[tuple[int, int], ...]) -> frozenset:
        return frozenset((rename_joints(pn[p], perm), w) for p, w in a)

    trans = frozenset(
        (
            rename_joints(t.name, perm),
            arcs(t.inputs),
            arcs(t.outputs),
            arcs(t.reads),
            arcs(t.inhibitors),
            frozenset(rename_joints(pn[p], perm) for p in t.resets),
            renamed_or_none(t.guard, perm),
            t.priority,
        )
        for t in net.transitions
    )
    sigs = frozenset((rename_joints(s.name, perm), s.kind, s.domain, s.initial) for s in net.signals)
    env = frozenset(
        (rename_joints(r.signal, perm), renamed_or_none(r.rise, perm), renamed_or_none(r.fall, perm))
        for r in net.environment
    )
    return places, trans, sigs, env


def symmetry_check(net: Net) -> str | None:
    """None when joint permutations are symmetries of the net, else the reason they are not."""
    joints = net.joints
    if len(joints) < 2:
        return "fewer than two joints"
    names = [p.name for p in net.places] + [t.name for t in net.transitions] + [s.name for s in net.signals]
    if any(joint_of(n, joints) is False for n in names):
        return "a name refers to several joints"
    base = net_signature(net, {})
    for perm in generators(joints):
        if net_signature(net, perm) != base:
            return "the net is not invariant under renaming its joints"
    return None
