"""``knotc learn DEMO -o recipe.knot``: a recipe learned from a demonstration (KPO)."""

from __future__ import annotations

import sys

from .common import count, emit_json, number_arg, positive_int, write_atomic

_metres = number_arg(float, 0, above=True, what="a length in metres")


def register(sub) -> None:
    from ..learn.formats import FORMATS

    p = sub.add_parser(
        "learn", help="learn a recipe from a demonstration (rope shapes frame by frame)",
        description="Read a demonstration (one 3D rope polyline per frame: CSV, NPY/NPZ or JSON, "
                    "docs/learn.md), turn every frame into a crossing state, hold states seen for "
                    "--min-frames frames in a row, explain each change by the shortest sequence of "
                    "basic operations, and write the recipe with the parameters measured on the frames. "
                    "The recipe is checked before it is written. Exit 1 when the demonstration cannot "
                    "be learned (no file is written), 2 on usage errors or an unreadable file.")
    p.add_argument("demo", metavar="DEMO", help="demonstration file ('-' for standard input)")
    p.add_argument("-o", "--output", required=True, metavar="FILE",
                   help="the recipe to write (atomically); '-' for standard output")
    p.add_argument("--format", choices=FORMATS, help="demonstration format (default: from the extension, "
                                                    "else sniffed)")
    p.add_argument("--min-frames", type=positive_int, default=3, metavar="N",
                   help="frames in a row a state must be seen to count (default 3)")
    p.add_argument("--diameter", type=_metres, metavar="D",
                   help="rope diameter in metres (default: from the file, else 1%% of the rope length); "
                        "crossings from jitter shorter than this are ignored")
    p.add_argument("--max-moves", type=count, default=3, metavar="N",
                   help="most basic operations that may explain one change of state (default 3)")
    p.add_argument("--name", help="the knot's name in the recipe (default: the file's stem)")
    p.add_argument("--json", action="store_true", help="report as one JSON object on standard output")
    p.set_defaults(func=cmd_learn)


def cmd_learn(args) -> int:
    from pathlib import Path

    from ..learn.formats import DemoError, read_demo
    from ..learn.learner import LearnError, learn

    if args.json and args.output == "-":
        print("knotc learn: error: --json and -o - both write to standard output", file=sys.stderr)
        return 2
    path = "<stdin>" if args.demo == "-" else args.demo
    try:
        data = sys.stdin.buffer.read() if args.demo == "-" else Path(args.demo).read_bytes()
    except OSError as e:
        print(f"knotc: error: cannot read {args.demo}: {e.strerror or e}", file=sys.stderr)
        return 2
    demo = None
    try:
        demo = read_demo(path, data, args.format)
        learned = learn(demo, min_frames=args.min_frames, diameter=args.diameter, max_moves=args.max_moves,
                        name=args.name)
    except (DemoError, LearnError) as e:
        text = demo.text if demo is not None else _text_of(data, args.format, path)
        if args.json:
            emit_json({"demo": path, "ok": False, "recipe": None,
                       "errors": [d.to_json() for d in e.diagnostics]})
        else:
            for d in e.diagnostics:
                print(d.render(path, text), file=sys.stderr)
        return 1
    try:
        write_atomic(args.output, learned.text)
    except OSError as e:
        print(f"knotc: error: cannot write {args.output}: {e.strerror or e}", file=sys.stderr)
        return 2
    if args.json:
        emit_json(report_json(learned, args.output))
    elif args.output != "-":
        _print_summary(learned, args.output)
    return 0


def _text_of(data: bytes, fmt: str | None, path: str) -> str | None:
    """The source text for rendering diagnostics (text formats only)."""
    from ..learn.formats import detect_format

    if (fmt or detect_format(path, data)) not in ("csv", "json"):
        return None
    try:
        return data.decode("utf-8").lstrip("\ufeff")
    except UnicodeDecodeError:
        return None


def report_json(learned, output: str) -> dict:
    demo = learned.demo
    ids = demo.ids
    return {
        "demo": demo.path, "ok": True, "format": demo.format, "frames": len(demo.frames),
        "diameter": learned.diameter, "length": learned.length, "min_frames": learned.min_frames,
        "jitter_crossings": learned.dropped, "fixed": list(learned.fixed),
        "states": [{"state": h.state.text, "frames": [ids[h.first], ids[h.last]]} for h in learned.held],
        "steps": [{"step": s.text, "skill": s.skill, "op": s.move.op, "frames": [ids[s.before], ids[s.after]],
                   "part": list(s.part), "parameters": s.params, "before": s.move.source.text,
                   "after": s.move.result.text} for s in learned.steps],
        "goal": learned.final.text, "recipe": output, "errors": [],
    }


def _print_summary(learned, output: str) -> None:
    demo = learned.demo
    n, h = len(learned.steps), len(learned.held)
    print(f"{demo.path}: {len(demo.frames)} frames ({demo.format}), {h} state{'s' if h != 1 else ''} held, "
          f"{n} step{'s' if n != 1 else ''} -> {output}")
    for s in learned.steps:
        print(f"  frames {demo.ids[s.before]}-{demo.ids[s.after]}  {s.skill:<16} {s.move.op:<6} {s.text}")
    print(f"  goal {learned.final}")
