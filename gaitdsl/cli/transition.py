"""`gaitc transition`: one pair, or every ordered pair of a folder (`--all`) in parallel."""

from __future__ import annotations

import os
from pathlib import Path

from ..transition import DifferentRobots, GaitBreaksRule, LegCannotSwitch, NoTransition, generate, recheck
from ..transition.source import UnwritableNumber


def _echo(msg: str, err: bool = False) -> None:
    import typer

    typer.echo(msg, err=err)


def _document(diagnostics, reports=()) -> str:
    import json

    return json.dumps({"gaitc": 1, "reports": list(reports), "diagnostics": [d.to_json() for d in diagnostics]},
                      indent=2, ensure_ascii=False)


def _emit(diagnostics, sources, fmt: str) -> None:
    """Diagnostics as the other commands show them: text on stderr, or a JSON document."""
    from ..errors import format_text

    if fmt == "json":
        _echo(_document(diagnostics))
    else:
        for d in diagnostics:
            _echo(format_text(d, sources), err=True)


def _gaits_in(res, path_key: str) -> list[str]:
    return [n for n in res.checked.declared_in(path_key) if n in res.gaits]


def _pick(res, key: str, wanted: str | None, flag: str, path: str) -> str:
    from ..loader import UsageError

    names = _gaits_in(res, key)
    if wanted is not None:
        if wanted not in res.gaits:
            raise UsageError(f"{flag} {wanted}: no gait of that name in {path} (gaits: {', '.join(names) or 'none'})")
        return wanted
    if len(names) != 1:
        raise UsageError(f"{path} declares {len(names)} gaits ({', '.join(names) or 'none'}); choose one with {flag}")
    return names[0]


def check_max_cycles(max_cycles: int) -> None:
    """--max-cycles is the caller's setting, not a property of the gaits: a usage error."""
    from ..loader import UsageError
    from ..transition import MAX_MAX_CYCLES

    if not 1 <= max_cycles <= MAX_MAX_CYCLES:
        raise UsageError(f"--max-cycles must be between 1 and {MAX_MAX_CYCLES}, not {max_cycles}")


def _check_name(res, name: str, given: bool, a_name: str, b_name: str) -> None:
    """The transition's name becomes a declaration in a file that imports the gaits' files:
    a valid name that nothing in their scope declares (else the file would not check)."""
    import re

    from ..loader import UsageError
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


def _different_robots(res, a_name: str, b_name: str, b_key: str, b_path: str):
    """G408 at the target gait's declaration, with the target file's gaits that would do."""
    from ..errors import diag

    A, B = res.gaits[a_name].gait, res.gaits[b_name].gait
    same = [n for n in _gaits_in(res, b_key) if n != a_name and res.gaits[n].gait.robot.name == A.robot.name]
    if same:
        hint = f"{b_path} has {'a gait' if len(same) == 1 else 'gaits'} on {A.robot.name!r}: {', '.join(same)}; " \
               "choose one with --to"
    else:
        robots = sorted({res.gaits[n].gait.robot.name for n in _gaits_in(res, b_key)})
        hint = (f"{b_path} has no gait on robot {A.robot.name!r} (its gaits are on {', '.join(map(repr, robots))}); "
                f"a transition joins two gaits of the same robot")
    return diag("G408", f"gait {B.name!r} is on robot {B.robot.name!r}, but the source gait {A.name!r} is on "
                f"{A.robot.name!r}", B.span, hint)


def no_transition_hint(e: NoTransition, aA, aB, *, speed_match: bool, max_cycles: int, allow_pause: bool,
                       order: str | None, rule_given: bool) -> str:
    """What could make a transition exist, for the failure at hand (dispatched on its type)."""
    from ..transition import MAX_MAX_CYCLES

    A, B = aA.gait, aB.gait
    robot = A.robot
    if isinstance(e, GaitBreaksRule):
        k = min(aA.stance.min_count, aB.stance.min_count)
        both = (f'--rule "stance >= {k}" (each gait has at least {k} feet down throughout)' if k > 0 else
                '--rule always (no static support asked of the transition)')
        return (f"give {'another' if rule_given else 'a'} rule that both gaits keep, e.g. {both}, "
                "or write the transition by hand with its own `valid when`")
    if isinstance(e, LegCannotSwitch):
        down_a = [i for i in range(len(robot.legs)) if A.duties[i] == 1]
        down_both = [i for i in down_a if B.duties[i] == 1]
        parts = []
        if down_both and robot.joints:
            ids = ", ".join(robot.legs[i].id for i in down_both)
            parts.append(f"leg{'s' * (len(down_both) > 1)} {ids}, down throughout both gaits, "
                         f"need{'s' * (len(down_both) == 1)} the same stance angle in both, "
                         "or a duty below 1 in one of them")
        rest = [i for i in down_a if i not in down_both]
        if rest:
            ids = ", ".join(robot.legs[i].id for i in rest)
            if not robot.stance_pause_allowed:
                pause = f"a stance pause, which robot {robot.name!r} forbids (`stance pause allowed` allows it)"
            elif not allow_pause:
                pause = "a stance pause (drop --no-pause)"
            else:
                pause = f"a stance pause where {B.name!r}'s stance reaches the angle it holds"
            parts.append(f"leg{'s' * (len(rest) > 1)} {ids}, down throughout {A.name!r}, "
                         f"need{'s' * (len(rest) == 1)} a duty below 1 in {A.name!r} to lift off, or {pause}")
        if not parts:
            parts.append("the leg needs a liftoff in the source gait or a stance pause into the target")
        return "; ".join(parts)
    tries = []
    if max_cycles < MAX_MAX_CYCLES:
        tries.append(f"--max-cycles {min(MAX_MAX_CYCLES, max_cycles + 2)} (more cycles to switch in; "
                     f"at most {MAX_MAX_CYCLES})")
    gA, gB = aA.ground_speed, aB.ground_speed
    if speed_match and gA and gB and abs(gA) != abs(gB):
        tries.append(f"--no-speed-match ({B.name!r} at its own period)")
    if order:
        tries.append("a looser --order (or none)")
    if robot.stance_pause_allowed and not allow_pause:
        tries.append("dropping --no-pause")
    if not robot.stance_pause_allowed:
        tries.append("a robot that allows stance pauses (`stance pause allowed`)")
    tries.append("a looser --rule")
    return "try " + "; ".join(tries)


def _check_out_file(out_path: Path) -> None:
    from . import check_out_folder
    from ..loader import UsageError

    if out_path.is_dir():
        raise UsageError(f"-o {out_path}: is a folder; give the transition's file, e.g. {out_path / 'NAME.gait'}")
    check_out_folder(out_path.parent, "-o", what=str(out_path))


def run_transition_cli(*, a, b, from_, to, out, fmt, all_dir, speed_match, max_cycles, order,
                       include_dynamic, jobs, name=None, allow_pause=True, rule=None) -> int:
    from ..api import check, rule_from_text
    from ..emit import write_all
    from ..errors import diag, format_text
    from ..loader import UsageError
    from ..timeline import transition_report, transition_text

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
    a_name = _pick(res, roots[0], from_, "--from", a)
    b_name = _pick(res, roots[-1], to, "--to", b)
    if a_name == b_name:
        raise UsageError(f"source and target are the same gait ({a_name}); give --from and --to")
    _check_name(res, name or f"{a_name}_to_{b_name}", name is not None, a_name, b_name)
    name = name or f"{a_name}_to_{b_name}"
    out_path = Path(out) if out is not None else Path(f"{name}.gait")
    _check_out_file(out_path)
    aA, aB = res.gaits[a_name], res.gaits[b_name]
    if aA.gait.robot.name != aB.gait.robot.name:
        _emit([_different_robots(res, a_name, b_name, roots[-1], b)], res.sources, fmt)
        return 1
    rule_obj = None
    if rule is not None:
        rule_obj, ds = rule_from_text(rule, aA.gait.robot)
        if rule_obj is None:
            _emit(ds, {"--rule": rule}, fmt)
            return 1
    try:
        text, found = generate(res, a_name, b_name, out_path, speed_match=speed_match, max_cycles=max_cycles,
                               order=order, name=name, allow_pause=allow_pause, rule=rule_obj)
    except DifferentRobots:  # checked above; kept should the library find another case
        _emit([_different_robots(res, a_name, b_name, roots[-1], b)], res.sources, fmt)
        return 1
    except UnwritableNumber as e:
        _emit([diag("G105", f"the transition from {a_name!r} to {b_name!r} cannot be written exactly: {e}",
                    aB.gait.span, "the gaits' numbers have too many large coprime denominators between them; "
                    "round offsets, duties, periods or strides to shorter fractions")], res.sources, fmt)
        return 1
    except NoTransition as e:
        hint = no_transition_hint(e, aA, aB, speed_match=speed_match, max_cycles=max_cycles,
                                  allow_pause=allow_pause, order=order, rule_given=rule is not None)
        msg = f"no transition from {a_name!r} to {b_name!r}: {e.reason}"
        miss = f"best near miss: {e.near_miss}" if e.near_miss else None
        if fmt == "json":  # a JSON diagnostic has no notes: the near miss goes in the message
            d = diag("G412", msg + (f" ({miss})" if miss else ""), aB.gait.span, hint)
        else:
            d = diag("G412", msg, aB.gait.span, hint, [miss] if miss else [])
        _emit([d], res.sources, fmt)
        return 1
    checked = recheck(text, out_path)
    ta = checked.transitions.get(name)
    if checked.errors or ta is None or not ta.ok:
        for d in checked.diagnostics:
            _echo(format_text(d, checked.sources), err=True)
        raise RuntimeError("the generated transition did not re-check valid")
    write_all([(out_path, text.encode("utf-8"))])
    if fmt == "json":
        report = transition_report(ta, proven_optimal=found.proven_optimal)
        report["source"] = str(out_path)
        _echo(_document([], [report]))
    else:
        _echo(f"wrote {out_path}: {a_name} -> {b_name}, ratio {float(found.ratio):.4g}, "
              f"duration {float(found.duration):.4g} s"
              + ("" if found.proven_optimal else " (not proven optimal: see the file's header)"))
        _echo(transition_text(ta).replace(ta.transition.source, str(out_path)))
    return 0


# --all: each worker loads the library once and searches the pairs it is given
_WORKER: dict = {}


def _worker_init(paths):
    if "res" not in _WORKER:  # forked workers inherit the parent's; spawned ones load their own
        from ..api import check

        _WORKER["res"] = check(paths, transitions=False)


def _worker_chunk(chunk):
    """Search a chunk of pairs, stage each generated file beside its destination, and
    re-check the chunk's files with the independent checker in one run (imports load once).
    Returns per pair (a, b, staged path or None, ratio, duration, why none, why the re-check failed,
    proven optimal)."""
    from ..api import check
    from ..errors import format_text

    res = _WORKER["res"]
    rows, staged = [], {}
    for a_name, b_name, out_path, speed_match, max_cycles, order, allow_pause, rule in chunk:
        name = f"{a_name}_to_{b_name}"
        try:
            text, found = generate(res, a_name, b_name, Path(out_path), speed_match=speed_match,
                                   max_cycles=max_cycles, order=order, allow_pause=allow_pause, rule=rule)
        except NoTransition as e:
            rows.append([a_name, b_name, None, None, None,
                         e.reason + (f" (best near miss: {e.near_miss})" if e.near_miss else ""), None, None])
            continue
        except UnwritableNumber as e:
            rows.append([a_name, b_name, None, None, None, f"found, but cannot be written exactly: {e}", None,
                         None])
            continue
        tmp = Path(out_path).parent / f".{name}.staged.gait"
        tmp.write_text(text, encoding="utf-8")
        staged[name] = tmp
        rows.append([a_name, b_name, str(tmp), float(found.ratio), float(found.duration), None, None,
                     found.proven_optimal])
    messages = []
    if staged:
        again = check([str(t) for t in staged.values()])
        # only the staged files' own errors: an invalid gait of the library (skipped, and
        # reported once by the caller) is analysed again here through their imports
        mine = {str(t) for t in staged.values()}
        messages = [format_text(d, again.sources) for d in again.errors if d.span and d.span.file in mine]
        for row in rows:
            name = f"{row[0]}_to_{row[1]}"
            if name not in staged:
                continue
            ta = again.transitions.get(name)
            errs = [d.message for d in again.errors if d.span and d.span.file == str(staged[name])]
            if ta is None or not ta.ok or errs:
                row[6] = errs[0] if errs else "did not re-check valid"
    return rows, messages


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'s' * (n != 1)}"


def run_all(all_dir: str, out, *, speed_match: bool, max_cycles: int, include_dynamic: bool, jobs: int,
            order: str | None, allow_pause: bool = True, rule_text: str | None = None) -> int:
    """Every ordered pair of gaits on one robot in `all_dir`. A gait that does not analyse
    valid is reported and its pairs skipped (exit 1 at the end); a folder that does not
    load (syntax, names) stops the run before anything is written."""
    import time

    from ..api import check, rule_from_text
    from ..emit import write_all
    from ..errors import format_text
    from ..loader import UsageError
    from ..transition import parse_order
    from . import check_out_folder

    t0 = time.perf_counter()
    if jobs < 0:
        raise UsageError(f"--jobs must be 0 (one worker per core) or more, not {jobs}")
    out_dir = Path(out) if out is not None else Path(".")
    check_out_folder(out_dir, "-o")
    res = check([all_dir], transitions=False)  # transitions already in the folder play no part
    if res.checked.diagnostics.errors:  # the folder does not load: nothing can be trusted
        for d in res.diagnostics:
            _echo(format_text(d, res.sources), err=True)
        return 1
    gaits = [n for n in res.reported if n in res.gaits]
    invalid = [n for n in gaits if any(d.severity == "error" for d in res.gaits[n].diagnostics)]
    dynamic = [n for n in gaits if n not in invalid and res.gaits[n].gait.dynamic and not include_dynamic]
    names = [n for n in gaits if n not in invalid and n not in dynamic]
    robot_of = {n: res.gaits[n].gait.robot for n in gaits}
    pairs = [(x, y) for x in names for y in names if x != y and robot_of[x].name == robot_of[y].name]
    skipped_pairs = [(x, y) for x in gaits for y in gaits if x != y and robot_of[x].name == robot_of[y].name
                     and (x in invalid or y in invalid) and x not in dynamic and y not in dynamic]
    left_out = []
    if invalid:
        are = "it is" if len(invalid) == 1 else "they are"
        left_out.append(f"{_plural(len(invalid), 'gait')} skipped because {are} "
                        f"not valid: {', '.join(invalid)} ({_plural(len(skipped_pairs), 'ordered pair')} "
                        "not searched)")
    if dynamic:
        left_out.append(f"{_plural(len(dynamic), 'dynamic gait')} (`valid when always`) left out: "
                        f"{', '.join(dynamic)}; pass --include-dynamic to include them")
    robots = {robot_of[x].name: robot_of[x] for x, _ in pairs}
    rules = {}
    for robot in robots.values():  # the options' mistakes first, before any gait's
        parse_order(order, robot)  # a leg the robot lacks is a usage error
        if rule_text is not None:
            rules[robot.name], ds = rule_from_text(rule_text, robot)
            for d in ds:
                _echo(format_text(d, {"--rule": rule_text}), err=True)
            if rules[robot.name] is None:
                return 1
    for n in invalid:
        for d in res.gaits[n].diagnostics:
            _echo(format_text(d, res.sources), err=True)
    if not pairs:
        why = "; ".join(left_out) or "no two of its gaits are on the same robot"
        _echo(f"gaitc: error: no pair of gaits to transition between in {all_dir}: {why}", err=True)
        return 1
    tasks = [(x, y, str(out_dir / f"{x}_to_{y}.gait"), speed_match, max_cycles, order, allow_pause,
              rules.get(robot_of[x].name)) for x, y in pairs]
    workers = jobs or os.cpu_count() or 1
    out_dir.mkdir(parents=True, exist_ok=True)
    for stale in out_dir.glob(".*_to_*.staged.gait"):  # left by a run that was killed
        stale.unlink()
    # each chunk: search, stage every generated file beside its destination and re-check
    # them with the independent checker; only files that pass are moved into place
    n_chunks = min(len(tasks), max(1, workers * 4)) if workers > 1 else 1
    chunks = [tasks[k::n_chunks] for k in range(n_chunks)] if tasks else []
    rows_by_name: dict[str, list] = {}
    try:
        _WORKER["res"] = res
        if workers > 1 and len(tasks) > 4:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
            with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_worker_init,
                                     initargs=([all_dir],)) as ex:
                results = list(ex.map(_worker_chunk, chunks))
        else:
            results = [_worker_chunk(c) for c in chunks]
        for rows_part, messages in results:
            for m in messages:
                _echo(m, err=True)
            for row in rows_part:
                rows_by_name[f"{row[0]}_to_{row[1]}"] = row
        rows = []
        written = bad = unproven = 0
        for a_name, b_name, final, *_ in tasks:
            _, _, tmp, ratio, duration, why, failed, proven = rows_by_name[f"{a_name}_to_{b_name}"]
            if tmp is not None and failed is None:
                os.replace(tmp, final)
                written += 1
                unproven += not proven
                mark = "yes" if proven else "**no**"
                rows.append(f"| {a_name} | {b_name} | {ratio:.4g} | {duration:.4g} | {mark} | |")
            elif tmp is not None:
                bad += 1
                rows.append(f"| {a_name} | {b_name} | — | — | — | generated but failed its re-check (a gaitc bug): "
                            f"{failed} |")
            else:
                rows.append(f"| {a_name} | {b_name} | — | — | — | {why} |")
    finally:
        for stale in out_dir.glob(".*_to_*.staged.gait"):
            stale.unlink()
    settings = [f"max cycles {max_cycles}", f"ground-speed matching {'on' if speed_match else 'off'}"]
    if not allow_pause:
        settings.append("no stance pauses")
    if order:
        settings.append(f"order `{order}`")
    settings.append(f"rule `{rule_text}`" if rule_text is not None else "each pair's default rule")
    summary = ["# Transitions", "",
               f"Generated by `gaitc transition --all {all_dir}`: {written} of {len(tasks)} ordered pairs "
               f"({', '.join(settings)}). "
               "Every file re-checked valid with the independent checker before it was written."
               + (f" {_plural(unproven, 'transition')} marked **no** under *proven optimal* "
                  f"{'is' if unproven == 1 else 'are'} valid, but a better one may exist: some start phases were "
                  "searched only in part (docs/language.md §8.3)." if unproven else ""), "",
               "| from | to | recirculation ratio | duration s | proven optimal | why none |",
               "|---|---|---|---|---|---|", *rows, ""]
    if left_out:
        summary += ["## Left out", "", *(f"- {x}." for x in left_out), ""]
    if invalid:
        summary += ["| skipped gait | file | first error |", "|---|---|---|"]
        for n in invalid:
            first = next(d for d in res.gaits[n].diagnostics if d.severity == "error")
            s = first.span
            where = f"{s.file}:{s.line}:{s.column}" if s else res.gaits[n].gait.source
            message = first.message.replace("|", "\\|")
            summary.append(f"| {n} | {where} | error[{first.code}]: {message} |")
        summary.append("")
    write_all([(out_dir / "SUMMARY.md", "\n".join(summary).encode("utf-8"))])
    _echo("\n".join(summary[4:]))
    _echo(f"{written} transitions written to {out_dir} for {len(tasks)} ordered pairs in "
          f"{time.perf_counter() - t0:.1f} s ({workers} worker{'s' * (workers > 1)})")
    for x in left_out:
        _echo(f"gaitc: {x}", err=True)
    return 1 if bad or invalid else 0
