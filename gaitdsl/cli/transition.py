"""`gaitc transition`: one pair, or every ordered pair of a folder (`--all`) in parallel.

The search and the checked files come from `gaitdsl.transition.run`; this module parses the
options, picks the two gaits and prints what happened.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .common import Command, Fmt, UsageError, app, check_out_folder, guard


@app.command("transition", cls=Command, short_help="Generate a verified transition from gait A to gait B.")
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
    """  # noqa: E501  (the exit-status paragraph is one line: the help reflows it)

    def body() -> int:
        return run_transition_cli(a=a, b=b, from_=from_, to=to, out=out, fmt=format.value, all_dir=all_,
                                  speed_match=not no_speed_match, max_cycles=max_cycles, order=order,
                                  include_dynamic=include_dynamic, jobs=jobs, name=name,
                                  allow_pause=not no_pause, rule=rule)

    guard(body)


def _echo(msg: str, err: bool = False) -> None:
    typer.echo(msg, err=err)


def _emit(diagnostics, sources, fmt: str) -> None:
    """Diagnostics as the other commands show them: text on stderr, or a JSON document."""
    from ..errors import format_text
    from .common import document

    if fmt == "json":
        _echo(document([], diagnostics))
    else:
        for d in diagnostics:
            _echo(format_text(d, sources), err=True)


def _check_name(res, name: str, given: bool, a_name: str, b_name: str) -> None:
    """The transition's name becomes a declaration in a file that imports the gaits' files:
    a valid name that nothing in their scope declares (else the file would not check)."""
    import re

    from ..parse import KEYWORDS

    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        raise UsageError(f"--name {name!r} is not a name: use letters, digits and _, not starting with a digit")
    if name in KEYWORDS:
        raise UsageError(f"--name {name!r} is a keyword of the language; choose another, e.g. {name}_1")
    prog, origin = res.checked.program, res.checked.origin
    scope = set(prog.visible(origin[a_name])) | set(prog.visible(origin[b_name]))
    if name in origin and origin[name] in scope:
        where = prog.files[origin[name]].display
        what = f"--name {name}" if given else f"the default name {name}"
        raise UsageError(f"{what}: {where} already declares {name!r}; choose another name with --name")


def _check_out_file(out_path: Path) -> None:
    if out_path.is_dir():
        raise UsageError(f"-o {out_path}: is a folder; give the transition's file, e.g. {out_path / 'NAME.gait'}")
    check_out_folder(out_path.parent, "-o", what=str(out_path))


def run_transition_cli(*, a, b, from_, to, out, fmt, all_dir, speed_match, max_cycles, order,
                       include_dynamic, jobs, name=None, allow_pause=True, rule=None) -> int:
    """The command's body: usage checks, then one pair or `--all`; returns the exit status."""
    from ..api import check, rule_from_text, select
    from ..emit import write_all
    from ..errors import format_text
    from ..transition.run import RecheckFailed, Settings, check_max_cycles, one

    check_max_cycles(max_cycles)
    if all_dir is not None:
        given = [flag for flag, v in (("A", a), ("B", b), ("--from", from_), ("--to", to), ("--name", name)) if v]
        if given:
            raise UsageError(f"--all DIR does every pair of the folder; it takes no {', '.join(given)}")
        if fmt == "json":
            raise UsageError("--all writes OUTDIR/SUMMARY.md; --format json is for one transition")
        return run_all(all_dir, out, speed_match=speed_match, max_cycles=max_cycles, include_dynamic=include_dynamic,
                       jobs=jobs, order=order, allow_pause=allow_pause, rule_text=rule)
    if a is None or b is None:
        raise UsageError("give two files, A.gait B.gait (or --all DIR)")
    res = check([a, b])
    if res.errors:
        _emit(res.diagnostics, res.sources, fmt)
        return 1
    roots = res.checked.program.roots
    a_name = select(res, from_, a, flag="--from", key=roots[0], kinds=("gait",))
    b_name = select(res, to, b, flag="--to", key=roots[-1], kinds=("gait",))
    if a_name == b_name:
        raise UsageError(f"source and target are the same gait ({a_name}); give --from and --to")
    _check_name(res, name or f"{a_name}_to_{b_name}", name is not None, a_name, b_name)
    name = name or f"{a_name}_to_{b_name}"
    out_path = Path(out) if out is not None else Path(f"{name}.gait")
    _check_out_file(out_path)
    settings = Settings(speed_match, max_cycles, order, allow_pause, None, rule is not None)
    if rule is not None and res.gaits[a_name].robot.name == res.gaits[b_name].robot.name:
        rule_obj, ds = rule_from_text(rule, res.gaits[a_name].robot)
        if rule_obj is None:
            _emit(ds, {"--rule": rule}, fmt)
            return 1
        settings = Settings(speed_match, max_cycles, order, allow_pause, rule_obj, True)
    try:
        pair = one(res, a_name, b_name, out_path, name, settings, b_key=roots[-1], b_path=b, notes=fmt != "json")
    except RecheckFailed as e:
        for d in e.checked.diagnostics:
            _echo(format_text(d, e.checked.sources), err=True)
        raise RuntimeError(str(e)) from None
    if pair.text is None or pair.found is None or pair.analysis is None:
        _emit(pair.diagnostics, res.sources, fmt)
        return 1
    write_all([(out_path, pair.text.encode("utf-8"))])
    ta, found = pair.analysis, pair.found
    if fmt == "json":
        from ..timeline import transition_report
        from .common import document

        report = transition_report(ta, proven_optimal=found.proven_optimal)
        report["source"] = str(out_path)
        _echo(document([report], []))
    else:
        _echo(f"wrote {out_path}: {a_name} -> {b_name}, ratio {float(found.ratio):.4g}, "
              f"duration {float(found.duration):.4g} s"
              + ("" if found.proven_optimal else " (not proven optimal: see the file's header)"))
        _echo(ta.text().replace(ta.transition.source, str(out_path)))
    return 0


def run_all(all_dir: str, out, *, speed_match: bool, max_cycles: int, include_dynamic: bool, jobs: int,
            order: str | None, allow_pause: bool = True, rule_text: str | None = None) -> int:
    """`--all`: every ordered pair of a folder (`gaitdsl.transition.run.every_pair`), printed."""
    from ..errors import format_text
    from ..transition.run import Settings, every_pair

    out_dir = Path(out) if out is not None else Path(".")
    if jobs < 0:
        raise UsageError(f"--jobs must be 0 (one worker per core) or more, not {jobs}")
    check_out_folder(out_dir, "-o")
    run = every_pair(all_dir, out_dir, Settings(speed_match, max_cycles, order, allow_pause), rule_text=rule_text,
                     include_dynamic=include_dynamic, jobs=jobs)
    for m in run.load_errors + run.messages:
        _echo(format_text(m.diagnostic, m.sources), err=True)
    if run.error is not None:
        _echo(f"gaitc: error: {run.error}", err=True)
    if run.load_errors or run.error is not None or not run.summary:
        return run.status
    _echo("\n".join(run.summary[4:]))
    _echo(f"{run.written} transitions written to {out_dir} for {len(run.pairs)} ordered pairs in "
          f"{run.seconds:.1f} s ({run.workers} worker{'s' * (run.workers > 1)})")
    for x in run.left_out:
        _echo(f"gaitc: {x}", err=True)
    return run.status
