"""The pygls wiring of `gaitc lsp`: LSP messages in, `features` calls, LSP messages out.

Each open document is checked on open and on every change (the buffer, not the disk), and
its diagnostics published with the document's version; the other open documents that import
it are re-checked too. Positions are converted between the client's units (UTF-16 by
default) and character indexes here, with the document's position codec.
"""

from __future__ import annotations

from pathlib import Path
from urllib.parse import unquote, urlparse

from lsprotocol import types as T
from pygls.lsp.server import LanguageServer
from pygls.workspace.position_codec import ServerTextPosition, ServerTextRange

from .. import __version__
from . import features as F
from .session import CheckedDocument, Session

_SEVERITY = {"error": T.DiagnosticSeverity.Error, "warning": T.DiagnosticSeverity.Warning}
_SYMBOL_KIND = {"robot": T.SymbolKind.Class, "gait": T.SymbolKind.Function, "shape": T.SymbolKind.Constant,
                "transition": T.SymbolKind.Event, "leg": T.SymbolKind.EnumMember, "joint": T.SymbolKind.Field,
                "group": T.SymbolKind.Enum, "import": T.SymbolKind.Module}
_ITEM_KIND = {"keyword": T.CompletionItemKind.Keyword, "robot": T.CompletionItemKind.Class,
              "gait": T.CompletionItemKind.Function, "shape": T.CompletionItemKind.Constant,
              "transition": T.CompletionItemKind.Event, "leg": T.CompletionItemKind.EnumMember,
              "joint": T.CompletionItemKind.Field, "group": T.CompletionItemKind.Enum,
              "unit": T.CompletionItemKind.Unit, "file": T.CompletionItemKind.File,
              "param": T.CompletionItemKind.Property}


class GaitServer(LanguageServer):
    """The server and what it keeps: the memos, and each open document's latest check."""

    def __init__(self) -> None:
        super().__init__("gaitc", __version__, text_document_sync_kind=T.TextDocumentSyncKind.Incremental)
        self.session = Session()
        self.checked: dict[str, CheckedDocument] = {}  # uri -> the latest check
        self.parsed: dict[str, CheckedDocument] = {}  # uri -> the latest check whose text parsed
        self.shut_down = False  # the client sent `shutdown` (before `exit`, as LSP requires)

    def path_of(self, uri: str) -> Path:
        u = urlparse(uri)
        if u.scheme == "file":
            return Path(unquote(u.path))
        # an unsaved new buffer: a file of that name in the current folder
        return Path.cwd() / (Path(unquote(u.path)).name or "untitled.gait")

    def check(self, uri: str) -> None:
        """Check one open document and publish its diagnostics; then the open documents that
        import it."""
        doc = self.workspace.get_text_document(uri)
        path = self.path_of(uri)
        unsaved = {str(self.path_of(u).resolve()): d.source for u, d in self.workspace.text_documents.items()
                   if u != uri}
        checked = self.session.check(path, doc.source, unsaved)
        self.checked[uri] = checked
        if checked.module is not None:
            self.parsed[uri] = checked
        self.publish(uri, checked, doc.version)
        for other, before in list(self.checked.items()):
            if other != uri and checked.key in before.result.checked.program.files:
                odoc = self.workspace.get_text_document(other)
                again = self.session.check(before.path, odoc.source, {**unsaved, checked.key: doc.source})
                self.checked[other] = again
                if again.module is not None:
                    self.parsed[other] = again
                self.publish(other, again, odoc.version)

    def publish(self, uri: str, checked: CheckedDocument, version: int | None) -> None:
        doc = self.workspace.get_text_document(uri)
        out = []
        for p in F.diagnostics(checked):
            message = p.message + "".join(f"\nnote: {n}" for n in p.notes) + (f"\nhint: {p.hint}" if p.hint else "")
            out.append(T.Diagnostic(range=client_range(doc.position_codec, doc.lines, p.range), message=message,
                                    severity=_SEVERITY.get(p.severity, T.DiagnosticSeverity.Error), code=p.code,
                                    source="gaitc", data={"hint": p.hint, "notes": list(p.notes)}))
        self.text_document_publish_diagnostics(T.PublishDiagnosticsParams(uri=uri, diagnostics=out, version=version))


def client_range(codec, lines, r: F.Range) -> T.Range:
    return codec.range_to_client_units(lines, ServerTextRange(ServerTextPosition(r.start_line, r.start_char),
                                                              ServerTextPosition(r.end_line, r.end_char)))


def make_server() -> GaitServer:  # noqa: C901  (one handler per LSP method)
    """The server with every feature registered."""
    server = GaitServer()

    def at(ls: GaitServer, uri: str, pos: T.Position) -> tuple[int, int]:
        p = ls.workspace.get_text_document(uri).position_from_client_units(pos)
        return p.line, p.character

    @server.feature(T.TEXT_DOCUMENT_DID_OPEN)
    def did_open(ls: GaitServer, params: T.DidOpenTextDocumentParams) -> None:
        ls.check(params.text_document.uri)

    @server.feature(T.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(ls: GaitServer, params: T.DidChangeTextDocumentParams) -> None:
        ls.check(params.text_document.uri)

    @server.feature(T.TEXT_DOCUMENT_DID_SAVE)
    def did_save(ls: GaitServer, params: T.DidSaveTextDocumentParams) -> None:
        ls.check(params.text_document.uri)  # imported files that are not open are read from disk again

    @server.feature(T.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: GaitServer, params: T.DidCloseTextDocumentParams) -> None:
        uri = params.text_document.uri
        ls.checked.pop(uri, None)
        ls.parsed.pop(uri, None)
        ls.text_document_publish_diagnostics(T.PublishDiagnosticsParams(uri=uri, diagnostics=[]))

    @server.feature(T.TEXT_DOCUMENT_HOVER)
    def hover(ls: GaitServer, params: T.HoverParams) -> T.Hover | None:
        uri = params.text_document.uri
        checked = ls.checked.get(uri)
        if checked is None:
            return None
        text = F.hover(checked, *at(ls, uri, params.position))
        if text is None:
            return None
        return T.Hover(contents=T.MarkupContent(kind=T.MarkupKind.Markdown, value=text))

    @server.feature(T.TEXT_DOCUMENT_COMPLETION, T.CompletionOptions(trigger_characters=['"', "/", "@", "("]))
    def completion(ls: GaitServer, params: T.CompletionParams) -> T.CompletionList:
        uri = params.text_document.uri
        doc = ls.workspace.get_text_document(uri)
        items = []
        for it in F.completion(ls.parsed.get(uri), ls.path_of(uri), doc.source, *at(ls, uri, params.position)):
            edit = None
            if it.replace is not None:
                edit = T.TextEdit(range=client_range(doc.position_codec, doc.lines, it.replace), new_text=it.label)
            items.append(T.CompletionItem(label=it.label, kind=_ITEM_KIND.get(it.kind), detail=it.detail or None,
                                          text_edit=edit))
        return T.CompletionList(is_incomplete=False, items=items)

    @server.feature(T.TEXT_DOCUMENT_DEFINITION)
    def definition(ls: GaitServer, params: T.DefinitionParams) -> list[T.Location]:
        uri = params.text_document.uri
        checked = ls.checked.get(uri)
        if checked is None:
            return []
        files = checked.result.checked.program.files
        doc = ls.workspace.get_text_document(uri)
        out = []
        for loc in F.definition(checked, *at(ls, uri, params.position)):
            lines = files[loc.path].text.splitlines(keepends=True) if loc.path in files else []
            out.append(T.Location(uri=Path(loc.path).as_uri(),
                                  range=client_range(doc.position_codec, lines, loc.range)))
        return out

    @server.feature(T.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    def document_symbol(ls: GaitServer, params: T.DocumentSymbolParams) -> list[T.DocumentSymbol]:
        uri = params.text_document.uri
        checked = ls.parsed.get(uri)
        if checked is None or checked.module is None:
            return []
        doc = ls.workspace.get_text_document(uri)
        lines = checked.text.splitlines(keepends=True)

        def convert(s: F.Symbol) -> T.DocumentSymbol:
            return T.DocumentSymbol(name=s.name, kind=_SYMBOL_KIND[s.kind], detail=s.detail or None,
                                    range=client_range(doc.position_codec, lines, s.range),
                                    selection_range=client_range(doc.position_codec, lines, s.selection),
                                    children=[convert(c) for c in s.children] or None)

        return [convert(s) for s in F.symbols(checked.module)]

    @server.feature(T.SHUTDOWN)
    def shutdown(ls: GaitServer, params: None) -> None:
        ls.shut_down = True

    @server.feature(T.TEXT_DOCUMENT_FORMATTING)
    def formatting(ls: GaitServer, params: T.DocumentFormattingParams) -> list[T.TextEdit]:
        uri = params.text_document.uri
        doc = ls.workspace.get_text_document(uri)
        new = F.formatting(doc.source, str(ls.path_of(uri)))
        if new is None:
            return []
        lines = doc.lines
        end = F.Range(0, 0, len(lines), 0)
        return [T.TextEdit(range=client_range(doc.position_codec, lines, end), new_text=new)]

    return server


def serve() -> int:
    """Run the server on stdin and stdout until the client ends it. Returns the exit status
    LSP specifies: 0 when `exit` came after `shutdown`, else 1 (the client went away, or sent
    `exit` alone)."""
    server = make_server()
    server.start_io()
    return 0 if server.shut_down else 1
