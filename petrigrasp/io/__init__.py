"""Interchange: PNML and Tina ``.net`` read/write, ``.pn`` (the DSL) output, DOT export, and
load/save/convert by format (``-``: standard input or output).

The names below are loaded on first use, so that reading one format does not import the others (the
command line's start-up time counts on small nets).
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

_WHERE = {
    **dict.fromkeys(
        ("READ_EXTENSIONS", "READ_FORMATS", "WRITE_EXTENSIONS", "WRITE_FORMATS", "format_of", "named_format"),
        "formats",
    ),
    **dict.fromkeys(("convert", "load_net", "render_net", "save_net"), "convert"),
    "net_to_dot": "dot",
    "write_dot": "dot",
    "to_pn": "pn",
    "write_pn": "pn",
    **dict.fromkeys(
        (
            "NodeLayout",
            "PnmlLayout",
            "parse_pnml",
            "parse_pnml_document",
            "parse_pnml_names",
            "read_pnml",
            "read_pnml_document",
            "read_pnml_names",
            "read_pnml_with_names",
            "to_pnml",
            "write_pnml",
        ),
        "pnml",
    ),
    "parse_tina": "tina",
    "read_tina": "tina",
    "to_tina": "tina",
    "write_tina": "tina",
}
__all__ = sorted(_WHERE)


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module 'petrigrasp.io' has no attribute {name!r}")
    return getattr(import_module(f"petrigrasp.io.{_WHERE[name]}"), name)
