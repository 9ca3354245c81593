"""A reader of boost's INFO format (`boost::property_tree::read_info`) that keeps locations.

It follows boost's own reader (`info_parser_read.hpp`) line by line, so a file reads here
as it reads in OCS2:

- a line holds `KEY [DATA] [{]`, or `{` / `}` alone; `;` starts a comment to the end of the
  line (outside quotes);
- a key or a value is a quoted string `"…"` (backslash escapes, a trailing `\\` continues
  the value with the next line's string) or a word: every character up to whitespace or
  `;`. Braces glued to a word are part of it, as in boost (`0.5}` is the value `0.5}`);
- `{` opens the children of the last key (on its line or a later one), `}` closes them;
- `#include "FILE"` at the start of a line reads FILE (relative to the current folder, as
  boost's `std::ifstream` does; here: relative to the including file) into the current
  block.

Every key and value keeps its `Span`, so the OCS2 bridge can point at the entry it means.
Malformed input raises `InfoError` with one located diagnostic.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from .. import codes
from ..errors import Diagnostic, Span, diag

MAX_INCLUDE_DEPTH = 100  # boost's limit ("include depth too large, probably recursive include")
_ESCAPES = {"0": "\0", "a": "\a", "b": "\b", "f": "\f", "n": "\n", "r": "\r", "t": "\t", "v": "\v",
            '"': '"', "'": "'", "\\": "\\"}


class InfoError(Exception):
    """A malformed INFO file: `diagnostic` says where and why."""

    def __init__(self, diagnostic: Diagnostic, sources: dict[str, str]):
        super().__init__(diagnostic.message)
        self.diagnostic = diagnostic
        self.sources = sources


@dataclass
class Node:
    """One key of the tree, with its value (boost's "data", "" when absent) and children in
    file order. `key_span` covers the key as written, `value_span` its value (None without)."""

    key: str
    value: str
    key_span: Span
    value_span: Span | None = None
    children: list[Node] = field(default_factory=list)
    close_span: Span | None = None  # the `}` ending the children, when they were braced

    @property
    def span(self) -> Span:
        """The value's span when there is one, else the key's."""
        return self.value_span or self.key_span

    def all(self, key: str) -> list[Node]:
        """Every child named `key`, in file order."""
        return [c for c in self.children if c.key == key]

    def first(self, key: str) -> Node | None:
        """The child boost's `get_child(key)` returns: the first of that name."""
        for c in self.children:
            if c.key == key:
                return c
        return None


@dataclass
class InfoFile:
    root: Node
    sources: dict[str, str]  # file name -> text, for every file read (includes too)


def read_info(path: str | Path, *, name: str | None = None) -> InfoFile:
    """Read the INFO file at `path`; its spans carry `name` (default: the path as given)."""
    sources: dict[str, str] = {}
    shown = name or str(path)
    text = _read_text(Path(path), shown, None, sources)
    root = Node("", "", Span(shown, 1, 1, 1, 1))
    _Reader(sources).read(text, shown, Path(path).parent, root, 0)
    return InfoFile(root, sources)


def parse_info(text: str, name: str = "<string>") -> InfoFile:
    """Read INFO text (no `#include`: it has no folder to read from)."""
    sources = {name: text}
    root = Node("", "", Span(name, 1, 1, 1, 1))
    _Reader(sources).read(text, name, None, root, 0)
    return InfoFile(root, sources)


def _read_text(path: Path, shown: str, at: Span | None, sources: dict[str, str]) -> str:
    try:
        data = path.read_bytes()
    except OSError as e:
        raise InfoError(diag(codes.INFO_UNREADABLE, f"cannot read {shown}: {e.strerror or e}", at,
                             "give a readable INFO file (OCS2's gait.info)"), sources) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InfoError(diag(codes.INFO_UNREADABLE, f"{shown} is not valid UTF-8 (byte {e.start})", at,
                             "save the file as UTF-8"), sources) from None
    sources[shown] = text
    return text


class _Reader:
    def __init__(self, sources: dict[str, str]):
        self.sources = sources
        self.glued: list[tuple[Span, str]] = []  # words with a brace in them (boost keeps it in the word)

    def fail(self, message: str, span: Span, hint: str, code=None) -> InfoError:
        return InfoError(diag(code or codes.INFO_SYNTAX, message, span, hint), self.sources)

    def read(self, text: str, file: str, folder: Path | None, root: Node, depth: int) -> None:  # noqa: C901  (boost's reader is one state machine; kept as one, it reads beside boost's)
        stack: list[tuple[Node, Span | None]] = [(root, None)]  # (block, where its `{` is)
        last: Node | None = None  # the key a `{` or a value would belong to
        expecting_value = False
        continuing = False  # a quoted value ended with `\`: the next line continues it
        lineno = 0
        for lineno, line in enumerate(text.split("\n"), 1):
            line = line.removesuffix("\r")
            i = _skip(line, 0)
            if i < len(line) and line[i] == "#" and not continuing:
                self.directive(line, i, lineno, file, folder, stack[-1][0], depth)
                continue
            while True:
                i = _skip(line, i)
                if i >= len(line) or line[i] == ";":
                    if expecting_value:
                        expecting_value = False
                    break
                at = Span(file, lineno, i + 1, lineno, i + 2)
                if continuing:
                    assert last is not None
                    if line[i] != '"':
                        raise self.fail('expected a quoted string continuing the value (the line before ended '
                                        'with `\\`)', at, 'start the line with `"`, or remove the `\\`')
                    s, i, continuing = self.string(line, i, lineno, file, allow_continue=True)
                    last.value += s
                    assert last.value_span is not None
                    last.value_span = Span(file, last.value_span.line, last.value_span.column, lineno, i + 1)
                    continue
                ch = line[i]
                if ch == "{":
                    if last is None:
                        raise self.fail("`{` without a key before it", at, "write the key the block belongs to "
                                        "before `{` (as `trot {`)")
                    stack.append((last, at))
                    last = None
                    expecting_value = False
                    i += 1
                elif ch == "}":
                    if len(stack) <= 1:
                        raise self.fail("`}` closes no block", at, "delete it, or open its block with `{`")
                    node, _ = stack.pop()
                    node.close_span = at
                    last = None
                    expecting_value = False
                    i += 1
                elif expecting_value:
                    assert last is not None
                    start = i
                    if ch == '"':
                        s, i, continuing = self.string(line, i, lineno, file, allow_continue=True)
                    else:
                        s, i = self.word(line, i, lineno, file)
                    last.value = s
                    last.value_span = Span(file, lineno, start + 1, lineno, i + 1)
                    expecting_value = False
                else:
                    start = i
                    if ch == '"':
                        s, i, _ = self.string(line, i, lineno, file, allow_continue=False)
                    else:
                        s, i = self.word(line, i, lineno, file)
                    last = Node(s, "", Span(file, lineno, start + 1, lineno, i + 1))
                    stack[-1][0].children.append(last)
                    expecting_value = True
        if continuing:
            raise self.fail("the file ends after `\\`, where the value's next line was expected",
                            Span(file, lineno, 1, lineno, 2), "remove the trailing `\\`")
        if len(stack) > 1:
            node, opened = stack[-1]
            assert opened is not None
            after = (opened.line, opened.column)
            glued = [(s, w) for s, w in self.glued if s.file == file and (s.line, s.column) > after]
            if glued:  # the likely cause: a `}` that boost reads as part of a word
                at, word = glued[0]
                raise self.fail(f"the block of `{node.key}` (line {opened.line}) is never closed: `{word}` is one "
                                "word, so its `}` closes nothing", at,
                                "put a space before the `}`: in INFO files a brace glued to a word is part of it",
                                codes.INFO_UNCLOSED)
            raise self.fail(f"the block of `{node.key}` opened here is never closed", opened,
                            "close it with `}`", codes.INFO_UNCLOSED)

    def directive(self, line: str, i: int, lineno: int, file: str, folder: Path | None, block: Node,
                  depth: int) -> None:
        j = i + 1
        word, k = self.word(line, j, lineno, file) if j < len(line) else ("", j)
        at = Span(file, lineno, i + 1, lineno, max(k, i + 1) + 1)
        if word != "include":
            raise self.fail(f"unknown directive `#{word}`", at, "INFO files know one directive, "
                            '`#include "FILE"`; comments start with `;`')
        k = _skip(line, k)
        if k >= len(line) or line[k] != '"':
            raise self.fail("`#include` needs a quoted file name", at, 'write `#include "other.info"`')
        name, k, _ = self.string(line, k, lineno, file, allow_continue=False)
        if _skip(line, k) < len(line):
            raise self.fail("`#include` must end its line", Span(file, lineno, k + 1, lineno, len(line) + 1),
                            "put what follows on its own line")
        if folder is None:
            raise self.fail("`#include` in text that has no folder", at, "read the file from disk")
        if depth >= MAX_INCLUDE_DEPTH:
            raise self.fail(f"includes nested deeper than {MAX_INCLUDE_DEPTH} (a file including itself?)",
                            at, "remove the recursive `#include`")
        target = folder / name
        shown = str(target)
        text = _read_text(target, shown, at, self.sources)
        self.read(text, shown, target.parent, block, depth + 1)

    def word(self, line: str, i: int, lineno: int, file: str) -> tuple[str, int]:
        j = i
        while j < len(line) and not _is_space(line[j]) and line[j] != ";":
            j += 1
        if "{" in line[i:j] or "}" in line[i:j]:
            self.glued.append((Span(file, lineno, i + 1, lineno, j + 1), line[i:j]))
        return self.unescape(line, i, j, lineno, file), j

    def string(self, line: str, i: int, lineno: int, file: str, *, allow_continue: bool) -> tuple[str, int, bool]:
        """A quoted string from line[i] == '"'; returns (text, index after it, continues)."""
        j = i + 1
        escaped = False
        while j < len(line) and (escaped or line[j] != '"'):
            escaped = not escaped and line[j] == "\\"
            j += 1
        if j >= len(line):
            raise self.fail("this string is not closed on its line", Span(file, lineno, i + 1, lineno, len(line) + 1),
                            'close it with `"`')
        s = self.unescape(line, i + 1, j, lineno, file)
        j += 1
        k = _skip(line, j)
        if k < len(line) and line[k] == "\\":
            rest = _skip(line, k + 1)
            if not allow_continue or (rest < len(line) and line[rest] != ";"):
                raise self.fail("unexpected `\\` after a string", Span(file, lineno, k + 1, lineno, k + 2),
                                "a `\\` after a quoted value continues it on the next line, and must end its line")
            return s, rest, True
        return s, j, False

    def unescape(self, line: str, i: int, j: int, lineno: int, file: str) -> str:
        if "\\" not in line[i:j]:
            return line[i:j]
        out = []
        k = i
        while k < j:
            c = line[k]
            if c == "\\":
                k += 1
                if k >= j or line[k] not in _ESCAPES:
                    raise self.fail("unknown escape sequence" if k < j else "a character is expected after `\\`",
                                    Span(file, lineno, k, lineno, min(k, j) + 2 if k < j else k + 1),
                                    "escapes are \\0 \\a \\b \\f \\n \\r \\t \\v \\\" \\' \\\\")
                out.append(_ESCAPES[line[k]])
            else:
                out.append(c)
            k += 1
        return "".join(out)


def _skip(line: str, i: int) -> int:
    while i < len(line) and _is_space(line[i]):
        i += 1
    return i


def _is_space(c: str) -> bool:
    return c.isascii() and c.isspace()  # as boost's is_ascii_space: non-ASCII is never a separator
