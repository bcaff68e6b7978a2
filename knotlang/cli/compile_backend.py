"""The robot half of ``knotc compile``: ``--backend NAME [--robot FILE] [-o OUT] [--format F] [--plot PNG]``.

``compile_cmd.py`` (the IR half) calls :func:`add_arguments` on its parser and,
when ``--backend`` is given, :func:`run` with the IR it built. Everything about
backends, verification and output files lives here, so the IR command only
wires two calls.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..backends.base import Backend

FORMAT_CHOICES = ("json", "ros", "csv")


def add_arguments(p) -> None:
    """The backend options (``-o`` is shared with ``--emit ir``, so it is added only if missing)."""
    g = p.add_argument_group("robot backends (docs/backends.md)")
    g.add_argument("--backend", metavar="NAME",
                   help="lower to a robot: scara, dual-arm, hand, or any installed through the "
                        "knotlang.backends entry points; the trajectory is verified before it is written")
    g.add_argument("--robot", metavar="FILE", help="robot model YAML instead of the backend's default")
    g.add_argument("--format", choices=FORMAT_CHOICES,
                   help="json (default; self-contained), ros (trajectory_msgs/JointTrajectory YAML) "
                        "or csv (+ OUT.csv.json sidecar); default from OUT's suffix")
    g.add_argument("--plot", metavar="PNG", help="also draw joint and Cartesian profiles (needs the [plot] extra)")
    if not any("-o" in a.option_strings for a in p._actions):
        g.add_argument("-o", "--output", metavar="OUT", default="-", help="output file ('-': stdout)")


def _fail(args, diags, source: str, text: str | None, code: int = 1) -> int:
    """Report rejected input: rendered on stderr, or the ``--json`` report on stdout."""
    if getattr(args, "json", False):
        from .common import emit_json

        emit_json({"ok": False, "file": args.file if source == "knotc compile" else source, "output": None,
                   "backend": args.backend,
                   "diagnostics": [d.to_json() for d in diags]})
    elif text is None and source == "knotc compile":  # not about a file: no line and column
        for d in diags:
            print(f"{source}: {d.severity}[{d.code}]: {d.message}"
                  + (f"\n  hint: {d.hint}" if d.hint else ""), file=sys.stderr)
    else:
        for d in diags:
            print(d.render(source, text), file=sys.stderr)
    return code


def load(name: str) -> "Backend | None":
    """The backend called ``name``, or None when none loads (:func:`run` reports that, B002).

    ``knotc compile`` looks its backend up once and hands it to :func:`run`:
    each lookup scans the installed packages' entry points.
    """
    from ..backends.base import BackendError, get_backend

    try:
        return get_backend(name)
    except BackendError:
        return None


def front_skills(name: str, backend: "Backend | None" = None) -> frozenset[str]:
    """The skills backend ``name`` (or ``backend``, already loaded) does from above the table
    (the IR is realized so); an unknown backend gets the default, and :func:`run` reports it."""
    from ..ir.lower import Options

    found = backend if backend is not None else load(name)
    return found.front_skills if found is not None else Options().front


def run(args: Any, ir: Any, source: str, text: str | None, backend: "Backend | None" = None) -> int:
    """Lower ``ir`` with ``args.backend``, verify, write; diagnostics on stderr, exit status back.

    ``source``/``text`` are the recipe's path and text, so refusals render with
    the recipe line they point at. ``backend``: ``args.backend`` already loaded.
    """
    from ..backends.base import BackendError, BackendRefusal, LowerOptions, get_backend
    from ..backends.compile import VerificationFailed, compile_ir, write_plot, write_program
    from ..backends.robot import RobotError

    out = getattr(args, "output", None) or "-"
    try:
        if backend is None:
            backend = get_backend(args.backend)
        result = compile_ir(ir, backend, args.robot, LowerOptions())
    except BackendError as exc:
        return _fail(args, exc.diagnostics, "knotc compile", None, 2)
    except RobotError as exc:
        return _fail(args, exc.diagnostics, exc.source, exc.text, exc.status)
    except BackendRefusal as exc:
        return _fail(args, exc.diagnostics, source, text)
    except VerificationFailed as exc:
        if not getattr(args, "json", False):
            print(f"{source}: the {args.backend} program fails verification; nothing written "
                  "(a backend bug: please report it)", file=sys.stderr)
        return _fail(args, exc.diagnostics[:10], source, None)
    if args.plot:
        from ..trajectory.plot import PlotUnavailable

        try:
            write_plot(result.program, backend, args.plot)
        except PlotUnavailable as exc:
            print(f"knotc: error: {exc}", file=sys.stderr)
            return 1
    try:
        written = write_program(result.program, out, args.format)
    except OSError as exc:
        from .compile_cmd import _usage

        return _usage(f"cannot write {out}: {exc.strerror or exc}", args)
    if getattr(args, "json", False):
        from .common import emit_json

        emit_json({"ok": True, "file": source, "output": written, "backend": args.backend,
                   "robot": result.program.robot.get("name"),
                   "timing": result.program.metadata.get("timing"),
                   "verify": {k: v for k, v in result.report.to_json().items()
                              if k in ("ok", "max_grasp_error", "grasp_targets")},
                   "diagnostics": []})
    return 0
