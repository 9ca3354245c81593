"""`gaitc import ocs2|champ|syropod`: another controller's gait file as `.gait` source, written atomically."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Optional

import typer

from .common import _CONTEXT, Command, Fmt, UsageError, _Group, app, check_out_folder, emit_diagnostics, guard

import_app = typer.Typer(cls=_Group, add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                         context_settings=_CONTEXT, help="Read other controllers' gait files into .gait source.")
app.add_typer(import_app, name="import")

QUAD_LEGS = {"LF": "left front", "RF": "right front", "LH": "left hind", "RH": "right hind"}  # OCS2's names
ROBOT_HELP = ("A .gait file declaring the robot (legs {legs}, no joints); without it a contact-only robot is "
              "written into OUT.")


@import_app.command("ocs2", cls=Command, short_help="Import an OCS2 / legged_control gait.info.")
def import_ocs2(
    info: str = typer.Argument(..., metavar="GAIT_INFO", help="The OCS2 gait file (boost INFO format)."),
    robot: Optional[str] = typer.Option(None, "--robot", metavar="ROBOT.gait",
                                        help=ROBOT_HELP.format(legs="LF RF LH RH")),
    out: Path = typer.Option(..., "-o", "--out", metavar="OUT.gait", help="The .gait file to write."),
) -> None:
    """Write every gait of GAIT_INFO's `list` as a .gait gait of the same name, with exact phases.

    Exit status: 0 written; 1 a malformed file or robot (located diagnostics, nothing written); 2 bad usage.
    """

    def read(taken: frozenset[str]):
        from ..bridges import ocs2
        from ..bridges.info import InfoError, read_info
        from ..parse import keywords

        try:
            f = read_info(info)
        except InfoError as e:
            return [], [e.diagnostic], e.sources, ocs2.OCS2_HEADER
        res = ocs2.read_gaits(f, keywords(), taken)
        return res.gaits, res.diagnostics, f.sources, ocs2.OCS2_HEADER

    guard(lambda: _import(info, robot, out, "OCS2", QUAD_LEGS, "quadruped", read))


@import_app.command("champ", cls=Command, short_help="Import CHAMP's gait parameters (gait.yaml).")
def import_champ(
    params: str = typer.Argument(..., metavar="GAIT_YAML", help="CHAMP's champ_config/config/gait/gait.yaml."),
    robot: Optional[str] = typer.Option(None, "--robot", metavar="ROBOT.gait",
                                        help=ROBOT_HELP.format(legs="LF RF LH RH")),
    out: Path = typer.Option(..., "-o", "--out", metavar="OUT.gait", help="The .gait file to write."),
) -> None:
    """Write CHAMP's one gait, its trot, as the .gait gait `trot`, with exact phases.

    Exit status: 0 written; 1 a malformed file or robot (located diagnostics, nothing written); 2 bad usage.
    """

    def read(taken: frozenset[str]):
        from ..bridges import champ

        res = champ.read_champ(params)
        return res.gaits, res.diagnostics, res.sources, champ.HEADER

    guard(lambda: _import(params, robot, out, "CHAMP", QUAD_LEGS, "quadruped", read))


@import_app.command("syropod", cls=Command, short_help="Import Syropod's gait parameters (gait.yaml).")
def import_syropod(
    params: str = typer.Argument(..., metavar="GAIT_YAML", help="syropod_highlevel_controller's config/gait.yaml."),
    robot: Optional[str] = typer.Option(None, "--robot", metavar="ROBOT.gait",
                                        help=ROBOT_HELP.format(legs="AR BR CR CL BL AL")),
    out: Path = typer.Option(..., "-o", "--out", metavar="OUT.gait", help="The .gait file to write."),
    step_frequency: str = typer.Option("1.0", "--step-frequency", metavar="HZ",
                                       help="Syropod's step_frequency (default 1.0, its default)."),
    time_delta: str = typer.Option("0.02", "--time-delta", metavar="S",
                                   help="Syropod's time_delta, its control period (default 0.02, its default)."),
) -> None:
    """Write every gait of a Syropod gait.yaml as a .gait gait of the same name, with exact phases.

    Exit status: 0 written; 1 a malformed file or robot (located diagnostics, nothing written); 2 bad usage.
    """

    def read(taken: frozenset[str]):
        from ..bridges import syropod
        from ..parse import keywords

        res = syropod.read_syropod(params, step_frequency, time_delta, keywords=keywords(), taken=taken)
        return res.gaits, res.diagnostics, res.sources, syropod.HEADER

    from ..bridges.syropod import LABELS, SYROPOD_LEGS

    guard(lambda: _import(params, robot, out, "Syropod", {leg: LABELS[leg] for leg in SYROPOD_LEGS}, "hexapod",
                          read))


def _import(path: str, robot: str | None, out: Path, stack: str, labels: dict[str, str], default: str,
            read: Callable) -> int:
    """The shared body: check the paths and the robot, read, report, write OUT atomically."""
    from ..bridges import ocs2
    from ..emit import write_all
    from ..errors import format_text

    if out.is_dir():
        raise UsageError(f"-o {out}: is a folder; give the .gait file to write")
    check_out_folder(out.parent, "-o", str(out))
    if not Path(path).is_file():
        raise UsageError(f"{path}: no such file")
    legs = tuple(labels)
    if robot is None:
        robot_name, ids, preamble = default, {leg: leg for leg in legs}, ocs2.default_robot(default, stack, labels)
    else:
        found = _robot(robot, out, legs)
        if isinstance(found, int):
            return found
        robot_name, ids, preamble = found
    gaits, diagnostics, sources, header = read(frozenset({robot_name}))
    for d in diagnostics:
        typer.echo(format_text(d, sources), err=True)
    if any(d.severity == "error" for d in diagnostics):
        typer.echo("gaitc: nothing written", err=True)
        return 1
    text = ocs2.gait_source(gaits, path, robot_name, ids, preamble, header, legs)
    write_all([(out, text.encode("utf-8"))])
    if robot is None:
        typer.echo(f"gaitc: no --robot: wrote robot {default!r} (legs {' '.join(legs)}, contacts only, "
                   f"`valid when always`) into {out}", err=True)
    typer.echo(f"wrote {out} ({len(gaits)} gait{'s' if len(gaits) != 1 else ''})")
    return 0


def _robot(path: str, out: Path, legs: tuple[str, ...]) -> tuple[str, dict[str, str], list[str]] | int:
    """The --robot file's robot: (name, the format's leg -> its id, the import line), or an exit
    status after printing why it cannot be used."""
    from .. import codes
    from ..api import check
    from ..bridges import ocs2
    from ..errors import Span, diag, format_text

    res = check([path], transitions=False)
    if res.errors:
        emit_diagnostics(res, Fmt.text)
        typer.echo("gaitc: nothing written", err=True)
        return 1
    key = res.checked.program.roots[0]
    robots = [res.checked.robots[n] for n in res.checked.declared_in(key) if n in res.checked.robots]
    fitting = [r for r in robots if ocs2.robot_legs(r, legs) is not None]
    want = " ".join(legs)
    problem = None
    if not fitting:
        at = robots[0].span if robots else Span(path, 1, 1, 1, 2)
        what = (f"robot {robots[0].name!r} has legs {' '.join(robots[0].leg_ids)}" if len(robots) == 1
                else f"none of its {len(robots)} robots has exactly those legs" if robots else "it declares no robot")
        problem = diag(codes.IMPORT_ROBOT, f"--robot {path}: no robot with legs {want}; {what}", at,
                       f"declare one robot whose legs are {want} (any order, any case)")
    elif len(fitting) > 1:
        problem = diag(codes.IMPORT_ROBOT, f"--robot {path}: {len(fitting)} robots have legs {want} "
                       f"({', '.join(r.name for r in fitting)})", fitting[1].span,
                       "give a file declaring one of them")
    elif fitting[0].joints:
        r = fitting[0]
        problem = diag(codes.IMPORT_ROBOT_JOINTS,
                       f"robot {r.name!r} declares joints ({', '.join(j.name for j in r.joints)}); the imported "
                       "file has no joint trajectories to give them", r.span,
                       "import onto a robot without joints, then add `shape` lines and switch the gaits over")
    if problem is not None:
        typer.echo(format_text(problem, res.sources), err=True)
        typer.echo("gaitc: nothing written", err=True)
        return 1
    r = fitting[0]
    ids = ocs2.robot_legs(r, legs)
    assert ids is not None
    if path.startswith("@"):
        where = path
    else:
        where = Path(os.path.relpath(Path(path).resolve(), out.resolve().parent)).as_posix()
    return r.name, ids, [f'import "{where}"  # the robot, from --robot']
