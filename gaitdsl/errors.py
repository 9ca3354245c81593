"""Diagnostics: where (`Span`), what (`Diagnostic`, with a code of the registry in
`gaitdsl.codes`), collecting them, and their text and JSON renderings.

`docs/errors.md` is generated from the registry: `python -m gaitdsl.errors > docs/errors.md`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Iterable

from .codes import CODES, ErrorCode, Severity

__all__ = ["CODES", "Collector", "Diagnostic", "ErrorCode", "GaitError", "Severity", "Span", "UsageError", "diag",
           "errors_markdown", "format_json", "format_text"]


class UsageError(Exception):
    """The caller's mistake in how gaitc was asked (a missing path, a bad option value): exit
    status 2 at the command line. Never raised for what a `.gait` file says: that is a
    diagnostic."""


@dataclass(frozen=True)
class Span:
    """A 1-based source range; `end_column` is one past the last character (as Lark)."""

    file: str
    line: int
    column: int
    end_line: int
    end_column: int


@dataclass(frozen=True)
class Diagnostic:
    code: str
    message: str
    span: Span | None
    hint: str | None = None
    severity: Severity = "error"
    notes: tuple[str, ...] = field(default=())

    def to_json(self) -> dict[str, Any]:
        s = self.span
        return {
            "code": self.code,
            "severity": self.severity,
            "message": self.message,
            "file": s.file if s else None,
            "line": s.line if s else None,
            "column": s.column if s else None,
            "end_line": s.end_line if s else None,
            "end_column": s.end_column if s else None,
            "hint": self.hint,
        }


def diag(code: str, message: str, span: Span | None, hint: str | None = None,
         notes: Iterable[str] = ()) -> Diagnostic:
    """Make a diagnostic with the registry's severity for `code`."""
    return Diagnostic(code, message, span, hint, CODES[code].severity, tuple(notes))


class GaitError(Exception):
    """Raised once with every diagnostic collected for a run (sqlglot-style)."""

    def __init__(self, diagnostics: Iterable[Diagnostic]):
        self.diagnostics = list(diagnostics)
        first = self.diagnostics[0].message if self.diagnostics else "error"
        super().__init__(first)


class Collector:
    """Collects diagnostics; `raise_if_errors` raises them all at once."""

    def __init__(self) -> None:
        self.items: list[Diagnostic] = []

    def add(self, code: str, message: str, span: Span | None, hint: str | None = None,
            notes: Iterable[str] = ()) -> None:
        self.items.append(diag(code, message, span, hint, notes))

    def extend(self, ds: Iterable[Diagnostic]) -> None:
        self.items.extend(ds)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == "error"]

    def raise_if_errors(self) -> None:
        if self.errors:
            raise GaitError(self.items)


# ----------------------------------------------------------------- formatting

def format_text(d: Diagnostic, sources: dict[str, str] | None = None) -> str:
    """`path:line:col: error[CODE]: message`, the source line, a caret under the span, a hint."""
    sources = sources or {}
    where = f"{d.span.file}:{d.span.line}:{d.span.column}: " if d.span else "gaitc: "
    out = [f"{where}{d.severity}[{d.code}]: {d.message}"]
    if d.span is not None:
        text = sources.get(d.span.file)
        if text is not None:
            lines = text.splitlines()
            if 1 <= d.span.line <= len(lines):
                src = lines[d.span.line - 1]
                start = d.span.column
                end = d.span.end_column if d.span.end_line == d.span.line else len(src) + 1
                width = max(1, end - start)
                gutter = f"{d.span.line:>4} | "
                out.append(gutter + src)
                pad = "".join(c if c == "\t" else " " for c in src[: start - 1])
                out.append(" " * (len(gutter) - 2) + "| " + pad + "^" * width)
    for n in d.notes:
        out.append(f"  note: {n}")
    if d.hint:
        out.append(f"  hint: {d.hint}")
    return "\n".join(out)


def format_json(ds: Iterable[Diagnostic]) -> str:
    return json.dumps([d.to_json() for d in ds], indent=2)


def errors_markdown() -> str:
    """The error-code reference, generated from the registry (`gaitdsl.codes`)."""
    groups = {"1": "Syntax and files", "2": "Names and imports", "3": "Gait semantics",
              "4": "Transitions", "5": "Resource limits",
              "6": "Bridges (import/export)"}
    out = ["# gaitc error codes", "",
           "Generated from `gaitdsl/codes.py` by `python -m gaitdsl.errors > docs/errors.md`;",
           "a test fails when this file and the registry disagree. Codes are stable: new codes",
           "are added, published ones are never renumbered or reused.", "",
           "Every diagnostic is printed as `path:line:col: severity[CODE]: message`, followed by",
           "the source line, a caret under the offending span and, mostly, a `hint:` line. With",
           "`--format json` it is an object `{code, severity, message, file, line, column,",
           "end_line, end_column, hint}`. An *error* makes gaitc exit with status 1; a *warning*",
           "does not.", ""]
    current = None
    for c in CODES.values():
        g = c.code[1]
        if g != current:
            current = g
            out += [f"## G{g}xx — {groups[g]}", "", "| code | title | severity |", "|---|---|---|"]
            out += [f"| [{x.code}](#{x.code.lower()}) | {x.title.replace('|', '/')} | {x.severity} |"
                    for x in CODES.values() if x.code[1] == g]
            out += [""]
        out += [f"### {c.code}", "", f"**{c.title}** ({c.severity})", "", "Example:", "", "```", c.example, "```",
                "", f"What to do: {c.fix}", ""]
    return "\n".join(out)


if __name__ == "__main__":  # pragma: no cover
    print(errors_markdown(), end="")
