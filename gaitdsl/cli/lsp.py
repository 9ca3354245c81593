"""`gaitc lsp`: the language server, on stdin and stdout (the `[lsp]` extra)."""

from __future__ import annotations

import os
import sys

from .common import Command, UsageError, app, guard

INSTALL = "pip install 'gaitdsl[lsp]'"
_EXTRA = ("pygls", "lsprotocol", "cattrs", "attrs")  # what the [lsp] extra brings


@app.command("lsp", cls=Command, short_help="Run the language server on stdio (for editors).")
def lsp() -> None:
    """Run the .gait language server on stdin and stdout: diagnostics, hover, completion, go to
    definition, outline and formatting, for any LSP editor (docs/lsp.md). Needs the [lsp] extra."""

    def body() -> int:
        try:
            from ..lsp.server import serve
        except ImportError as e:  # pygls or lsprotocol missing: the extra is not installed
            if (e.name or "").partition(".")[0] not in _EXTRA:
                raise
            raise UsageError(f"the language server needs pygls ({e.name or e}): {INSTALL}") from None
        code = serve()
        if sys.stdout.closed:  # pygls closes stdout on `exit`; the exit path still flushes it
            sys.stdout = open(os.devnull, "w")
        return code

    guard(body)
