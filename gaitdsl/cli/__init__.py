"""`gaitc`: a thin typer layer over `gaitdsl.api`, one module per command.

Exit status: 0 all good; 1 a source error, an invalid gait or transition, or no transition
found; 2 bad usage. Diagnostics go to stderr (text) or into the JSON document (stdout).
A user's mistake never produces a traceback; an internal error says so briefly (set
GAITC_DEBUG=1 for the traceback).

Each command module only parses its options, calls the library and formats what it returns;
the library's modules are imported inside the command bodies, so start-up stays light.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Optional

import typer

from . import check, report, compile, transition, plot  # noqa: F401,I001  (each registers its command, in this order)
from .common import (Command, Fmt, OutFmt, UsageError, app, check_app, check_out_folder, document,
                     emit_diagnostics, guard)

__all__ = ["Fmt", "OutFmt", "app", "check_app", "check_out_folder", "main"]


@app.command("simulate", cls=Command, short_help="Play a gait or transition on a MuJoCo model (needs [sim]).")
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
                typer.echo(document([], e.res.diagnostics))
            else:
                emit_diagnostics(e.res, Fmt.text)
            return 1
        except ValueError as e:
            typer.echo(f"gaitc: error: {e}", err=True)
            return 1
        typer.echo(json.dumps(r, indent=2, ensure_ascii=False) if json_ else summary_text(r))
        return 0

    guard(body)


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
