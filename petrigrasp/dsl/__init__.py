"""The net language: text -> syntax nodes (``parser``) -> model (``resolve``). The only way text enters."""

from __future__ import annotations

from pathlib import Path

from petrigrasp.dsl.parser import parse
from petrigrasp.dsl.resolve import Joints, resolve
from petrigrasp.errors import DSLSemanticError, InputError, Span
from petrigrasp.model import Net

__all__ = ["load", "load_all", "loads", "loads_all", "parse"]


def loads_all(text: str, filename: str | None = None, joints: Joints = None) -> list[Net]:
    """Every net of a source text, templates instantiated over ``joints`` (a count or member names)."""
    source = parse(text, filename)
    if not source.nets:
        raise DSLSemanticError("the file declares no net", Span(filename, 1, 1), source=text)
    seen: dict[str, int] = {}
    for block in source.nets:
        if block.name in seen:
            raise DSLSemanticError(f"net '{block.name}' is declared twice (first at line {seen[block.name]})",
                                   block.span, source=text)
        seen[block.name] = block.span.line
    return [resolve(block, joints, text) for block in source.nets]


def loads(text: str, filename: str | None = None, joints: Joints = None, net: str | None = None) -> Net:
    """One net of a source text: the one named ``net``, else the first."""
    nets = loads_all(text, filename, joints)
    if net is None:
        return nets[0]
    for n in nets:
        if n.name == net:
            return n
    names = ", ".join(n.name for n in nets)
    raise DSLSemanticError(f"no net '{net}' in the file (it declares: {names})", Span(filename, 1, 1))


def _read(path: str | Path) -> str:
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read: {exc}") from None


def load(path: str | Path, joints: Joints = None, net: str | None = None) -> Net:
    return loads(_read(path), str(path), joints, net)


def load_all(path: str | Path, joints: Joints = None) -> list[Net]:
    return loads_all(_read(path), str(path), joints)
