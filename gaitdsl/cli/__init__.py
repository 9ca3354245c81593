"""`gaitc`: a thin typer layer over `gaitdsl.api`.

Exit status: 0 all good; 1 a source error, an invalid gait or transition, or no transition
found; 2 bad usage. Diagnostics go to stderr (text) or into the JSON document (stdout).
A user's mistake never produces a traceback; an internal error says so briefly (set
GAITC_DEBUG=1 for the traceback).
"""

from __future__ import annotations

import json
import os
import sys
from enum import Enum
from pathlib import Path
from typing import List, Optional

import typer

from ..errors import format_text
from ..loader import UsageError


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


class _Command(typer.core.TyperCommand):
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


def _emit_diagnostics(res, fmt: Fmt) -> None:
    if fmt == Fmt.text:
        for d in res.diagnostics:
            typer.echo(format_text(d, res.sources), err=True)


def _document(reports: list[dict], diagnostics) -> str:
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


def _guard(fn):
    """Run a command body: usage errors exit 2, internal errors exit 3 without a traceback."""
    try:
        code = fn()
    except UsageError as e:
        typer.echo(f"gaitc: error: {e}", err=True)
        raise typer.Exit(2)
    except typer.Exit:
        raise
    except KeyboardInterrupt:
        typer.echo("gaitc: interrupted", err=True)
        raise typer.Exit(130)
    except BrokenPipeError:  # the reader went away (`gaitc check … | head`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        raise typer.Exit(141)  # as a shell reports a process killed by SIGPIPE
    except Exception as e:  # pragma: no cover - a bug in gaitc, not the user's mistake
        if os.environ.get("GAITC_DEBUG"):
            raise
        typer.echo(f"gaitc: internal error: {type(e).__name__}: {e} (set GAITC_DEBUG=1 for details; "
                   "please report it)", err=True)
        raise typer.Exit(3)
    raise typer.Exit(code)


@check_app.command("validity", cls=_Command, short_help="Say exactly whether each gait and transition is valid.")
def check_validity(
    paths: List[str] = typer.Argument(..., metavar="PATH", help="Files or folders (@rhex names a bundled library)."),
    format: Fmt = typer.Option(Fmt.text, "--format", metavar="text|json", help="text or json."),
) -> None:
    """Say, exactly, whether every instant of each gait and transition is supported."""

    def body() -> int:
        from ..api import check
        from ..report import gait_summary_line

        res = check(paths)
        if format == Fmt.json:
            typer.echo(_document(res.reports(), res.diagnostics))
        else:
            _emit_diagnostics(res, format)
            for name in res.reported:
                if name in res.gaits:
                    a = res.gaits[name]
                    typer.echo(gait_summary_line(a))
                    for v in a.stance.violations:
                        typer.echo(f"    invalid on [{float(v.start):.6g}, {float(v.end):.6g}): {v.reason}")
                else:
                    from ..timeline import transition_summary_line

                    typer.echo(transition_summary_line(res.transitions[name]))
        return 1 if res.errors else 0

    _guard(body)


@app.command("report", cls=_Command, short_help="Stance-count table, class, speeds and verdict per gait.")
def report(
    paths: List[str] = typer.Argument(..., metavar="PATH", help="Files or folders (@rhex names a bundled library)."),
    format: Fmt = typer.Option(Fmt.text, "--format", metavar="text|json", help="text or json."),
    html: Optional[Path] = typer.Option(None, "--html", metavar="FILE",
                                        help="Also write an offline HTML page with figures."),
) -> None:
    """Show each gait's stance-count table (paper Fig. 5/6), class, speeds and verdict."""

    def body() -> int:
        from ..api import check
        from ..report import gait_text

        if html is not None:  # (as compile's -o: a missing folder is created, a file in the way is refused)
            if html.is_dir():
                raise UsageError(f"--html {html}: is a folder; give the page's file name, e.g. {html / 'report.html'}")
            check_out_folder(html.parent, "--html", what=str(html))
        res = check(paths)
        if format == Fmt.json:
            typer.echo(_document(res.reports(), res.diagnostics))
        else:
            _emit_diagnostics(res, format)
            texts = []
            for name in res.reported:
                if name in res.gaits:
                    texts.append(gait_text(res.gaits[name]))
                else:
                    from ..timeline import transition_text

                    texts.append(transition_text(res.transitions[name]))
            typer.echo("\n\n".join(texts))
        if html is not None:
            from ..html import write_html

            written = write_html(res, html)
            typer.echo(f"wrote {written}", err=format == Fmt.json)  # (stdout stays one JSON document)
        return 1 if res.errors else 0

    _guard(body)


@app.command("compile", cls=_Command, short_help="Write checked lookup tables (json, csv, npz, C, yaml).")
def compile_cmd(
    paths: List[str] = typer.Argument(..., metavar="PATH", help="Files or folders (@rhex names a bundled library)."),
    out: Path = typer.Option(Path("."), "-o", "--out", metavar="DIR", help="Output folder."),
    formats: List[OutFmt] = typer.Option([OutFmt.json], "-f", "--format", metavar="FORMAT",
                                         help="json, csv, npz, c or yaml; repeat for several (-f c -f yaml)."),
    samples: int = typer.Option(1000, "--samples", metavar="N", help="Samples per table."),
    allow_invalid: bool = typer.Option(False, "--allow-invalid", help="Compile invalid gaits too."),
) -> None:
    """Write checked lookup tables, DIR/NAME.EXT per gait or transition, atomically."""

    def body() -> int:
        from ..api import blocking_errors, check, compile_outputs
        from ..emit import write_all

        check_out_folder(out, "-o")
        res = check(paths)
        outputs = compile_outputs(res, out, [f.value for f in formats], samples, allow_invalid)
        _emit_diagnostics(res, Fmt.text)
        if blocking_errors(res, allow_invalid):
            typer.echo("gaitc: nothing written", err=True)
            return 1
        folders = [p for p, _ in outputs if p.is_dir()]
        if folders:
            raise UsageError(f"cannot write {folders[0]}: a folder of that name is in the way (nothing written)")
        write_all(outputs)
        for p, _ in outputs:
            typer.echo(f"wrote {p}")
        return 1 if res.errors and not allow_invalid else 0

    _guard(body)


@app.command("transition", cls=_Command, short_help="Generate a verified transition from gait A to gait B.")
def transition_cmd(
    a: Optional[str] = typer.Argument(None, metavar="A", help="File with the source gait."),
    b: Optional[str] = typer.Argument(None, metavar="B", help="File with the target gait."),
    from_: Optional[str] = typer.Option(None, "--from", metavar="NAME", help="Source gait name (when A has several)."),
    to: Optional[str] = typer.Option(None, "--to", metavar="NAME", help="Target gait name (when B has several)."),
    out: Optional[Path] = typer.Option(None, "-o", "--out", metavar="PATH",
                                       help="Output .gait file (default FROM_to_TO.gait), "
                                            "or with --all the output folder (default: the current one)."),
    format: Fmt = typer.Option(Fmt.text, "--format", metavar="text|json", help="text or json (not with --all)."),
    all_: Optional[str] = typer.Option(None, "--all", metavar="DIR",
                                       help="Every ordered pair of gaits on the same robot in this folder, and "
                                            "OUT/SUMMARY.md. A gait that is not valid is reported and its pairs "
                                            "skipped (exit 1 at the end); a folder that does not load stops the run."),
    no_speed_match: bool = typer.Option(False, "--no-speed-match", help="Run B at its own period."),
    max_cycles: int = typer.Option(3, "--max-cycles", metavar="K", show_default=False,
                                   help="Every leg starts its switch within K cycles of A, counted "
                                        "from the transition's first switch: 1 to 8 (default 3); outside "
                                        "that range, a usage error (exit 2)."),
    order: Optional[str] = typer.Option(None, "--order", metavar="ORDER",
                                        help="Switching order constraint, e.g. '1 4, 2 5, 3 6'."),
    rule: Optional[str] = typer.Option(None, "--rule", metavar="RULE",
                                       help="Check the transition against this rule instead of "
                                            "the default one (docs/language.md 8.2): a rule as written after `valid "
                                            "when`, e.g. 'stance >= 2 and stance(left) >= 1', read against the source "
                                            "gait's robot (its groups; margin needs leg positions), and written as the "
                                            "file's `valid when`. With --all, read against each robot. A bad rule is "
                                            "a located diagnostic (--rule:LINE:COL), exit 1."),
    include_dynamic: bool = typer.Option(False, "--include-dynamic", help="With --all: include `valid when always` "
                                         "gaits. Left out by default, and the run says so; exit 1 when that "
                                         "leaves no pair."),
    jobs: int = typer.Option(0, "--jobs", metavar="N", help="With --all: worker processes (0 = one per core)."),
    name: Optional[str] = typer.Option(None, "--name", metavar="NAME",
                                       help="Name of the transition (default FROM_to_TO)."),
    no_pause: bool = typer.Option(False, "--no-pause", help="Use retimed flights only, even where pauses are allowed."),
) -> None:
    """Generate a verified transition from gait A to gait B (paper section IV-B).

    Exit status: 0 written; 1 a source error, an invalid gait, a bad --rule, gaits on different robots (G408) or no transition (G412, with a hint for the case); 2 bad usage.
    """  # the exit-status paragraph is one line: the help reflows it

    def body() -> int:
        from .transition import run_transition_cli

        return run_transition_cli(a=a, b=b, from_=from_, to=to, out=out, fmt=format.value, all_dir=all_,
                                  speed_match=not no_speed_match, max_cycles=max_cycles, order=order,
                                  include_dynamic=include_dynamic, jobs=jobs, name=name,
                                  allow_pause=not no_pause, rule=rule)

    _guard(body)


@app.command("plot", cls=_Command, short_help="Draw leg diagrams, footfalls, stance counts, transitions.")
def plot_cmd(
    path: Optional[str] = typer.Argument(None, metavar="PATH", help="A .gait file (gait or transition)."),
    out: Optional[Path] = typer.Option(None, "-o", "--out", metavar="OUT",
                                       help="OUT.png or OUT.svg (a folder with --all)."),
    name: Optional[str] = typer.Option(None, "--name", metavar="NAME",
                                       help="Which declaration, when the file has several."),
    all_: Optional[str] = typer.Option(None, "--all", metavar="DIR",
                                       help="Plot every gait and transition under this folder."),
) -> None:
    """Draw the paper's figures: leg diagram, footfalls, stance count, transitions."""

    def body() -> int:
        from ..plot import run_plot_cli

        return run_plot_cli(path=path, out=out, name=name, all_dir=all_)

    _guard(body)


@app.command("simulate", cls=_Command, short_help="Play a gait or transition on a MuJoCo model (needs [sim]).")
def simulate_cmd(
    path: str = typer.Argument(..., metavar="PATH",
                               help="A .gait file with a gait or a transition (@rhex/tripod.gait)."),
    duration: Optional[float] = typer.Option(None, "--duration", metavar="SECONDS",
                                             help="Seconds simulated (default 3; a transition: 1 s of its source "
                                                  "gait, the switch, then 2 s, or 10 s on stairs)."),
    terrain: str = typer.Option("flat", "--terrain", metavar="flat|stairs", help="flat or stairs."),
    name: Optional[str] = typer.Option(None, "--name", metavar="NAME",
                                       help="Which declaration, when the file has several."),
    json_: bool = typer.Option(False, "--json", help="Print the report as JSON."),
    render: Optional[Path] = typer.Option(None, "--render", metavar="FILE",
                                          help="Save the last frame as a PNG (MuJoCo EGL)."),
    video: Optional[Path] = typer.Option(None, "--video", metavar="FILE",
                                         help="Record the run: OUT.gif, or OUT.mp4 where ffmpeg "
                                              "is installed (25 frames per simulated second)."),
) -> None:
    """Play a gait or transition on a RHex-like MuJoCo model; report speed, roll, pitch, falls."""

    def body() -> int:
        from ..sim import VIDEO_FORMATS, SimSourceError, SimUnavailable, simulate, summary_text

        if terrain not in ("flat", "stairs"):
            raise UsageError(f"--terrain must be flat or stairs, not {terrain!r}")
        if duration is not None and not duration > 0:
            raise UsageError("--duration must be positive")
        if video is not None and video.suffix.lower() not in VIDEO_FORMATS:
            raise UsageError(f"--video must end in {' or '.join(VIDEO_FORMATS)}, not {video.name!r}")
        try:
            r = simulate(path, duration=duration, terrain=terrain, name=name,
                         render=str(render) if render else None, video=str(video) if video else None)
        except SimUnavailable as e:
            typer.echo(f"gaitc: error: {e}", err=True)
            return 2
        except SimSourceError as e:
            if json_:
                typer.echo(_document([], e.res.diagnostics))
            else:
                _emit_diagnostics(e.res, Fmt.text)
            return 1
        except ValueError as e:
            typer.echo(f"gaitc: error: {e}", err=True)
            return 1
        typer.echo(json.dumps(r, indent=2, ensure_ascii=False) if json_ else summary_text(r))
        return 0

    _guard(body)


def main() -> None:  # console entry point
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
