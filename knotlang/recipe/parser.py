"""``.knot`` text -> :class:`RecipeFile`, with user-phrased, located syntax errors.

The grammar lives in ``grammar/knot.lark`` (installed as ``knotlang.grammar``).
lark's parse tree is turned into the dataclasses of :mod:`.ast` by a Transformer
that keeps every node's span for diagnostics.
"""

from __future__ import annotations

import re
from functools import lru_cache
from importlib import resources
from pathlib import Path

from ..diagnostics import Diagnostic
from . import ast as A

SYNTAX = "K001"
BAD_VALUE = "K002"
DUPLICATE = "K003"

_FRIENDLY = {
    "NAME": "a name", "STRING": 'a quoted string ("...")', "INT": "a whole number",
    "NUMBER": "a number", "STATE": "a crossing state (E_l - ... - E_r)",
    "KNOTNAME": "a knot name such as 3_1 or 3_1#3_1*", "TAG": "a tag (letters, digits, - and _)", "LEVEL": "`over` or `under`",
    "SIGN": "`+` or `-`", "UNIT": "a unit (m, cm, mm, g, kg, deg, rad)", "OBJKIND": "rod, ring or post",
    "CLAMP": "`clamp`", "WEIGHT": "`weight`", "HOLD": "`hold`", "APPROACH": "front, rear or any", "GRASP": "parallel or orthogonal", "ORDER": "`same` or `reverse`",
    "$END": "the end of the file", "LOOP_KW": "`loop`", "CROSS_KW": "`move` or `permute`",
    "ARRANGE_KW": "`arrange`", "TIGHTEN_AUTO": "`auto`", "PULL": "`pull`", "UO1": "`UO_I`",
    "UO2": "`UO_II`", "UO4": "`UO_IV`",
}


def grammar_text() -> str:
    """The grammar, from the installed package or the source tree."""
    try:
        return resources.files("knotlang.grammar").joinpath("knot.lark").read_text(encoding="utf-8")
    except (ModuleNotFoundError, FileNotFoundError):
        return (Path(__file__).resolve().parents[2] / "grammar" / "knot.lark").read_text(encoding="utf-8")


_COMMENTS: list = []  # filled by the lexer during one parse (see `parse`)


#: environment variable naming the cache folder of the LALR tables ("" turns the cache off)
CACHE_ENV = "KNOTLANG_CACHE_DIR"


def cache_dir() -> Path | None:
    """Where the parse tables are cached: ``$KNOTLANG_CACHE_DIR``, else the user's cache folder."""
    import os

    env = os.environ.get(CACHE_ENV)
    if env is not None:
        return Path(env) if env else None
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "knotlang"


def _trusted(path: Path) -> bool:
    """A cache file we may unpickle: ours, and writable by nobody else."""
    import os
    import stat

    try:
        st = path.stat()
    except OSError:
        return False
    if not stat.S_ISREG(st.st_mode) or st.st_mode & 0o022:
        return False
    return not hasattr(os, "getuid") or st.st_uid == os.getuid()


@lru_cache(maxsize=1)
def _parser():
    """The LALR parser, built once per process; its tables come from a cache file when one fits.

    Building the tables takes ~0.1 s, a third of ``knotc check``; loading them
    from lark's cache file takes ~15 ms. The file name carries a digest of the
    grammar, these options, the lark and Python versions, so a changed grammar
    never meets stale tables (lark re-checks a digest stored inside, too).
    lark reads or writes the file while this process holds an exclusive lock
    on the folder's lock file, so concurrent runs never see half a file. A
    cache folder that cannot be created, locked or written, or a cache file
    someone else could have written (never unpickled), just means the tables
    are built in memory: the parser is the same either way.
    """
    import hashlib
    import sys

    import lark
    from lark import Lark

    text = grammar_text()
    options = dict(parser="lalr", lexer="contextual", propagate_positions=True, maybe_placeholders=True)
    callbacks = {"COMMENT": _COMMENTS.append}
    folder = cache_dir()
    lock = _lock(folder) if folder is not None else None
    if lock is None:
        return Lark(text, lexer_callbacks=callbacks, **options)
    try:
        digest = hashlib.sha256("\0".join([text, repr(sorted(options.items())), lark.__version__,
                                            sys.version.split()[0]]).encode()).hexdigest()[:32]
        path = folder / f"knot-grammar-{digest}.lark"
        if path.exists() and not _trusted(path):
            return Lark(text, lexer_callbacks=callbacks, **options)
        parser = Lark(text, lexer_callbacks=callbacks, cache=str(path), **options)
        try:  # lark writes with the umask's mode; a group-writable file would never be trusted
            if path.exists() and path.stat().st_mode & 0o077:
                path.chmod(0o600)
        except OSError:
            pass
        return parser
    finally:
        lock.close()


def _lock(folder: Path):
    """An open lock file in ``folder`` held exclusively (closing it releases the lock), or None."""
    import os

    try:
        import fcntl
    except ImportError:  # no POSIX locks (Windows): no cache
        return None
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        fd = os.open(folder / "knot-grammar.lock", os.O_RDWR | os.O_CREAT, 0o600)
    except OSError:
        return None
    f = os.fdopen(fd, "r+b")
    try:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX)
    except OSError:
        f.close()
        return None
    return f


def _describe_expected(expected: set[str]) -> str:
    parser = _parser()
    names = []
    for t in sorted(expected):
        if t in _FRIENDLY:
            names.append(_FRIENDLY[t])
            continue
        try:
            pat = parser.get_terminal(t).pattern
            names.append(f"`{pat.value}`" if pat.type == "str" else t.lower())
        except KeyError:
            names.append(t.lower())
    # categories (a name, a number, ...) before keywords, then alphabetical
    names = sorted(dict.fromkeys(names), key=lambda s: (s.startswith("`"), s))
    if len(names) > 8:
        names = names[:8] + ["..."]
    return ", ".join(names)


def parse(text: str, path: str = "<input>") -> tuple[A.RecipeFile | None, list[Diagnostic]]:
    """Parse a whole file. Returns the tree (None if any syntax error) and diagnostics."""
    from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

    diags: list[Diagnostic] = []
    if "\x00" in text:
        i = text.index("\x00")
        line = text.count("\n", 0, i) + 1
        col = i - (text.rfind("\n", 0, i) + 1) + 1
        return None, [Diagnostic(SYNTAX, "the file contains a NUL byte; is it a text file?", line, col)]

    last: list = [None]

    def on_error(e: UnexpectedInput) -> bool:
        # Recovery drops the offending token and goes on; errors that only repeat
        # the previous one (same expectation, the cascade of one mistake) are not reported.
        if len(diags) >= 20:
            return False
        expected = _accepted(e)
        at_end = isinstance(e, UnexpectedToken) and e.token.type == "$END"
        line = getattr(e, "line", None)
        same_line = bool(diags) and diags[-1].line == line
        if expected != last[0] and not (at_end and diags) and not same_line:
            diags.append(_syntax_diag(e))
        last[0] = expected
        if at_end:
            return False
        if isinstance(e, UnexpectedToken):
            _repair(e, expected)
        return True

    parser = _parser()
    _COMMENTS.clear()
    try:
        tree = parser.parse(text, on_error=on_error)
    except UnexpectedInput as e:  # unrecoverable (e.g. at end of file)
        d = _syntax_diag(e)
        if not any((x.line, x.column) == (d.line, d.column) for x in diags):
            diags.append(d)
        return None, _hint_unclosed(text, diags)
    except (UnexpectedCharacters, UnexpectedEOF, UnexpectedToken) as e:  # pragma: no cover
        diags.append(_syntax_diag(e))
        return None, diags
    if diags:
        return None, _hint_unclosed(text, diags)
    # the lexer knows what is a comment (`#` inside `3_1#3_1` is not); lines are counted by \n only
    comments = sorted({(t.line, t.column, str(t).rstrip(" \t")) for t in _COMMENTS})
    _COMMENTS.clear()
    builder = _Builder()
    recipes = builder.transform(tree)
    return A.RecipeFile(path, text, recipes, comments), builder.diags


def _hint_unclosed(text: str, diags: list[Diagnostic]) -> list[Diagnostic]:
    """An error at the end of the file with a ``{`` still open says which one."""
    from dataclasses import replace

    open_ = _unclosed(text)
    if open_ is None:
        return diags
    line, col, head = open_
    out = []
    for d in diags:
        if d.code == SYNTAX and "end of file" in d.message and d.hint is None:
            what = f" (`{head}`)" if head else ""
            d = replace(d, hint=f"a `}}` is missing: the `{{` at {line}:{col}{what} is never closed")
        out.append(d)
    return out


_FILLERS = [("SIGN", "+"), ("LEVEL", "over"), ("NUMBER", "0"), ("INT", "0"), ("NAME", "x"),
            ("STRING", '""'), ("STATE", "E_l - E_r"), ("KNOTNAME", "0_1"), ("UNIT", "m"),
            ("APPROACH", "front"), ("ORDER", "same"), ("GRASP", "parallel")]  # only after their keywords


def _accepted(e) -> frozenset:
    """Tokens really acceptable here (LALR's merged lookahead sets list too many)."""
    ip = getattr(e, "interactive_parser", None)
    if ip is not None:
        try:
            return frozenset(ip.accepts())
        except Exception:  # pragma: no cover - fall back to lark's own set
            pass
    return frozenset(getattr(e, "expected", ()) or getattr(e, "allowed", ()) or ())


def _repair(e, expected: frozenset) -> None:
    """Error recovery: pretend the missing token was there, then retry the bad one;
    if that still fails, the bad token stands for the missing one and is dropped."""
    from lark import Token
    from lark.exceptions import UnexpectedInput

    ip = e.interactive_parser
    for name, value in _FILLERS:
        if name not in expected:
            continue
        filler = Token.new_borrow_pos(name, value, e.token)
        trial = ip.copy()
        try:
            trial.feed_token(filler)
            trial.feed_token(e.token)
        except UnexpectedInput:
            ip.feed_token(filler)  # take the bad token as the missing one and drop it
            return
        ip.feed_token(filler)
        ip.feed_token(e.token)
        return


def _syntax_diag(e) -> Diagnostic:
    from lark.exceptions import UnexpectedCharacters, UnexpectedToken

    line = getattr(e, "line", 1) or 1
    col = getattr(e, "column", 1) or 1
    if isinstance(e, UnexpectedToken):
        tok = e.token
        if tok.type == "$END":
            what = "end of file"
            line, col = tok.line or line, tok.column or col
        else:
            what = _code(str(tok.value))
        accepted = set(_accepted(e))
        exp = _describe_expected(accepted)
        return Diagnostic(SYNTAX, f"unexpected {what}; expected {exp}", line, col,
                          max(1, len(str(tok.value)) if tok.type != "$END" else 1),
                          hint=_did_you_mean(str(tok.value), accepted) if tok.type != "$END" else None)
    if isinstance(e, UnexpectedCharacters):
        ch = e.char
        exp = _describe_expected(set(e.allowed or ()))
        msg = f"unexpected character {_code(ch)}" + (f"; expected {exp}" if exp else "")
        return Diagnostic(SYNTAX, msg, line, col, 1)
    return Diagnostic(SYNTAX, "unexpected end of the file", line, col)


def _code(text: str) -> str:
    """``text`` in backquotes, as the messages quote source; one holding a backquote gets
    double ones and spaces (Markdown's rule), so ` reads as `` ` `` and not as `````."""
    return f"`` {text} ``" if "`" in text else f"`{text}`"


def _did_you_mean(word: str, accepted: set[str]) -> str | None:
    """A keyword the misspelt ``word`` is close to (``mvoe`` -> ``move``), if any."""
    import difflib

    if not word.isidentifier():
        return None
    parser = _parser()
    words = set()
    for t in accepted:
        if t in _FRIENDLY:  # e.g. "`move` or `permute`"
            words.update(w for w in re.findall(r"`([A-Za-z_]\w*)`", _FRIENDLY[t]))
            continue
        try:
            pat = parser.get_terminal(t).pattern
        except KeyError:
            continue
        if pat.type == "str" and pat.value.isidentifier():
            words.add(pat.value)
    words.discard(word)
    swapped = [w for w in sorted(words) if len(w) == len(word) > 2 and sorted(w) == sorted(word)]
    close = swapped or difflib.get_close_matches(word, sorted(words), n=1, cutoff=0.75)
    return f"did you mean `{close[0]}`?" if close else None


def _unclosed(text: str) -> tuple[int, int, str] | None:
    """The outermost ``{`` left open at the end of ``text`` (strings and comments skipped):
    its line, column and the words before it on its line (``knot my_stopper``)."""
    stack: list[int] = []
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        if ch == '"':
            j = text.find('"', i + 1)
            while j > 0 and text[j - 1] == "\\":
                j = text.find('"', j + 1)
            i = n if j < 0 else j + 1
            continue
        if ch == "#" and (i == 0 or text[i - 1] in " \t\n"):
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if ch == "{":
            stack.append(i)
        elif ch == "}" and stack:
            stack.pop()
        i += 1
    if not stack:
        return None
    at = stack[0]
    start = text.rfind("\n", 0, at) + 1
    head = " ".join(text[start:at].split()[:2])
    return text.count("\n", 0, at) + 1, at - start + 1, head


def _span(meta) -> A.Span:
    if getattr(meta, "empty", False) or not hasattr(meta, "line"):
        return A.NOWHERE
    return A.Span(meta.line, meta.column, meta.end_line, meta.end_column)


def _num_text(x: float) -> str:
    return f"{x:g}"


def _tspan(tok) -> A.Span:
    return A.Span(tok.line, tok.column, tok.end_line, tok.end_column)


_ESCAPES = {"\\": "\\", '"': '"', "n": "\n", "t": "\t"}


class _BadEscape(ValueError):
    pass


def _unquote(tok) -> str:
    """The text of a string token. Escapes: \\\\ \\" \\n \\t \\uXXXX \\UXXXXXXXX (others: K002)."""
    s = str(tok)[1:-1]
    if "\\" not in s:
        return s
    out, i = [], 0
    while i < len(s):
        ch = s[i]
        if ch == "\\":
            nxt = s[i + 1] if i + 1 < len(s) else ""
            width = {"u": 4, "U": 8}.get(nxt)
            if width:
                digits = s[i + 2:i + 2 + width]
                if len(digits) != width or any(c not in "0123456789abcdefABCDEF" for c in digits) \
                        or int(digits, 16) > 0x10FFFF:
                    raise _BadEscape(f"`\\{nxt}{digits}` is not a character; write \\{nxt} and {width} hex digits")
                out.append(chr(int(digits, 16)))
                i += 2 + width
                continue
            if nxt not in _ESCAPES:
                raise _BadEscape(f"unknown escape `\\{nxt}` in a string; use \\\\, \\\", \\n or \\t")
            out.append(_ESCAPES[nxt])
            i += 2
        else:
            out.append(ch)
            i += 1
    return "".join(out)


_MAX_DIGITS = 9


class _Builder:
    """Tree -> dataclasses. Values that parse but make no sense become K002."""

    def __init__(self):
        self.diags: list[Diagnostic] = []
        self._reported: set[A.Span] = set()

    def transform(self, tree) -> list[A.Recipe]:
        return [self.knot(k) for k in tree.children]

    def bad(self, msg: str, span: A.Span, code: str = BAD_VALUE, hint: str | None = None) -> None:
        self.diags.append(Diagnostic(code, msg, span.line, span.column, span.length, hint=hint))

    # -- leaves ---------------------------------------------------------------
    def string(self, tok) -> str:
        try:
            return _unquote(tok)
        except _BadEscape as e:
            self.bad(str(e), _tspan(tok))
            return str(tok)[1:-1]

    def integer(self, tok, what: str) -> int | None:
        """The value of an INT token, or None after a K002 when it has too many digits."""
        if len(str(tok)) > _MAX_DIGITS:
            self.bad(f"{what} `{str(tok)[:12]}...` is far too large", _tspan(tok))
            return None
        return int(tok)

    def quantity(self, t) -> A.Quantity:
        num, unit = t.children
        try:
            value = float(num)
        except ValueError:  # pragma: no cover - the lexer guarantees a number
            value = 0.0
        q = A.Quantity(value, str(unit) if unit else None, _span(t.meta))
        if value != value or abs(value) == float("inf"):
            self.bad(f"`{num}` is not a finite number", _tspan(num))
            self._reported.add(q.span)
            q = A.Quantity(1.0, q.unit, q.span)  # reported once; later checks stay quiet
        return q

    def point(self, t) -> A.Point:
        name, attr = t.children
        return A.Point(str(name), str(attr) if attr else None, _span(t.meta))

    def seg_ref(self, t) -> A.SegRef:
        if t.data == "seg_between":
            a, b = (self.point(c) for c in t.children)
            return A.SegRef(a, b, _span(t.meta))
        return A.SegRef(self.point(t.children[0]), None, _span(t.meta))

    def state(self, tok) -> A.StateText:
        raw = str(tok)
        lead = len(raw) - len(raw.lstrip())  # the token may start with the blanks before it
        stripped = raw.strip()
        col = tok.column + lead
        return A.StateText(stripped, A.Span(tok.line, col, tok.line, col + len(stripped)))

    # -- the recipe -------------------------------------------------------------
    def knot(self, t) -> A.Recipe:
        name, title, *items = t.children
        r = A.Recipe(str(name), _span(t.meta))
        if title is not None:
            r.title = self.string(title)
        seen: dict[str, A.Span] = {}
        single = {"title", "hands", "approach", "initial", "steps", "goal", "closure",
                  "tighten_auto", "tighten_pull"}
        for it in items:
            kind = str(it.data)
            span = _span(it.meta)
            key = "tighten" if kind.startswith("tighten") else kind
            if kind in single and key in seen:
                self.bad(f"`{_ITEM_WORD.get(key, key)}` is given twice in knot `{r.name}`", span, DUPLICATE,
                         hint=f"first given on line {seen[key].line}")
                continue
            seen[key] = span
            payload = getattr(self, "item_" + kind)(r, it)
            r.items.append((key, span, payload))
        return r

    def item_title(self, r, t):
        if r.title is not None:
            self.bad("the title is already given after the knot's name", _span(t.meta), DUPLICATE)
        r.title = self.string(t.children[0])
        return r.title

    def item_aliases(self, r, t):
        vals = [self.string(c) for c in t.children]
        r.aliases.extend(vals)
        return vals

    def item_abok(self, r, t):
        vals = [v for c in t.children if (v := self.integer(c, "an ABOK number")) is not None]
        r.abok.extend(vals)
        return vals

    def item_tags(self, r, t):
        vals = [str(c) for c in t.children]
        r.tags.extend(vals)
        return vals

    def item_note(self, r, t):
        r.notes.append(self.string(t.children[0]))
        return r.notes[-1]

    def item_source(self, r, t):
        r.sources.append(self.string(t.children[0]))
        return r.sources[-1]

    def item_rope(self, r, t):
        name, *props = t.children
        c = A.Component("rope", str(name), _span(t.meta))
        for p in props:
            key, val = p.children
            self._component_prop(c, str(key), val)
        self._add_component(r, c)
        return c

    def item_object(self, r, t):
        kind, name, *props = t.children
        c = A.Component(str(kind), str(name), _span(t.meta))
        for p in props:
            if p.data == "object_at":
                c.at = (self.quantity(p.children[0]), self.quantity(p.children[1]))
            elif p.data == "object_angle":
                c.angle = self.quantity(p.children[0])
            else:
                key, val = p.children
                self._component_prop(c, str(key), val)
        self._add_component(r, c)
        return c

    def _component_prop(self, c: A.Component, key: str, val) -> None:
        if key == "material":
            c.material = self.string(val)
            return
        q = self.quantity(val)
        if key in ("length", "diameter"):
            if q.unit is None:  # a bare number would be read as metres: `diameter 6` is a 6 m rope
                self.bad(f"`{key} {_num_text(q.value)}` needs a length unit: `{_num_text(q.value)} mm`, "
                         f"`{_num_text(q.value)} cm` or `{_num_text(q.value)} m`", q.span)
            elif q.unit not in ("m", "cm", "mm"):
                self.bad(f"{key} needs a length unit (m, cm, mm), not `{q.unit}`", q.span)
            elif q.si <= 0:
                self.bad(f"{key} must be positive", q.span)
        setattr(c, key, q)

    def _add_component(self, r: A.Recipe, c: A.Component) -> None:
        for other in r.components:
            if other.name == c.name:
                self.bad(f"component `{c.name}` is declared twice", c.span, DUPLICATE,
                         hint=f"first declared on line {other.span.line}")
                return
        r.components.append(c)

    def item_fix(self, r, t):
        point, how, amount = t.children
        r.fixes.append(A.Fix(self.point(point), str(how.children[0]) if how else "clamp",
                             self.quantity(amount) if amount is not None else None, _span(t.meta)))
        return r.fixes[-1]

    def item_hands(self, r, t):
        n = self.integer(t.children[0], "`hands`")
        if n is None:
            return None
        if n < 1 or n > 2:
            self.bad("`hands` is 1 or 2", _span(t.meta))
        r.hands = n
        return n

    def item_approach(self, r, t):
        r.approach = str(t.children[0])
        return r.approach

    def item_initial(self, r, t):
        r.start = self.state(t.children[0])
        return r.start

    def item_goal(self, r, t):
        r.goal = self.state(t.children[0])
        return r.goal

    def item_closure(self, r, t):
        over, under = t.children
        r.closure = A.Closure(str(over), str(under) if under else None, _span(t.meta))
        return r.closure

    def item_tighten_auto(self, r, t):
        r.tighten = A.Tighten(True, (), (), _span(t.meta))
        return r.tighten

    def item_tighten_pull(self, r, t):
        pull, _, hold = t.children
        r.tighten = A.Tighten(False, tuple(self.seg_ref(c) for c in pull.children),
                              tuple(self.seg_ref(c) for c in hold.children) if hold else (), _span(t.meta))
        return r.tighten

    def item_steps(self, r, t):
        steps: list[A.Step] = []
        for c in t.children:
            if c.data == "expect":
                st = self.state(c.children[0])
                if not steps:
                    self.bad("`expect` comes after the step whose result it states", st.span)
                elif steps[-1].expect is not None:
                    self.bad("this step already has an `expect`", st.span, DUPLICATE)
                else:
                    steps[-1].expect = st
                continue
            steps.append(self.step(c))
        r.steps = steps
        r.steps_span = _span(t.meta)
        return steps

    # -- steps ----------------------------------------------------------------
    def step(self, t) -> A.Step:
        action, *labels = t.children
        labels = tuple(A.Point(str(x), None, _tspan(x)) for x in labels if x is not None)
        kind = str(action.data)
        span = _span(t.meta)
        ch = action.children
        if kind == "loop":
            s = A.Step(str(ch[0]), "loop", span, segment=self.seg_ref(ch[1]))
            self._options(s, ch[2:])
        elif kind == "cross":
            s = A.Step(str(ch[0]), "cross", span, segment=self.seg_ref(ch[1]), level=str(ch[2]),
                       target=self.seg_ref(ch[3]))
            self._options(s, ch[4:])
        elif kind == "arrange":
            s = A.Step(str(ch[0]), "arrange", span,
                       crossings=tuple(A.Point(str(x), None, _tspan(x)) for x in ch[1:]))
        elif kind == "pull_out":
            s = A.Step(str(ch[0]), "pull_out", span, crossings=(self.point(ch[1]),))
        else:  # pull_kink / pull_apart
            s = A.Step(str(ch[0]), kind, span,
                       crossings=tuple(A.Point(str(x), None, _tspan(x)) for x in ch[1:]))
        s.labels = labels
        return s

    def _options(self, s: A.Step, opts) -> None:
        seen = set()
        for o in opts:
            key = o.data
            if key in seen:
                self.bad(f"`{key}` is given twice in this step", _span(o.meta), DUPLICATE)
                continue
            seen.add(key)
            v = o.children[0]
            if key == "at":
                x = float(v)
                if not 0.0 <= x <= 1.0:
                    self.bad(f"position `at {v}` is outside [0, 1] (a fraction along the segment)", _tspan(v))
                s.at = x
            elif key == "sign":
                s.sign = 1 if str(v) == "+" else -1
            elif key == "first":
                s.first = str(v)
            elif key == "size":
                x = float(v)
                if not 0.0 < x < 1.0:
                    self.bad(f"loop size `{v}` must be a fraction of the rope in (0, 1)", _tspan(v))
                s.size = x
            elif key == "order":
                s.order = str(v)
            elif key == "grasp":
                s.grasp = str(v)
            elif key == "angle":
                q = self.quantity(v)
                if q.unit not in (None, "deg", "rad"):
                    self.bad(f"an angle is in deg or rad, not `{q.unit}`", q.span)
                s.angle = q
            elif key == "length":
                q = self.quantity(v)
                if q.unit not in (None, "m", "cm", "mm"):
                    self.bad(f"length is a fraction of the rope or a length in m/cm/mm, not `{q.unit}`", q.span)
                elif q.si <= 0:
                    self.bad("length must be positive", q.span)
                s.length = q


_ITEM_WORD = {"initial": "start", "tighten": "tighten"}
