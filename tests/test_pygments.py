"""The Pygments lexer (gaitdsl/pygments_lexer.py) reads .gait as the parser does.

Every bundled file and every ```gait block of the docs lexes without an error token, and each
token the parser reads (keyword, number, unit, string, name, leg id, comparison, punctuation)
and each comment gets a token type of its kind. The positions come from gaitdsl's own lexer
and parser, not from a second reading of the text, so the lexer cannot drift from the language.
The helpers here (`gait_sources`, `parser_tokens`) are shared with tests/test_textmate.py.
"""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from collections.abc import Callable, Iterator
from importlib import metadata
from pathlib import Path
from typing import NamedTuple

import pygments.lexers
import pytest
from lark.exceptions import UnexpectedInput
from pygments.token import Comment, Error, Keyword, Name, Number, Operator, Punctuation, String

from gaitdsl import parse
from gaitdsl.pygments_lexer import GaitLexer

ROOT = Path(__file__).resolve().parent.parent
DOCS = [ROOT / "README.md", ROOT / "gaits" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
_FENCE = re.compile(r"^```gait[ \t]*\n(.*?)^```", re.S | re.M)


class Source(NamedTuple):
    """One .gait text: a bundled file, or a ```gait block of a doc (named `doc.md:LINE`)."""

    name: str
    text: str


def gait_sources() -> list[Source]:
    """Every bundled .gait file, then every ```gait block of README.md, gaits/README.md and docs/."""
    files = [Source(p.relative_to(ROOT).as_posix(), p.read_text(encoding="utf-8"))
             for p in sorted((ROOT / "gaits").rglob("*.gait"))]
    blocks = []
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8") if doc.exists() else ""
        blocks += [Source(f"{doc.relative_to(ROOT).as_posix()}:{text.count(chr(10), 0, m.start()) + 1}", m.group(1))
                   for m in _FENCE.finditer(text)]
    return files + blocks


class Tok(NamedTuple):
    """A stretch of one line, 0-based columns [start, end), and what kind of text it is."""

    kind: str  # keyword number unit string comparison leg declaration name punctuation comment
    line: int
    start: int
    end: int
    text: str


_NOT_KEYWORD = frozenset({"NAME", "NUM", "LEG_INT", "STRING", "UNIT", "CMP"})
_DECLARES = frozenset({"ROBOT", "GAIT", "TRANSITION", "JOINT", "GROUP"})


def _lark_tokens(text: str) -> tuple[list, bool]:
    """The tokens as the parser reads them (its contextual lexer); for a fragment that does not
    parse on its own (a few lines of a gait in the README), the plain lexer's tokens."""
    interactive = parse.parser().parse_interactive(text)
    try:
        toks = list(interactive.iter_parse())
        interactive.feed_eof()
        return toks, True
    except UnexpectedInput:
        return list(parse.parser().lex(text)), False


def _kinds(toks: list) -> Iterator[str]:
    """What each token is, from its type and the tokens before it (as the grammar places it)."""
    depth, block, prev, in_group = 0, "", "", False
    for i, t in enumerate(toks):
        kind, value = t.type, str(t)
        if kind not in _NOT_KEYWORD and value in parse.KEYWORDS:
            in_group = False
            yield "keyword"
        elif kind == "NUM" or (kind == "SLASH" and prev == "NUM"):
            yield "number"
        elif kind == "SIM":  # a pattern terminal (it reserves no word), a keyword where it stands
            yield "keyword"
        elif kind in ("UNIT", "KG"):
            yield "unit"
        elif kind == "STRING":
            yield "string"
        elif kind == "CMP":
            yield "comparison"
        elif kind in ("NAME", "LEG_INT") and (prev == "LEG" or in_group):
            yield "declaration" if prev == "LEG" and block == "robot" else "leg"
        elif kind == "NAME" and (prev in _DECLARES or (prev == "SHAPE" and depth == 0)):
            in_group = prev == "GROUP"
            yield "declaration"
        elif kind in ("NAME", "LEG_INT"):
            yield "name"
        else:
            if kind == "EQUAL" and i >= 2 and toks[i - 2].type == "GROUP":
                in_group = True
            elif kind != "EQUAL":
                in_group = False
            yield "punctuation"
        if kind in ("ROBOT", "GAIT", "TRANSITION") and depth == 0:
            block = value
        depth += {"LBRACE": 1, "RBRACE": -1}.get(kind, 0)
        prev = kind


def parser_tokens(text: str) -> tuple[list[Tok], bool]:
    """Every token gaitdsl reads in `text`, and every comment, each with its kind; and whether
    the text parsed as a whole file (else the kinds are the plain lexer's: keywords, numbers,
    strings and comments are still right, names and leg ids may be told apart less finely)."""
    toks, whole = _lark_tokens(text)
    out = [Tok(kind, t.line, t.column - 1, t.end_column - 1, str(t))
           for t, kind in zip(toks, _kinds(toks), strict=True)]
    strings: dict[int, list[tuple[int, int]]] = {}
    for t in out:
        if t.kind == "string":
            strings.setdefault(t.line, []).append((t.start, t.end))
    for n, line in enumerate(text.split("\n"), 1):
        for m in re.finditer("#", line):
            if not any(a <= m.start() < b for a, b in strings.get(n, [])):
                out.append(Tok("comment", n, m.start(), len(line.rstrip()), line[m.start():].rstrip()))
                break
    return out, whole


SOURCES = gait_sources()
# forms the bundled files do not use: several items on a line, glued units, escapes, names as
# leg ids, keyframes over lines, every setting of a transition
DENSE = Source("dense.gait", r"""robot r{leg fl "a \"b\" #x" at(0.2,-0.1)m leg 01 at (0,0) cm
  joint hip limited(-60deg, 60 deg) max speed 1e3 deg/s joint knee rotary  # c
  group left = fl 01 valid when not (stance >= 1 and margin > 1/100 m) or always
  stance pause forbidden com at (0, 0) m}
shape s1 = keyframes cubic { stance 0: 10 deg flight 1/2: -10 deg
  stance 1: 10 deg }
shape s2 = s1
gait g on r { period 500 ms offset 0 .5 duty 0.5 0.6 stride 1 2 cm
  leg fl offset 1/3 leg 01 stride 2 cm shape hip = s2 shape knee = buehler(sweep 1 rad, center 0 rad)
  valid when stance(left) >= 1 }
gait h on r { frequency 2 Hz offset 0 0.5 duty 0.7 shape hip = s1 shape knee = s1 }
transition t on r { from g at 0 to h at 1/2 target period 1 s
  leg fl flight 0 s -> 0.2 s leg 01 pause 0.1 s -> 0.1 s end 1 s }
""")


def test_sources_are_found_and_the_bundled_ones_parse():
    names = [s.name for s in SOURCES]
    assert sum(n.endswith(".gait") for n in names) >= 300, "the bundled libraries"
    assert sum(n.startswith("docs/language.md:") for n in names) >= 8
    assert any(n.startswith("README.md:") for n in names), "the README's ```gait blocks"
    assert parser_tokens(DENSE.text)[1]
    for s in SOURCES:
        if s.name.endswith(".gait") or s.name.startswith("docs/language.md:"):
            assert parser_tokens(s.text)[1], f"{s.name} does not parse"


def test_parser_tokens_tell_the_kinds_apart():
    text = ('robot r { leg 1 "a" at (0, 1/2) m  # x\n group left = 1 fl\n joint hip rotary }\n'
            'shape w = buehler(sweep 40 deg)\ngait g on r { shape hip = w  leg 1 duty 0.5 '
            'valid when stance(left) >= 1 }\n')
    toks, whole = parser_tokens(text)
    assert whole
    kinds = {(t.text, t.kind) for t in toks}
    assert {("robot", "keyword"), ("r", "declaration"), ("1", "declaration"), ('"a"', "string"),
            ("/", "number"), ("m", "unit"), ("# x", "comment"), ("left", "declaration"), ("fl", "leg"),
            ("hip", "declaration"), ("rotary", "keyword"), ("w", "declaration"), ("sweep", "name"),
            ("deg", "unit"), ("g", "declaration"), (">=", "comparison"), ("{", "punctuation")} <= kinds
    gait_line = [t for t in toks if t.line == 5]
    assert [t.kind for t in gait_line if t.text in ("hip", "w")] == ["name", "name"], "references, not declarations"
    assert [t.kind for t in gait_line if t.text == "1"] == ["leg", "number"]  # leg 1 …, stance(left) >= 1


# ---------------------------------------------------------------- the lexer


def _pygments_types(text: str) -> dict[tuple[int, int], object]:
    """The Pygments token type of every character, by (1-based line, 0-based column)."""
    types: dict[tuple[int, int], object] = {}
    line_starts = [0] + [m.end() for m in re.finditer("\n", text)]
    line = 0
    for index, ttype, value in GaitLexer().get_tokens_unprocessed(text):
        for k, ch in enumerate(value):
            at = index + k
            while line + 1 < len(line_starts) and line_starts[line + 1] <= at:
                line += 1
            if ch != "\n":
                types[(line + 1, at - line_starts[line])] = ttype
    return types


PYGMENTS_KINDS: dict[str, Callable[[object], bool]] = {
    "keyword": lambda t: t in Keyword and t not in Keyword.Type,
    "number": lambda t: t in Number,
    "unit": lambda t: t in Keyword.Type,
    "string": lambda t: t in String,
    "comparison": lambda t: t in Operator,
    "leg": lambda t: t in Name.Constant,
    "declaration": lambda t: t in Name and t is not Name,
    "name": lambda t: t in Name and t is not Name,  # the bare Name is the fallback: no bundled name needs it
    "punctuation": lambda t: t in Punctuation or t in Operator,
    "comment": lambda t: t in Comment,
}
FRAGMENT_KINDS = ("keyword", "number", "unit", "string", "comment", "comparison")


def _mismatches(source: Source) -> list[str]:
    types = _pygments_types(source.text)
    bad = [f"{source.name}:{line}:{col + 1}: error token"
           for (line, col), t in types.items() if t in Error]
    toks, whole = parser_tokens(source.text)
    for t in toks:
        if not whole and t.kind not in FRAGMENT_KINDS:
            continue
        got = {types.get((t.line, c)) for c in range(t.start, t.end)}
        if not all(PYGMENTS_KINDS[t.kind](g) for g in got):
            bad.append(f"{source.name}:{t.line}:{t.start + 1}: {t.kind} {t.text!r} lexed as {sorted(map(str, got))}")
    return bad


def test_every_bundled_file_and_doc_block_lexes_as_the_parser_reads_it():
    bad = [m for s in (*SOURCES, DENSE) for m in _mismatches(s)]
    assert not bad, f"{len(bad)} mismatches, e.g.\n" + "\n".join(bad[:20])


@pytest.mark.parametrize("text,kinds", [
    ("offset 1/3 2.5e-3 .5 -0.175", [("1/3", Number), ("2.5e-3", Number), (".5", Number), ("-0.175", Number)]),
    ("max speed 30 rad/s", [("30", Number), ("rad/s", Keyword.Type)]),
    ("period 12ms", [("12", Number), ("ms", Keyword.Type)]),
    ('import "@rhex/a\\"b.gait"', [("import", Keyword.Namespace), ('\\"', String.Escape)]),
    ("leg 1 stance 0 -> 0.2, 0.5 -> 0.7", [("1", Name.Constant), ("stance", Keyword), ("->", Operator),
                                           (",", Punctuation)]),
    ("offset 0.62 + 0.05 - 0.01", [("+", Operator), ("-", Operator), ("0.05", Number)]),
    ("offset 0.5 stride 1 s", [("stride", Keyword), ("s", Keyword.Type)]),
])
def test_lexer_reads_each_form(text, kinds):
    toks = [(v, t) for _, t, v in GaitLexer().get_tokens_unprocessed(f"gait g on r {{\n{text}\n}}\n")]
    assert all(t not in Error for _, t in toks), toks
    for value, ttype in kinds:
        assert (value, ttype) in toks, (value, toks)


def test_keyword_and_unit_lists_are_the_languages():
    from gaitdsl import pygments_lexer

    assert len(pygments_lexer.KEYWORDS) == len(set(pygments_lexer.KEYWORDS))
    assert set(pygments_lexer.KEYWORDS) == parse.KEYWORDS
    assert sorted(pygments_lexer.UNITS) == sorted(parse.UNITS)


def _declared_entry_point() -> str:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    return project["entry-points"]["pygments.lexers"]["gait"]


def test_entry_point_names_the_lexer():
    target = _declared_entry_point()
    assert metadata.EntryPoint("gait", target, "pygments.lexers").load() is GaitLexer
    assert GaitLexer.aliases == ["gait"] and GaitLexer.filenames == ["*.gait"] and GaitLexer.name == "gait"


def test_pygments_finds_the_lexer_through_the_declared_entry_point(tmp_path, monkeypatch):
    """Pygments' own plugin lookup, on a distribution that declares what pyproject.toml does
    (the one installed here may predate the entry point: see the next test)."""
    info = tmp_path / "gaitdsl_entry_point_probe-0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: gaitdsl-entry-point-probe\nVersion: 0\n",
                                   encoding="utf-8")
    (info / "entry_points.txt").write_text(f"[pygments.lexers]\ngait = {_declared_entry_point()}\n", encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert isinstance(pygments.lexers.get_lexer_by_name("gait"), GaitLexer)
    assert isinstance(pygments.lexers.get_lexer_for_filename("walk.gait"), GaitLexer)


def test_installed_entry_point_finds_the_lexer():
    installed = [e for e in metadata.entry_points(group="pygments.lexers") if e.name == "gait"]
    if not installed:
        pytest.skip("the installed gaitdsl predates the pygments.lexers entry point (reinstall it to register it)")
    assert installed[0].value == _declared_entry_point()
    assert isinstance(pygments.lexers.get_lexer_by_name("gait"), GaitLexer)


def test_gaitc_does_not_import_pygments():
    """Pygments is only the docs' concern: gaitc's own start-up and checks never load it."""
    probe = ("import sys, gaitdsl, gaitdsl.api, gaitdsl.cli; gaitdsl.check(['@rhex/tripod.gait']); "
             "print(sorted(m for m in sys.modules if m.split('.')[0] == 'pygments'))")
    r = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"
