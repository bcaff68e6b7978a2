"""``knotc report`` and ``knotc gallery``: self-contained HTML pages of recipes (docs/report.md)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .check_cmd import read_input
from .common import emit_json, pick_recipe, write_atomic


def register(sub) -> None:
    p = sub.add_parser(
        "report", help="write one self-contained HTML page about a recipe",
        description="Check a recipe and write one HTML page (inline SVG and CSS, no script, no external "
                    "resource): the recipe, a diagram per step with the move and grasp points marked, "
                    "the state graph around the plan, tightening, closure, and trajectory plots per "
                    "backend (or its refusal). Exit 1 when the recipe does not check, 2 on a usage error.")
    p.add_argument("file", metavar="FILE", help="a .knot file ('-' for standard input)")
    p.add_argument("-o", "--output", required=True, metavar="OUT.html",
                   help="the page, written atomically ('-': standard output)")
    p.add_argument("--recipe", metavar="NAME", help="which knot of the file (needed when it has several)")
    _backend_options(p)
    p.add_argument("--json", action="store_true", help="print a JSON summary on standard output; needs -o FILE")
    p.set_defaults(func=run_report, _parser=p)

    g = sub.add_parser(
        "gallery", help="build an HTML gallery of every recipe in a directory",
        description="Write SITE/index.html (a card per recipe: final diagram, title, closure, backends) "
                    "and one report page per recipe, every file atomically. Exit 1 when some recipe does "
                    "not check (its card shows why; the other pages are written), 2 on a usage error.")
    g.add_argument("directory", metavar="DIR", help="a directory of .knot files (searched recursively)")
    g.add_argument("-o", "--output", required=True, metavar="SITE", help="output directory (created if missing)")
    g.add_argument("--title", default="knotlang recipes", help="the index page's title")
    g.add_argument("-j", "--jobs", type=_jobs, default=1, metavar="N",
                   help="build pages in N worker processes (default 1; the site is the same bytes either way)")
    _backend_options(g)
    g.add_argument("--json", action="store_true", help="print a JSON summary (files written, per-recipe status)")
    g.set_defaults(func=run_gallery, _parser=g)


def _backend_options(p) -> None:
    p.add_argument("--backend", action="append", metavar="NAME", dest="backends",
                   help="compile for this backend (repeatable; default: every installed backend)")
    p.add_argument("--no-backends", action="store_true", help="leave the trajectory panels out")


def _jobs(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError("must be at least 1")
    return n


def _backends(args) -> list[str] | None:
    """The backend names asked for (None: every installed one); exits 2 on an unknown name."""
    if args.no_backends:
        if args.backends:
            args._parser.error("--backend and --no-backends contradict each other")
        return []
    if not args.backends:
        return None
    from ..backends.base import registered

    known = registered()
    for name in args.backends:
        if name not in known:
            args._parser.error(f"unknown backend {name!r} (installed: {', '.join(known)})")
    return list(dict.fromkeys(args.backends))


def _cannot_write(what: str, e: OSError) -> int:
    print(f"knotc: error: cannot write {what}: {e.strerror or e}", file=sys.stderr)
    return 2


def run_report(args) -> int:
    if args.json and args.output == "-":
        args._parser.error("--json prints a summary on standard output; give -o FILE for the page")
    backends = _backends(args)
    data = read_input(args.file)
    if data is None:
        return 2
    path = "<stdin>" if args.file == "-" else args.file
    from ..recipe import check_bytes

    rep = check_bytes(data, path, require_knot=True)
    if not rep.ok:
        errors = [d for d in rep.diagnostics if d.severity == "error"]
        if args.json:
            emit_json({"ok": False, "file": path, "output": None, "files": [], "recipe": None,
                       "diagnostics": [d.to_json() for d in errors]})
        else:
            for d in errors:
                print(d.render(path, rep.text), file=sys.stderr)
        return 1
    checked, problem = pick_recipe(rep.recipes, args.recipe, path)
    if problem:
        args._parser.error(problem)
    from ..report.analysis import analyse
    from ..report.page import render_page
    from ..report.progress import Progress

    progress = Progress()
    progress.prefix = f"{checked.recipe.name}: "
    result = analyse(checked, path, rep.text, backends, progress)
    progress("page")
    html = render_page(result)
    progress.done()
    try:
        write_atomic(args.output, html)
    except OSError as e:
        return _cannot_write(args.output, e)
    if args.json:
        emit_json({"ok": True, "file": path, "output": args.output, "files": [args.output],
                   "recipe": result.summary(), "diagnostics": []})
    return 0


def run_gallery(args) -> int:
    root = Path(args.directory)
    if not root.is_dir():
        args._parser.error(f"{args.directory} is not a directory")
    backends = _backends(args)
    from ..report.gallery import build_entries, knot_files, render_index
    from ..report.progress import Progress

    files = knot_files(root)
    if not files:
        args._parser.error(f"{args.directory} holds no .knot file")
    site = Path(args.output)
    try:
        site.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        return _cannot_write(str(site), e)
    progress = Progress()
    entries = []
    if args.jobs > 1 and len(files) > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=min(args.jobs, len(files))) as pool:
            futures = [pool.submit(build_entries, str(root), str(f), backends) for f in files]
            for k, fut in enumerate(futures):
                progress(f"[{k + 1}/{len(files)}] {files[k].name}")
                entries.extend(fut.result())
    else:
        for k, f in enumerate(files):
            progress.prefix = f"[{k + 1}/{len(files)}] "
            entries.extend(build_entries(str(root), str(f), backends, progress))
    progress.done()
    written = []
    try:
        for e in entries:
            if e.html is not None:
                target = site / e.page
                write_atomic(target, e.html)
                written.append(str(target))
        index = site / "index.html"
        write_atomic(index, render_index(entries, args.title))
        written.append(str(index))
    except OSError as e:
        return _cannot_write(str(site), e)
    bad = [e for e in entries if not e.ok]
    if not args.json:
        for e in bad:
            for text in e.errors:
                print(text, file=sys.stderr)
        print(f"{site}: {len(written)} files ({len(entries) - len(bad)} recipe pages and the index)"
              + (f"; {len(bad)} file{'s' if len(bad) != 1 else ''} did not check" if bad else ""),
              file=sys.stderr)
    else:
        recipes = []
        for e in entries:
            s = dict(e.summary)
            s.setdefault("status", "ok")
            s["page"] = str(site / e.page) if e.page else None
            recipes.append(s)
        emit_json({"ok": not bad, "output": str(site), "files": written, "recipes": recipes,
                   "errors": len(bad)})
    return 1 if bad else 0
