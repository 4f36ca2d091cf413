"""``petrigrasp convert IN OUT``: convert a net between formats; ``-`` is standard input or output."""

from __future__ import annotations

import argparse
from typing import Any

from petrigrasp.cli import args as A
from petrigrasp.io.formats import READ_FORMATS, WRITE_FORMATS


def add_parser(sub: Any) -> None:
    convert = sub.add_parser(
        "convert",
        help="convert a net between formats (.pn, .pnml, .net, .dot)",
        description="Read IN (.pn, .pnml, .net) and write OUT (.pn, .pnml, .net, .dot). A name without a "
        "known extension, such as - (standard input or output), takes its format from --format.",
    )
    convert.add_argument("input", metavar="IN", help="the net to read; - for standard input")
    convert.add_argument("output", metavar="OUT", help="the file to write; - for standard output")
    convert.add_argument(
        "--format",
        choices=WRITE_FORMATS,
        default=None,
        help="the format of IN or OUT where the name does not tell it (-)",
    )
    convert.add_argument(
        "--input-format",
        choices=READ_FORMATS,
        default=None,
        help="the format of IN, whatever its name (for - - with two formats)",
    )
    convert.add_argument("--joints", type=A.joints, default=None, help="joints of a template .pn net")
    convert.add_argument(
        "--net-name",
        dest="net_name",
        default=None,
        help="which net of a .pn file holding several (default: the first)",
    )
    convert.add_argument(
        "--allow-lossy",
        action="store_true",
        help="write what the target format cannot hold without it instead of failing",
    )
    convert.set_defaults(func=run)


def formats(args: argparse.Namespace) -> tuple[str | None, str | None]:
    """The formats of IN and OUT the options give (None: by extension); ``--format`` goes to each side
    whose name does not tell its format, and is an error when no side needs it."""
    from petrigrasp.errors import InputError
    from petrigrasp.io.formats import named_format

    source = args.input_format
    target = None
    if args.format is not None:
        if named_format(args.output, writing=True) is None:
            target = args.format
        if source is None and named_format(args.input) is None:
            source = args.format
        elif target is None:
            raise InputError(
                f"--format {args.format}: IN and OUT name their formats by their extensions; "
                "--format is for a name that does not (such as -)"
            )
    if source is None and named_format(args.input) is None:
        raise InputError(
            f"IN {args.input!r} does not name its format; give it with --format or "
            f"--input-format ({', '.join(READ_FORMATS)})"
        )
    if target is None and named_format(args.output, writing=True) is None:
        raise InputError(
            f"OUT {args.output!r} does not name its format; give it with --format "
            f"({', '.join(WRITE_FORMATS)})"
        )
    return source, target


def run(args: argparse.Namespace) -> int:
    from petrigrasp.errors import InputError
    from petrigrasp.io.convert import convert
    from petrigrasp.io.formats import format_of
    from petrigrasp.io.output import check_outputs

    source, target = formats(args)
    check_outputs([args.output], [args.input])
    fmt = format_of(args.input, source)
    if args.joints is not None and fmt != "pn":
        raise InputError("--joints applies to .pn sources only")
    if args.net_name is not None and fmt not in ("pn", "pnml"):
        raise InputError("--net-name applies to .pn and .pnml sources only")
    convert(
        args.input,
        args.output,
        source_format=source,
        target_format=target,
        allow_lossy=args.allow_lossy,
        joints=args.joints,
        net=args.net_name,
    )
    return 0
