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
) -> None:
    """Write checked lookup tables, DIR/NAME.EXT per gait or transition, atomically (-f ocs2: DIR/gait.info)."""

    def body() -> int:
        from ..api import blocking_errors, check, compile_outputs
        from ..emit import write_all

        check_out_folder(out, "-o")
        res = check(paths)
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
