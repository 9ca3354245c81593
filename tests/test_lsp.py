"""`gaitc lsp` end to end: a real LSP client (pytest-lsp) talks to the server over stdio.

Every feature is exercised on files with and without errors, with imports and with the
bundled `@rhex` library (tests/data/lsp/). Diagnostics are compared with what the CLI's own
check (`gaitdsl.api.check`) says about the same files.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("pygls", reason="the language server needs the [lsp] extra (pygls)")
pytest_lsp = pytest.importorskip("pytest_lsp", reason="the end-to-end tests need pytest-lsp (the [test] extra)")

from lsprotocol import types as T  # noqa: E402
from pytest_lsp import ClientServerConfig, LanguageClient  # noqa: E402

from gaitdsl import api  # noqa: E402
from gaitdsl.resources import library_root  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "lsp"
RHEX = library_root() / "rhex"

aio = pytest.mark.asyncio(loop_scope="module")  # the tests share one server

ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
ENV.pop("GAITC_DEBUG", None)


@pytest_lsp.fixture(scope="module", config=ClientServerConfig(server_command=[sys.executable, "-m", "gaitdsl.cli",
                                                                              "lsp"], server_env=ENV))
async def client(lsp_client: LanguageClient):
    await lsp_client.initialize_session(T.InitializeParams(capabilities=T.ClientCapabilities(),
                                                           root_uri=DATA.as_uri()))
    yield
    await lsp_client.shutdown_session()


def uri(path: Path) -> str:
    return path.resolve().as_uri()


_versions: dict[str, int] = {}


async def open_doc(client: LanguageClient, path: Path, text: str | None = None) -> list[T.Diagnostic]:
    """Open `path` (with `text`, or its file's text) and wait for its diagnostics."""
    u = uri(path)
    _versions[u] = 1
    client.text_document_did_open(T.DidOpenTextDocumentParams(T.TextDocumentItem(
        uri=u, language_id="gait", version=1, text=path.read_text() if text is None else text)))
    return await _published(client, u, 1)


async def change_doc(client: LanguageClient, path: Path, text: str) -> list[T.Diagnostic]:
    """Replace the buffer's whole text (unsaved) and wait for its diagnostics."""
    u = uri(path)
    _versions[u] += 1
    client.text_document_did_change(T.DidChangeTextDocumentParams(
        T.VersionedTextDocumentIdentifier(uri=u, version=_versions[u]),
        [T.TextDocumentContentChangeWholeDocument(text=text)]))
    return await _published(client, u, _versions[u])


async def close_doc(client: LanguageClient, path: Path) -> None:
    client.text_document_did_close(T.DidCloseTextDocumentParams(T.TextDocumentIdentifier(uri=uri(path))))
    await client.wait_for_notification(T.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)


async def _published(client: LanguageClient, u: str, version: int) -> list[T.Diagnostic]:
    while True:
        params = await client.wait_for_notification(T.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        if params.uri == u and params.version == version:
            return list(params.diagnostics)


def cli_diagnostics(path: Path) -> list[tuple]:
    """What `gaitc check` reports for the file: (code, message, hint, 0-based range) each."""
    res = api.check([str(path.resolve())])
    return [(d.code, d.message, d.hint, (d.span.line - 1, d.span.column - 1, d.span.end_line - 1,
                                         d.span.end_column - 1)) for d in res.diagnostics]


def as_tuples(ds: list[T.Diagnostic]) -> list[tuple]:
    out = []
    for d in ds:
        r = d.range
        out.append((d.code, d.message.split("\nhint: ")[0], d.data["hint"],
                    (r.start.line, r.start.character, r.end.line, r.end.character)))
    return out


def pos(text: str, needle: str, nth: int = 0, into: int = 0) -> T.Position:
    """The position `into` characters into the `nth` occurrence of `needle` in `text`."""
    at = -1
    for _ in range(nth + 1):
        at = text.index(needle, at + 1)
    at += into
    line = text.count("\n", 0, at)
    return T.Position(line=line, character=at - (text.rfind("\n", 0, at) + 1))


# ----------------------------------------------------------------- diagnostics

@aio
async def test_diagnostics_match_the_cli(client: LanguageClient):
    walk = DATA / "walk.gait"
    got = await open_doc(client, walk)
    want = cli_diagnostics(walk)
    assert want and {w[0] for w in want} == {"G320"}  # `hop` is invalid: a real diagnostic to compare
    assert as_tuples(got) == want
    assert all(d.source == "gaitc" and d.severity == T.DiagnosticSeverity.Error for d in got)
    assert "hint: the rule is `stance(right) >= 1`" in got[0].message
    # a file without errors: nothing
    assert await open_doc(client, DATA / "robot.gait") == []
    await close_doc(client, DATA / "robot.gait")


@aio
async def test_diagnostics_follow_the_unsaved_buffer(client: LanguageClient, tmp_path: Path):
    path = tmp_path / "edited.gait"
    path.write_text('import "@rhex/rhex.gait"\n')  # on disk: nothing wrong
    assert await open_doc(client, path) == []
    text = 'import "@rhex/rhex.gait"\ngait g on rhex {\n    period 0.5 s\n    duty 0.6\n    offset 0 0.5 0 0.5 0 0.5\n'
    got = await change_doc(client, path, text)  # not saved: the file on disk never changes
    path2 = tmp_path / "same_on_disk.gait"
    path2.write_text(text)
    assert as_tuples(got) == cli_diagnostics(path2)
    assert [d.code for d in got] == ["G103"]  # the block is never closed
    got = await change_doc(client, path, text + "}\n")
    path2.write_text(text + "}\n")
    assert as_tuples(got) == cli_diagnostics(path2)
    assert [d.code for d in got] == ["G301"] or all(d.severity == T.DiagnosticSeverity.Error for d in got)
    got = await change_doc(client, path, text + "    shape hip = buehler(sweep 40 deg, center 0 deg)\n}\n")
    assert got == []
    await close_doc(client, path)


@aio
async def test_errors_in_imports_are_shown_on_the_import_line(client: LanguageClient):
    path = DATA / "uses_broken.gait"
    text = path.read_text()
    got = await open_doc(client, path)
    by_code = {d.code: d for d in got}
    assert set(by_code) == {c for c, *_ in cli_diagnostics(path)} == {"G106", "G206", "G212"}
    inner = by_code["G206"]  # in broken_robot.gait, shown on the line that imports it
    assert inner.range.start == pos(text, '"broken_robot.gait"') and inner.range.start.line == 0
    assert inner.message.startswith(f"in {DATA / 'broken_robot.gait'}:4:23: unknown group 'nowhere'")
    folder = by_code["G106"]  # `import "@rhex"`: a bundled library is a folder; the hint names its files
    assert folder.range.start == pos(text, '"@rhex"')
    assert "@rhex/rhex.gait" in folder.data["hint"]
    assert by_code["G212"].range.start == pos(text, '"@nolib')
    await close_doc(client, path)


@aio
async def test_an_open_import_is_read_from_its_buffer(client: LanguageClient, tmp_path: Path):
    robot, gait = tmp_path / "r.gait", tmp_path / "g.gait"
    robot.write_text((DATA / "robot.gait").read_text())
    gait.write_text((DATA / "walk.gait").read_text().replace('"robot.gait"', '"r.gait"'))
    before = await open_doc(client, gait)
    assert [d.code for d in before] == ["G320"]
    await open_doc(client, robot)
    await _published(client, uri(gait), 1)  # opening the import re-checks its open importer
    # rename the robot in the (unsaved) buffer: the open importer is re-checked and says so
    client.text_document_did_change(T.DidChangeTextDocumentParams(
        T.VersionedTextDocumentIdentifier(uri=uri(robot), version=2),
        [T.TextDocumentContentChangeWholeDocument(text=robot.read_text().replace("robot quad", "robot quadruped"))]))
    while True:
        params = await client.wait_for_notification(T.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        if params.uri == uri(gait):
            break
    assert {d.code for d in params.diagnostics} == {"G204"}  # unknown robot `quad`, from the buffer
    await close_doc(client, robot)
    await close_doc(client, gait)


# ----------------------------------------------------------------- hover

async def hover(client: LanguageClient, path: Path, at: T.Position) -> str | None:
    h = await client.text_document_hover_async(T.HoverParams(T.TextDocumentIdentifier(uri=uri(path)), at))
    return None if h is None else h.contents.value


@aio
async def test_hover(client: LanguageClient):
    walk = DATA / "walk.gait"
    text = walk.read_text()
    await open_doc(client, walk)
    res = api.check([str(walk.resolve())])
    trot = await hover(client, walk, pos(text, "trot", into=1))
    s = res.gaits["trot"].stance
    assert "**gait trot**" in trot and f"class: {s.class_name}" in trot and "stance: 2–4 legs" in trot
    assert "verdict: valid" in trot and f"min margin: {s.min_margin:.4g} m" in trot
    assert f"ground speed: {float(res.gaits['trot'].ground_speed):.6g} m/s" in trot
    hop = await hover(client, walk, pos(text, "gait hop", into=6))
    assert "verdict: INVALID on 1 interval" in hop and "ground speed: —" in hop
    rule = await hover(client, walk, pos(text, "valid when stance(right)", into=3))
    assert "gait hop: fails on [0.4, 1) of the cycle: stance(right) 0 < 1" in rule
    group = await hover(client, walk, pos(text, "stance(right)", into=8))
    assert group == "**group right** of robot `quad`: legs fr hr"
    robot_rule = DATA / "robot.gait"
    rtext = robot_rule.read_text()
    await open_doc(client, robot_rule)
    leg = await hover(client, robot_rule, pos(rtext, "hl", nth=1))  # in `group left = fl hl`
    assert leg == '**leg hl** "hind left" of robot `quad`, at (-0.2, 0.1) m'
    assert await hover(client, robot_rule, pos(rtext, "# A small")) is None
    await close_doc(client, robot_rule)
    await close_doc(client, walk)


@aio
async def test_hover_on_a_transition_with_bundled_gaits(client: LanguageClient):
    path = DATA / "switch.gait"
    text = path.read_text()
    assert await open_doc(client, path) == []
    ta = api.check([str(path.resolve())]).transitions["walk_to_stair_left"]
    got = await hover(client, path, pos(text, "walk_to_stair_left on"))
    assert f"ratio: {ta.ratio:.4g}" in got and f"duration: {float(ta.duration):.6g} s" in got
    assert "verdict: valid" in got
    tripod = await hover(client, path, pos(text, "from tripod", into=6))
    assert "**gait tripod** on `rhex` (@rhex/tripod.gait)" in tripod and "class: tripod" in tripod
    leg = await hover(client, path, pos(text, "leg 2", into=4))
    assert leg == '**leg 2** "left middle" of robot `rhex`, at (0, 0.15) m'
    rule = await hover(client, path, pos(text, "valid when", into=2))
    assert "transition walk_to_stair_left: holds everywhere" in rule
    await close_doc(client, path)


# ----------------------------------------------------------------- completion

async def complete(client: LanguageClient, path: Path, at: T.Position) -> dict[str, T.CompletionItem]:
    r = await client.text_document_completion_async(T.CompletionParams(T.TextDocumentIdentifier(uri=uri(path)), at))
    items = r.items if isinstance(r, T.CompletionList) else (r or [])
    return {i.label: i for i in items}


@aio
async def test_completion(client: LanguageClient, tmp_path: Path):
    walk = DATA / "walk.gait"
    text = walk.read_text()
    await open_doc(client, walk)
    # keywords the grammar accepts at the start of a gait line, and only those
    got = await complete(client, walk, pos(text, "    period 0.5 s", 0, 4))
    assert {"period", "frequency", "duty", "offset", "stride", "shape", "leg", "valid"} <= set(got)
    assert "robot" not in got and "joint" not in got
    assert got["period"].kind == T.CompletionItemKind.Keyword
    # units after a number
    got = await complete(client, walk, pos(text, "0.5 s", into=4))
    assert {"s", "ms"} <= {k for k, i in got.items() if i.kind == T.CompletionItemKind.Unit}
    # names: the gait's robot's joints after `shape`, shapes in scope after `shape hip =`
    got = await complete(client, walk, pos(text, "hip = swing", into=0))
    assert {"hip", "knee"} <= set(got) and got["hip"].kind == T.CompletionItemKind.Field
    got = await complete(client, walk, pos(text, "swing\n", into=0))
    assert "swing" in got and {"buehler", "keyframes"} <= set(got)
    # robots in scope after `on`; groups after `stance(`
    got = await complete(client, walk, pos(text, "quad {", into=0))
    assert set(k for k, i in got.items() if i.kind == T.CompletionItemKind.Class) == {"quad"}
    got = await complete(client, walk, pos(text, "right) >= 1", into=0))
    assert {"left", "right"} == {k for k, i in got.items() if i.kind == T.CompletionItemKind.Enum}
    # while typing (the buffer does not parse): leg ids after `leg` in a gait, from the last check
    typing = text.replace("    duty 0.6\n", "    duty 0.6\n    leg \n", 1)
    await change_doc(client, walk, typing)
    got = await complete(client, walk, pos(typing, "    leg \n", into=8))
    assert {"fl", "fr", "hl", "hr"} <= set(got) and got["fl"].detail == "front left"
    await change_doc(client, walk, text)
    # top level: declaration keywords
    got = await complete(client, walk, T.Position(line=len(text.splitlines()), character=0))
    assert {"gait", "robot", "shape", "transition", "import"} <= set(got)
    await close_doc(client, walk)


@aio
async def test_completion_of_import_paths_and_bundled_names(client: LanguageClient, tmp_path: Path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "mine.gait").write_text((DATA / "robot.gait").read_text())
    path = tmp_path / "new.gait"
    text = 'import "@rhex/rhex.gait"\nimport "\n'
    path.write_text(text)
    await open_doc(client, path, text)
    got = await complete(client, path, T.Position(line=1, character=8))
    assert {"@rhex/tripod.gait", "@rise/rise.gait", "lib/mine.gait"} <= set(got)
    assert "new.gait" not in got
    edit = got["@rhex/tripod.gait"].text_edit
    assert edit.range.start == T.Position(line=1, character=8) and edit.new_text == "@rhex/tripod.gait"
    # a robot from the bundled library is in scope after `on`
    text2 = 'import "@rhex/rhex.gait"\n\ngait g on rhex {\n    period 1 s\n}\n'
    await change_doc(client, path, text2)
    got = await complete(client, path, pos(text2, "rhex {"))
    assert "rhex" in got
    got = await complete(client, path, pos(text2, "period 1", into=0))
    assert "period" in got
    await close_doc(client, path)


# ----------------------------------------------------------------- definition

async def definition(client: LanguageClient, path: Path, at: T.Position) -> list[T.Location]:
    r = await client.text_document_definition_async(T.DefinitionParams(T.TextDocumentIdentifier(uri=uri(path)), at))
    return list(r or [])


@aio
async def test_definition(client: LanguageClient):
    walk, robot = DATA / "walk.gait", DATA / "robot.gait"
    text, rtext = walk.read_text(), robot.read_text()
    await open_doc(client, walk)
    (loc,) = await definition(client, walk, pos(text, "on quad", into=4))  # the robot, in the imported file
    assert loc.uri == uri(robot) and loc.range.start == pos(rtext, "quad")
    (loc,) = await definition(client, walk, pos(text, "hip = swing", into=7))  # a shape in the same file
    assert loc.uri == uri(walk) and loc.range.start == pos(text, "swing")
    (loc,) = await definition(client, walk, pos(text, "stance(right)", into=8))  # a group of the robot
    assert loc.uri == uri(robot) and loc.range.start == pos(rtext, "right =")
    (loc,) = await definition(client, walk, pos(text, '"robot.gait"'))  # the import line: the file
    assert loc.uri == uri(robot)
    assert await definition(client, walk, pos(text, "period")) == []
    await close_doc(client, walk)


@aio
async def test_definition_into_bundled_files(client: LanguageClient):
    path = DATA / "switch.gait"
    text = path.read_text()
    await open_doc(client, path)
    (loc,) = await definition(client, path, pos(text, "from tripod", into=6))
    assert loc.uri == uri(RHEX / "tripod.gait")
    assert loc.range.start == pos((RHEX / "tripod.gait").read_text(), "tripod on")
    (loc,) = await definition(client, path, pos(text, "on rhex", into=4))
    assert loc.uri == uri(RHEX / "rhex.gait")
    assert loc.range.start == pos((RHEX / "rhex.gait").read_text(), "rhex {")
    (loc,) = await definition(client, path, pos(text, "stance(left)", into=8))
    assert loc.uri == uri(RHEX / "rhex.gait")
    assert loc.range.start == pos((RHEX / "rhex.gait").read_text(), "group left", into=6)
    await close_doc(client, path)


# ----------------------------------------------------------------- symbols, formatting

@aio
async def test_document_symbols(client: LanguageClient):
    robot = DATA / "robot.gait"
    await open_doc(client, robot)
    r = await client.text_document_document_symbol_async(T.DocumentSymbolParams(T.TextDocumentIdentifier(uri(robot))))
    (quad,) = r
    assert (quad.name, quad.kind) == ("quad", T.SymbolKind.Class)
    assert [(c.name, c.kind) for c in quad.children] == [
        ("fl", T.SymbolKind.EnumMember), ("fr", T.SymbolKind.EnumMember), ("hl", T.SymbolKind.EnumMember),
        ("hr", T.SymbolKind.EnumMember), ("hip", T.SymbolKind.Field), ("knee", T.SymbolKind.Field),
        ("left", T.SymbolKind.Enum), ("right", T.SymbolKind.Enum)]
    await close_doc(client, robot)
    walk = DATA / "walk.gait"
    await open_doc(client, walk)  # a file with errors still has its outline
    r = await client.text_document_document_symbol_async(T.DocumentSymbolParams(T.TextDocumentIdentifier(uri(walk))))
    assert [(s.name, s.kind) for s in r] == [("robot.gait", T.SymbolKind.Module), ("swing", T.SymbolKind.Constant),
                                             ("trot", T.SymbolKind.Function), ("hop", T.SymbolKind.Function)]
    await close_doc(client, walk)


@aio
async def test_formatting(client: LanguageClient, tmp_path: Path):
    path = tmp_path / "messy.gait"
    text = 'import "@rhex/rhex.gait"\ngait   g on rhex {\nperiod 0.5 s\n  duty 0.63   # kept\n' \
           'offset 0 0.5 0 0.5 0 0.5\nshape hip = buehler(sweep 40 deg, center 0 deg)\n}\n'
    path.write_text(text)
    await open_doc(client, path)
    edits = await client.text_document_formatting_async(T.DocumentFormattingParams(
        T.TextDocumentIdentifier(uri(path)), T.FormattingOptions(tab_size=4, insert_spaces=True)))
    try:
        from gaitdsl.fmt import format_source  # type: ignore[import-not-found,import-untyped,unused-ignore]
    except ImportError:  # until `gaitc fmt` is merged the server offers no edits
        assert not edits
    else:
        want = format_source(text, source=str(path)).text
        (edit,) = edits
        assert edit.range.start == T.Position(line=0, character=0)
        assert edit.new_text == want and want != text
    await close_doc(client, path)


# ----------------------------------------------------------------- without the extra

def test_without_pygls_the_command_says_how_to_install_it(tmp_path: Path):
    fake = tmp_path / "pygls"
    fake.mkdir()
    (fake / "__init__.py").write_text("raise ModuleNotFoundError(\"No module named 'pygls'\", name='pygls')\n")
    env = {**ENV, "PYTHONPATH": str(tmp_path) + os.pathsep + str(ROOT)}
    r = subprocess.run([sys.executable, "-m", "gaitdsl.cli", "lsp"], capture_output=True, text=True, env=env,
                       timeout=60, stdin=subprocess.DEVNULL)
    assert r.returncode == 2
    assert "pip install 'gaitdsl[lsp]'" in r.stderr and "Traceback" not in r.stderr
    assert r.stdout == ""


# ----------------------------------------------------------------- the pure parts, without a client

def _parsed(parse, text: str, name: str):
    from gaitdsl.errors import GaitError

    try:
        return parse(text, name)
    except GaitError as e:
        return e.diagnostics


def test_a_file_parsed_by_declarations_is_the_file_parsed_whole():
    """Every bundled file, every file of the diagnostics corpus (most with a syntax error) and
    cut-short versions of them: the same module, or the same diagnostics, as `parse_text`."""
    from gaitdsl.lsp.session import Session, declarations
    from gaitdsl.parse import parse_text

    files = sorted([*library_root().rglob("*.gait"), *(ROOT / "tests" / "diagnostics").glob("*.gait"),
                    *DATA.glob("*.gait")])
    session = Session()
    cut = 0
    for f in files:
        text = f.read_bytes().decode("utf-8", "replace")
        parts = declarations(text)
        assert "".join(p for _, p in parts) == text
        cut += len(parts) > 1
        for t in (text, text[: len(text) * 2 // 3], text.replace("}", "", 1)):
            assert _parsed(session.parse, t, str(f)) == _parsed(parse_text, t, str(f)), f
    assert cut > len(files) // 2  # most files have several declarations: the cut is exercised


def test_an_edit_re_parses_and_re_analyses_only_what_it_changed(tmp_path: Path):
    from gaitdsl.lsp.session import Session

    path = tmp_path / "many.gait"
    gaits = "".join(f"gait g{i} on rhex {{\n    period 0.5 s\n    duty 0.6{i}\n    offset 0 0.5 0 0.5 0 0.5\n"
                    "    shape hip = buehler(sweep 40 deg, center 0 deg)\n}\n" for i in range(6))
    text = 'import "@rhex/rhex.gait"\n' + gaits
    s = Session()
    first = s.check(path, text)  # not on disk: an unsaved buffer
    assert [d.code for d in first.diagnostics] == [] and len(first.result.gaits) == 6
    parsed, analysed = s.parsed.misses, s.analysed.misses
    edited = text.replace("duty 0.63", "duty 0.35")
    again = s.check(path, edited)
    assert s.parsed.misses - parsed == 1  # the one declaration that changed
    assert s.analysed.misses - analysed == 1  # g3's analysis; the other five are re-used
    assert not again.result.gaits["g3"].stance.valid and again.result.gaits["g2"] is first.result.gaits["g2"]
    path.write_text(edited)  # the same diagnostics as the CLI's check of the saved file
    assert again.diagnostics == api.check([str(path)]).diagnostics


def test_keywords_completed_are_the_grammars_at_the_cursor():
    from gaitdsl.lsp.features import completion

    def words(text: str) -> set[str]:
        lines = text.split("\n")
        return {i.label for i in completion(None, DATA / "x.gait", text, len(lines) - 1, len(lines[-1]))
                if i.kind == "keyword"}

    assert words("robot r {\n    ") == {"leg", "joint", "com", "group", "valid", "stance"}
    assert words("robot r {\n    stance ") == {"pause"}
    assert words("robot r {\n    stance pause ") == {"allowed", "forbidden"}
    assert words("gait g on r {\n    shape hip = keyframes ") == {"linear", "cubic"}
    assert words("transition t on r {\n    leg 1 ") == {"flight", "pause", "lift"}
    assert words("gait g on r {\n    valid when ") >= {"stance", "margin", "not", "always"}
    assert words("gait g on r {\n  period 0.5 ss\n  ") == set()  # a syntax error before the cursor


def test_formatting_uses_gaitc_fmt(monkeypatch):
    """The formatting request's text is `gaitdsl.fmt.format_source`'s (a stand-in module here,
    so the wiring is tested whether or not `gaitc fmt` is merged); none when it has errors."""
    import types

    from gaitdsl.lsp.features import formatting

    seen = []

    def format_source(text, *, source):
        seen.append(source)
        return types.SimpleNamespace(text=None if "bad" in text else text.upper(), diagnostics=[])

    monkeypatch.setitem(sys.modules, "gaitdsl.fmt", types.SimpleNamespace(format_source=format_source))
    assert formatting("gait g on r {\n}\n", "x.gait") == "GAIT G ON R {\n}\n"
    assert formatting("bad", "x.gait") is None
    assert formatting("ALREADY\n", "x.gait") is None  # formatted already: no edit
    assert seen == ["x.gait", "x.gait", "x.gait"]


def _rpc(*messages: dict) -> bytes:
    import json

    out = b""
    for m in messages:
        body = json.dumps({"jsonrpc": "2.0", **m}).encode()
        out += b"Content-Length: %d\r\n\r\n" % len(body) + body
    return out


@pytest.mark.parametrize("shutdown, status", [(True, 0), (False, 1)])
def test_exit_status_follows_the_protocol(shutdown, status):
    """LSP: `exit` after `shutdown` ends the server with 0, `exit` alone with 1; no traceback either way."""
    messages = [{"id": 1, "method": "initialize", "params": {"capabilities": {}}},
                {"method": "initialized", "params": {}}]
    if shutdown:
        messages.append({"id": 2, "method": "shutdown"})
    messages.append({"method": "exit"})
    proc = subprocess.run([sys.executable, "-m", "gaitdsl.cli", "lsp"], input=_rpc(*messages), capture_output=True,
                          env=ENV, timeout=60)
    assert proc.returncode == status, proc.stderr.decode()
    assert b"Traceback" not in proc.stderr
    assert b'"id": 1' in proc.stdout or b'"id":1' in proc.stdout  # it answered initialize
