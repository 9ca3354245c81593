"""The VS Code extension's TextMate grammar (editors/vscode/syntaxes/gait.tmLanguage.json),
run by the engine VS Code runs (vscode-textmate + vscode-oniguruma, under node).

Every bundled file and every ```gait block of the docs is tokenized; no character that is
not white space is left with only the root scope `source.gait` (and block `meta.*` scopes),
and each token the parser reads gets a scope of its kind: keywords a keyword scope, numbers
`constant.numeric`, units `keyword.other.unit`, strings, comments, declared names
`entity.name.*`, leg ids `…leg.gait`, comparisons and punctuation theirs. The positions come
from gaitdsl's parser (tests/test_pygments.py: `parser_tokens`).

The engine comes from npm: editors/vscode/package-lock.json pins it, and `npm ci` installs it
into editors/vscode/node_modules (git-ignored) when it is missing. Without node or npm the
tests skip.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from collections.abc import Callable
from functools import cache
from pathlib import Path

import pytest
from test_pygments import DENSE, SOURCES, Source, parser_tokens  # the shared sources and the parser's tokens

from gaitdsl import parse

ROOT = Path(__file__).resolve().parent.parent
EXT = ROOT / "editors" / "vscode"
GRAMMAR = EXT / "syntaxes" / "gait.tmLanguage.json"
ENGINE = ("vscode-textmate", "vscode-oniguruma")

NODE, NPM = shutil.which("node"), shutil.which("npm")
needs_node = pytest.mark.skipif(not (NODE and NPM), reason="node and npm are needed to run the TextMate engine")


def _install_engine() -> None:
    """`npm ci` from the committed lock file, once: later runs find node_modules."""
    if all((EXT / "node_modules" / p / "package.json").exists() for p in ENGINE):
        return
    r = subprocess.run([NPM, "ci", "--no-audit", "--no-fund"], cwd=EXT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"npm ci failed in {EXT}:\n{r.stdout}\n{r.stderr}"


@cache
def _node_flags() -> list[str]:
    """V8 reserves about 10 GB of address space for each WebAssembly memory to catch
    out-of-bounds accesses with its trap handler, which fails under a virtual-memory ulimit;
    without the handler it checks bounds in code and needs no reservation (node >= 20.15)."""
    flag = "--disable-wasm-trap-handler"
    r = subprocess.run([NODE, flag, "-e", ""], capture_output=True, timeout=60)
    return [flag] if r.returncode == 0 else []


Scopes = dict[tuple[int, int], list[str]]


def textmate_scopes(sources: list[Source]) -> dict[str, Scopes]:
    """For each source, the scope stack of every character, by (1-based line, 0-based column)."""
    _install_engine()
    payload = json.dumps({"documents": [{"name": s.name, "text": s.text} for s in sources]})
    r = subprocess.run([NODE, *_node_flags(), str(EXT / "test" / "tokenize.js"), "--json"], input=payload,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    stacks = [s.split(" ") for s in out["scopes"]]
    result = {}
    for doc in out["documents"]:
        result[doc["name"]] = {(line, c): stacks[i] for line, a, b, i in doc["tokens"] for c in range(a, b)}
    return result


@pytest.fixture(scope="module")
def scopes() -> dict[str, Scopes]:
    return textmate_scopes([*SOURCES, DENSE])


def _own(stack: list[str]) -> list[str]:
    """The scopes that say what the text is: not the root, not a block's `meta.*`."""
    return [s for s in stack if not s.startswith(("source.", "meta."))]


def _any(pattern: str) -> Callable[[list[str]], bool]:
    rx = re.compile(pattern)
    return lambda stack: any(rx.match(s) for s in _own(stack))


KEYWORD = _any(r"keyword\.(control|other(?!\.unit)|operator\.logical)\.")
KINDS: dict[str, Callable[[list[str]], bool]] = {
    "keyword": KEYWORD,
    "number": _any(r"constant\.numeric\."),
    "unit": _any(r"keyword\.other\.unit\."),
    "string": _any(r"string\.quoted\."),
    "comparison": _any(r"keyword\.operator\.comparison\."),
    "leg": _any(r"(constant\.other|entity\.name\.constant)\.leg\."),
    "declaration": _any(r"entity\.name\."),
    # `variable.other.gait` is the grammar's fallback for a name it cannot place: none of these needs it
    "name": _any(r"(entity\.name\.|variable\.(?!other\.gait$)|constant\.other\.leg\.)"),
    "punctuation": _any(r"(punctuation|keyword\.operator)\."),
    "comment": _any(r"comment\."),
}
FRAGMENT_KINDS = ("keyword", "number", "unit", "string", "comment", "comparison")


def _problems(source: Source, scoped: Scopes) -> list[str]:
    bad = []
    for n, line in enumerate(source.text.split("\n"), 1):
        for c, ch in enumerate(line):
            if not ch.isspace() and not _own(scoped.get((n, c), [])):
                bad.append(f"{source.name}:{n}:{c + 1}: {ch!r} has only {scoped.get((n, c))}")
    toks, whole = parser_tokens(source.text)
    for t in toks:
        if not whole and t.kind not in FRAGMENT_KINDS:
            continue
        for c in range(t.start, t.end):
            stack = scoped.get((t.line, c), [])
            if not KINDS[t.kind](stack):
                bad.append(f"{source.name}:{t.line}:{c + 1}: {t.kind} {t.text!r} scoped {' '.join(stack)}")
                break
    return bad


@needs_node
def test_every_bundled_file_and_doc_block_is_scoped_as_the_parser_reads_it(scopes):
    bad = [p for s in (*SOURCES, DENSE) for p in _problems(s, scopes[s.name])]
    assert not bad, f"{len(bad)} problems, e.g.\n" + "\n".join(bad[:20])


@needs_node
def test_a_wrong_scope_is_caught(scopes):
    """The check above can fail: an unscoped character and a keyword scoped as a name are found."""
    source = next(s for s in SOURCES if s.name == "gaits/rhex/rhex.gait")
    scoped = dict(scopes[source.name])
    line, col = next((n, line.index("robot")) for n, line in enumerate(source.text.split("\n"), 1)
                     if line.startswith("robot"))
    for c in range(col, col + 5):
        scoped[(line, c)] = ["source.gait", "variable.other.gait"]
    scoped[(line, col + 6)] = ["source.gait"]
    problems = _problems(source, scoped)
    assert any(f":{line}:{col + 1}: keyword 'robot'" in p for p in problems), problems
    assert any(f":{line}:{col + 7}: 'r' has only" in p for p in problems), problems


def _grammar() -> dict:
    return json.loads(GRAMMAR.read_text(encoding="utf-8"))


def test_keywords_are_the_languages():
    words: list[str] = []
    for p in _grammar()["repository"]["keywords"]["patterns"]:
        m = re.fullmatch(r"\\b\(\?:([A-Za-z|]+)\)\\b", p["match"])
        assert m and KEYWORD([p["name"]]), p
        words += m.group(1).split("|")
    assert len(words) == len(set(words))
    assert set(words) == parse.KEYWORDS


def test_units_are_the_languages():
    number = _grammar()["repository"]["number"]["match"]
    units = re.findall(r"\(\?:([A-Za-z/|]+)\)\(\?!", number)
    assert len(units) == 1, number
    assert sorted(units[0].split("|")) == sorted(parse.UNITS)


CASES = [
    # (a line inside `gait g on r { … }`, [(text, scope it must carry)])
    ("offset 1/3 2.5e-3 .5 -0.175", [("1/3", "constant.numeric.gait"), ("2.5e-3", "constant.numeric.gait"),
                                     (".5", "constant.numeric.gait"), ("-0.175", "constant.numeric.gait")]),
    ("max speed 30 rad/s", [("rad/s", "keyword.other.unit.gait"), ("max", "keyword.other.setting.gait")]),
    ("period 12ms", [("12", "constant.numeric.gait"), ("ms", "keyword.other.unit.gait")]),
    ('import "@rhex/a\\"b.gait"', [("import", "keyword.control.import.gait"),
                                   ('\\"', "constant.character.escape.gait")]),
    ("leg 1 stance 0 -> 0.2, 0.5 -> 0.7", [("1", "constant.other.leg.gait"), ("stance", "keyword.other.quantity.gait"),
                                           ("->", "keyword.operator.arrow.gait"),
                                           (",", "punctuation.separator.comma.gait")]),
    ("offset 0.62 + 0.05 - 0.01", [("+", "keyword.operator.arithmetic.gait"),
                                   ("-", "keyword.operator.arithmetic.gait"), ("0.05", "constant.numeric.gait")]),
    ("shape hip = buehler(sweep 40 deg, center 0 deg)", [("hip", "variable.other.joint.gait"),
                                                         ("sweep", "variable.parameter.gait"),
                                                         ("deg", "keyword.other.unit.gait")]),
    ("valid when not stance(left) >= 1 or margin > 0.01 m", [("left", "variable.other.group.gait"),
                                                             ("not", "keyword.operator.logical.gait"),
                                                             (">=", "keyword.operator.comparison.gait"),
                                                             ("m", "keyword.other.unit.gait")]),
]


@pytest.fixture(scope="module")
def case_scopes() -> dict[str, Scopes]:
    return textmate_scopes([Source(text, f"gait g on r {{\n{text}\n}}\n") for text, _ in CASES])


def _find(value: str, text: str) -> int:
    """Where `value` stands as a whole token of `text` (`m` the unit, not the m of `margin`)."""
    before = {True: r"(?<![A-Za-z_])", False: r"(?<![A-Za-z0-9_.])"}[value[0].isalpha()] if value[0].isalnum() else ""
    after = {True: r"(?![A-Za-z0-9_])", False: r"(?![0-9])"}[value[-1].isalpha()] if value[-1].isalnum() else ""
    m = re.search(before + re.escape(value) + after, text)
    assert m, (value, text)
    return m.start()


@needs_node
@pytest.mark.parametrize("text,expected", CASES, ids=[c[0] for c in CASES])
def test_each_form_gets_its_scope(text, expected, case_scopes):
    scoped = case_scopes[text]
    for n, line in enumerate(f"gait g on r {{\n{text}\n}}".split("\n"), 1):
        assert all(ch.isspace() or _own(scoped[(n, c)]) for c, ch in enumerate(line)), (line, scoped)
    for value, scope in expected:
        col = _find(value, text)
        assert all(scope in scoped[(2, c)] for c in range(col, col + len(value))), (value, scoped[(2, col)])


def _manifest() -> dict:
    return json.loads((EXT / "package.json").read_text(encoding="utf-8"))


def test_manifest_ties_the_language_grammar_configuration_and_server_together():
    m = _manifest()
    (language,) = m["contributes"]["languages"]
    assert language["id"] == "gait" and language["extensions"] == [".gait"]
    assert json.loads((EXT / language["configuration"]).read_text(encoding="utf-8"))["comments"]["lineComment"] == "#"
    (grammar,) = m["contributes"]["grammars"]
    assert grammar["language"] == "gait" and (EXT / grammar["path"]).resolve() == GRAMMAR
    assert grammar["scopeName"] == _grammar()["scopeName"] == "source.gait"
    assert m["activationEvents"] == ["onLanguage:gait"]
    assert (EXT / m["main"]).is_file()
    assert m["contributes"]["configuration"]["properties"]["gait.server.path"]["default"] == "gaitc"
    assert "vscode-languageclient" in m["dependencies"]
    lock = json.loads((EXT / "package-lock.json").read_text(encoding="utf-8"))
    assert lock["packages"][""]["devDependencies"] == m["devDependencies"]
    assert set(ENGINE) <= set(m["devDependencies"])
    assert all(f"node_modules/{p}" in lock["packages"] for p in (*ENGINE, "vscode-languageclient"))


def test_language_configuration_pairs_brackets_and_quotes():
    c = json.loads((EXT / "language-configuration.json").read_text(encoding="utf-8"))
    assert c["brackets"] == [["{", "}"], ["(", ")"]]
    assert {(p["open"], p["close"]) for p in c["autoClosingPairs"]} == {("{", "}"), ("(", ")"), ('"', '"')}


def _activate(settings: dict) -> dict:
    _install_engine()
    r = subprocess.run([NODE, str(EXT / "test" / "extension.js"), json.dumps(settings)], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


@needs_node
def test_extension_starts_gaitc_lsp_on_stdio():
    """extension.js, activated with `vscode` and the client stubbed (test/extension.js)."""
    (client,) = _activate({})["clients"]
    assert client["serverOptions"]["run"] == {"command": "gaitc", "args": ["lsp"]}  # no transport: plain stdio
    assert client["documentSelector"] == [{"language": "gait"}]
    got = _activate({"gait.server.path": "/opt/venv/bin/gaitc", "test.startFails": True})
    assert got["clients"][0]["serverOptions"]["run"]["command"] == "/opt/venv/bin/gaitc"
    (error,) = got["errors"]
    assert "/opt/venv/bin/gaitc lsp" in error and "gait.server.path" in error
