"""`gaitc fmt`: rewrite .gait files in the canonical layout, or say which would change."""

from __future__ import annotations

from typing import List

import typer

from .common import Command, app, guard


@app.command("fmt", cls=Command, short_help="Rewrite .gait files in the canonical layout.")
def fmt(
    paths: List[str] = typer.Argument(..., metavar="PATH", help="Files or folders (every .gait file below)."),
    check: bool = typer.Option(False, "--check",
                               help="Write nothing; name each file that would change and exit 1 if any would."),
    diff: bool = typer.Option(False, "--diff",
                              help="Write nothing; print a unified diff of each change and exit 1 if any."),
) -> None:
    """Rewrite each file in the canonical layout (docs/language.md, "Formatting"): files are
    replaced whole, unchanged files are not touched. A file that does not parse is left
    alone and its errors are printed as `gaitc check` prints them."""

    def body() -> int:
        import difflib

        from ..emit import write_all
        from ..errors import format_text
        from ..fmt import format_files

        files = format_files(paths)
        failed = False
        for f in files:
            for d in f.result.diagnostics:
                typer.echo(format_text(d, {f.display: f.before} if f.before is not None else {}), err=True)
                failed = failed or d.severity == "error"
        changed = [f for f in files if f.changed]
        if check or diff:
            for f in changed:
                assert f.before is not None and f.result.text is not None
                if check:
                    typer.echo(f"would reformat: {f.display}")
                if diff:
                    lines = difflib.unified_diff(f.before.splitlines(True), f.result.text.splitlines(True),
                                                 fromfile=f.display, tofile=f.display)
                    typer.echo("".join(ln if ln.endswith("\n") else ln + "\n\\ No newline at end of file\n"
                                       for ln in lines), nl=False)
            return 1 if failed or changed else 0
        write_all([(f.path, (f.result.text or "").encode("utf-8")) for f in changed])
        for f in changed:
            typer.echo(f"reformatted: {f.display}")
        return 1 if failed else 0

    guard(body)
