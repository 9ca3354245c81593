"""Running the search for a user: one pair written as a checked file, or every pair of a folder.

`one` and `every_pair` return what happened (named outcomes and diagnostics) and never
print; `gaitdsl.cli.transition` formats them. Every file they produce is re-checked with
the independent checker before it is written, and written whole (`gaitdsl.emit.write_all`).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from .. import codes
from ..errors import Diagnostic, UsageError, diag
from .problem import (
    DEFAULT_MAX_CYCLES,
    MAX_MAX_CYCLES,
    DifferentRobots,
    Found,
    GaitBreaksRule,
    LegCannotSwitch,
    NoTransition,
    WindowedGait,
)
from .source import UnwritableNumber, generate, recheck

if TYPE_CHECKING:
    from ..analysis import GaitAnalysis
    from ..api import Result
    from ..rules import Rule
    from ..timeline import TransitionAnalysis


@dataclass(frozen=True)
class Settings:
    """How the search runs (the `gaitc transition` options)."""

    speed_match: bool = True
    max_cycles: int = DEFAULT_MAX_CYCLES
    order: str | None = None
    allow_pause: bool = True
    rule: Rule | None = None  # checked against instead of the default rule
    rule_given: bool = False  # --rule was given (the hint for a failure depends on it)


def check_max_cycles(max_cycles: int) -> None:
    """--max-cycles is the caller's setting, not a property of the gaits: a usage error."""
    if not 1 <= max_cycles <= MAX_MAX_CYCLES:
        raise UsageError(f"--max-cycles must be between 1 and {MAX_MAX_CYCLES}, not {max_cycles}")


# ----------------------------------------------------------------- one pair

@dataclass
class PairResult:
    """One pair: the checked file's text and analysis, or the diagnostics saying why none."""

    text: str | None = None
    found: Found | None = None
    analysis: TransitionAnalysis | None = None
    diagnostics: list[Diagnostic] = field(default_factory=list)


def gaits_in(res: Result, path_key: str) -> list[str]:
    """The gaits declared in one loaded file, in order."""
    return [n for n in res.checked.declared_in(path_key) if n in res.gaits]


def different_robots(res: Result, a_name: str, b_name: str, b_key: str, b_path: str) -> Diagnostic:
    """G408 at the target gait's declaration, with the target file's gaits that would do."""
    A, B = res.gaits[a_name].gait, res.gaits[b_name].gait
    same = [n for n in gaits_in(res, b_key) if n != a_name and res.gaits[n].gait.robot.name == A.robot.name]
    if same:
        hint = f"{b_path} has {'a gait' if len(same) == 1 else 'gaits'} on {A.robot.name!r}: {', '.join(same)}; " \
               "choose one with --to"
    else:
        robots = sorted({res.gaits[n].gait.robot.name for n in gaits_in(res, b_key)})
        hint = (f"{b_path} has no gait on robot {A.robot.name!r} (its gaits are on {', '.join(map(repr, robots))}); "
                f"a transition joins two gaits of the same robot")
    return diag(codes.DIFFERENT_ROBOTS,
                f"gait {B.name!r} is on robot {B.robot.name!r}, but the source gait {A.name!r} is on "
                f"{A.robot.name!r}", B.span, hint)


def no_transition_hint(e: NoTransition, aA: GaitAnalysis, aB: GaitAnalysis, *, speed_match: bool, max_cycles: int,
                       allow_pause: bool, order: str | None, rule_given: bool) -> str:
    """What could make a transition exist, for the failure at hand (dispatched on its type)."""
    A, B = aA.gait, aB.gait
    robot = A.robot
    if isinstance(e, GaitBreaksRule):
        k = min(aA.stance.min_count, aB.stance.min_count)
        both = (f'--rule "stance >= {k}" (each gait has at least {k} feet down throughout)' if k > 0 else
                '--rule always (no static support asked of the transition)')
        return (f"give {'another' if rule_given else 'a'} rule that both gaits keep, e.g. {both}, "
                "or write the transition by hand with its own `valid when`")
    if isinstance(e, LegCannotSwitch):
        return _leg_cannot_switch_hint(aA, aB, allow_pause)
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


def _leg_cannot_switch_hint(aA: GaitAnalysis, aB: GaitAnalysis, allow_pause: bool) -> str:
    A, B = aA.gait, aB.gait
    robot = A.robot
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


def one(res: Result, a_name: str, b_name: str, out_path: Path, name: str, settings: Settings, *,
        b_key: str, b_path: str, notes: bool = True) -> PairResult:
    """Search A → B and re-check the file it would write at `out_path` (nothing is written).

    `b_key`/`b_path` name B's file (for the G408 hint); `notes=False` puts a near miss in
    the message (a JSON diagnostic has no notes)."""
    aA, aB = res.gaits[a_name], res.gaits[b_name]
    if aA.gait.robot.name != aB.gait.robot.name:
        return PairResult(diagnostics=[different_robots(res, a_name, b_name, b_key, b_path)])
    s = settings
    try:
        text, found = generate(res, a_name, b_name, out_path, speed_match=s.speed_match, max_cycles=s.max_cycles,
                               order=s.order, name=name, allow_pause=s.allow_pause, rule=s.rule)
    except DifferentRobots:  # checked above; kept should the search find another case
        return PairResult(diagnostics=[different_robots(res, a_name, b_name, b_key, b_path)])
    except UnwritableNumber as e:
        return PairResult(diagnostics=[diag(
            codes.NUMBER_OUT_OF_RANGE,
            f"the transition from {a_name!r} to {b_name!r} cannot be written exactly: {e}", aB.gait.span,
            "the gaits' numbers have too many large coprime denominators between them; "
            "round offsets, duties, periods or strides to shorter fractions")])
    except WindowedGait as e:
        return PairResult(diagnostics=[diag(
            codes.WINDOWED_TRANSITION, f"no transition from {a_name!r} to {b_name!r}: {e.reason}", e.gait.span,
            "the transition search takes gaits whose legs each have one stance window (offset and duty); "
            "windowed gaits can be checked, reported, plotted and compiled")])
    except NoTransition as e:
        hint = no_transition_hint(e, aA, aB, speed_match=s.speed_match, max_cycles=s.max_cycles,
                                  allow_pause=s.allow_pause, order=s.order, rule_given=s.rule_given)
        msg = f"no transition from {a_name!r} to {b_name!r}: {e.reason}"
        miss = f"best near miss: {e.near_miss}" if e.near_miss else None
        if not notes:
            return PairResult(diagnostics=[diag(codes.NO_TRANSITION,
                                                msg + (f" ({miss})" if miss else ""), aB.gait.span, hint)])
        return PairResult(diagnostics=[diag(codes.NO_TRANSITION, msg, aB.gait.span, hint, [miss] if miss else [])])
    checked = recheck(text, out_path)
    ta = checked.transitions.get(name)
    if checked.errors or ta is None or not ta.ok:
        raise RecheckFailed(checked)
    return PairResult(text, found, ta)


class RecheckFailed(RuntimeError):
    """A generated transition did not re-check valid: a bug in gaitc, never the user's input."""

    def __init__(self, checked: Result):
        super().__init__("the generated transition did not re-check valid")
        self.checked = checked


# ----------------------------------------------------------------- every pair of a folder

@dataclass
class PairOutcome:
    """One ordered pair of an `every_pair` run."""

    source: str
    target: str
    path: Path  # where its file goes
    ratio: float | None = None
    duration: float | None = None  # seconds
    proven: bool | None = None
    why_none: str | None = None  # no transition was found, and why
    recheck_failed: str | None = None  # found, but its file did not re-check (a gaitc bug)
    staged: Path | None = None  # the file beside `path`, before it is moved into place

    @property
    def name(self) -> str:
        return f"{self.source}_to_{self.target}"


@dataclass
class Message:
    """A diagnostic with the sources it points into."""

    diagnostic: Diagnostic
    sources: dict[str, str]


@dataclass
class EveryPair:
    """What `every_pair` did. The messages are in the order a user should read them."""

    status: int = 0  # the exit status: 1 when nothing could run, a gait was invalid or a file failed
    load_errors: list[Message] = field(default_factory=list)  # the folder does not load: nothing ran
    messages: list[Message] = field(default_factory=list)  # rule, invalid gaits and re-check diagnostics
    error: str | None = None  # the run could not start (no pair)
    pairs: list[PairOutcome] = field(default_factory=list)
    left_out: list[str] = field(default_factory=list)  # sentences: gaits left out, and why
    summary: list[str] = field(default_factory=list)  # the lines of SUMMARY.md
    summary_path: Path | None = None
    workers: int = 1
    seconds: float = 0.0

    @property
    def written(self) -> int:
        return sum(1 for p in self.pairs if p.staged is not None and p.recheck_failed is None)


# each worker loads the library once and searches the chunks of pairs it is given
_WORKER: dict[str, Result] = {}


@dataclass(frozen=True)
class _Task:
    source: str
    target: str
    path: str
    settings: Settings


def _worker_init(paths: list[str]) -> None:
    if "res" not in _WORKER:  # forked workers inherit the parent's; spawned ones load their own
        from ..api import check

        _WORKER["res"] = check(paths, transitions=False)


def _worker_chunk(chunk: list[_Task]) -> tuple[list[PairOutcome], list[Message]]:
    """Search a chunk of pairs, stage each generated file beside its destination, and
    re-check the chunk's files with the independent checker in one run (imports load once)."""
    from ..api import check

    res = _WORKER["res"]
    rows: list[PairOutcome] = []
    for t in chunk:
        row = PairOutcome(t.source, t.target, Path(t.path))
        rows.append(row)
        s = t.settings
        try:
            text, found = generate(res, t.source, t.target, Path(t.path), speed_match=s.speed_match,
                                   max_cycles=s.max_cycles, order=s.order, allow_pause=s.allow_pause, rule=s.rule)
        except NoTransition as e:
            row.why_none = e.reason + (f" (best near miss: {e.near_miss})" if e.near_miss else "")
            continue
        except UnwritableNumber as e:
            row.why_none = f"found, but cannot be written exactly: {e}"
            continue
        row.staged = Path(t.path).parent / f".{row.name}.staged.gait"
        row.staged.write_text(text, encoding="utf-8")
        row.ratio, row.duration, row.proven = float(found.ratio), float(found.duration), found.proven_optimal
    staged = {str(r.staged): r for r in rows if r.staged is not None}
    messages: list[Message] = []
    if staged:
        again = check(list(staged))
        # only the staged files' own errors: an invalid gait of the library (skipped, and
        # reported once by the caller) is analysed again here through their imports
        messages = [Message(d, again.sources) for d in again.errors if d.span and d.span.file in staged]
        for path, row in staged.items():
            ta = again.transitions.get(row.name)
            errs = [d.message for d in again.errors if d.span and d.span.file == path]
            if ta is None or not ta.ok or errs:
                row.recheck_failed = errs[0] if errs else "did not re-check valid"
    return rows, messages


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'s' * (n != 1)}"


def every_pair(all_dir: str, out_dir: Path, settings: Settings, *, rule_text: str | None = None,
               include_dynamic: bool = False, jobs: int = 0) -> EveryPair:
    """Every ordered pair of gaits on one robot in `all_dir`, written to `out_dir` with its
    SUMMARY.md. A gait that does not analyse valid is reported and its pairs skipped (status
    1); a folder that does not load (syntax, names) stops the run before anything is written.
    `rule_text` is read against each robot (its diagnostics come first)."""
    from ..api import check, rule_from_text
    from .source import parse_order

    t0 = time.perf_counter()
    run = EveryPair()
    if jobs < 0:
        raise UsageError(f"--jobs must be 0 (one worker per core) or more, not {jobs}")
    res = check([all_dir], transitions=False)  # transitions already in the folder play no part
    if res.checked.diagnostics.errors:  # the folder does not load: nothing can be trusted
        run.load_errors = [Message(d, res.sources) for d in res.diagnostics]
        run.status = 1
        return run
    gaits = [n for n in res.reported if n in res.gaits]
    invalid = [n for n in gaits if any(d.severity == "error" for d in res.gaits[n].diagnostics)]
    dynamic = [n for n in gaits if n not in invalid and res.gaits[n].gait.dynamic and not include_dynamic]
    names = [n for n in gaits if n not in invalid and n not in dynamic]
    robot_of = {n: res.gaits[n].gait.robot for n in gaits}
    pairs = [(x, y) for x in names for y in names if x != y and robot_of[x].name == robot_of[y].name]
    skipped_pairs = [(x, y) for x in gaits for y in gaits if x != y and robot_of[x].name == robot_of[y].name
                     and (x in invalid or y in invalid) and x not in dynamic and y not in dynamic]
    if invalid:
        are = "it is" if len(invalid) == 1 else "they are"
        run.left_out.append(f"{_plural(len(invalid), 'gait')} skipped because {are} "
                            f"not valid: {', '.join(invalid)} ({_plural(len(skipped_pairs), 'ordered pair')} "
                            "not searched)")
    if dynamic:
        run.left_out.append(f"{_plural(len(dynamic), 'dynamic gait')} (`valid when always`) left out: "
                            f"{', '.join(dynamic)}; pass --include-dynamic to include them")
    robots = {robot_of[x].name: robot_of[x] for x, _ in pairs}
    rules = {}
    for robot in robots.values():  # the options' mistakes first, before any gait's
        parse_order(settings.order, robot)  # a leg the robot lacks is a usage error
        if rule_text is not None:
            rules[robot.name], ds = rule_from_text(rule_text, robot)
            run.messages += [Message(d, {"--rule": rule_text}) for d in ds]
            if rules[robot.name] is None:
                run.status = 1
                return run
    for n in invalid:
        run.messages += [Message(d, res.sources) for d in res.gaits[n].diagnostics]
    if not pairs:
        why = "; ".join(run.left_out) or "no two of its gaits are on the same robot"
        run.error = f"no pair of gaits to transition between in {all_dir}: {why}"
        run.status = 1
        return run
    tasks = [_Task(x, y, str(out_dir / f"{x}_to_{y}.gait"),
                   Settings(settings.speed_match, settings.max_cycles, settings.order, settings.allow_pause,
                            rules.get(robot_of[x].name), rule_text is not None)) for x, y in pairs]
    run.workers = jobs or os.cpu_count() or 1
    run.pairs, messages = _search_all(res, all_dir, out_dir, tasks, run.workers)
    run.messages += messages
    run.summary = _summary(res, all_dir, run, settings, rule_text, invalid)
    run.summary_path = out_dir / "SUMMARY.md"
    from ..emit import write_all

    write_all([(run.summary_path, "\n".join(run.summary).encode("utf-8"))])
    run.seconds = time.perf_counter() - t0
    bad = sum(1 for p in run.pairs if p.staged is not None and p.recheck_failed is not None)
    run.status = 1 if bad or invalid else 0
    return run


def _search_all(res: Result, all_dir: str, out_dir: Path, tasks: list[_Task],
                workers: int) -> tuple[list[PairOutcome], list[Message]]:
    """Search every task in chunks (in worker processes when it pays), then move each file
    that re-checked into place. Returns the outcomes in task order, and the re-check messages."""
    out_dir.mkdir(parents=True, exist_ok=True)
    for stale in out_dir.glob(".*_to_*.staged.gait"):  # left by a run that was killed
        stale.unlink()
    n_chunks = min(len(tasks), max(1, workers * 4)) if workers > 1 else 1
    chunks = [tasks[k::n_chunks] for k in range(n_chunks)] if tasks else []
    by_name: dict[str, PairOutcome] = {}
    messages: list[Message] = []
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
        for rows, found_messages in results:
            messages += found_messages
            by_name.update((r.name, r) for r in rows)
        outcomes = [by_name[f"{t.source}_to_{t.target}"] for t in tasks]
        for row in outcomes:
            if row.staged is not None and row.recheck_failed is None:
                os.replace(row.staged, row.path)
    finally:
        for stale in out_dir.glob(".*_to_*.staged.gait"):
            stale.unlink()
    return outcomes, messages


def _summary(res: Result, all_dir: str, run: EveryPair, settings: Settings, rule_text: str | None,
             invalid: list[str]) -> list[str]:
    """The lines of SUMMARY.md."""
    rows = []
    unproven = 0
    for p in run.pairs:
        if p.staged is not None and p.recheck_failed is None:
            unproven += not p.proven
            mark = "yes" if p.proven else "**no**"
            rows.append(f"| {p.source} | {p.target} | {p.ratio:.4g} | {p.duration:.4g} | {mark} | |")
        elif p.staged is not None:
            rows.append(f"| {p.source} | {p.target} | — | — | — | generated but failed its re-check (a gaitc bug): "
                        f"{p.recheck_failed} |")
        else:
            rows.append(f"| {p.source} | {p.target} | — | — | — | {p.why_none} |")
    parts = [f"max cycles {settings.max_cycles}", f"ground-speed matching {'on' if settings.speed_match else 'off'}"]
    if not settings.allow_pause:
        parts.append("no stance pauses")
    if settings.order:
        parts.append(f"order `{settings.order}`")
    parts.append(f"rule `{rule_text}`" if rule_text is not None else "each pair's default rule")
    summary = ["# Transitions", "",
               f"Generated by `gaitc transition --all {all_dir}`: {run.written} of {len(run.pairs)} ordered pairs "
               f"({', '.join(parts)}). "
               "Every file re-checked valid with the independent checker before it was written."
               + (f" {_plural(unproven, 'transition')} marked **no** under *proven optimal* "
                  f"{'is' if unproven == 1 else 'are'} valid, but a better one may exist: some start phases were "
                  "searched only in part (docs/language.md §8.3)." if unproven else ""), "",
               "| from | to | recirculation ratio | duration s | proven optimal | why none |",
               "|---|---|---|---|---|---|", *rows, ""]
    if run.left_out:
        summary += ["## Left out", "", *(f"- {x}." for x in run.left_out), ""]
    if invalid:
        summary += ["| skipped gait | file | first error |", "|---|---|---|"]
        for n in invalid:
            first = next(d for d in res.gaits[n].diagnostics if d.severity == "error")
            s = first.span
            where = f"{s.file}:{s.line}:{s.column}" if s else res.gaits[n].gait.source
            message = first.message.replace("|", "\\|")
            summary.append(f"| {n} | {where} | error[{first.code}]: {message} |")
        summary.append("")
    return summary
