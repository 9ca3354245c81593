"""Checking an editor's documents as `gaitc check` checks files, re-using what did not change.

A check of one document loads it and everything it imports (imports resolve as on the
command line, `@rhex`/`@rise` included), with the texts of all open documents read instead
of the disk. Two memos keep a re-check after an edit to what the edit can affect:

- parsed declarations, by (shown name, first line, text): a file is cut into its top-level
  declarations and only those whose text (or first line) changed are parsed again. When
  any part has an error, the whole file is parsed as the CLI parses it, so syntax errors
  are the CLI's (the parts of a file that parses make exactly the module the whole does:
  the grammar is a sequence of independent declarations, cut between lines);
- analyses, by the checked model of the gait or transition (frozen, compared by value, spans
  included): only a declaration whose model changed, or that uses one that did, is analysed
  again. Name resolution and unit checks run on every check; they are cheap.
"""

from __future__ import annotations

import re
from collections import OrderedDict
from collections.abc import Callable, Hashable, Mapping
from dataclasses import dataclass
from itertools import pairwise
from pathlib import Path
from typing import Generic, TypeVar

from .. import ast
from ..analysis import Analysis, GaitAnalysis, analyse
from ..api import Result
from ..check import build
from ..errors import Diagnostic, GaitError
from ..loader import load
from ..parse import parse_text

PARSE_MEMO = 4096  # parsed declarations and files kept (an edit adds one or two)
ANALYSIS_MEMO = 4096  # analyses kept

V = TypeVar("V")


class _Memo(Generic[V]):
    """A least-recently-used memo of at most `size` values."""

    def __init__(self, size: int):
        self.size = size
        self.items: OrderedDict[Hashable, V] = OrderedDict()
        self.hits = 0
        self.misses = 0

    def get(self, key: Hashable, make: Callable[[], V]) -> V:
        try:
            value = self.items[key]
        except KeyError:
            self.misses += 1
            value = self.items[key] = make()
            if len(self.items) > self.size:
                self.items.popitem(last=False)
            return value
        self.hits += 1
        self.items.move_to_end(key)
        return value


_NOT_CODE = re.compile(r'"([^"\\\n]|\\.)*"|#[^\n]*')
_DECL_START = re.compile(r"[ \t]*(import|robot|gait|shape|transition)(?![A-Za-z0-9_])")


def declarations(text: str) -> list[tuple[int, str]]:
    """The file cut before each line that starts a top-level declaration (outside braces):
    (0-based first line, text) each; the texts joined are the file."""
    lines = text.split("\n")
    starts = [0]
    depth = 0
    for i, line in enumerate(lines):
        if depth == 0 and i > 0 and _DECL_START.match(line):
            starts.append(i)
        code = _NOT_CODE.sub("", line)
        depth = max(0, depth + code.count("{") - code.count("}"))
    starts.append(len(lines))
    return [(a, "\n".join(lines[a:b]) + ("\n" if b < len(lines) else "")) for a, b in pairwise(starts)]


@dataclass
class CheckedDocument:
    """One check of one document: its text, the run's `Result`, and the document's module
    (None when this text does not parse)."""

    path: Path
    key: str  # resolved path, the loader's key
    display: str  # the file name diagnostics carry
    text: str
    result: Result

    @property
    def module(self) -> ast.Module | None:
        lf = self.result.checked.program.files.get(self.key)
        return lf.module if lf is not None else None

    @property
    def diagnostics(self) -> list[Diagnostic]:
        return self.result.diagnostics


class Session:
    """What the server keeps between checks: the memos."""

    def __init__(self) -> None:
        self.parsed: _Memo[ast.Module | GaitError] = _Memo(PARSE_MEMO)
        self.analysed: _Memo[Analysis] = _Memo(ANALYSIS_MEMO)

    def parse(self, text: str, display: str) -> ast.Module:
        """`parse_text`, declaration by declaration, memoised (its syntax errors too)."""
        parts = declarations(text)
        modules = []
        for first_line, part in parts if len(parts) > 1 else ():
            m = self._parse_memo(display, first_line, part)
            if isinstance(m, GaitError):
                break
            modules.append(m)
        else:
            if modules:
                return ast.Module(display, tuple(i for m in modules for i in m.imports),
                                  tuple(d for m in modules for d in m.decls))
        out = self._parse_memo(display, 0, text)
        if isinstance(out, GaitError):
            raise GaitError(out.diagnostics)
        return out

    def _parse_memo(self, display: str, first_line: int, text: str) -> ast.Module | GaitError:
        def make() -> ast.Module | GaitError:
            try:  # blank lines before the part: its spans are the lines of the file
                return parse_text("\n" * first_line + text, display)
            except GaitError as e:
                return e

        return self.parsed.get((display, first_line, text), make)

    def check(self, path: Path, text: str, unsaved: Mapping[str, str] | None = None) -> CheckedDocument:
        """Check `text` as the file `path`, with `unsaved` (resolved path -> text: the other
        open documents) read instead of the disk."""
        key = str(path.resolve())
        buffers = dict(unsaved or {})
        buffers[key] = text
        display = str(path)
        program = load([display], unsaved=buffers, parse=self.parse)
        checked = build(program)
        res = Result(checked)
        gaits: dict[str, GaitAnalysis] = {}
        for name, g in checked.gaits.items():
            a = self.analysed.get(("gait", g), lambda g=g: analyse(g))  # type: ignore[misc]
            assert isinstance(a, GaitAnalysis)
            gaits[name] = a
        res.analyses.update(gaits)
        if checked.transitions:
            from ..timeline import analyse_transition

            for name, t in checked.transitions.items():
                # a transition's model holds its two gaits' models: equal models, equal analyses
                res.analyses[name] = self.analysed.get(("transition", t),
                                                       lambda t=t: analyse_transition(t, gaits))  # type: ignore[misc]
        for root in program.roots:
            for name in checked.declared_in(root):
                if name in res.analyses and name not in res.reported:
                    res.reported.append(name)
        return CheckedDocument(path, key, display, text, res)
