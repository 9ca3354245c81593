"""`gaitc report`: stance-count tables, class, speeds and verdicts, as text, JSON or a page."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from .common import Command, Fmt, UsageError, app, check_out_folder, document, emit_diagnostics, guard


@app.command("report", cls=Command, short_help="Stance-count table, class, speeds and verdict per gait.")
def report(
    paths: List[str] = typer.Argument(..., metavar="PATH", help="Files or folders (@rhex names a bundled library)."),
    format: Fmt = typer.Option(Fmt.text, "--format", metavar="text|json", help="text or json."),
    html: Optional[Path] = typer.Option(None, "--html", metavar="FILE",
                                        help="Also write an offline HTML page with figures."),
) -> None:
    """Show each gait's stance-count table (paper Fig. 5/6), class, speeds and verdict."""

    def body() -> int:
        from ..api import check

        if html is not None:  # (as compile's -o: a missing folder is created, a file in the way is refused)
            if html.is_dir():
                raise UsageError(f"--html {html}: is a folder; give the page's file name, e.g. {html / 'report.html'}")
            check_out_folder(html.parent, "--html", what=str(html))
        res = check(paths)
        if format == Fmt.json:
            typer.echo(document(res.reports(), res.diagnostics))
        else:
            emit_diagnostics(res, format)
            typer.echo("\n\n".join(res.analyses[name].text() for name in res.reported))
        if html is not None:
            from ..html import write_html

            written = write_html(res, html)
            typer.echo(f"wrote {written}", err=format == Fmt.json)  # (stdout stays one JSON document)
        return 1 if res.errors else 0

    guard(body)
