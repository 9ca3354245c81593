"""The library's front door: load → check → analyse → compile → emit, as plain functions.

`gaitdsl.cli` is a thin layer over these; they never print and never exit. `gaitdsl.emit`
(and `gaitdsl.timeline`) are imported by the functions that need them, so `gaitc check`
does not pay for them at start-up.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, cast

from . import ast, codes
from .analysis import Analysis, FamilyAnalysis, GaitAnalysis, analyse, analyse_family
from .check import Checked, build
from .compile import DEFAULT_SAMPLES, MAX_SAMPLES, SampledTable
from .errors import Diagnostic, UsageError, diag
from .loader import load as load_files
from .model import Robot
from .rules import Rule

if TYPE_CHECKING:
    from .timeline import TransitionAnalysis


@dataclass
class Result:
    """Everything one run knows: the model, the analyses, and all diagnostics."""

    checked: Checked
    analyses: dict[str, Analysis] = field(default_factory=dict)  # gaits, then transitions
    reported: list[str] = field(default_factory=list)  # names declared in the files the user named
    families: dict[str, FamilyAnalysis] = field(default_factory=dict)
    reported_families: list[str] = field(default_factory=list)  # families declared in the files named

    @property
    def gaits(self) -> dict[str, GaitAnalysis]:
        return {n: a for n, a in self.analyses.items() if isinstance(a, GaitAnalysis)}

    @property
    def transitions(self) -> dict[str, TransitionAnalysis]:
        return {n: cast("TransitionAnalysis", a) for n, a in self.analyses.items() if a.kind == "transition"}

    @property
    def diagnostics(self) -> list[Diagnostic]:
        out = list(self.checked.diagnostics.items)
        for a in self.analyses.values():
            out.extend(a.diagnostics)
        for f in self.families.values():
            out.extend(f.diagnostics)
        return out

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == "error"]

    @property
    def sources(self) -> dict[str, str]:
        return self.checked.program.sources

    def reports(self) -> list[dict]:
        """§4 reports (no tables) of the gaits and transitions the user named, then their families."""
        return [self.analyses[n].report() for n in self.reported] + [self.families[n].report()
                                                                      for n in self.reported_families]

    def summary_lines(self) -> list[str]:
        """The `gaitc check validity` lines of every gait, transition and family the user named."""
        return [line for n in self.reported for line in self.analyses[n].summary_lines()] + [
            line for n in self.reported_families for line in self.families[n].summary_lines()]

    def analysis(self, name: str) -> Analysis | None:
        return self.analyses.get(name)


def check(paths: list[str], *, transitions: bool = True) -> Result:
    """Load, resolve and analyse every gait and transition in `paths` (and their imports).

    Raises `UsageError` for a path that does not exist; source errors are collected in
    `Result.diagnostics`, never raised. `transitions=False` skips analysing transitions
    (they are still parsed and resolved): for callers that only need the gaits.
    """
    program = load_files(paths)
    checked = build(program)
    res = Result(checked)
    gaits = {name: analyse(g) for name, g in checked.gaits.items()}
    res.analyses.update(gaits)
    if checked.transitions and transitions:
        from .timeline import analyse_transition

        for name, t in checked.transitions.items():
            res.analyses[name] = analyse_transition(t, gaits)
    res.families.update({name: analyse_family(f) for name, f in checked.families.items()})
    for key in program.roots:
        for name in checked.declared_in(key):
            if name in res.analyses and name not in res.reported:
                res.reported.append(name)
            if name in res.families and name not in res.reported_families:
                res.reported_families.append(name)
    return res


def select(res: Result, wanted: str | None, path: str, *, flag: str = "--name", key: str | None = None,
           kinds: tuple[str, ...] = ("gait", "transition"), prefer_transition: bool = False) -> str:
    """The one declaration a command works on: `wanted` if given, else the only one of `kinds`
    declared in the file the user named (`key`, default: every file named), else a usage error.
    `prefer_transition`: a file with one transition and the gaits it imports means the transition."""
    keys = [key] if key is not None else res.checked.program.roots
    names = [n for k in keys for n in res.checked.declared_in(k)
             if n in res.analyses and res.analyses[n].kind in kinds]
    what = " or ".join(kinds)
    whats = " and ".join(f"{k}s" for k in kinds)
    if wanted is not None:
        a = res.analyses.get(wanted)
        if a is None or a.kind not in kinds:
            raise UsageError(f"{flag} {wanted}: no {what} of that name in {path} "
                             f"({whats}: {', '.join(names) or 'none'})")
        return wanted
    if len(names) == 1:
        return names[0]
    transitions = [n for n in names if res.analyses[n].kind == "transition"]
    if prefer_transition and len(transitions) == 1:
        return transitions[0]
    if not names:
        raise UsageError(f"{path} declares no {what}")
    raise UsageError(f"{path} declares {len(names)} {whats} ({', '.join(names)}); choose one with {flag}")


def table_of(res: Result, name: str, samples: int = DEFAULT_SAMPLES) -> SampledTable:
    """The checked table of one gait or transition of `res`."""
    return res.analyses[name].table(samples)


# One table is built in memory at a time and its outputs go to temporary files at once
# (`emit.write_all`; nothing is renamed into place before all are written, so a failure
# still writes nothing); with all five formats that is about 200 bytes per table value.
MAX_TABLE_VALUES = 2_000_000  # per table (samples x legs x joints)

INVALIDITY = (codes.GAIT_INVALID, codes.TRANSITION_INVALID)  # what --allow-invalid lets through


def blocking_errors(res: Result, allow_invalid: bool) -> list[Diagnostic]:
    return [d for d in res.errors if not (allow_invalid and d.code in INVALIDITY)]


def compile_outputs(res: Result, out_dir: Path, formats: list[str], samples: int = DEFAULT_SAMPLES,
                    allow_invalid: bool = False) -> list[tuple[Path, Callable[[], bytes]]]:
    """Every requested output, as (path, a function making its bytes); empty when anything
    blocks compilation. `emit.write_all` writes them all or none.

    The per-run formats (`emit.RUN_OUTPUTS`: `ocs2`, one `gait.info` with every gait and
    transition) are made here at once, and their diagnostics (legs OCS2 cannot name, rounded
    times) join `res`'s, so that callers report and block on them like any other."""
    from .emit import EXTENSIONS, FORMATS, RUN_OUTPUTS, emit

    if not 1 <= samples <= MAX_SAMPLES:
        raise UsageError(f"--samples must be between 1 and {MAX_SAMPLES}")
    for f in formats:
        if f not in FORMATS and f not in RUN_OUTPUTS:
            raise UsageError(f"unknown format {f!r}; formats: {', '.join((*FORMATS, *RUN_OUTPUTS))}")
    if blocking_errors(res, allow_invalid):
        return []
    run_outputs: list[tuple[Path, Callable[[], bytes]]] = []
    if "ocs2" in formats:
        from .bridges.ocs2 import export_info

        gaits, transitions = res.gaits, res.transitions
        named = [res.analyses[n] for n in res.reported]
        text, ds = export_info([gaits[n] for n in res.reported if n in gaits],
                               [transitions[n] for n in res.reported if n in transitions],
                               list(dict.fromkeys(a.span.file for a in named)))
        res.checked.diagnostics.extend(ds)
        if blocking_errors(res, allow_invalid):
            return []
        run_outputs.append((out_dir / RUN_OUTPUTS["ocs2"], functools.partial(str.encode, text, "utf-8")))
    formats = [f for f in formats if f in FORMATS]
    for name in res.reported if formats else ():
        values = samples * _cells(res, name)
        if values > MAX_TABLE_VALUES:
            raise UsageError(f"the table of {name!r} would hold {values:,} values (samples x legs x joints); "
                             f"the limit per table is {MAX_TABLE_VALUES:,}: lower --samples")
    made: dict[str, tuple] = {}  # the one table being written: (table, report) of one name

    def output(name: str, fmt: str) -> bytes:
        if name not in made:
            made.clear()  # (the previous table's outputs are on disk already)
            made[name] = (table_of(res, name, samples), _report(res, name))
        table, report = made[name]
        return emit(fmt, report, table)

    # (path, a function making its bytes): `emit.write_all` makes and writes them in order,
    # one table at a time
    return [(out_dir / f"{name}.{EXTENSIONS[f]}", functools.partial(output, name, f))
            for name in res.reported for f in formats] + run_outputs


def _cells(res: Result, name: str) -> int:
    """Table entries per sample of one gait or transition: legs x joints (at least one)."""
    robot = res.analyses[name].robot
    return len(robot.legs) * max(1, len(robot.joints))


def _report(res: Result, name: str) -> dict:
    return res.analyses[name].report()


def compile_paths(paths: list[str], out_dir: str | Path = ".", formats: list[str] | None = None,
                  samples: int = DEFAULT_SAMPLES, allow_invalid: bool = False) -> tuple[Result, list[Path]]:
    """Check `paths` and write their tables; writes nothing when anything fails."""
    res = check(paths)
    outputs = compile_outputs(res, Path(out_dir), formats or ["json"], samples, allow_invalid)
    if not outputs:
        return res, []
    from .emit import write_all

    write_all(outputs)
    return res, [p for p, _ in outputs]


# ------------------------------------------------------------------ families

def parse_assignments(text: str, flag: str) -> dict[str, str]:
    """`turn=0.3,k=1/2` (the values of --at and --grid) as name -> value text."""
    out: dict[str, str] = {}
    for part in (x.strip() for x in text.split(",")):
        name, eq, value = part.partition("=")
        if not eq or not name.strip().isidentifier() or not value.strip():
            raise UsageError(f"{flag} {text}: write NAME=VALUE pairs, e.g. {flag} turn=0.3")
        if name.strip() in out:
            raise UsageError(f"{flag} {text}: {name.strip()} is given twice")
        out[name.strip()] = value.strip()
    return out


def select_family(res: Result, wanted: str | None, path: str) -> FamilyAnalysis:
    """The family a command works on: `wanted`, else the only one declared in the files named."""
    names = res.reported_families
    if wanted is not None:
        if wanted not in res.families:
            raise UsageError(f"--name {wanted}: no family of that name in {path} "
                             f"(families: {', '.join(names) or 'none'})")
        return res.families[wanted]
    if len(names) == 1:
        return res.families[names[0]]
    if not names:
        raise UsageError(f"{path} declares no family (--at and --grid pick members of a family)")
    raise UsageError(f"{path} declares {len(names)} families ({', '.join(names)}); choose one with --name")


def _point(fa: FamilyAnalysis, values: dict[str, Fraction], flag: str) -> tuple[Fraction, ...]:
    f = fa.family
    names = [p.name for p in f.params]
    for n in values:
        if n not in names:
            raise UsageError(f"{flag}: family {f.name!r} has no parameter {n!r} (parameters: {', '.join(names)})")
    missing = [n for n in names if n not in values]
    if missing:
        raise UsageError(f"{flag}: give a value for {', '.join(missing)} of family {f.name!r}")
    for p in f.params:
        if not p.lo <= values[p.name] <= p.hi:
            raise UsageError(f"{flag}: {p.name} = {values[p.name]} is outside its range [{p.lo}, {p.hi}]")
    return tuple(values[n] for n in names)


def _number(text: str, flag: str) -> Fraction:
    try:
        return Fraction(text)
    except (ValueError, ZeroDivisionError):
        raise UsageError(f"{flag}: {text!r} is not a number (write 0.3, -1 or 3/10)") from None


def member_name(family: str, point: dict[str, Fraction]) -> str:
    """The name of a family's member compiled with --at: `climb_turn_0p3`, `climb_turn_m1_2`
    (for -1/2): letters, digits and `_`, so that it is a file name and a C identifier."""
    from .check.family import exact_text

    def part(x: Fraction) -> str:
        return exact_text(x).replace("-", "m").replace("/", "_").replace(".", "p")

    return "_".join([family, *(f"{n}_{part(x)}" for n, x in point.items())])


def family_member(res: Result, fa: FamilyAnalysis, at: str, flag: str = "--at") -> str:
    """Add the member of `fa` at the point `at` (`turn=0.3`) to `res` as a reported gait, its
    diagnostics with it, and return its name; `res` then compiles it as any gait."""
    values = {n: _number(v, flag) for n, v in parse_assignments(at, flag).items()}
    point = _point(fa, values, flag)
    name = member_name(fa.name, dict(zip([p.name for p in fa.family.params], point, strict=True)))
    assert fa.family.member is not None  # (every checked family can build its members)
    g, ds = fa.family.member(name, point)
    res.checked.diagnostics.extend(ds)
    if g is not None:
        res.analyses[name] = analyse(g)
    res.reported = [name] if g is not None else []
    return name


def family_grid(res: Result, fa: FamilyAnalysis, grid: str, at: str | None,
                samples: int, allow_invalid: bool) -> tuple[Path, Callable[[], bytes]] | None:
    """The npz table of `fa` over a parameter grid (`turn=21`: 21 values from lo to hi; other
    parameters fixed with `at`), as (file name, a function making its bytes); None when a member
    of the grid is not a gait, or is invalid without `allow_invalid` (its diagnostics join `res`)."""
    import numpy as np

    from .compile import family_grid_npz, family_schedule

    counts = parse_assignments(grid, "--grid")
    fixed = {n: _number(v, "--at") for n, v in parse_assignments(at, "--at").items()} if at else {}
    axes: list[tuple[str, list[Fraction]]] = []
    params = {p.name: p for p in fa.family.params}
    for n, c in counts.items():
        if n not in params:
            raise UsageError(f"--grid: family {fa.name!r} has no parameter {n!r} (parameters: {', '.join(params)})")
        if n in fixed:
            raise UsageError(f"--grid and --at both give {n}")
        if not c.isdigit() or not 2 <= int(c) <= 1001:
            raise UsageError(f"--grid {n}={c}: give a number of values from 2 to 1001")
        p, k = params[n], int(c)
        axes.append((n, [p.lo + (p.hi - p.lo) * i / (k - 1) for i in range(k)]))
    cells = 1
    for _, v in axes:
        cells *= len(v)
    if cells * samples * _cells_of(fa) > MAX_TABLE_VALUES:
        raise UsageError(f"the grid table would hold {cells * samples * _cells_of(fa):,} values; the limit is "
                         f"{MAX_TABLE_VALUES:,}: lower --samples or the grid")
    tables, members, names = [], [], [p.name for p in fa.family.params]
    for combo in np.ndindex(*[len(v) for _, v in axes]):
        values = dict(fixed)
        values.update({n: v[i] for (n, v), i in zip(axes, combo, strict=True)})
        point = _point(fa, values, "--grid/--at")
        assert fa.family.member is not None
        g, ds = fa.family.member(member_name(fa.name, dict(zip(names, point, strict=True))), point)
        res.checked.diagnostics.extend(ds)
        if g is None:
            return None
        a = analyse(g)
        res.checked.diagnostics.extend(a.diagnostics)
        if not a.ok and not allow_invalid:
            return None
        tables.append(a.table(samples))
        members.append(g)
    schedule = family_schedule(fa, axes, fixed, members)
    return Path(f"{fa.name}.npz"), functools.partial(family_grid_npz, axes, fixed, tables, schedule)


def _cells_of(fa: FamilyAnalysis) -> int:
    return len(fa.family.robot.legs) * max(1, len(fa.family.robot.joints))


RULE_SOURCE = "--rule"  # the file name that `rule_from_text`'s diagnostics carry by default
_RULE_PREFIX = "robot r { valid when "  # the text is read as the rule of a synthetic robot
_RULE_HINT = ("a rule is comparisons such as `stance >= 3`, `stance(left) >= 1` or `margin >= 0.02 m`, "
              "joined by `and`, `or`, `not` and parentheses, or `always` (docs/language.md §6)")


def rule_from_text(text: str, robot: Robot, *, source: str = RULE_SOURCE) -> tuple[Rule | None, list[Diagnostic]]:
    """Read `text`, a rule written as after `valid when` (docs/language.md §6), against
    `robot`: its groups, and its legs' positions for `margin`.

    Returns `(rule, diagnostics)`; `rule` is None exactly when a diagnostic is an error.
    The text is parsed and checked by the language's own grammar and checker, as the
    `valid when` of a synthetic robot declaration, and every diagnostic is located in the
    text itself: its span's file is `source`, and line 1, column 1 is the text's first
    character, so `format_text(d, {source: text})` puts the caret under the rule."""
    from .check import Builder
    from .errors import GaitError, Span
    from .loader import Program
    from .parse import parse_text

    lines = text.split("\n")
    end = (len(lines), len(lines[-1]) + 1)  # just past the end of the text
    note = f"the rule is read against robot {robot.name!r} ({robot.source})"

    def in_text(line: int, column: int) -> tuple[int, int]:
        """A position in the synthetic source, as a position in `text`."""
        return line, column - len(_RULE_PREFIX) if line == 1 else column

    def located(d: Diagnostic, message: str | None = None, hint: str | None = None) -> Diagnostic:
        s = d.span
        if s is None:
            span = Span(source, 1, 1, 1, 1)
        else:  # clamped to the text: the synthetic `}` after it is its end
            (l1, c1), (l2, c2) = (min(end, max((1, 1), in_text(s.line, s.column))),
                                  min(end, in_text(s.end_line, s.end_column)))
            if (l2, c2) <= (l1, c1):
                l2, c2 = l1, c1 + 1
            span = Span(source, l1, c1, l2, c2)
        return diag(d.code, message or d.message, span, hint or d.hint, (*d.notes, note))

    if not text.strip():
        return None, [located(diag(codes.UNEXPECTED_TOKEN, "the rule is empty", None, _RULE_HINT))]
    for i, ch in enumerate(text):  # a brace would end the synthetic declaration early
        if ch in "{}":
            line = text.count("\n", 0, i) + 1
            column = i - (text.rfind("\n", 0, i) + 1) + 1
            return None, [diag(codes.UNEXPECTED_CHARACTER, f"unexpected character {ch!r} in a rule",
                               Span(source, line, column, line, column + 1), _RULE_HINT, (note,))]
    try:
        module = parse_text(_RULE_PREFIX + text + "\n}\n", source)
    except GaitError as e:
        out = []
        for d in e.diagnostics:
            closing = "unexpected `}`"
            if d.span is not None and in_text(d.span.line, d.span.column) >= end and d.message.startswith(closing):
                # the synthetic `}` after the text: the rule stopped before it was complete
                out.append(located(d, "the rule ends too early" + d.message[len(closing):]))
            elif text.split()[0] == "valid":  # `--rule "valid when …"`: `valid` cannot start a rule
                out.append(located(d, hint="give the rule alone, without `valid when`"))
            else:
                out.append(located(d))
        return None, out
    robot_decl = module.decls[0]
    assert isinstance(robot_decl, ast.RobotDecl)  # (the text was read as one robot's rule)
    items = robot_decl.items
    if len(items) > 1:  # `stance >= 3 leg 7`: more robot items after the rule
        return None, [located(diag(codes.UNEXPECTED_TOKEN, "unexpected words after the rule", items[1].span,
                                   "give one rule; join several with `and` or `or`"))]
    b = Builder(Program())
    missing_at = [leg.id for leg in robot.legs if leg.position is None]
    valid = items[0]
    assert isinstance(valid, ast.ValidDecl)
    rule = b.rule(valid.rule, dict(robot.groups), missing_at, len(robot.legs))
    ds = [located(d) for d in b.col.items]
    if rule is None or any(d.severity == "error" for d in ds):
        return None, ds
    return rule, ds


_FROM_EMIT = ("EXTENSIONS", "FORMATS", "emit", "write_all")  # once imported here eagerly


def __getattr__(name: str):
    if name in _FROM_EMIT:
        from . import emit as _emit

        return getattr(_emit, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
