"""Interchange: PNML read/write, Tina ``.net`` read/write, DOT export, and load/save by extension."""

from petrigrasp.io.convert import READ_EXTENSIONS, WRITE_EXTENSIONS, load_net, save_net
from petrigrasp.io.dot import net_to_dot, write_dot
from petrigrasp.io.pnml import (
    parse_pnml,
    parse_pnml_names,
    read_pnml,
    read_pnml_names,
    read_pnml_with_names,
    to_pnml,
    write_pnml,
)
from petrigrasp.io.tina import parse_tina, read_tina, to_tina, write_tina

__all__ = [
    "READ_EXTENSIONS", "WRITE_EXTENSIONS", "load_net", "net_to_dot", "parse_pnml", "parse_pnml_names",
    "parse_tina", "read_pnml", "read_pnml_names", "read_pnml_with_names", "read_tina", "save_net",
    "to_pnml", "to_tina", "write_dot", "write_pnml", "write_tina",
]
