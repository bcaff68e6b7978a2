"""Canonical layout of ``.knot`` files: idempotent, keeps comments and item order.

Every item and step goes on its own line, indented two spaces per block, with one
space between tokens; at most one blank line is kept where the author left any.
Comments on their own line stay before the item that follows them; a comment at
the end of a line stays at the end of that item's line.
"""

from __future__ import annotations

from . import ast as A
from .ast import _num

INDENT = "  "


def _q(s: str) -> str:
    """Quote a string with the escapes the parser reads back (\\\\ \\" \\n \\t)."""
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t") + '"'


def _qty(q: A.Quantity | None) -> str:
    return q.text() if q else ""


def format_item(kind: str, payload) -> str:
    if kind == "title":
        return f"title {_q(payload)}"
    if kind == "aliases":
        return "aliases " + ", ".join(_q(a) for a in payload)
    if kind == "abok":
        return "abok " + ", ".join(str(n) for n in payload)
    if kind == "tags":
        return "tags " + ", ".join(payload)
    if kind == "note":
        return f"note {_q(payload)}"
    if kind == "source":
        return f"source {_q(payload)}"
    if kind in ("rope", "object"):
        c: A.Component = payload
        parts = [c.kind, c.name]
        if c.length:
            parts += ["length", _qty(c.length)]
        if c.diameter:
            parts += ["diameter", _qty(c.diameter)]
        if c.material is not None:
            parts += ["material", _q(c.material)]
        if c.stiffness:
            parts += ["stiffness", _qty(c.stiffness)]
        if c.at:
            parts += ["at", f"({_qty(c.at[0])}, {_qty(c.at[1])})"]
        if c.angle:
            parts += ["angle", _qty(c.angle)]
        return " ".join(parts)
    if kind == "fix":
        f: A.Fix = payload
        return " ".join(x for x in ["fix", f.point.text(), f.how, _qty(f.amount)] if x)
    if kind == "hands":
        return f"hands {payload}"
    if kind == "approach":
        return f"approach {payload}"
    if kind == "initial":
        return f"start {payload.text}"
    if kind == "goal":
        return f"goal {payload.text}"
    if kind == "closure":
        c = payload
        return f"closure {c.over}" + (f" under {c.under}" if c.under else "")
    if kind == "tighten":
        t: A.Tighten = payload
        if t.auto:
            return "tighten auto"
        out = "tighten pull " + ", ".join(r.text() for r in t.pull)
        if t.hold:
            out += " hold " + ", ".join(r.text() for r in t.hold)
        return out
    raise ValueError(kind)  # pragma: no cover


def format_step(s: A.Step) -> str:
    kw = s.keyword
    if s.kind == "loop":
        parts = [kw, s.segment.text()]
    elif s.kind == "cross":
        parts = [kw, s.segment.text(), s.level, s.target.text()]
    elif s.kind == "arrange":
        parts = [kw, ", ".join(p.name for p in s.crossings)]
    elif s.kind == "pull_out":
        parts = [kw, s.crossings[0].text()] + (["out"] if kw == "pull" else [])
    elif s.kind == "pull_kink":
        parts = [kw] + (["kink"] if kw == "pull" else []) + [s.crossings[0].name]
    else:  # pull_apart
        parts = [kw, ", ".join(p.name for p in s.crossings)] + (["apart"] if kw == "pull" else [])
    if s.at is not None:
        parts += ["at", _num(s.at)]
    if s.sign is not None:
        parts += ["sign", "+" if s.sign > 0 else "-"]
    if s.first is not None:
        parts += ["first", s.first]
    if s.order is not None:
        parts += ["order", s.order]
    if s.size is not None:
        parts += ["size", _num(s.size)]
    if s.grasp is not None:
        parts += ["grasp", s.grasp]
    if s.angle is not None:
        parts += ["angle", s.angle.text()]
    if s.length is not None:
        parts += ["length", s.length.text()]
    if s.labels:
        parts += ["as", ", ".join(p.name for p in s.labels)]
    return " ".join(parts)


class _Writer:
    def __init__(self, f: A.RecipeFile, starts: dict[int, int]):
        self.lines: list[str] = []
        self.src = f.text.split("\n")
        self.comments = sorted(f.comments)
        self.ci = 0  # next comment to place
        self.starts = starts  # source line -> how many written lines start on it still to come

    def _blank_before(self, line: int) -> bool:
        i = line - 2
        while i >= 0 and self.src[i].strip().startswith("#"):
            i -= 1
        return i >= 0 and not self.src[i].strip()

    def emit(self, text: str, line: int, depth: int, *, end_line: int | None = None,
             comment_depth: int | None = None) -> None:
        """Write one anchored line: leading comments, the text, its trailing comments.

        Comments on any line of a multi-line item trail the item's one line (the
        first after it, the others on lines of their own), so a second pass finds
        them where the first put them. Comments before a closing brace are indented
        as the block's contents."""
        pad = INDENT * depth
        cpad = INDENT * (depth if comment_depth is None else comment_depth)
        first = True
        while self.ci < len(self.comments) and self.comments[self.ci][0] < line:
            cl, _, ct = self.comments[self.ci]
            if first and self.lines and self.lines[-1] != "" and self._blank_before(cl + 1) \
                    and not self.lines[-1].endswith("{"):
                self.lines.append("")
            first = False
            self.lines.append(cpad + ct)
            self.ci += 1
        if first and self.lines and self.lines[-1] != "" and not self.lines[-1].endswith("{") \
                and self._blank_before(line) and not text.startswith("}"):
            self.lines.append("")
        last = line if end_line is None else end_line
        self.starts[line] -= 1
        trailing = []
        # a comment at the end of a source line trails the last item that starts on it
        while (self.ci < len(self.comments) and self.comments[self.ci][0] <= last
               and not self.starts.get(self.comments[self.ci][0])):
            trailing.append(self.comments[self.ci][2])
            self.ci += 1
        self.lines.append(pad + text + ("  " + trailing[0] if trailing else ""))
        self.lines.extend(pad + c for c in trailing[1:])

    def rest(self) -> None:
        while self.ci < len(self.comments):
            if self.lines and self.lines[-1] != "":
                self.lines.append("")
            self.lines.append(self.comments[self.ci][2])
            self.ci += 1


def format_file(f: A.RecipeFile) -> str:
    """The canonical text of a parsed file (``fmt(fmt(x)) == fmt(x)``)."""
    lines = list(_layout(f))
    starts: dict[int, int] = {}  # how many written lines start on each source line
    for item in lines:
        if item is not None:
            starts[item[1]] = starts.get(item[1], 0) + 1
    w = _Writer(f, starts)
    for item in lines:
        if item is None:  # between two recipes
            if w.lines and w.lines[-1] != "":
                w.lines.append("")
            continue
        text, line, depth, kw = item
        w.emit(text, line, depth, **kw)
    w.rest()
    return "\n".join(w.lines) + "\n" if w.lines else ""


def _layout(f: A.RecipeFile):
    """Each line to write: ``(text, source line, depth, emit options)``, ``None`` between recipes."""
    for k, r in enumerate(f.recipes):
        if k:
            yield None
        head = f"knot {r.name}" + (f" {_q(r.title)}" if r.title is not None and not _has_title_item(r) else "")
        yield head + " {", r.span.line, 0, {}
        for kind, span, payload in r.items:
            if kind == "steps":
                yield "steps {", span.line, 1, {}
                for s in payload:
                    yield format_step(s), s.span.line, 2, {"end_line": s.span.end_line}
                    if s.expect is not None:
                        yield f"expect {s.expect.text}", s.expect.span.line, 2, {}
                yield "}", span.end_line, 1, {"comment_depth": 2}
            else:
                yield format_item(kind, payload), span.line, 1, {"end_line": span.end_line}
        yield "}", r.span.end_line, 0, {"comment_depth": 1}


def _has_title_item(r: A.Recipe) -> bool:
    return any(kind == "title" for kind, _, _ in r.items)
