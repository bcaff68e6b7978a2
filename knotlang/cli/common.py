"""Helpers every command shares: word input, JSON lines, diagnostics, atomic files."""

from __future__ import annotations

import argparse
import json
import math
import os
import stat
import sys
import tempfile
from pathlib import Path
from typing import Any, Callable, Iterator

from ..diagnostics import Diagnostic


def number_arg(kind: type, minimum: float, *, above: bool = False, what: str | None = None
               ) -> Callable[[str], Any]:
    """An argparse ``type=`` for a finite number at least ``minimum`` (more than it with
    ``above``): a bad value is a usage error (exit 2) that says what was expected."""
    word = what or ("a whole number" if kind is int else "a number")
    rel = ">" if above else ">="

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            value = None
        if value is None or not math.isfinite(value) or value < minimum or (above and value == minimum):
            raise argparse.ArgumentTypeError(f"expected {word} {rel} {minimum:g}, got {text!r}")
        return value

    parse.__name__ = f"{kind.__name__} {rel} {minimum:g}"
    return parse


positive_int = number_arg(int, 1)  # counts of things that must exist: frames, plans, workers
count = number_arg(int, 0)  # counts that may be zero: alternatives, moves
positive_float = number_arg(float, 0, above=True)  # seconds, lengths


def pick_recipe(recipes: list, name: str | None, path: str) -> tuple[Any, str | None]:
    """The one checked recipe of a file a command works on (``--recipe NAME`` picks it when
    the file has several): ``(recipe, None)``, or ``(None, usage message)``."""
    chosen = recipes if name is None else [c for c in recipes if c.recipe.name == name]
    if name is not None and not chosen:
        names = ", ".join(c.recipe.name for c in recipes) or "none"
        return None, f"{path} has no knot `{name}` (it has: {names})"
    if len(chosen) != 1:
        names = ", ".join(c.recipe.name for c in chosen) or "none"
        return None, f"{path} defines {len(chosen)} knots ({names}); choose one with --recipe"
    return chosen[0], None


def add_words_argument(p, what: str = "crossing state") -> None:
    p.add_argument("words", nargs="+", metavar="WORD",
                   help=f"a {what} such as 'E_l - C1u- - C2l- - C1l- - C2u- - E_r'; "
                        "several words, or '-' to read one per line from standard input")
    p.add_argument("--json", action="store_true", help="one JSON object per word, one per line")


def iter_words(words: list[str]) -> Iterator[tuple[str, int, str]]:
    """Yield ``(source name, line, text)`` for command-line words and ``-`` (stdin)."""
    for i, w in enumerate(words, 1):
        if w == "-":
            for j, line in enumerate(sys.stdin, 1):
                line = line.rstrip("\r\n")
                if line.strip() and not line.lstrip().startswith("#"):
                    yield "<stdin>", j, line
        else:
            yield "<args>", i, w


def relocate(diags: list[Diagnostic], line: int) -> list[Diagnostic]:
    """Put one-line diagnostics of a word on its input line."""
    from dataclasses import replace

    return [replace(d, line=line) for d in diags]


def print_diagnostics(diags: list[Diagnostic], source: str, text: str, line: int) -> None:
    """Render diagnostics of a one-line input to stderr (line numbering kept)."""
    fake = "\n" * (line - 1) + text
    for d in relocate(diags, line):
        print(d.render(source, fake), file=sys.stderr)


def errors_json(diags: list[Diagnostic], line: int = 1) -> list[dict]:
    """The ``errors`` list of a word's JSON object: code, message, line and column."""
    return [{"code": d.code, "message": d.message, "line": line, "column": d.column} for d in diags]


class WordRun:
    """One pass over a word-taking command's WORDs (or ``-``): each valid state is yielded;
    a bad word gets ``error_fields`` + its errors as its JSON line, or located diagnostics
    on stderr, and makes the exit status 1 without stopping the rest."""

    def __init__(self, words: list[str], as_json: bool,
                 error_fields: dict[str, Any] | Callable[[str], dict[str, Any]]):
        """``error_fields``: the JSON fields of a bad word, or a function of the word giving them."""
        self.words, self.as_json, self.error_fields = words, as_json, error_fields
        self.status = 0

    def __iter__(self):
        from ..topology import State

        for source, line, text in iter_words(self.words):
            state, diags = State.check(text)
            if state is None:
                self.status = 1
                if self.as_json:
                    fields = self.error_fields(text) if callable(self.error_fields) else self.error_fields
                    emit_json({**fields, "errors": errors_json(diags, line)})
                else:
                    print_diagnostics(diags, source, text, line)
                continue
            yield state


def emit_json(obj: Any) -> None:
    text = json.dumps(obj, ensure_ascii=False)
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:  # an argument's undecodable bytes (lone surrogates): escape them
        text = json.dumps(obj)
    sys.stdout.write(text + "\n")
    sys.stdout.flush()


def write_atomic(path: str | os.PathLike, data: str | bytes) -> None:
    """Write a whole file or nothing: temp file beside it, then rename. ``-`` is stdout.

    A path that is not a regular file (``/dev/null``, a FIFO, a terminal) is written to in
    place: renaming over it would replace the device with a file. A symbolic link is
    followed, so the file it points to is the one replaced."""
    if str(path) == "-":
        if isinstance(data, bytes):
            sys.stdout.buffer.write(data)
        else:
            sys.stdout.write(data)
        sys.stdout.flush()
        return
    mode = "wb" if isinstance(data, bytes) else "w"
    target = Path(os.path.realpath(path))
    try:
        special = not stat.S_ISREG(target.stat().st_mode) and not target.is_dir()
    except FileNotFoundError:
        special = False
    if special:
        with open(target, mode, **({} if mode == "wb" else {"encoding": "utf-8"})) as f:
            f.write(data)
        return
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent or ".")
    try:
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8"})) as f:
            f.write(data)
        # mkstemp makes the file private (0600); give it the mode a plain open() would
        try:
            os.chmod(tmp, target.stat().st_mode & 0o7777)
        except FileNotFoundError:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
