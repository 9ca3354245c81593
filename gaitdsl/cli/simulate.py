"""`gaitc simulate`: check the file, pick the declaration, run `gaitdsl.sim`, print the result."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer

from .common import Command, Fmt, UsageError, app, document, emit_diagnostics, guard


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
    """Play a gait or transition on a MuJoCo model of its robot; report speed, roll, pitch, falls, slip."""

    def body() -> int:
        return run(path, duration, terrain, name, json_, render, video)

    guard(body)


def run(path: str, duration: float | None, terrain: str, name: str | None, json_: bool, render: Path | None,
        video: Path | None) -> int:
    """The command's body: its exit status (usage errors are raised as `UsageError`)."""
    # imported here: gaitdsl.sim brings numpy, and cli/__init__ may import this module early
    from .. import sim
    from ..api import blocking_errors, check, select

    if terrain not in ("flat", "stairs"):
        raise UsageError(f"--terrain must be flat or stairs, not {terrain!r}")
    if duration is not None and not duration > 0:
        raise UsageError("--duration must be positive")
    if video is not None and video.suffix.lower() not in sim.VIDEO_FORMATS:
        raise UsageError(f"--video must end in {' or '.join(sim.VIDEO_FORMATS)}, not {video.name!r}")
    try:
        sim.import_mujoco()  # before reading the file: without MuJoCo nothing else matters
    except sim.SimUnavailable as e:
        typer.echo(f"gaitc: error: {e}", err=True)
        return 2
    try:
        res = check([path])
        if blocking_errors(res, allow_invalid=True):  # an invalid gait is still simulated
            if json_:
                typer.echo(document([], res.diagnostics))
            else:
                emit_diagnostics(res, Fmt.text)
            return 1
        r = sim.simulate(res, select(res, name, path, prefer_transition=True), duration=duration, terrain=terrain,
                         render=str(render) if render else None, video=str(video) if video else None)
    except ValueError as e:
        typer.echo(f"gaitc: error: {e}", err=True)
        return 1
    typer.echo(json.dumps(r, indent=2, ensure_ascii=False) if json_ else sim.summary_text(r))
    return 0
