"""`gaitc`: a thin typer layer over `gaitdsl.api`, one module per command.

Exit status: 0 all good; 1 a source error, an invalid gait or transition, or no transition
found; 2 bad usage. Diagnostics go to stderr (text) or into the JSON document (stdout).
A user's mistake never produces a traceback; an internal error says so briefly (set
GAITC_DEBUG=1 for the traceback).

Each command module only parses its options, calls the library and formats what it returns;
the library's modules are imported inside the command bodies, so start-up stays light.
"""

from __future__ import annotations

import os
import sys

# isort: off
from . import check, compile, plot, report, simulate, transition, fmt, lsp, imports  # noqa: F401  (each registers its command, in this order; `import` is a group, which typer lists after the commands)
# isort: on
from .common import Fmt, OutFmt, app, check_app, check_out_folder

__all__ = ["Fmt", "OutFmt", "app", "check_app", "check_out_folder", "main"]


def main() -> None:  # console entry point
    code: str | int | None
    try:
        app(prog_name="gaitc")
        code = 0
    except SystemExit as e:
        code = e.code
    _exit_now(code)


def _exit_now(code) -> None:
    """End the process once the command is done and its output flushed.

    Everything a command writes is complete when it returns (files are written whole and
    renamed into place, worker pools are shut down), so the interpreter's teardown, freeing
    every module and object one by one, is ~30-80 ms of waiting that the OS does at once.
    It is skipped with os._exit, except under a tracer or profiler (coverage, cProfile: they
    write their data at exit) or with GAITC_DEBUG=1."""
    if code is None:
        code = 0
    elif not isinstance(code, int):  # sys.exit("message") semantics
        print(code, file=sys.stderr)
        code = 1
    if os.environ.get("GAITC_DEBUG") or sys.gettrace() is not None or sys.getprofile() is not None:
        sys.exit(code)
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (BrokenPipeError, ValueError):  # `gaitc … | head`, or a closed stream
        code = code or 1
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    main()
