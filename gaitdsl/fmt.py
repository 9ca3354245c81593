"""`gaitc fmt`: the canonical layout of a `.gait` file (docs/language.md, "Formatting").

The formatter works on lark's parse tree of the grammar with every token kept, so a rule it
knows nothing about still formats sanely: its tokens joined by single spaces, no space
before `,` `)` `:` or after `(`. What it knows on top of that:

- a braced block (`robot … { … }`, `keyframes linear { … }`) puts its items one per line,
  indented by 4 spaces; a block inside a setting (keyframes) keeps the author's grouping of
  items on lines, and stays on one line if it was written on one;
- a number (`0.63`, `1/3`) is one cell, written exactly as in the source, and a unit after
  it stays with it;
- consecutive one-line items of the same shape (the legs of a robot, `offset`/`duty` lists,
  per-leg settings, one-line keyframe shapes) are aligned as a table;
- comments stay where they were: own-line comments before the line they preceded, trailing
  comments after their line, consecutive trailing comments aligned; a run of blank lines
  becomes one.

Comments are ignored by the grammar, so they are read from the text between tokens.
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Iterator, NamedTuple

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedInput

from .errors import Collector, Diagnostic, GaitError, UsageError

__all__ = ["FileFormat", "FormatResult", "format_files", "format_source"]

INDENT = "    "
KEY_GAP = "   "  # between items sharing a line (keyframes): `stance 0: -30 deg   stance 1: 30 deg`
MAX_ALIGNED_CELL = 30  # a longer cell (a long exact fraction) is not padded into a table
_COMMENT = re.compile(r"#[^\n]*")
_GLUE_BEFORE = frozenset({",", ")", ":", "]"})
_CALLS = frozenset({"buehler", "limited", "stance"})  # words whose `(` follows without a space
_PLAIN_TYPES = frozenset({"NAME", "LEG_INT", "STRING", "NUM", "UNIT", "CMP"})


@dataclass
class FormatResult:
    """The formatted text (None when the source does not parse) and why it did not parse."""

    text: str | None
    diagnostics: list[Diagnostic] = field(default_factory=list)


@lru_cache(maxsize=1)
def _parser() -> Lark:
    """The language's parser, keeping every token (keywords and punctuation too)."""
    from .parse import _KeywordBoundary
    from .resources import grammar_file

    return Lark(grammar_file().read_text(encoding="utf-8"), parser="lalr", lexer="contextual",
                keep_all_tokens=True, maybe_placeholders=False, postlex=_KeywordBoundary(), cache=True)


def format_source(text: str, *, source: str = "<text>") -> FormatResult:
    """Format one file's text; never prints. Diagnostics (and text None) only when it does not
    parse: they are the same located diagnostics as `gaitc check` gives."""
    from .parse import _GluedKeyword, parse_text

    try:
        tree = _parser().parse(text)
    except (UnexpectedInput, _GluedKeyword):
        try:
            parse_text(text, source)
        except GaitError as e:
            return FormatResult(None, list(e.diagnostics))
        raise  # pragma: no cover - the two parsers share one grammar
    return FormatResult(format_tree(tree, text))


@dataclass
class FileFormat:
    """One file of `format_files`: its text as read (None if unreadable) and its formatting."""

    path: Path
    display: str
    before: str | None
    result: FormatResult

    @property
    def changed(self) -> bool:
        return self.result.text is not None and self.result.text != self.before


def format_files(paths: list[str]) -> list[FileFormat]:
    """Format the named files and every `.gait` file under the named folders (nothing is
    written). Raises UsageError for a path that does not exist or names a bundled library."""
    from .loader import _read, expand_paths

    for p in paths:
        if p.startswith("@"):
            raise UsageError(f"{p}: bundled libraries are not formatted in place (they ship formatted); "
                             "to format a copy, give its path, e.g. `gaitc fmt my_gaits/`")
    out = []
    for path, display in expand_paths(paths):
        col = Collector()
        text = _read(path, display, None, col)
        result = format_source(text, source=display) if text is not None else FormatResult(None, col.items)
        out.append(FileFormat(path, display, text, result))
    return out


# ----------------------------------------------------------------- comments


class _Comment(NamedTuple):
    text: str
    pos: int
    blank: bool  # an empty line before it in the source


@dataclass
class _Source:
    """The tokens of the tree in order, and the comments between them."""

    tokens: list[Token]
    index: dict[int, int]  # a token's start_pos -> its index in `tokens`
    leading: dict[int, list[_Comment]]  # own-line comments before token i (len(tokens): end of file)
    trailing: dict[int, list[_Comment]]  # comments on the line of token i, after it
    blank: dict[int, bool]  # an empty line before token i
    comment_pos: list[int]


def _tokens(node: Tree | Token) -> list[Token]:
    """Every token under a node, in order; iterative (lark's `scan_values` recurses, and a
    long `and` chain is as deep as it is long)."""
    out: list[Token] = []
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, Token):
            out.append(n)
        else:
            stack.extend(reversed(n.children))
    return out


def _read_source(tree: Tree, text: str) -> _Source:
    tokens = _tokens(tree)
    src = _Source(tokens, {t.start_pos or 0: i for i, t in enumerate(tokens)}, {}, {}, {}, [])
    prev_end, prev_line = 0, 0  # the end of the previous token or comment, and its (last) line
    for i in range(len(tokens) + 1):
        start = tokens[i].start_pos or 0 if i < len(tokens) else len(text)
        for m in _COMMENT.finditer(text, prev_end, start):
            line = max(prev_line, 1) + text.count("\n", prev_end, m.start())
            c = _Comment(m.group(0).rstrip(), m.start(), prev_line > 0 and line - prev_line >= 2)
            src.comment_pos.append(m.start())
            if i > 0 and "\n" not in text[prev_end:m.start()] and prev_line == line:
                src.trailing.setdefault(i - 1, []).append(c)
            else:
                src.leading.setdefault(i, []).append(c)
            prev_end, prev_line = m.end(), line
        if i < len(tokens):
            tok = tokens[i]
            src.blank[i] = prev_line > 0 and (tok.line or 0) - prev_line >= 2
            prev_end, prev_line = tok.end_pos or 0, tok.end_line or 0
    return src


# ----------------------------------------------------------------- lines of cells


class _Piece(NamedTuple):
    """A token, or a whole number `p/q`, as written."""

    text: str
    kind: str  # for alignment: N number, U unit, I name or leg id, S string, K keyword, else itself
    tokens: tuple[int, ...]


class _Word(NamedTuple):
    """Pieces written together, separated from the next word by spaces: `(0.20,`, `30 deg`."""

    text: str
    kind: tuple[str, ...]
    gap: str  # what separates it from the word before (when not aligned)
    number_at: int  # where its number starts (after a `(`), -1 if it does not start with one


@dataclass
class _Line:
    depth: int
    words: list[_Word] = field(default_factory=list)
    tokens: list[int] = field(default_factory=list)
    opens: bool = False  # ends with the `{` of a block written over several lines
    closes: bool = False  # starts with a block's `}`
    pieces: list[_Piece] = field(default_factory=list)
    gaps: list[str] = field(default_factory=list)  # before each piece: "", " " (in a word) or a word gap
    text: str = ""
    comment: str | None = None
    leading: list[_Comment] = field(default_factory=list)
    blank: bool = False

    def _called(self, prev: _Piece) -> bool:
        """Whether `prev` names a family, whose `(` follows it without a space: `family f(`,
        `gait g = f(`."""
        before = self.pieces[-2].text if len(self.pieces) >= 2 else None
        return prev.text.isidentifier() and before in ("family", "=")

    def add(self, piece: _Piece, gap: str | None = None) -> None:
        """Add a piece; `gap` forces the separation before it (items on one line)."""
        if not self.pieces:
            sep = ""
        elif gap is not None:
            sep = gap
        else:
            prev = self.pieces[-1]
            if (piece.text in _GLUE_BEFORE or prev.text in ("(", "[") or (piece.text == "(" and prev.text in _CALLS)
                    or piece.text == "(" and self._called(prev)):
                sep = ""
            elif piece.kind == "U" and prev.kind == "N":
                sep = "\0"  # a number's unit: one space, inside the word
            else:
                sep = " "
        self.pieces.append(piece)
        self.gaps.append(sep)
        self.tokens.extend(piece.tokens)

    def make_words(self) -> None:
        words: list[_Word] = []
        text, gap, number_at = "", "", -1
        kind: list[str] = []
        for piece, sep in zip(self.pieces, self.gaps, strict=True):
            if sep in ("", "\0") and kind:
                text += "" if sep == "" else " "
            else:
                if kind:
                    words.append(_Word(text, tuple(kind), gap, number_at))
                text, kind, gap, number_at = "", [], sep, -1
            if piece.kind == "N" and number_at < 0 and all(k == "(" for k in kind):
                number_at = len(text)
            text += piece.text
            kind.append(piece.kind)
        if kind:
            words.append(_Word(text, tuple(kind), gap, number_at))
        self.words = words

    @property
    def key(self) -> tuple | None:
        """Lines with equal keys are aligned as a table when they follow each other."""
        if self.opens or self.closes or len(self.words) < 2:
            return None
        return (self.depth, tuple((w.kind, w.gap) for w in self.words))


def _kind(tok: Token) -> str:
    if tok.type in ("NAME", "LEG_INT"):
        return "I"
    if tok.type in ("STRING", "UNIT", "NUM"):
        return {"STRING": "S", "UNIT": "U", "NUM": "N"}[tok.type]
    if tok.type not in _PLAIN_TYPES and str(tok).isidentifier():
        return "K"
    return str(tok)


class _Mark(NamedTuple):
    what: str  # "open", "items" or "close"
    block: Tree
    token: Token | None = None
    items: tuple = ()


def _is_block(t: Tree) -> bool:
    kids = t.children
    return any(isinstance(k, Token) and k == "{" for k in kids) and any(isinstance(k, Token) and k == "}" for k in kids)


def _events(node: Tree | Token) -> Iterator[_Piece | _Mark]:
    """The pieces of a node in order, with its blocks marked; iterative, so a long `and`
    chain (left-nested by the parser) cannot exhaust the stack."""
    stack: list[Iterator] = [iter([node])]
    while stack:
        child = next(stack[-1], None)
        if child is None:
            stack.pop()
        elif isinstance(child, _Mark):
            yield child
        elif isinstance(child, Token):
            yield _Piece(str(child), _kind(child), (child.start_pos or 0,))
        elif child.data == "number":
            toks = [t for t in child.children if isinstance(t, Token)]
            yield _Piece("".join(map(str, toks)), "N", tuple(t.start_pos or 0 for t in toks))
        elif _is_block(child):
            kids = child.children
            i = next(n for n, k in enumerate(kids) if isinstance(k, Token) and k == "{")
            j = max(n for n, k in enumerate(kids) if isinstance(k, Token) and k == "}")
            # (the commas a keyframes block may have between its keyframes go: one per line, or a gap)
            items = tuple(k for k in kids[i + 1:j] if not (isinstance(k, Token) and k == ","))
            marks = [_Mark("open", child, kids[i]), _Mark("items", child, items=items),
                     _Mark("close", child, kids[j])]
            stack.append(iter([*kids[:i], *marks, *kids[j + 1:]]))
        else:
            stack.append(iter(child.children))


class _Layout:
    """Builds the output lines of a tree, one item at a time."""

    def __init__(self, src: _Source):
        self.src = src
        self.lines: list[_Line] = []
        self.cur = _Line(0)

    def finish(self) -> None:
        if self.cur.pieces:
            self.lines.append(self.cur)
        self.cur = _Line(self.cur.depth)

    def item(self, node: Tree | Token, depth: int) -> None:
        """One item (a declaration, a setting) from the start of a line."""
        inline: list[bool] = []  # per open block: written on one line
        for ev in _events(node):
            if isinstance(ev, _Piece):
                self.cur.add(ev)
                continue
            if ev.what == "open":
                assert ev.token is not None
                # the item's own block (robot, gait) is never on one line; a block inside
                # a setting (keyframes) stays on one if it was written on one
                one_line = ev.block is not node and self._one_line(ev.block)
                inline.append(one_line)
                self.cur.add(_Piece("{", "{", (ev.token.start_pos or 0,)))
                if not one_line:
                    self.cur.opens = True
                    self.finish()
            elif ev.what == "items":
                if inline[-1]:
                    for n, it in enumerate(ev.items):
                        self._inline_item(it, first=n == 0)
                else:
                    self._block_items(ev.items, depth + 1, grouped=ev.block is not node)
            else:
                assert ev.token is not None
                if not inline.pop():
                    self.cur = _Line(depth, closes=True)
                self.cur.add(_Piece("}", "}", (ev.token.start_pos or 0,)))

    def _inline_item(self, it, first: bool) -> None:
        gap = None if first else KEY_GAP
        for ev in _events(it):
            if isinstance(ev, _Piece):
                self.cur.add(ev, gap)
                gap = None
            elif ev.what == "items":  # a block in a one-line block is itself on that line
                for n, sub in enumerate(ev.items):
                    self._inline_item(sub, first=n == 0)
            else:
                assert ev.token is not None
                self.cur.add(_Piece(str(ev.token), str(ev.token), (ev.token.start_pos or 0,)), gap)
                gap = None

    def _block_items(self, items, depth: int, grouped: bool) -> None:
        """A block's items, one per line; when `grouped` (keyframes) items that shared a
        line in the source share one here."""
        last_line = -1
        for it in items:
            first, end = self._extent(it)
            if grouped and first == last_line and self.lines and not self.cur.pieces:
                self.cur = self.lines.pop()
                self._inline_item(it, first=False)
            else:
                self.cur = _Line(depth)
                self.item(it, depth)
            self.finish()
            last_line = end

    def _extent(self, node) -> tuple[int, int]:
        toks = _tokens(node)
        return min(t.line or 0 for t in toks), max(t.end_line or 0 for t in toks)

    def _one_line(self, block: Tree) -> bool:
        toks = [k for k in block.children if isinstance(k, Token)]
        opened = next(t for t in toks if t == "{")
        closed = [t for t in toks if t == "}"][-1]
        if opened.line != closed.line:
            return False
        # no comment inside it (the comments' offsets are in order)
        return bisect.bisect_right(self.src.comment_pos, opened.start_pos or 0) \
            == bisect.bisect_left(self.src.comment_pos, closed.end_pos or 0)


def format_tree(tree: Tree, text: str) -> str:
    """The canonical text of a parse tree (of the grammar, all tokens kept) of `text`."""
    src = _read_source(tree, text)
    layout = _Layout(src)
    for child in tree.children:
        layout.cur = _Line(0)
        layout.item(child, 0)
        layout.finish()
    lines = layout.lines
    for line in lines:
        line.make_words()
    _attach_comments(lines, src)
    _align_tables(lines)
    return _render(lines, src)


def _attach_comments(lines: list[_Line], src: _Source) -> None:
    for line in lines:
        idx = [src.index[p] for p in line.tokens]
        first = idx[0]
        line.blank = src.blank.get(first, False)
        for n, i in enumerate(idx):
            for c in src.leading.get(i, []):
                line.leading.append(c if n == 0 else c._replace(blank=False))  # moved up: no blank
        trailing = [c for i in idx for c in src.trailing.get(i, [])]
        if trailing:
            line.leading.extend(c._replace(blank=False) for c in trailing[:-1])
            line.comment = trailing[-1].text


def _align_tables(lines: list[_Line]) -> None:
    """Each line's text; runs of lines with the same key are padded into columns."""
    run: list[_Line] = []
    for line in [*lines, None]:
        if line is not None and run and line.key is not None and line.key == run[-1].key and not line.blank \
                and not line.leading:
            run.append(line)
            continue
        if run:
            _columns(run)
        run = [line] if line is not None else []


def _columns(run: list[_Line]) -> None:
    words = [line.words for line in run]
    aligned = len(run) > 1 and all(len(w.text) <= MAX_ALIGNED_CELL for ws in words for w in ws)
    if not aligned:
        for line in run:
            line.text = "".join(w.gap + w.text for w in line.words)
        return
    texts: list[list[str]] = [[] for _ in run]
    for col in range(len(words[0])):
        cells = [ws[col] for ws in words]
        signed = any(c.number_at >= 0 and c.text[c.number_at] in "+-" for c in cells)
        for t, c in zip(texts, cells, strict=True):
            s = c.text
            if signed and c.number_at >= 0 and s[c.number_at] not in "+-":
                s = s[:c.number_at] + " " + s[c.number_at:]
            t.append(s)
        if col < len(words[0]) - 1:
            width = max(len(t[-1]) for t in texts)
            for t in texts:
                t[-1] = t[-1].ljust(width)
    for line, t in zip(run, texts, strict=True):
        line.text = "".join(w.gap + s for w, s in zip(line.words, t, strict=True))


def _render(lines: list[_Line], src: _Source) -> str:
    out: list[str] = []
    code_at: list[int] = []  # indices (in out) of lines with a trailing comment, for alignment
    comments: dict[int, tuple[int, str]] = {}  # out index -> (depth, comment)
    after_open = True

    def emit(s: str, blank: bool) -> None:
        nonlocal after_open
        if blank and out and not after_open and out[-1] != "":
            out.append("")
        out.append(s)
        after_open = False

    for line in lines:
        for c in line.leading:
            emit(INDENT * (line.depth + line.closes) + c.text, c.blank)
        code = INDENT * line.depth + line.text
        emit(code, line.blank and not line.closes)
        if line.comment is not None:
            comments[len(out) - 1] = (line.depth, line.comment)
            code_at.append(len(out) - 1)
        after_open = line.opens
    for c in src.leading.get(len(src.tokens), []):
        emit(c.text, c.blank)
    # consecutive lines (same depth) with trailing comments: the comments in one column
    group: list[int] = []
    for k in [*code_at, None]:
        if group and k is not None and k == group[-1] + 1 and comments[k][0] == comments[group[-1]][0]:
            group.append(k)
            continue
        if group:
            col = max(len(out[g]) for g in group) + 2
            for g in group:
                out[g] = out[g].ljust(col) + comments[g][1]
        group = [k] if k is not None else []
    return "".join(s + "\n" for s in out)
