"""`gaitc compile`: checked lookup tables in json, csv, npz, C and ROS 2 YAML, written atomically."""

from __future__ import annotations

from pathlib import Path
from typing import List

import typer

from .common import Command, Fmt, OutFmt, UsageError, app, check_out_folder, emit_diagnostics, guard


@app.command("compile", cls=Command, short_help="Write checked lookup tables (json, csv, npz, C, yaml) or an OCS2 "
             "gait.info.")
def compile_cmd(
    paths: List[str] = typer.Argument(..., metavar="PATH", help="Files or folders (@rhex names a bundled library)."),
    out: Path = typer.Option(Path("."), "-o", "--out", metavar="DIR", help="Output folder."),
    formats: List[OutFmt] = typer.Option([OutFmt.json], "-f", "--format", metavar="FORMAT",
                                         help="json, csv, npz, c or yaml, or ocs2 (one DIR/gait.info with every gait "
                                              "and transition); repeat for several (-f c -f yaml)."),
    samples: int = typer.Option(1000, "--samples", metavar="N", help="Samples per table."),
    allow_invalid: bool = typer.Option(False, "--allow-invalid", help="Compile invalid gaits too."),
    ats: List[str] = typer.Option(None, "--at", metavar="P=V,...",
                                  help="Compile the member of the file's family at these parameter values "
                                       "(turn=0.3); repeat or separate with commas for several."),
    grids: List[str] = typer.Option(None, "--grid", metavar="P=N,...",
                                    help="With -f npz: one table of the family over N values of each parameter, "
                                         "from its lowest to its highest (turn=21); --at fixes the others."),
    name: str = typer.Option(None, "--name", metavar="FAMILY", help="The family, when the file has several."),
) -> None:
    """Write checked lookup tables, DIR/NAME.EXT per gait or transition, atomically (-f ocs2: DIR/gait.info)."""

    at = ",".join(ats) if ats else None  # (--at k=1 --at q=2 is --at k=1,q=2)
    grid = ",".join(grids) if grids else None

    def body() -> int:
        from ..api import blocking_errors, check, compile_outputs
        from ..emit import write_all

        check_out_folder(out, "-o")
        res = check(paths)
        if grid is not None or at is not None:
            from ..api import family_grid, family_member, select_family

            fa = select_family(res, name, " ".join(paths))
            res.checked.diagnostics.items[:] = [d for d in res.checked.diagnostics.items if d.span is None
                                                or d.code != "G366"]  # (the member's own check decides)
            res.families = {}
            if grid is not None:
                if [f.value for f in formats] != ["npz"]:
                    raise UsageError("--grid writes one npz table: give -f npz")
                made = family_grid(res, fa, grid, at, samples, allow_invalid)
                emit_diagnostics(res, Fmt.text)
                if made is None or blocking_errors(res, allow_invalid):
                    typer.echo("gaitc: nothing written", err=True)
                    return 1
                write_all([(out / made[0], made[1])])
                typer.echo(f"wrote {out / made[0]}")
                return 0
            assert at is not None  # (no --grid, so --at brought us here)
            family_member(res, fa, at)
        outputs = compile_outputs(res, out, [f.value for f in formats], samples, allow_invalid)
        emit_diagnostics(res, Fmt.text)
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

    guard(body)
