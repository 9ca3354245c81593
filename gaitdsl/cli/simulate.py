"""`gaitc simulate`: check the file, pick the declaration, run `gaitdsl.sim`, print the result."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from ..loader import UsageError

if TYPE_CHECKING:
    from ..api import Result


def run(path: str, duration: float | None, terrain: str, name: str | None, json_: bool, render: Path | None,
        video: Path | None) -> int:
    """The command's body: its exit status (usage errors are raised as `UsageError`)."""
    # imported here: gaitdsl.sim brings numpy, and cli/__init__ may import this module early
    from .. import sim
    from ..api import blocking_errors, check
    from . import Fmt, _document, _emit_diagnostics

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
                typer.echo(_document([], res.diagnostics))
            else:
                _emit_diagnostics(res, Fmt.text)
            return 1
        r = sim.simulate(res, _pick(res, name, path), duration=duration, terrain=terrain,
                         render=str(render) if render else None, video=str(video) if video else None)
    except ValueError as e:
        typer.echo(f"gaitc: error: {e}", err=True)
        return 1
    typer.echo(json.dumps(r, indent=2, ensure_ascii=False) if json_ else sim.summary_text(r))
    return 0


def _pick(res: Result, name: str | None, path: str) -> str:
    """The gait or transition to simulate: `name`, the file's only one, or its only transition."""
    names = [n for n in res.reported if n in res.gaits or n in res.transitions]
    if name is not None:
        if name not in names:
            raise UsageError(f"{path} declares no gait or transition {name!r} (it has: {', '.join(names) or 'none'})")
        return name
    if len(names) == 1:
        return names[0]
    if not names:
        raise UsageError(f"{path} declares no gait or transition")
    # a file with a transition and the gaits it imports: prefer the transition
    trs = [n for n in names if n in res.transitions]
    if len(trs) == 1:
        return trs[0]
    raise UsageError(f"{path} declares several: {', '.join(names)}; choose one with --name")
