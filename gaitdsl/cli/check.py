"""`gaitc check validity`: the exact verdict on every gait and transition."""

from __future__ import annotations

from typing import List

import typer

from .common import Command, Fmt, check_app, document, emit_diagnostics, guard


@check_app.command("validity", cls=Command, short_help="Say exactly whether each gait and transition is valid.")
def check_validity(
    paths: List[str] = typer.Argument(..., metavar="PATH", help="Files or folders (@rhex names a bundled library)."),
    format: Fmt = typer.Option(Fmt.text, "--format", metavar="text|json", help="text or json."),
) -> None:
    """Say, exactly, whether every instant of each gait and transition is supported."""

    def body() -> int:
        from ..api import check

        res = check(paths)
        if format == Fmt.json:
            typer.echo(document(res.reports(), res.diagnostics))
        else:
            emit_diagnostics(res, format)
            for line in res.summary_lines():
                typer.echo(line)
        return 1 if res.errors else 0

    guard(body)
