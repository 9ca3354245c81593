"""What every command shares: the typer app, option types, diagnostics output and the guard."""

from __future__ import annotations

import json
import os
import sys
from enum import Enum
from pathlib import Path

import typer

from ..errors import UsageError, format_text

__all__ = ["Fmt", "OutFmt", "UsageError", "app", "check_app", "check_out_folder", "document", "emit_diagnostics",
           "guard", "Command"]


def _tidy_params(params):
    """Help as command-line conventions have it, with any typer from 0.12 on.

    The help is plain (rich_markup_mode=None): click's formatter wraps help text between
    words and never splits an option's name or value (rich's tables fold a long value name
    mid-word), and it shows a flag with no value (typer 0.2x's rich panels print `<bool>`
    after flags, which take none). Each argument and valued option has a metavar saying what
    it takes; typer 0.2x also prints an argument's Python type (`<list[str]>`) after it, so
    where a metavar is given the type is left out."""
    for p in params:
        if getattr(p, "param_type_name", None) == "argument" and p.metavar and hasattr(p, "display_type_rich"):
            p.display_type_rich = lambda ctx=None: None
    return params


class Command(typer.core.TyperCommand):
    def get_params(self, ctx):
        return _tidy_params(super().get_params(ctx))


class _Group(typer.core.TyperGroup):
    def get_params(self, ctx):
        return _tidy_params(super().get_params(ctx))


_CONTEXT = {"help_option_names": ["-h", "--help"]}
app = typer.Typer(cls=_Group, no_args_is_help=True, pretty_exceptions_enable=False, rich_markup_mode=None,
                  context_settings=_CONTEXT,
                  help="gaitc: check, compile, plot and transition gaits written in the .gait language.")
check_app = typer.Typer(cls=_Group, add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                        context_settings=_CONTEXT, help="Checks.")
app.add_typer(check_app, name="check")


def _show_version(value: bool) -> None:
    if value:
        from .. import __version__

        typer.echo(f"gaitc {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", "-V", callback=_show_version, is_eager=True,
                                 help="Print gaitc's version and exit."),
) -> None:
    pass


class Fmt(str, Enum):
    text = "text"
    json = "json"


class OutFmt(str, Enum):
    json = "json"
    csv = "csv"
    npz = "npz"
    c = "c"
    yaml = "yaml"
    ocs2 = "ocs2"


def emit_diagnostics(res, fmt: Fmt) -> None:
    """Text diagnostics on stderr (with --format json they are in the document instead)."""
    if fmt == Fmt.text:
        for d in res.diagnostics:
            typer.echo(format_text(d, res.sources), err=True)


def document(reports: list[dict], diagnostics) -> str:
    """The JSON document of a command: `{"gaitc": 1, "reports": [...], "diagnostics": [...]}`."""
    return json.dumps({"gaitc": 1, "reports": reports, "diagnostics": [d.to_json() for d in diagnostics]},
                      indent=2, ensure_ascii=False)


def check_out_folder(folder: Path, flag: str, what: str | None = None) -> None:
    """An output folder must be a folder, or not exist yet below a folder (it is created):
    a regular file in its place is the user's mistake (exit 2), found before any work."""
    shown = what or str(folder)
    for p in (folder, *folder.parents):
        if p.is_dir():
            return
        if p.exists() or p.is_symlink():
            if p == folder and what is None:
                raise UsageError(f"{flag} {shown}: is a file, not a folder; give a folder (it is created if missing)")
            raise UsageError(f"{flag} {shown}: {p} is a file, not a folder")


def guard(fn):
    """Run a command body: usage errors exit 2, internal errors exit 3 without a traceback."""
    try:
        code = fn()
    except UsageError as e:
        typer.echo(f"gaitc: error: {e}", err=True)
        raise typer.Exit(2) from None
    except typer.Exit:
        raise
    except KeyboardInterrupt:
        typer.echo("gaitc: interrupted", err=True)
        raise typer.Exit(130) from None
    except BrokenPipeError:  # the reader went away (`gaitc check … | head`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        raise typer.Exit(141) from None  # as a shell reports a process killed by SIGPIPE
    except Exception as e:  # pragma: no cover - a bug in gaitc, not the user's mistake
        if os.environ.get("GAITC_DEBUG"):
            raise
        typer.echo(f"gaitc: internal error: {type(e).__name__}: {e} (set GAITC_DEBUG=1 for details; "
                   "please report it)", err=True)
        raise typer.Exit(3) from None
    raise typer.Exit(code)
