"""The coordination and observer nets a scenario names, with their rules, parsed once per file version."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Any

from petrigrasp.errors import did_you_mean
from petrigrasp.grasp.scenario.model import NetRef, UnknownRules


@lru_cache(maxsize=32)
def _load_net(
    path: Path, mtime: float, net_name: str | None, joints: tuple[str, ...] | None
) -> tuple[Any, Any]:
    from petrigrasp.dsl import load_grasp

    return load_grasp(path, joints=joints, net=net_name)


def load_net_ref(ref: NetRef) -> tuple[Any, Any]:
    """The (net, rules) a ``NetRef`` names; parsed once per file version."""
    from petrigrasp.dsl import load_document

    net, rules = _load_net(ref.path, ref.path.stat().st_mtime, ref.net_name, ref.joints)
    if ref.rules is not None and (rules is None or rules.name != ref.rules):
        doc = load_document(ref.path, ref.joints)
        match = [r for r in doc.rules if r.name == ref.rules]
        if not match:
            declared = [r.name for r in doc.rules]
            raise UnknownRules(
                f"{ref.path}: no rules '{ref.rules}' (it declares: {', '.join(declared) or 'none'})",
                hint=did_you_mean(ref.rules, declared),
            )
        rules = match[0]
    return net, rules
