"""`gaitc plot`: the paper's figures of a gait or transition, or of a whole folder; the valid
set of a family."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..errors import format_text
from .common import Command, UsageError, app, guard


@app.command("plot", cls=Command, short_help="Draw leg diagrams, footfalls, stance counts, transitions.")
def plot_cmd(
    path: Optional[str] = typer.Argument(None, metavar="PATH", help="A .gait file (gait, transition or family)."),
    out: Optional[Path] = typer.Option(None, "-o", "--out", metavar="OUT",
                                       help="OUT.png or OUT.svg (a folder with --all)."),
    name: Optional[str] = typer.Option(None, "--name", metavar="NAME",
                                       help="Which declaration (a gait, transition or family), when the file has "
                                            "several."),
    family: bool = typer.Option(False, "--family", help="Draw the file's family (its valid set); without it, a file "
                                "that declares a family draws it too."),
    samples: Optional[int] = typer.Option(None, "--samples", metavar="N",
                                          help="A family's members drawn per parameter (default 201 for one "
                                               "parameter, 31 for two); the valid set itself is exact."),
    all_: Optional[str] = typer.Option(None, "--all", metavar="DIR",
                                       help="Plot every gait and transition under this folder."),
) -> None:
    """Draw the paper's figures: leg diagram, footfalls, stance count, transitions."""

    def body() -> int:
        return run_plot_cli(path=path, out=out, name=name, all_dir=all_, family=family, samples=samples)

    guard(body)


def _format_of(out: Path) -> str:
    from ..plot import FORMATS

    ext = out.suffix.lower().lstrip(".")
    if ext not in FORMATS:
        raise UsageError(f"-o must end in .png or .svg, got {out.name!r}")
    return ext


def run_plot_cli(path: str | None, out: Path | None, name: str | None, all_dir: str | None, family: bool = False,
                 samples: int | None = None) -> int:
    """`gaitc plot PATH [-o OUT.png|svg] [--name NAME] [--family] [--samples N]` and
    `gaitc plot --all DIR [-o OUTDIR]`.

    Writes nothing when a source error blocks the analysis (exit 1). An invalid gait,
    transition or family is still drawn — its invalid intervals or pieces in red — and the
    exit status is 1. A file that declares a family (or `--family`, or `--name FAMILY`)
    draws the family's valid set; `--all` draws gaits and transitions only.
    """
    from .. import codes
    from ..api import INVALIDITY, check, select
    from ..emit import write_all
    from ..plot import render

    _check_usage(path, name, all_dir, family, samples)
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
    # an invalid family is drawn, as an invalid gait is: its figure shows where
    blocking = [d for d in res.errors if d.code not in (*INVALIDITY, codes.FAMILY_INVALID)]
    if blocking:
        _echo("gaitc: nothing written", err=True)
        return 1
    if all_dir is None and _wants_family(res, path, name, family, samples):
        assert path is not None
        return _plot_family(res, path, name, out, fmt if out is not None else "png", samples)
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


def _check_usage(path: str | None, name: str | None, all_dir: str | None, family: bool, samples: int | None) -> None:
    """Usage errors found from the options alone, before any work."""
    if samples is not None and not 2 <= samples <= 1001:
        raise UsageError(f"--samples {samples}: give a number of members per parameter from 2 to 1001")
    if all_dir is not None and (family or samples is not None):
        raise UsageError("--family and --samples draw one family; they cannot be used with --all")
    if path is not None and all_dir is not None:
        raise UsageError("give either a PATH or --all DIR, not both")
    if path is None and all_dir is None:
        raise UsageError("nothing to plot: give a .gait file, or --all DIR")
    if all_dir is not None and name is not None:
        raise UsageError("--name picks one declaration; it cannot be used with --all")


def _wants_family(res, path: str | None, name: str | None, family: bool, samples: int | None) -> bool:
    """Whether the command draws a family: asked for (`--family`), named (`--name F`), or the
    file (not a folder or library: `@rhex` holds a family among many gaits) declares one and no
    declaration is named. Usage errors for a name that is nothing, and for `--samples` without
    a family."""
    if name is not None and name not in res.analyses and name not in res.families and res.reported_families:
        others = ", ".join(res.reported) or "none"
        raise UsageError(f"--name {name}: no gait, transition or family of that name in {path} (families: "
                         f"{', '.join(res.reported_families)}; gaits and transitions: {others})")
    if family:
        return True
    one_file = path is not None and path.endswith(".gait")
    wanted = (name in res.families and name not in res.analyses if name is not None
              else bool(res.reported_families) and one_file)
    if not wanted and samples is not None:
        raise UsageError(f"--samples sets how many members of a family are drawn; {name or path} is no family")
    return wanted


def _plot_family(res, path: str, name: str | None, out: Path | None, fmt: str, samples: int | None) -> int:
    from ..emit import write_all
    from ..plot import render_family

    names = res.reported_families
    if name is not None:
        if name not in res.families:
            raise UsageError(f"--name {name}: no family of that name in {path} "
                             f"(families: {', '.join(names) or 'none'})")
        fa = res.families[name]
    elif len(names) == 1:
        fa = res.families[names[0]]
    elif not names:
        raise UsageError(f"{path} declares no family (--family draws a family's valid set)")
    else:
        raise UsageError(f"{path} declares {len(names)} families ({', '.join(names)}); choose one with --name")
    n = len(fa.family.params)
    if n > 2:
        raise UsageError(f"family {fa.name!r} has {n} parameters: gaitc plot draws the valid set of a family of one "
                         "or two parameters (nothing written); `gaitc check validity` decides it, and a family "
                         "with all but two of them fixed draws as a map")
    target = Path(out) if out is not None else Path(f"{fa.name}.png")
    write_all([(target, render_family(fa, fmt, samples))])
    _echo(f"wrote {target}")
    if not fa.ok:
        _echo(f"gaitc: family {fa.name} is not valid over its whole range; its figure marks the invalid "
              "members in red", err=True)
    return 1 if res.errors else 0


def _echo(msg: str, err: bool = False) -> None:
    typer.echo(msg, err=err)
