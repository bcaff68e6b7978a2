"""``knotc fmt``: rewrite recipes in the canonical layout (or check that they are)."""

from __future__ import annotations

import sys

from ..recipe import decode, parse
from ..recipe.fmt import format_file
from .check_cmd import read_bytes
from .common import emit_json, write_atomic


def register(sub) -> None:
    p = sub.add_parser("fmt", help="format recipes in the canonical layout",
                       description="Format .knot files in place (comments kept). Exit 1 with --check "
                                   "when a file would change, or on a syntax error.")
    p.add_argument("files", nargs="+", metavar="FILE", help=".knot files ('-': standard input to standard output)")
    p.add_argument("--check", action="store_true", help="change nothing; exit 1 if a file is not formatted")
    p.add_argument("--diff", action="store_true", help="with --check, show what would change")
    p.add_argument("--format", choices=("text", "json"), default="text",
                   help='json: print {"ok", "files": [{"path", "status", "diagnostics"}]}: status is formatted, '
                        "unchanged, would reformat, unreadable, unwritable or error")
    p.add_argument("--json", action="store_const", const="json", dest="format", help="same as --format json")
    p.set_defaults(func=run)


def run(args) -> int:
    args.json = args.format == "json"
    status = 0
    files = []

    def done(name: str, what: str, diags=(), text: str | None = None, message: str | None = None) -> None:
        entry = {"path": name, "status": what, "diagnostics": [d.to_json() for d in diags]}
        if message:
            entry["message"] = message
        files.append(entry)
        if not args.json:
            for d in diags:
                print(d.render(name, text), file=sys.stderr)
            if what in ("formatted", "would reformat"):
                print(f"{name}: {what}", file=sys.stderr)

    for path in args.files:
        name = "<stdin>" if path == "-" else path
        data, why = read_bytes(path)
        if data is None:
            if not args.json:
                print(f"knotc: error: {why}", file=sys.stderr)
            done(name, "unreadable", message=why)
            status = 2
            continue
        text, diags = decode(data)
        f = None
        if text is not None:
            f, diags = parse(text, name)
        if f is None or any(d.severity == "error" for d in diags):
            done(name, "error", diags, text)
            status = max(status, 1)
            continue
        out = format_file(f)
        if path == "-" and not args.check:
            sys.stdout.write(out)  # the formatted text is the output: no report mixed into it
            continue
        if out == text:
            done(name, "unchanged")
            continue
        if args.check:
            done(name, "would reformat")
            if args.diff and not args.json:
                import difflib

                sys.stderr.writelines(difflib.unified_diff(text.splitlines(True), out.splitlines(True),
                                                           name, name + " (formatted)"))
            status = max(status, 1)
        else:
            try:
                write_atomic(path, out)
            except OSError as e:
                why = f"cannot write {path}: {e.strerror or e}"
                if not args.json:
                    print(f"knotc: error: {why}", file=sys.stderr)
                done(name, "unwritable", message=why)
                status = 2
                continue
            done(name, "formatted")
    if args.json and not (len(args.files) == 1 and args.files[0] == "-" and not args.check):
        emit_json({"ok": status == 0, "files": files})
    return status
