"""`gaitc plot`: the paper's figures of a gait or transition, or of a whole folder."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..errors import format_text
from .common import Command, UsageError, app, guard


@app.command("plot", cls=Command, short_help="Draw leg diagrams, footfalls, stance counts, transitions.")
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
        return run_plot_cli(path=path, out=out, name=name, all_dir=all_)

    guard(body)


def _format_of(out: Path) -> str:
    from ..plot import FORMATS

    ext = out.suffix.lower().lstrip(".")
    if ext not in FORMATS:
        raise UsageError(f"-o must end in .png or .svg, got {out.name!r}")
    return ext


def run_plot_cli(path: str | None, out: Path | None, name: str | None, all_dir: str | None) -> int:
    """`gaitc plot PATH [-o OUT.png|svg] [--name NAME]` and `gaitc plot --all DIR [-o OUTDIR]`.

    Writes nothing when a source error blocks the analysis (exit 1). An invalid gait or
    transition is still drawn — its invalid intervals in red — and the exit status is 1.
    """
    from ..api import INVALIDITY, check, select
    from ..emit import write_all
    from ..plot import render

    if path is not None and all_dir is not None:
        raise UsageError("give either a PATH or --all DIR, not both")
    if path is None and all_dir is None:
        raise UsageError("nothing to plot: give a .gait file, or --all DIR")
    if all_dir is not None and name is not None:
        raise UsageError("--name picks one declaration; it cannot be used with --all")
    if all_dir is not None:
        out_dir = Path(out) if out is not None else Path(".")
        if out_dir.exists() and not out_dir.is_dir():
            raise UsageError(f"with --all, -o must be a folder; {out_dir} is a file")
    elif out is not None:
        fmt = _format_of(Path(out))
    target = all_dir if all_dir is not None else path
    assert target is not None
    res = check([target])
    for d in res.diagnostics:
        _echo(format_text(d, res.sources), err=True)
    blocking = [d for d in res.errors if d.code not in INVALIDITY]
    if blocking:
        _echo("gaitc: nothing written", err=True)
        return 1
    if all_dir is not None:
        names = list(res.reported)
        if not names:
            _echo(f"gaitc: no gaits or transitions under {all_dir}", err=True)
            return 1
        targets = [(n, out_dir / f"{n}.png", "png") for n in names]
    else:
        if name is None and not res.reported:
            _echo(f"gaitc: {path} declares no gait or transition", err=True)
            return 1
        name = select(res, name, str(path))
        if out is None:
            out, fmt = Path(f"{name}.png"), "png"
        targets = [(name, Path(out), fmt)]
    outputs = [(p, render(res, n, f)) for n, p, f in targets]
    write_all(outputs)
    for p, _ in outputs:
        _echo(f"wrote {p}")
    invalid = [n for n, _, _ in targets if not (s := res.analyses[n].stance) or not s.valid]
    for n in invalid:
        _echo(f"gaitc: {n} is invalid; its figure marks the invalid intervals in red", err=True)
    return 1 if res.errors else 0


def _echo(msg: str, err: bool = False) -> None:
    typer.echo(msg, err=err)
