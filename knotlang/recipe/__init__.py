"""The ``.knot`` recipe language: parse, check, lint, format.

>>> from knotlang.recipe import check_text
>>> report = check_text('knot k { steps { loop r sign - first over as A } }')
>>> report.ok
True
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from ..diagnostics import Diagnostic
from . import ast
from .checker import CheckedRecipe, check
from .parser import parse

NOT_TEXT = "K000"
NO_KNOT = "K111"  # (lint) the file defines no knot


@dataclass
class FileReport:
    path: str
    text: str
    file: ast.RecipeFile | None
    recipes: list[CheckedRecipe] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)

    @property
    def errors(self) -> int:
        return sum(d.severity == "error" for d in self.diagnostics)

    @property
    def warnings(self) -> int:
        return sum(d.severity == "warning" for d in self.diagnostics)

    @property
    def ok(self) -> bool:
        return self.errors == 0


def decode(data: bytes) -> tuple[str | None, list[Diagnostic]]:
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        # the column in characters, as every other diagnostic counts it (the line is valid up to e.start)
        col = len(data[data.rfind(b"\n", 0, e.start) + 1:e.start].decode("utf-8")) + 1
        return None, [Diagnostic(NOT_TEXT, f"the file is not UTF-8 text (byte 0x{data[e.start]:02x})", line, col)]
    return text.lstrip("\ufeff"), []


_ALLOW = re.compile(r"#\s*knotc:\s*allow\s+([A-Z]\d{3}(?:\s*,\s*[A-Z]\d{3})*)")


def allowed_away(diags: list[Diagnostic], text: str) -> list[Diagnostic]:
    """Warnings whose line carries ``# knotc: allow CODE[, CODE]`` are dropped: the author has
    looked and keeps it (like a linter's ``noqa``). Errors are never dropped."""
    lines = text.splitlines()
    out = []
    for d in diags:
        if d.severity == "warning" and 1 <= d.line <= len(lines):
            m = _ALLOW.search(lines[d.line - 1])
            if m and d.code in {c.strip() for c in m.group(1).split(",")}:
                continue
        out.append(d)
    return out


def check_text(text: str, path: str = "<input>", *, lint: bool = False, claims: bool = True,
               require_knot: bool = False) -> FileReport:
    """Parse and check every recipe of one file; with ``lint`` add the warnings. With
    ``require_knot`` a file that defines no knot is an error (a command that compiles one)."""
    f, diags = parse(text, path)
    rep = FileReport(path, text, f, diagnostics=list(diags))
    if f is None:
        return rep
    for r in f.recipes:
        c = check(r)
        if claims and c.final is not None and c.ok:
            from .claims import check_claims

            c.diagnostics += check_claims(c)
        if lint and c.ok:
            from .lint import lint as run_lint

            c.diagnostics += allowed_away(run_lint(c), text)
        if not lint:  # `check` reports errors only; warnings are the linter's
            c.diagnostics = [d for d in c.diagnostics if d.severity == "error"]
        rep.recipes.append(c)
        rep.diagnostics += c.diagnostics
    if (lint or require_knot) and not f.recipes:
        rep.diagnostics.append(Diagnostic(NO_KNOT, "the file defines no knot", 1, 1, 1,
                                          severity="error" if require_knot else "warning",
                                          hint="a recipe starts `knot NAME { ... }` (docs/language.md)"))
    names: dict[str, int] = {}
    for r in f.recipes:
        if r.name in names:
            rep.diagnostics.append(Diagnostic("K003", f"knot `{r.name}` is defined twice in this file",
                                              r.span.line, r.span.column, len(r.name) + 5,
                                              hint=f"first defined on line {names[r.name]}"))
        names.setdefault(r.name, r.span.line)
    rep.diagnostics.sort(key=lambda d: (d.line, d.column, d.code))
    return rep


def check_bytes(data: bytes, path: str, **kw) -> FileReport:
    text, diags = decode(data)
    if text is None:  # shown with the bad bytes replaced, so the diagnostic has its line and caret
        return FileReport(path, data.decode("utf-8", errors="replace"), None, diagnostics=diags)
    return check_text(text, path, **kw)


__all__ = ["CheckedRecipe", "FileReport", "ast", "check", "check_bytes", "check_text", "parse"]
