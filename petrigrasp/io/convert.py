"""Load, save and convert nets by format: ``pn`` (the DSL), ``pnml``, ``net`` (Tina) and ``dot`` (drawing
only), named by the file's extension or given outright (for ``-``, standard input or output).

PNML to PNML keeps the net id, the ``<name>`` labels and the graphics (:class:`PnmlLayout`). A ``.pn``
source may hold a rules block (Table I) for the net: converting it drops the block, which counts as a loss
(``allow_lossy``), since only the net is written. Formats are imported on use, to keep the command line
quick.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from petrigrasp.errors import InterchangeError
from petrigrasp.io.formats import format_of, source_name
from petrigrasp.model.net import Net
from petrigrasp.sources import read_text

if TYPE_CHECKING:  # pragma: no cover - annotations only: no pathlib import at start-up
    from pathlib import Path

    from petrigrasp.dsl.resolve import Joints
    from petrigrasp.io.pnml import PnmlLayout


def _pn_source(path: str | Path, joints: Joints, net: str | None) -> tuple[Net, list[str]]:
    """The chosen net of a ``.pn`` source and the names of the rules blocks written for it."""
    from petrigrasp.dsl import loads_document

    doc = loads_document(read_text(path), source_name(path), joints)
    chosen = doc.net(net, source_name(path))
    return chosen, [r.name for r in doc.rules if r.net == chosen.name]


def _dsl_only(path: str | Path, fmt: str, joints: Joints, net: str | None) -> None:
    if fmt != "pn" and joints is not None:
        raise InterchangeError(f"{source_name(path)}: joints apply to .pn sources only")
    if fmt not in ("pn", "pnml") and net is not None:
        raise InterchangeError(f"{source_name(path)}: a net name applies to .pn and .pnml sources only")


def load_net(
    path: str | Path,
    *,
    format: str | None = None,
    joints: Joints = None,
    net: str | None = None,
    warn: Callable[[str], None] | None = None,
) -> Net:
    """Read a net (``-``: standard input); ``joints`` are for ``.pn``, ``net`` (which of several) for
    ``.pn`` and ``.pnml``; ``warn`` is told what a PNML file holds that is not read."""
    fmt = format_of(path, format)
    _dsl_only(path, fmt, joints, net)
    if fmt == "pnml":
        from petrigrasp.io.pnml import read_pnml_document

        model, layout = read_pnml_document(path, net)
        if warn is not None:
            for w in layout.warnings:
                warn(w)
        return model
    if fmt == "net":
        from petrigrasp.io.tina import read_tina

        return read_tina(path)
    return _pn_source(path, joints, net)[0]


def render_net(net: Net, format: str, *, allow_lossy: bool = False, layout: PnmlLayout | None = None) -> str:
    """The net's text in ``format``; lossy conversions raise unless allowed. ``layout`` is for PNML."""
    fmt = format_of("", format, writing=True)
    if fmt == "pnml":
        from petrigrasp.io.pnml import to_pnml

        return to_pnml(net, allow_lossy=allow_lossy, layout=layout)
    if fmt == "net":
        from petrigrasp.io.tina import to_tina

        return to_tina(net, allow_lossy=allow_lossy)
    if fmt == "pn":
        from petrigrasp.io.pn import to_pn

        return to_pn(net)
    from petrigrasp.io.dot import net_to_dot

    return net_to_dot(net)


def save_net(
    net: Net,
    path: str | Path,
    *,
    format: str | None = None,
    allow_lossy: bool = False,
    layout: PnmlLayout | None = None,
) -> None:
    """Write a net in ``format`` or the one its extension names (``-``: standard output)."""
    from petrigrasp.io.output import write_rendered

    fmt = format_of(path, format, writing=True)
    write_rendered(path, lambda: render_net(net, fmt, allow_lossy=allow_lossy, layout=layout))


def convert(
    source: str | Path,
    target: str | Path,
    *,
    source_format: str | None = None,
    target_format: str | None = None,
    allow_lossy: bool = False,
    joints: Joints = None,
    net: str | None = None,
) -> None:
    """Read ``source`` and write ``target`` (either may be ``-``), keeping what the pair of formats can."""
    src = format_of(source, source_format)
    dst = format_of(target, target_format, writing=True)
    _dsl_only(source, src, joints, net)
    layout = None
    if src == "pnml":
        from petrigrasp.io.pnml import read_pnml_document

        model, layout = read_pnml_document(source, net)
        if layout.warnings and dst != "dot" and not allow_lossy:
            raise InterchangeError(
                f"{source_name(source)}: what the file holds and this reader does not read would be lost: "
                f"{'; '.join(layout.warnings[:3])}"
                + (f" (and {len(layout.warnings) - 3} more)" if len(layout.warnings) > 3 else "")
                + ". Pass --allow-lossy to convert without it"
            )
        if dst != "pnml":
            layout = None
    elif src == "pn":
        model, rules = _pn_source(source, joints, net)
        if rules and dst != "dot" and not allow_lossy:
            from petrigrasp.io.pnml import few

            raise InterchangeError(
                f"{source_name(source)}: the rules block {few(rules)} for net "
                f"'{model.name}' would be lost: convert writes the net only. Pass "
                "--allow-lossy to write it without them"
            )
    else:
        model = load_net(source, format=src)
    save_net(model, target, format=dst, allow_lossy=allow_lossy, layout=layout)
