"""Interchange: PNML read/write, Tina ``.net`` read/write, DOT export, and load/save by extension.

The names below are loaded on first use, so that reading one format does not import the others (the
command line's start-up time counts on small nets).
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

_WHERE = {
    "READ_EXTENSIONS": "convert", "WRITE_EXTENSIONS": "convert", "load_net": "convert", "save_net": "convert",
    "net_to_dot": "dot", "write_dot": "dot",
    "parse_pnml": "pnml", "parse_pnml_names": "pnml", "read_pnml": "pnml", "read_pnml_names": "pnml",
    "read_pnml_with_names": "pnml", "to_pnml": "pnml", "write_pnml": "pnml",
    "parse_tina": "tina", "read_tina": "tina", "to_tina": "tina", "write_tina": "tina",
}
__all__ = sorted(_WHERE)


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module 'petrigrasp.io' has no attribute {name!r}")
    return getattr(import_module(f"petrigrasp.io.{_WHERE[name]}"), name)
