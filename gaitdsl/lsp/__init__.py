"""`gaitc lsp`: the language server (the `[lsp]` extra, pygls).

- `session`: checking editor buffers as the CLI checks files, re-using what did not change
  (parsed files by name and text, analyses by their checked model).
- `features`: diagnostics, hover, completion, definition, symbols and formatting as plain
  functions of a checked document and a position (0-based line, character index).
- `server`: the pygls wiring; the only module that imports pygls and lsprotocol.
"""
