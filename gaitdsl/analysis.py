"""Stage 3: exact analysis of a gait — stance intervals, class, validity, speeds, joints.

Validity is decided on the exact stance intervals (`gaitdsl.stance`) with the rule
evaluator (`gaitdsl.rules`); nothing is sampled. Joint checks use each shape's exact
piecewise-polynomial form (`gaitdsl.shapes`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING, Any, ClassVar, Literal, Protocol

from . import codes
from .errors import Diagnostic, Span, diag
from .model import Family, Gait, Probe, Robot
from .rules import Evaluator, rule_text
from .shapes import Curve, ShapeProblem, build_leg_curve
from .stance import Interval, class_name, sweep

if TYPE_CHECKING:
    from .compile import SampledTable

SPEED_MISMATCH = Fraction(1, 100)  # SPEC §1: warn above 1 %


@dataclass(frozen=True)
class Violation:
    start: Fraction
    end: Fraction
    mask: int
    reason: str


@dataclass
class StanceAnalysis:
    """Stance intervals over a domain (a gait's cycle, or a transition's duration)."""

    intervals: list[Interval]
    min_count: int
    max_count: int
    violations: list[Violation]
    min_margin: float | None  # metres, over intervals with a foot down
    rule: str
    dynamic: bool

    @property
    def valid(self) -> bool:
        return self.dynamic or not self.violations

    @property
    def class_name(self) -> str:
        return class_name(self.min_count)


class Analysis(Protocol):
    """What every analysed declaration offers, a gait or a transition alike.

    Callers use this interface instead of asking which kind they hold; the report, text and
    table functions are imported when first called, so `gaitc check` does not pay for them.
    """

    diagnostics: list[Diagnostic]

    @property
    def kind(self) -> Literal["gait", "transition"]: ...

    @property
    def name(self) -> str: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def span(self) -> Span: ...
    @property
    def stance(self) -> StanceAnalysis | None: ...
    @property
    def ok(self) -> bool: ...
    def report(self) -> dict[str, Any]: ...
    def text(self) -> str: ...
    def summary_lines(self) -> list[str]: ...
    def table(self, samples: int) -> SampledTable: ...


@dataclass
class GaitAnalysis:
    kind: ClassVar[Literal["gait"]] = "gait"

    gait: Gait
    stance: StanceAnalysis
    ground_speeds: tuple[Fraction, ...] | None
    curves: list[list[Curve]]  # [leg][joint]; empty when a shape failed
    diagnostics: list[Diagnostic] = field(default_factory=list)

    @property
    def name(self) -> str:
        return self.gait.name

    @property
    def robot(self) -> Robot:
        return self.gait.robot

    @property
    def span(self) -> Span:
        return self.gait.span

    @property
    def ground_speed(self) -> Fraction | None:
        g = self.ground_speeds
        return sum(g, Fraction(0)) / len(g) if g else None

    @property
    def ok(self) -> bool:
        """Valid and free of joint errors: fit to compile."""
        return self.stance.valid and not any(d.severity == "error" for d in self.diagnostics)

    def report(self) -> dict[str, Any]:
        """The §4 report (docs/formats.md)."""
        from .report import gait_report

        return gait_report(self)

    def text(self) -> str:
        """The `gaitc report` text: stance-count table, class, speeds, verdict."""
        from .report import gait_text

        return gait_text(self)

    def summary_lines(self) -> list[str]:
        """The `gaitc check validity` lines: the verdict, then each invalid interval."""
        from .report import gait_summary_line

        return [gait_summary_line(self)] + [f"    invalid on [{float(v.start):.6g}, {float(v.end):.6g}): {v.reason}"
                                            for v in self.stance.violations]

    def table(self, samples: int) -> SampledTable:
        """The checked lookup table over one cycle."""
        from .compile import gait_table

        return gait_table(self, samples)


def analyse_intervals(intervals: list[Interval], robot: Robot, rule, dynamic: bool) -> StanceAnalysis:
    ev = Evaluator(rule, robot.positions, robot.com)
    violations = []
    if not dynamic:
        for iv in intervals:
            if not ev.holds(iv.mask):
                violations.append(Violation(iv.start, iv.end, iv.mask, ev.explain(iv.mask)))
    min_margin = None
    if all(p is not None for p in robot.positions):
        values = [m.value for iv in intervals if iv.mask and (m := ev.margin(iv.mask)) is not None]
        min_margin = min(values) if values else None
    counts = [iv.count for iv in intervals]
    return StanceAnalysis(intervals, min(counts), max(counts), violations, min_margin,
                          rule_text(rule), dynamic)


def legs_text(robot: Robot, mask: int) -> str:
    legs = [leg.id for i, leg in enumerate(robot.legs) if mask >> i & 1]
    return "{" + ", ".join(legs) + "}"


def fmt_phase(x: Fraction) -> str:
    return f"{float(x):.6g}"


def _rule_site(gait: Gait):
    """Where to point at an invalid gait: its own `valid when`, else its name (the rule
    inherited from the robot lives in another file)."""
    if gait.rule_span is not None and gait.rule_span != gait.robot.rule_span:
        return gait.rule_span
    return gait.span


def _speed_mismatch(gait: Gait, g: tuple[Fraction, ...] | None, ds: list[Diagnostic]) -> None:
    """G330 when the legs (or, with windows, the windows) push at different ground speeds."""
    robot = gait.robot
    if g and gait.windowed:
        _window_speed_mismatch(gait, ds)
    elif g:
        mean = sum(g, Fraction(0)) / len(g)
        if mean != 0 and (max(g) - min(g)) / abs(mean) > SPEED_MISMATCH:
            fast = robot.legs[g.index(max(g))].id
            slow = robot.legs[g.index(min(g))].id
            ds.append(diag(codes.GROUND_SPEED_MISMATCH, f"legs push at different ground speeds in gait {gait.name!r}: "
                           f"leg {fast} at {float(max(g)):.4g} m/s, leg {slow} at {float(min(g)):.4g} m/s "
                           f"({float((max(g) - min(g)) / abs(mean)) * 100:.3g} % apart); they will slip",
                           gait.span, "make stride ∝ duty (γ = τ f / δ, paper eq. 9)"))


def _window_speed_mismatch(gait: Gait, ds: list[Diagnostic]) -> None:
    """G330 over every stance window of every leg (`Gait.window_speeds`)."""
    speeds = gait.window_speeds()
    assert speeds is not None  # (the caller has ground speeds)
    flat = [(v, i, w) for i, row in enumerate(speeds) for w, v in enumerate(row)]
    mean = sum((v for v, _, _ in flat), Fraction(0)) / len(flat)
    hi, lo = max(flat), min(flat)
    if mean == 0 or (hi[0] - lo[0]) / abs(mean) <= SPEED_MISMATCH:
        return

    def where(x: tuple[Fraction, int, int]) -> str:
        ws = gait.leg_windows(x[1])
        leg = gait.robot.legs[x[1]].id
        if len(ws) == 1:
            return f"leg {leg}"
        w = ws[x[2]]
        return f"leg {leg} in its window {fmt_phase(w.start)} -> {fmt_phase(w.end)}"

    ds.append(diag(codes.GROUND_SPEED_MISMATCH, f"legs push at different ground speeds in gait {gait.name!r}: "
                   f"{where(hi)} at {float(hi[0]):.4g} m/s, {where(lo)} at {float(lo[0]):.4g} m/s "
                   f"({float((hi[0] - lo[0]) / abs(mean)) * 100:.3g} % apart); they will slip", gait.span,
                   "a window pushes its leg's stride share (stride / windows) in its own duration: give the legs "
                   "windows of equal length, or strides in proportion"))


def analyse(gait: Gait) -> GaitAnalysis:
    """Everything `check validity` and `report` say about one gait."""
    robot = gait.robot
    intervals = sweep([gait.stance_pieces(i) for i in range(len(robot.legs))], Fraction(0), Fraction(1))
    stance = analyse_intervals(intervals, robot, gait.rule, gait.dynamic)
    out = GaitAnalysis(gait, stance, gait.ground_speeds(), [])
    ds = out.diagnostics
    if stance.violations:
        v = stance.violations[0]
        more = len(stance.violations) - 1
        ds.append(diag(codes.GAIT_INVALID, f"gait {gait.name!r} is invalid: {v.reason} on "
                       f"[{fmt_phase(v.start)}, {fmt_phase(v.end)}) with legs {legs_text(robot, v.mask)} down"
                       + (f" (and {more} more interval{'s' * (more > 1)})" if more else ""),
                       _rule_site(gait),
                       f"the rule is `{stance.rule}`; change offsets or duties, or the rule"))
    if all(d == 0 for d in gait.duties):
        ds.append(diag(codes.NEVER_TOUCHES_GROUND, f"gait {gait.name!r} never puts a foot down", gait.span))
    _speed_mismatch(gait, out.ground_speeds, ds)
    curves: list[list[Curve]] = []
    failed = False
    joint_problems: dict[tuple, list[str]] = {}  # (code, joint, message, span, hint, notes) -> legs

    def problem(code, leg, joint, message, span, hint=None):
        notes: tuple[str, ...] = ()
        if span is not None and gait.span is not None and span.file != gait.span.file:
            # a named shape declared in another file: point at the gait that plays it, and
            # say where the shape is
            notes = (f"the shape is declared at {span.file}:{span.line}:{span.column}",)
            span = gait.span
        joint_problems.setdefault((code, joint.name, message, span or gait.span, hint, notes), []).append(leg.id)

    f = float(gait.frequency)
    for i, leg in enumerate(robot.legs):
        row = []
        for j, joint in enumerate(robot.joints):
            shape = gait.shapes[i][j]
            try:
                c = build_leg_curve(shape, gait.steps(i), joint)
            except ShapeProblem as e:
                failed = True
                problem(e.code, leg, joint, e.message, shape.span, e.hint)
                continue
            row.append(c)
            if joint.max_speed is not None:
                speed = c.max_rate() * f
                if speed > joint.max_speed * (1 + 1e-12):
                    need = c.max_rate() / joint.max_speed
                    problem(codes.JOINT_TOO_FAST, leg, joint, f"reaches {speed:.4g} rad/s; its max speed is "
                            f"{joint.max_speed:.4g} rad/s", shape.span,
                            f"a period of at least {need:.4g} s keeps this shape within the limit")
            if joint.kind == "limited" and joint.lower is not None and joint.upper is not None:
                lo, hi = c.angle_range()
                if lo < joint.lower - 1e-12 or hi > joint.upper + 1e-12:
                    problem(codes.JOINT_OUT_OF_RANGE,
                            leg, joint, f"moves over [{math.degrees(lo):.4g}°, {math.degrees(hi):.4g}°], "
                            f"outside its range [{math.degrees(joint.lower):.4g}°, {math.degrees(joint.upper):.4g}°]",
                            shape.span, "cubic keyframes can overshoot between keyframes; add keyframes or use linear")
        curves.append(row)
    for (code, jname, message, span, hint, notes), legs in joint_problems.items():
        who = f"leg{'s' * (len(legs) > 1)} {', '.join(legs)}"
        ds.append(diag(code, f"gait {gait.name!r}, {who}, joint {jname}: {message}", span, hint, notes))
    out.curves = [] if failed else curves
    return out


# ------------------------------------------------------------------ families

@dataclass(frozen=True)
class Piece:
    """A piece of a one-parameter family's range: a breakpoint [b, b] or an open cell (a, b)
    between two, with what its member is like everywhere on it."""

    lo: Fraction
    hi: Fraction
    lo_included: bool
    hi_included: bool
    valid: bool
    class_name: str | None  # the member's stance class; None when it is no gait
    why: str | None  # invalid: the first violation at `point`, or why the member is no gait
    point: Fraction  # the member checked: the breakpoint, or the cell's midpoint
    min_count: int | None = None
    min_margin: float | None = None


@dataclass(frozen=True)
class Range:
    """A maximal run of pieces (`valid_set`, `class_by_interval`)."""

    lo: Fraction
    hi: Fraction
    lo_included: bool
    hi_included: bool
    class_name: str | None = None
    valid: bool = True

    def text(self, digits: bool = True) -> str:
        if self.lo == self.hi:
            return f"{{{fmt_value(self.lo)}}}"
        return (("[" if self.lo_included else "(") + f"{fmt_value(self.lo)}, {fmt_value(self.hi)}"
                + ("]" if self.hi_included else ")"))


def fmt_value(x: Fraction) -> str:
    """A parameter value for people: exact when short, else 6 significant digits."""
    from .check.family import exact_text

    t = exact_text(x)
    return t if len(t) <= 12 else f"{float(x):.6g}"


@dataclass
class FamilyAnalysis:
    """A family's exact valid set over its parameter (docs/families.md)."""

    kind: ClassVar[Literal["family"]] = "family"

    family: Family
    pieces: list[Piece]  # one parameter: the range in pieces
    diagnostics: list[Diagnostic] = field(default_factory=list)
    # two parameters: the first member found invalid (point, why), None when the box is valid
    counterexample: tuple[tuple[Fraction, ...], str] | None = None

    @property
    def name(self) -> str:
        return self.family.name

    @property
    def decided(self) -> bool:
        """Whether gaitc decided the family's validity (one or two parameters)."""
        return len(self.family.params) <= 2

    @property
    def valid_set(self) -> list[Range]:
        """The maximal intervals of parameter values where the member is valid, in order."""
        return _runs(self.pieces, lambda p: p.valid, keep=lambda p: p.valid)

    @property
    def class_by_interval(self) -> list[Range]:
        """The range in maximal runs of one (validity, stance class)."""
        return _runs(self.pieces, lambda p: (p.valid, p.class_name), keep=lambda p: True)

    @property
    def ok(self) -> bool:
        """Every member over the whole range (box) is valid; False when not decided."""
        return self.decided and all(p.valid for p in self.pieces) and self.counterexample is None

    def report(self) -> dict[str, Any]:
        from .report import family_report

        return family_report(self)

    def summary_lines(self) -> list[str]:
        from .report import family_summary_line

        return [family_summary_line(self)]


def _runs(pieces: list[Piece], key, keep) -> list[Range]:
    out: list[Range] = []
    run: list[Piece] = []
    for p in [*pieces, None]:
        if run and (p is None or key(p) != key(run[0])):
            if keep(run[0]):
                a, b = run[0], run[-1]
                out.append(Range(a.lo, b.hi, a.lo_included, b.hi_included, a.class_name, a.valid))
            run = []
        if p is not None:
            run.append(p)
    return out


def _piece(probe: Probe, lo: Fraction, hi: Fraction, closed: bool) -> Piece:
    x = probe.point[0]  # (two parameters: the first; the caller keeps the point)
    g = probe.gait
    if g is None:
        return Piece(lo, hi, closed, closed, False, None, probe.problem, x)
    intervals = sweep([g.stance_pieces(i) for i in range(len(g.robot.legs))], Fraction(0), Fraction(1))
    st = analyse_intervals(intervals, g.robot, g.rule, g.dynamic)
    why = None
    if not st.valid:
        v = st.violations[0]
        why = f"{v.reason} on [{fmt_phase(v.start)}, {fmt_phase(v.end)})"
    return Piece(lo, hi, closed, closed, st.valid, st.class_name, why, x, st.min_count, st.min_margin)


def analyse_family(family: Family) -> FamilyAnalysis:
    """The valid set of a one-parameter family from its members at the breakpoints and
    between them (`check.family`): exact, since nothing that decides validity changes
    inside a cell."""
    if len(family.params) != 1:
        return _analyse_box(family)
    bps, probes = family.breakpoints, family.probes
    pieces = []
    for k, probe in enumerate(probes):
        if k % 2 == 0:
            b = bps[k // 2]
            pieces.append(_piece(probe, b, b, True))
        else:
            pieces.append(_piece(probe, bps[k // 2], bps[k // 2 + 1], False))
    out = FamilyAnalysis(family, pieces)
    if not out.ok:
        from .report import family_summary_line

        p = family.params[0]
        out.diagnostics.append(diag(codes.FAMILY_INVALID, family_summary_line(out).split(": ", 1)[1], family.span,
                                    _family_hint(out), (f"the range is declared at {p.span.file}:{p.span.line}:"
                                                        f"{p.span.column}: {p.name} in [{fmt_value(p.lo)}, "
                                                        f"{fmt_value(p.hi)}]",)))
    return out


def _analyse_box(family: Family) -> FamilyAnalysis:
    """A two-parameter family: valid when the member on every face is; else the first
    invalid member found, as a counterexample."""
    out = FamilyAnalysis(family, [])
    if len(family.params) != 2:
        return out
    for probe in family.probes:
        piece = _piece(probe, Fraction(0), Fraction(0), True)
        if not piece.valid:
            out.counterexample = (probe.point, piece.why or "invalid")
            break
    if out.counterexample is not None:
        from .report import family_summary_line

        out.diagnostics.append(diag(codes.FAMILY_INVALID, family_summary_line(out).split(": ", 1)[1], family.span,
                                    "narrow the ranges to one of the valid boxes, or change the values so the rule "
                                    "holds for every member"))
    return out


def _family_hint(fa: FamilyAnalysis) -> str:
    p = fa.family.params[0]
    vs = fa.valid_set
    if not vs:
        return "no member is valid: change the family's values so the rule holds for some member"
    widest = max(vs, key=lambda r: r.hi - r.lo)
    if widest.lo_included and widest.hi_included and widest.lo < widest.hi:
        return (f"narrow the range to `{p.name} in [{fmt_value(widest.lo)}, {fmt_value(widest.hi)}]`, or change the "
                "values so the rule holds for every member")
    return (f"the widest valid piece is {p.name} in {widest.text()}; narrow the range inside it, or change the values "
            "so the rule holds for every member")
