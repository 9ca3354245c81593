"""`gaitc transition`: one pair, or every ordered pair of a folder (`--all`) in parallel."""

from __future__ import annotations

import os
from pathlib import Path

from ..transition import GaitBreaksRule, NoTransition, generate, recheck


def _echo(msg: str, err: bool = False) -> None:
    import typer

    typer.echo(msg, err=err)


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




def run_transition_cli(*, a, b, from_, to, out, fmt, all_dir, speed_match, max_cycles, order,
                       include_dynamic, jobs, name=None, allow_pause=True) -> int:
    import json

    from ..api import check
    from ..emit import write_all
    from ..errors import diag, format_text
    from ..loader import UsageError
    from ..timeline import transition_report, transition_text

    if all_dir is not None:
        return run_all(all_dir, out, speed_match=speed_match, max_cycles=max_cycles, include_dynamic=include_dynamic,
                       jobs=jobs, order=order)
    if a is None or b is None:
        raise UsageError("give two files, A.gait B.gait (or --all DIR)")
    res = check([a, b])
    if res.errors:
        for d in res.diagnostics:
            _echo(format_text(d, res.sources), err=True)
        return 1
    roots = res.checked.program.roots
    a_name = _pick(res, roots[0], from_, "--from", a)
    b_name = _pick(res, roots[-1], to, "--to", b)
    if a_name == b_name:
        raise UsageError(f"source and target are the same gait ({a_name}); give --from and --to")
    name = name or f"{a_name}_to_{b_name}"
    out_path = Path(out) if out is not None else Path(f"{name}.gait")
    try:
        text, found = generate(res, a_name, b_name, out_path, speed_match=speed_match, max_cycles=max_cycles,
                               order=order, name=name, allow_pause=allow_pause)
    except NoTransition as e:
        msg = f"no transition from {a_name!r} to {b_name!r}: {e.reason}"
        if e.near_miss:
            hint = f"best near miss: {e.near_miss}"
        elif isinstance(e, GaitBreaksRule):
            hint = ("a gait that is not statically supported (e.g. `valid when always`) admits no statically "
                    "valid transition; write one by hand with its own `valid when` rule")
        else:
            hint = "try --max-cycles, --no-speed-match, or a robot that allows stance pauses"
        if fmt == "json":
            d = diag("G412", msg, res.gaits[b_name].gait.span, hint)
            _echo(json.dumps({"gaitc": 1, "reports": [], "diagnostics": [d.to_json()]}, indent=2))
        else:
            _echo(f"gaitc: error[G412]: {msg}", err=True)
            _echo(f"  hint: {hint}", err=True)
        return 1
    checked = recheck(text, out_path)
    ta = checked.transitions.get(name)
    if checked.errors or ta is None or not ta.ok:
        for d in checked.diagnostics:
            _echo(format_text(d, checked.sources), err=True)
        raise RuntimeError("the generated transition did not re-check valid")
    write_all([(out_path, text.encode("utf-8"))])
    if fmt == "json":
        report = transition_report(ta)
        report["source"] = str(out_path)
        _echo(json.dumps({"gaitc": 1, "reports": [report], "diagnostics": []}, indent=2))
    else:
        _echo(f"wrote {out_path}: {a_name} -> {b_name}, ratio {float(found.ratio):.4g}, "
              f"duration {float(found.duration):.4g} s")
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
    Returns per pair (a, b, staged path or None, ratio, duration, why none, why the re-check failed)."""
    from ..api import check
    from ..errors import format_text

    res = _WORKER["res"]
    rows, staged = [], {}
    for a_name, b_name, out_path, speed_match, max_cycles, order in chunk:
        name = f"{a_name}_to_{b_name}"
        try:
            text, found = generate(res, a_name, b_name, Path(out_path), speed_match=speed_match,
                                   max_cycles=max_cycles, order=order)
        except NoTransition as e:
            rows.append([a_name, b_name, None, None, None,
                         e.reason + (f" (best near miss: {e.near_miss})" if e.near_miss else ""), None])
            continue
        tmp = Path(out_path).parent / f".{name}.staged.gait"
        tmp.write_text(text, encoding="utf-8")
        staged[name] = tmp
        rows.append([a_name, b_name, str(tmp), float(found.ratio), float(found.duration), None, None])
    messages = []
    if staged:
        again = check([str(t) for t in staged.values()])
        messages = [format_text(d, again.sources) for d in again.errors]
        for row in rows:
            name = f"{row[0]}_to_{row[1]}"
            if name not in staged:
                continue
            ta = again.transitions.get(name)
            errs = [d.message for d in again.errors if d.span and d.span.file == str(staged[name])]
            if ta is None or not ta.ok or errs:
                row[6] = errs[0] if errs else "did not re-check valid"
    return rows, messages


def run_all(all_dir: str, out, *, speed_match: bool, max_cycles: int, include_dynamic: bool, jobs: int,
            order: str | None) -> int:
    import time

    from ..api import check
    from ..emit import write_all
    from ..errors import format_text

    t0 = time.perf_counter()
    res = check([all_dir], transitions=False)  # transitions already in the folder play no part
    if res.errors:
        for d in res.diagnostics:
            _echo(format_text(d, res.sources), err=True)
        return 1
    out_dir = Path(out) if out is not None else Path(".")
    names = [n for n in res.reported if n in res.gaits and (include_dynamic or not res.gaits[n].gait.dynamic)]
    pairs = [(x, y) for x in names for y in names
             if x != y and res.gaits[x].gait.robot.name == res.gaits[y].gait.robot.name]
    tasks = [(x, y, str(out_dir / f"{x}_to_{y}.gait"), speed_match, max_cycles, order) for x, y in pairs]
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
        written = bad = 0
        for a_name, b_name, final, *_ in tasks:
            _, _, tmp, ratio, duration, why, failed = rows_by_name[f"{a_name}_to_{b_name}"]
            if tmp is not None and failed is None:
                os.replace(tmp, final)
                written += 1
                rows.append(f"| {a_name} | {b_name} | {ratio:.4g} | {duration:.4g} | |")
            elif tmp is not None:
                bad += 1
                rows.append(f"| {a_name} | {b_name} | — | — | generated but failed its re-check (a gaitc bug): "
                            f"{failed} |")
            else:
                rows.append(f"| {a_name} | {b_name} | — | — | {why} |")
    finally:
        for stale in out_dir.glob(".*_to_*.staged.gait"):
            stale.unlink()
    summary = ["# Transitions", "",
               f"Generated by `gaitc transition --all {all_dir}`: {written} of {len(tasks)} ordered pairs "
               f"(max cycles {max_cycles}, ground-speed matching {'on' if speed_match else 'off'}). "
               "Every file re-checked valid with the independent checker before it was written.", "",
               "| from | to | recirculation ratio | duration s | why none |", "|---|---|---|---|---|", *rows, ""]
    write_all([(out_dir / "SUMMARY.md", "\n".join(summary).encode("utf-8"))])
    _echo("\n".join(summary[4:]))
    _echo(f"{written} transitions written to {out_dir} for {len(tasks)} ordered pairs in "
          f"{time.perf_counter() - t0:.1f} s ({workers} worker{'s' * (workers > 1)})")
    return 1 if bad else 0
