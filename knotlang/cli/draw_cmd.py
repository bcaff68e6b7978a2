"""``knotc state draw``: draw a crossing state (SVG) and dump its table coordinates."""

from __future__ import annotations

import sys

from ..topology import State
from .common import emit_json, errors_json, number_arg, print_diagnostics, write_atomic


def register(ssub) -> None:
    """Add ``draw`` to the ``knotc state`` subcommands (through ``state_cmd._EXTRA``)."""
    d = ssub.add_parser(
        "draw", help="draw a state as a knot diagram (SVG) with its table coordinates",
        description="Draw one crossing state: the rope with over/under gaps, crossing numbers, "
                    "segment names and its ends. -o writes the SVG ('-' for stdout); --json prints "
                    "the table coordinates (K-data: points, segments, crossing points).")
    d.add_argument("word", metavar="WORD", help="a crossing state, or '-' to read one from standard input")
    d.add_argument("-o", "--output", metavar="FILE", help="write the SVG here ('-' = standard output)")
    d.add_argument("--json", action="store_true", help="print the coordinates as one JSON object")
    d.add_argument("--length", type=number_arg(float, 0, above=True, what="a length in metres"), metavar="METRES",
                   help="scale the coordinates so that the first rope is this long")
    d.add_argument("--no-caption", action="store_true", help="leave the state word off the drawing")
    d.set_defaults(func=cmd_draw, _draw_parser=d)


def _read_word(word: str) -> tuple[str, int, str] | None:
    if word != "-":
        return "<args>", 1, word
    for j, line in enumerate(sys.stdin, 1):
        line = line.rstrip("\r\n")
        if line.strip() and not line.lstrip().startswith("#"):
            return "<stdin>", j, line
    return None


def cmd_draw(args) -> int:
    if not args.output and not args.json:
        args._draw_parser.error("nothing to do: give -o FILE.svg and/or --json")
    if args.json and args.output == "-":
        args._draw_parser.error("--json and -o - would both write to standard output")
    got = _read_word(args.word)
    if got is None:
        args._draw_parser.error("no state word on standard input")
    source, line, text = got
    state, diags = State.check(text)
    if state is None:
        if args.json:

            emit_json({"state": None, "errors": errors_json(diags, line)})
        else:
            print_diagnostics(diags, source, text, line)
        return 1
    from ..draw import layout  # numpy / networkx: only when drawing
    from ..draw.svg import render_svg

    lay = layout(state, length=args.length)
    if args.output:
        try:
            write_atomic(args.output, render_svg(lay, title=not args.no_caption))
        except OSError as e:
            print(f"knotc: error: cannot write {args.output}: {e.strerror or e}", file=sys.stderr)
            return 2
    if args.json:
        out = lay.to_json()
        if args.output:
            out["svg"] = args.output
        emit_json(out)
    return 0
