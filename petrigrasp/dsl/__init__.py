"""The net language: text -> syntax nodes (``parser``) -> model (``resolve``, ``rules``). The only way text
enters.

A file holds nets (``net ... end``) and rules blocks (``rules NAME for NET ... end``, Table I) in any
order; a rules block refers to a net of the same file.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from petrigrasp.errors import DSLSemanticError, Span, did_you_mean
from petrigrasp.model import Net
from petrigrasp.model.rules import Rules

if TYPE_CHECKING:
    from petrigrasp.dsl import syntax as S
    from petrigrasp.dsl.resolve import Joints

__all__ = [
    "Document",
    "UnknownNet",
    "load",
    "load_all",
    "load_document",
    "load_grasp",
    "load_rules",
    "loads",
    "loads_all",
    "loads_document",
    "loads_grasp",
    "loads_rules",
    "parse",
]


class UnknownNet(DSLSemanticError):
    """A net asked for by name that the file does not declare."""


@dataclass(frozen=True)
class Document:
    """Everything a file declares: its nets (instantiated over the joints) and its rules blocks."""

    nets: tuple[Net, ...]
    rules: tuple[Rules, ...]

    def net(self, name: str | None = None, filename: str | None = None) -> Net:
        """The net named ``name``, else the first."""
        if name is None:
            return self.nets[0]
        for n in self.nets:
            if n.name == name:
                return n
        names = ", ".join(n.name for n in self.nets)
        raise UnknownNet(
            f"no net '{name}' in the file (it declares: {names})",
            Span(filename, 1, 1),
            hint=did_you_mean(name, [n.name for n in self.nets]),
        )

    def rules_for(self, net: str) -> Rules | None:
        """The rules block for ``net`` (the first, if there are several)."""
        return next((r for r in self.rules if r.net == net), None)


def parse(text: str, filename: str | None = None) -> S.SourceFile:
    """The syntax tree of a source text (``parser.parse``)."""
    from petrigrasp.dsl.parser import parse as parse_text

    return parse_text(text, filename)


def _rules_blocks(source: S.SourceFile, text: str) -> tuple[Rules, ...]:
    from petrigrasp.dsl.rules import resolve_rules

    nets = {b.name: b for b in source.nets}
    seen: dict[str, int] = {}
    out = []
    for block in source.rules:
        if block.name in seen:
            raise DSLSemanticError(
                f"rules '{block.name}' are declared twice (first at line {seen[block.name]})",
                block.span,
                source=text,
            )
        seen[block.name] = block.span.line
        if block.net not in nets:
            hint = did_you_mean(block.net, list(nets)) or (
                f"the file declares: {', '.join(nets)}" if nets else "declare the net in the same file"
            )
            raise DSLSemanticError(
                f"rules '{block.name}' are for net '{block.net}', which this file does not declare",
                block.net_span,
                source=text,
                hint=hint,
            )
        out.append(resolve_rules(block, nets[block.net], text))
    return tuple(out)


def loads_document(text: str, filename: str | None = None, joints: Joints = None) -> Document:
    """Every net and rules block of a source text, nets instantiated over ``joints``.

    A document read before (the same text, file name and joints, read by the same code) comes from the
    user's cache directory: parsing and resolving cost a command about 0.15 s (lark's import and the
    parse), unpickling the model about a millisecond."""
    from petrigrasp.dsl import cache

    path = cache.path_for(text, filename, joints)
    doc = cache.read(path) if path is not None else None
    if doc is None:
        doc = _resolve_document(text, filename, joints)
        if path is not None:
            cache.write(path, doc)
    return doc


def _resolve_document(text: str, filename: str | None, joints: Joints) -> Document:
    from petrigrasp.dsl.resolve import resolve

    source = parse(text, filename)
    if not source.nets:
        raise DSLSemanticError("the file declares no net", Span(filename, 1, 1), source=text)
    seen: dict[str, int] = {}
    for block in source.nets:
        if block.name in seen:
            raise DSLSemanticError(
                f"net '{block.name}' is declared twice (first at line {seen[block.name]})",
                block.span,
                source=text,
            )
        seen[block.name] = block.span.line
    nets = tuple(resolve(block, joints, text) for block in source.nets)
    return Document(nets, _rules_blocks(source, text))


def loads_all(text: str, filename: str | None = None, joints: Joints = None) -> list[Net]:
    """Every net of a source text, templates instantiated over ``joints`` (a count or member names)."""
    return list(loads_document(text, filename, joints).nets)


def loads(text: str, filename: str | None = None, joints: Joints = None, net: str | None = None) -> Net:
    """One net of a source text: the one named ``net``, else the first."""
    return loads_document(text, filename, joints).net(net, filename)


def loads_rules(text: str, filename: str | None = None, name: str | None = None) -> Rules:
    """One rules block: the one named ``name``, else the first."""
    doc = loads_document(text, filename)
    if not doc.rules:
        raise DSLSemanticError("the file declares no rules block", Span(filename, 1, 1), source=text)
    if name is None:
        return doc.rules[0]
    for r in doc.rules:
        if r.name == name:
            return r
    declared = ", ".join(r.name for r in doc.rules)
    raise DSLSemanticError(
        f"no rules '{name}' in the file (it declares: {declared})",
        Span(filename, 1, 1),
        hint=did_you_mean(name, [r.name for r in doc.rules]),
    )


def loads_grasp(
    text: str, filename: str | None = None, joints: Joints = None, net: str | None = None
) -> tuple[Net, Rules | None]:
    """A coordination net and its rules (None when the file has none for it)."""
    doc = loads_document(text, filename, joints)
    n = doc.net(net, filename)
    return n, doc.rules_for(n.name)


def _read(path: str | Path) -> str:
    from petrigrasp.sources import read_text

    return read_text(path)


def load(path: str | Path, joints: Joints = None, net: str | None = None) -> Net:
    return loads(_read(path), str(path), joints, net)


def load_all(path: str | Path, joints: Joints = None) -> list[Net]:
    return loads_all(_read(path), str(path), joints)


def load_document(path: str | Path, joints: Joints = None) -> Document:
    return loads_document(_read(path), str(path), joints)


def load_rules(path: str | Path, name: str | None = None) -> Rules:
    return loads_rules(_read(path), str(path), name)


def load_grasp(path: str | Path, joints: Joints = None, net: str | None = None) -> tuple[Net, Rules | None]:
    return loads_grasp(_read(path), str(path), joints, net)
