"""`gaitc simulate`: check the file, pick the declaration, run `gaitdsl.sim`, print the result."""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Optional

import typer

from .common import Command, Fmt, UsageError, app, document, emit_diagnostics, guard

if TYPE_CHECKING:
    from ..api import Result


@app.command("simulate", cls=Command, short_help="Play a gait or transition on a MuJoCo model (needs [sim]).")
def simulate_cmd(
    path: str = typer.Argument(..., metavar="PATH",
                               help="A .gait file with a gait or a transition (@rhex/tripod.gait), or a "
                                    "family to steer (--steer)."),
    duration: Optional[float] = typer.Option(None, "--duration", metavar="SECONDS",
                                             help="Seconds simulated (default 3; a transition: 1 s of its source "
                                                  "gait, the switch, then 2 s, or 10 s on stairs)."),
    terrain: str = typer.Option("flat", "--terrain", metavar="flat|stairs", help="flat or stairs."),
    name: Optional[str] = typer.Option(None, "--name", metavar="NAME",
                                       help="Which declaration, when the file has several (with --steer: which "
                                            "family)."),
    steer: Optional[str] = typer.Option(None, "--steer", metavar="T:V,...",
                                        help="Steer the file's one-parameter family live: TIME:VALUE pairs, seconds "
                                             "from 0 and a parameter value, each held until the next "
                                             "(\"0:0, 2:1, 4:-1\"). The parameter moves at most its whole range "
                                             "per second and stays in the exact valid set (default duration: the "
                                             "last time + 3 s)."),
    json_: bool = typer.Option(False, "--json", help="Print the report as JSON."),
    render: Optional[Path] = typer.Option(None, "--render", metavar="FILE",
                                          help="Save the last frame as a PNG (MuJoCo EGL)."),
    video: Optional[Path] = typer.Option(None, "--video", metavar="FILE",
                                         help="Record the run: OUT.gif, or OUT.mp4 where ffmpeg "
                                              "is installed (25 frames per simulated second)."),
) -> None:
    """Play a gait or transition on a MuJoCo model of its robot; report speed, roll, pitch, falls, slip.
    With --steer, play a family, its parameter steered live; report the heading rate too."""

    def body() -> int:
        return run(path, duration, terrain, name, json_, render, video, steer)

    guard(body)


def run(path: str, duration: float | None, terrain: str, name: str | None, json_: bool, render: Path | None,
        video: Path | None, steer: str | None = None) -> int:
    """The command's body: its exit status (usage errors are raised as `UsageError`)."""
    # imported here: gaitdsl.sim brings numpy, and cli/__init__ may import this module early
    from .. import codes, sim
    from ..api import blocking_errors, check, select

    commands = None
    if steer is not None:
        try:
            commands = sim.parse_steer(steer)
        except sim.SteerError as e:
            raise UsageError(str(e)) from None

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
        # an invalid gait is still simulated; a family partly invalid is steered in its valid set
        blocking = [d for d in blocking_errors(res, allow_invalid=True)
                    if not (commands is not None and d.code == codes.FAMILY_INVALID)]
        if blocking:
            if json_:
                typer.echo(document([], res.diagnostics))
            else:
                emit_diagnostics(res, Fmt.text)
            return 1
        if commands is not None:
            family = _steered_family(res, name, path)
            r, steering = sim.simulate_steered(res, family, commands, duration=duration, terrain=terrain,
                                               render=str(render) if render else None,
                                               video=str(video) if video else None)
            for c in steering.clamps:
                typer.echo(f"gaitc: warning: --steer {c.at_s:g}:{_exact(c.requested)}: {steering.parameter} = "
                           f"{_exact(c.requested)} is outside the valid set "
                           + (f"{c.valid.text()}" if len(steering.valid_set) == 1 else
                              f"piece {c.valid.text()} the run steers in (the parameter moves continuously and "
                              "cannot cross an invalid gap)")
                           + f"; steering to {_exact(c.played)} instead", err=True)
        else:
            r = sim.simulate(res, select(res, name, path, prefer_transition=True), duration=duration,
                             terrain=terrain, render=str(render) if render else None,
                             video=str(video) if video else None)
    except ValueError as e:
        typer.echo(f"gaitc: error: {e}", err=True)
        return 1
    typer.echo(json.dumps(r, indent=2, ensure_ascii=False) if json_ else sim.summary_text(r))
    return 0


def _exact(x: Fraction) -> str:
    from ..check.family import exact_text

    return exact_text(x)


def _steered_family(res: Result, name: str | None, path: str) -> str:
    """The family --steer steers: `name`, else the only one declared; one parameter. `UsageError` otherwise."""
    fams = res.reported_families
    if name is not None:
        if name not in res.families:
            what = "a gait" if name in res.gaits else "a transition" if name in res.transitions else "not declared"
            raise UsageError(f"--steer steers a family; {name} is {what} in {path} "
                             f"(families: {', '.join(fams) or 'none'})")
        fam = name
    elif len(fams) == 1:
        fam = fams[0]
    elif not fams:
        raise UsageError(f"--steer steers a family, and {path} declares none; simulate its gaits without --steer")
    else:
        raise UsageError(f"{path} declares {len(fams)} families ({', '.join(fams)}); choose one with --name")
    params = res.families[fam].family.params
    if len(params) != 1:
        raise UsageError(f"--steer steers a family of one parameter; {fam} has {len(params)} "
                         f"({', '.join(p.name for p in params)}): simulate one of its members instead")
    return fam
