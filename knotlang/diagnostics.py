"""Located diagnostics shared by every stage (state words, recipes, IR).

A diagnostic renders as ``path:line:col: error[CODE]: message``, then the source
line and a caret under the offending span, then an optional hint. Codes are
stable; ``docs/diagnostics.md`` lists them all.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Diagnostic:
    code: str
    message: str
    line: int = 1
    column: int = 1  # 1-based
    length: int = 1
    severity: str = "error"  # "error" | "warning" | "note"
    hint: str | None = None

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "code": self.code,
            "severity": self.severity,
            "message": self.message,
            "line": self.line,
            "column": self.column,
        }
        if self.hint:
            out["hint"] = self.hint
        return out

    def render(self, path: str, source: str | None) -> str:
        head = f"{path}:{self.line}:{self.column}: {self.severity}[{self.code}]: {self.message}"
        lines = [head]
        if source is not None:
            src_lines = source.split("\n")  # lines as the lexer counts them: \n only
            if 1 <= self.line <= len(src_lines):
                text = src_lines[self.line - 1].rstrip("\r").expandtabs(1)
                lines.append(f"  {text}")
                width = max(1, min(self.length, max(1, len(text) - self.column + 1)))
                lines.append("  " + " " * (self.column - 1) + "^" * width)
        if self.hint:
            lines.append(f"  hint: {self.hint}")
        return "\n".join(lines)


@dataclass
class DiagnosticError(Exception):
    """Raised when an input is rejected; carries every diagnostic found."""

    diagnostics: list[Diagnostic] = field(default_factory=list)
    #: exit status for the command line: 1 rejected input, 2 a file that could not be read
    #: (a usage error, docs/diagnostics.md)
    status: int = 1

    def __str__(self) -> str:
        return "; ".join(f"{d.code}: {d.message} (column {d.column})" for d in self.diagnostics)
