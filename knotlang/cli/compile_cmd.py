"""``knotc compile``: check a recipe, realize its steps on the rope, write the IR (or a robot program).

The pipeline is check -> lower (the IR, its geometry verified by projection) ->
emit. Without ``--backend`` the IR document itself is written (``--emit ir``).
A backend plugs in after the IR: :mod:`.compile_backend` adds its options to
this parser and, given ``--backend NAME``, receives the finished
:class:`knotlang.ir.schema.Document`; nothing before the IR changes.
"""

from __future__ import annotations

from dataclasses import replace

import sys

from .check_cmd import read_bytes
from .common import emit_json, pick_recipe, write_atomic

IR_FORMATS = ("yaml", "json")


def _backend_half():
    try:
        from . import compile_backend
    except ImportError:  # pragma: no cover - a build without the backends
        return None
    return compile_backend


def register(sub) -> None:
    p = sub.add_parser("compile", help="compile a recipe to robot-agnostic IR (or, with --backend, a robot program)",
                       description="Check a recipe, realize every step on a simulated rope (the geometry is "
                                   "verified by projecting the rope) and write the IR. Exit 1 on a rejected "
                                   "recipe, 2 on a usage error.")
    p.add_argument("file", metavar="FILE", help="a .knot file ('-' for standard input)")
    p.add_argument("--emit", choices=("ir",), default=None,
                   help="write the IR document (the default without --backend)")
    p.add_argument("-o", "--output", default="-", metavar="OUT",
                   help="output file, written atomically ('-', the default: standard output)")
    p.add_argument("--recipe", metavar="NAME", help="which knot of the file (needed when it has several)")
    p.add_argument("--lift-height", type=float, default=None, metavar="M",
                   help="height of the carried rope above the highest rope part (default 0.10 m, KPO)")
    p.add_argument("--json", action="store_true",
                   help="print a JSON report (ok, output, diagnostics) on standard output; needs -o FILE")
    p.add_argument("--for", dest="for_backend", metavar="NAME",
                   help="with --emit ir: realize the steps as backend NAME does them (from above the "
                        "table for scara and dual-arm), the IR that --backend NAME lowers")
    half = _backend_half()
    if half is not None:
        half.add_arguments(p)
    fmt = next((a for a in p._actions if "--format" in a.option_strings), None)
    if fmt is None:
        p.add_argument("--format", choices=IR_FORMATS, default=None, help="IR format: yaml (default) or json")
    else:  # one --format for both halves: the IR's formats and the backend's
        fmt.choices = tuple(dict.fromkeys((*IR_FORMATS, *(fmt.choices or ()))))
        fmt.help = f"IR: yaml (default) or json; with --backend: {fmt.help}"
    p.set_defaults(func=run)


def _report(args, ok: bool, diags, path: str, text: str | None) -> None:
    if args.json:
        emit_json({"ok": ok, "file": path, "output": args.output if ok else None,
                   "diagnostics": [d.to_json() for d in diags]})
        return
    for d in diags:
        print(d.render(path, text), file=sys.stderr)


def _usage(message: str, args=None) -> int:
    """A usage error (exit 2): on standard error, and with ``--json`` as the report too."""
    print(f"knotc compile: error: {message}", file=sys.stderr)
    if args is not None and getattr(args, "json", False):
        emit_json({"ok": False, "file": args.file, "output": None, "diagnostics": [
            {"code": "usage", "severity": "error", "message": message}]})
    return 2


def run(args) -> int:
    backend = getattr(args, "backend", None)
    if backend and args.emit == "ir":
        return _usage("--emit ir writes the IR; --backend writes a robot program: give one of them", args)
    if args.for_backend and backend:
        return _usage("--for NAME goes with --emit ir; --backend NAME already realizes the IR for NAME", args)
    if not backend and args.format not in (None, *IR_FORMATS):
        return _usage(f"--format {args.format} needs --backend; the IR is written as yaml or json", args)
    if backend and args.format in ("yaml",):
        return _usage("a robot program is written as json, ros or csv", args)
    if args.json and args.output == "-":
        return _usage("--json prints a report on standard output; give -o FILE for the output", args)
    if args.lift_height is not None and not (0.0 < args.lift_height <= 1.0):
        return _usage("--lift-height must be in (0, 1] m", args)
    data, why = read_bytes(args.file)
    if data is None:
        return _usage(why, args)
    path = "<stdin>" if args.file == "-" else args.file
    from ..recipe import check_bytes

    rep = check_bytes(data, path, require_knot=True)
    if not rep.ok:
        _report(args, False, [d for d in rep.diagnostics if d.severity == "error"], path, rep.text)
        return 1
    checked, problem = pick_recipe(rep.recipes, args.recipe, path)
    if problem:
        return _usage(problem, args)
    from ..ir.lower import LoweringError, Options, lower

    opts = Options() if args.lift_height is None else Options(lift_height=args.lift_height)
    loaded = None  # the backend, looked up once (each lookup scans the entry points)
    if backend or args.for_backend:  # realized for the robot: which steps its gripper does from above
        name = backend or args.for_backend
        if args.for_backend:  # (an unknown --backend is reported by the backend half, B002)
            from ..backends.base import BackendError, get_backend

            try:
                loaded = get_backend(name)
            except BackendError as exc:
                return _usage(exc.diagnostics[0].message, args)
        else:
            loaded = _backend_half().load(name)
        opts = replace(opts, front=_backend_half().front_skills(name, loaded))
    from ..report.progress import Progress

    progress = Progress()  # a line on a terminal's standard error while the steps are realized
    try:
        doc = lower(checked, path, rep.text, opts, progress=progress)
    except LoweringError as e:
        progress.done()
        _report(args, False, e.diagnostics, path, rep.text)
        return 1
    progress.done()
    if backend:
        return _backend_half().run(args, doc, path, rep.text, loaded)
    from ..ir.serialize import dumps

    try:
        write_atomic(args.output, dumps(doc, args.format or "yaml"))
    except OSError as e:
        return _usage(f"cannot write {args.output}: {e.strerror or e}", args)
    _report(args, True, [], path, rep.text)
    return 0
