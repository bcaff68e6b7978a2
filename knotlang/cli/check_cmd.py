"""``knotc check`` and ``knotc lint``: verify recipes, report located diagnostics."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..recipe import FileReport, check_bytes


def register(sub) -> None:
    for name, helptext in (("check", "check recipes against rope topology (errors only)"),
                           ("lint", "check recipes and warn about likely mistakes")):
        p = sub.add_parser(name, help=helptext, description=helptext + ". Exit 1 on any error"
                           + (" (or any warning with --deny warnings)" if name == "lint" else "") + ".")
        p.add_argument("files", nargs="+", metavar="FILE", help=".knot files ('-' for standard input)")
        p.add_argument("--format", choices=("text", "json"), default="text", help="output format")
        p.add_argument("--json", action="store_const", const="json", dest="format", help="same as --format json")
        if name == "lint":
            p.add_argument("--deny", action="append", choices=("warnings",), default=[],
                           help="--deny warnings: exit 1 when there is any warning")
        p.set_defaults(func=run, lint=name == "lint")


def read_bytes(path: str) -> tuple[bytes | None, str | None]:
    """The bytes of a file argument (``-``: standard input), or ``None`` and why not."""
    try:
        return (sys.stdin.buffer.read() if path == "-" else Path(path).read_bytes()), None
    except OSError as e:
        return None, f"cannot read {path}: {e.strerror or e}"


def read_input(path: str) -> bytes | None:
    """The bytes of a file argument, or None after saying why it cannot be read."""
    data, why = read_bytes(path)
    if why is not None:
        print(f"knotc: error: {why}", file=sys.stderr)
    return data


def report_json(rep: FileReport) -> dict:
    return {
        "path": rep.path,
        "ok": rep.ok,
        "recipes": [{"name": c.recipe.name, "ok": c.ok, "steps": len(c.steps), "planned": c.planned,
                     "final": c.final.text if c.final is not None else None} for c in rep.recipes],
        "diagnostics": [d.to_json() for d in rep.diagnostics],
    }


def run(args) -> int:
    reports = []
    entries: list[dict] = []  # the JSON's files, in argument order, unreadable ones too
    unreadable = False
    for path in args.files:
        data, why = read_bytes(path)
        if data is None:
            unreadable = True
            if args.format == "json":
                entries.append({"path": path, "ok": False, "unreadable": why, "recipes": [], "diagnostics": []})
            else:
                print(f"knotc: error: {why}", file=sys.stderr)
            continue
        reports.append(check_bytes(data, "<stdin>" if path == "-" else path, lint=args.lint))
        entries.append(report_json(reports[-1]))
    errors = sum(r.errors for r in reports)
    warnings = sum(r.warnings for r in reports)
    if args.format == "json":
        json.dump({"files": entries, "errors": errors, "warnings": warnings,
                   "unreadable": sum(1 for e in entries if "unreadable" in e)}, sys.stdout, ensure_ascii=False)
        sys.stdout.write("\n")
    else:
        for rep in reports:
            for d in rep.diagnostics:
                print(d.render(rep.path, rep.text), file=sys.stderr)
            if rep.ok:
                n = len(rep.recipes)
                denied = bool(getattr(args, "deny", None)) and rep.warnings
                print(f"{rep.path}: {'fails (warnings denied)' if denied else 'ok'} ({n} recipe{'s' if n != 1 else ''}"
                      + (f", {rep.warnings} warning{'s' if rep.warnings != 1 else ''}" if rep.warnings else "") + ")")
        if len(reports) > 1 or errors or warnings:
            print(f"{len(reports)} file{'s' if len(reports) != 1 else ''}: {errors} error{'s' if errors != 1 else ''}, "
                  f"{warnings} warning{'s' if warnings != 1 else ''}", file=sys.stderr)
    if unreadable:
        return 2
    if errors or (getattr(args, "deny", None) and warnings):
        return 1
    return 0
