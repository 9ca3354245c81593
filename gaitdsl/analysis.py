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
from .model import Family, Gait, Probe, Robot, Shape, Step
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
    # several parameters: the first member found invalid (point, why), None when the box is valid
    counterexample: tuple[tuple[Fraction, ...], str] | None = None
    joints: list[JointOverRange] = field(default_factory=list)  # one parameter: each joint over the range
    box_joints: list[JointOverBox] = field(default_factory=list)  # several parameters: each joint over the box

    @property
    def name(self) -> str:
        return self.family.name

    @property
    def decided(self) -> bool:
        """Whether gaitc decided the family's validity: always, for any number of parameters
        (a family too big to decide is an error, G368, and has no analysis)."""
        return True

    @property
    def valid_set(self) -> list[Range]:
        """The maximal intervals of parameter values where the member is valid, in order."""
        return _runs(self.pieces, lambda p: p.valid, keep=lambda p: p.valid)

    @property
    def class_by_interval(self) -> list[Range]:
        """The range in maximal runs of one (validity, stance class)."""
        return _runs(self.pieces, lambda p: (p.valid, p.class_name), keep=lambda p: True)

    @property
    def stance_ok(self) -> bool:
        """Every member over the whole range (box) satisfies the rule."""
        return all(p.valid for p in self.pieces) and self.counterexample is None

    @property
    def ok(self) -> bool:
        """`stance_ok`, and no member breaks a joint's limit (no error among `diagnostics`)."""
        return self.stance_ok and not any(d.severity == "error" for d in self.diagnostics)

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
    x = probe.point[0]  # (several parameters: the first; the caller keeps the point)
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
    out.joints = family_joints(family)
    if not out.stance_ok:
        from .report import family_summary_line

        p = family.params[0]
        out.diagnostics.append(diag(codes.FAMILY_INVALID, family_summary_line(out).split(": ", 1)[1], family.span,
                                    _family_hint(out), (f"the range is declared at {p.span.file}:{p.span.line}:"
                                                        f"{p.span.column}: {p.name} in [{fmt_value(p.lo)}, "
                                                        f"{fmt_value(p.hi)}]",)))
    out.diagnostics.extend(_joint_diagnostics(family, out.joints))
    return out


@dataclass(frozen=True)
class JointOverRange:
    """One joint of a one-parameter family over its whole range (docs/families.md, "Joints").

    `max_speed` is the supremum of the joint's speed over every member of the range, exact up
    to float rounding, where every leg plays a buehler clock or linear keyframes and has one
    stance window (the speed of each curve segment is then (affine)/(affine · affine) in the
    parameter, maximised in closed form on each cell); None where it is not proven (cubic
    keyframes, legs with several windows). `fastest` is the fastest member checked (a lower
    bound, reached at `fastest_at`). The angle range is over the keyframes' angles, each
    affine in the parameter: exact for linear keyframes (a linear curve's extremes are
    keyframes), keyframes only for cubic (`angles_exact` False: a spline may overshoot)."""

    joint: str
    max_speed: float | None  # rad/s, sup over the range; math.inf where a segment's duration reaches 0
    max_speed_at: float | None  # the parameter value where it is reached (or approached)
    fastest: float  # rad/s: the fastest member checked
    fastest_at: float
    lowest: float | None  # rad, limited joints
    highest: float | None
    angles_exact: bool
    outside: tuple[tuple[float, float], ...] = ()  # parameter ranges where a keyframe is outside the joint's range


@dataclass(frozen=True)
class _Lerp:
    """A family's member rebuilt at any parameter value from two members (every value of a
    family is affine in its parameter, so each is the line through its two values)."""

    g1: Gait
    g2: Gait
    q1: Fraction
    q2: Fraction

    def frac(self, a: Fraction, b: Fraction, p: Fraction) -> Fraction:
        return a + (b - a) * (p - self.q1) / (self.q2 - self.q1)

    def num(self, a: float | None, b: float | None, p: Fraction) -> float | None:
        if a is None or b is None:
            return None
        return a + (b - a) * float((p - self.q1) / (self.q2 - self.q1))

    def shape(self, i: int, j: int, p: Fraction) -> Shape:
        s1, s2 = self.g1.shapes[i][j], self.g2.shapes[i][j]
        keys = tuple((k1[0], self.frac(k1[1], k2[1], p), self.num(k1[2], k2[2], p))
                     for k1, k2 in zip(s1.keys, s2.keys, strict=True))
        return Shape(kind=s1.kind, sweep=self.num(s1.sweep, s2.sweep, p), center=self.num(s1.center, s2.center, p),
                     keys=keys, span=s1.span)  # type: ignore[arg-type]

    def period(self, p: Fraction) -> Fraction:
        return self.frac(self.g1.period, self.g2.period, p)

    def duty(self, i: int, p: Fraction) -> Fraction:
        return self.frac(self.g1.duties[i], self.g2.duties[i], p)

    def curve(self, i: int, j: int, p: Fraction, joint) -> Curve | None:
        d = self.duty(i, p)
        if not 0 <= d <= 1:
            return None
        try:
            return build_leg_curve(self.shape(i, j, p), (Step(Fraction(0), d, Fraction(1)),), joint)
        except ShapeProblem:
            return None


def _lerp(family: Family) -> _Lerp | None:
    """Two members that are gaits, as far apart as the probes allow; None when the shapes
    cannot be paired (fewer than two gaits, or a leg with several windows)."""
    gaits = [(p.point[0], p.gait) for p in family.probes if p.gait is not None]
    if len(gaits) < 2:
        return None
    (q1, g1), (q2, g2) = gaits[0], gaits[-1]
    if g1.windowed or g2.windowed:
        return None
    for r1, r2 in zip(g1.shapes, g2.shapes, strict=True):
        for s1, s2 in zip(r1, r2, strict=True):
            if s1.kind != s2.kind or len(s1.keys) != len(s2.keys):
                return None
    return _Lerp(g1, g2, q1, q2)


def _sup_on_cell(n: tuple[float, float], w: tuple[float, float], t: tuple[float, float],
                 a: float, b: float) -> tuple[float, float]:
    """sup |N / (W T)| over the open cell (a, b) for affine N, W, T (each (value at 0, slope))
    with W, T > 0 inside, and where: at the cell's ends (as limits) and where the derivative
    vanishes, (βD₀ − αD₁) − 2αD₂ p − βD₂ p² = 0 for N = α + βp, D = W·T = D₀ + D₁p + D₂p²."""
    (al, be), (w0, w1), (t0, t1) = n, w, t
    d0, d1, d2 = w0 * t0, w0 * t1 + w1 * t0, w1 * t1

    def at(p: float) -> float:
        np_, wp, tp = al + be * p, w0 + w1 * p, t0 + t1 * p
        scale = 1e-12 * max(1.0, abs(w0), abs(w1) * max(abs(a), abs(b), 1.0))
        if wp > scale and tp > 0:
            return abs(np_) / (wp * tp)
        if abs(np_) <= 1e-12 * max(1.0, abs(al), abs(be)) and w1 != 0 and tp > 0:  # 0/0: N/W is the constant β/w₁
            return abs(be / w1) / tp
        return math.inf

    cands = [a, b]
    qa, qb, qc = -be * d2, -2 * al * d2, be * d0 - al * d1
    if qa != 0:
        disc = qb * qb - 4 * qa * qc
        if disc >= 0:
            r = math.sqrt(disc)
            cands += [(-qb + r) / (2 * qa), (-qb - r) / (2 * qa)]
    elif qb != 0:
        cands.append(-qc / qb)
    best = max(((at(p), p) for p in cands if a <= p <= b), key=lambda x: x[0])
    return best


def _fastest_checked(family: Family, j: int) -> tuple[float, tuple[Fraction, ...]]:
    """The fastest speed of joint `j` among the members checked (the probes), and where."""
    joint = family.robot.joints[j]
    fastest, at = 0.0, tuple(p.lo for p in family.params)
    for probe in family.probes:
        g = probe.gait
        if g is None:
            continue
        for i in range(len(family.robot.legs)):
            try:
                rate = float(build_leg_curve(g.shapes[i][j], g.steps(i), joint).max_rate()) * float(g.frequency)
            except ShapeProblem:
                continue
            if rate > fastest:
                fastest, at = rate, probe.point
    return fastest, at


def _speed_sup(lerp: _Lerp, i: int, j: int, joint, bps: tuple[Fraction, ...]) -> tuple[float, float]:
    """sup of leg `i`'s joint `j` speed over the range: each breakpoint's member, and each open
    cell in closed form (its segments are the same all over the cell, each with an affine
    angle change N and width W, the period T affine: `_sup_on_cell`)."""
    sup, sup_at = 0.0, float(bps[0])
    for x in bps:
        c, per = lerp.curve(i, j, x, joint), lerp.period(x)
        if c is not None and per > 0 and (v := float(c.max_rate()) / float(per)) > sup:
            sup, sup_at = v, float(x)
    for a, b in zip(bps, bps[1:], strict=False):
        p1, p2 = a + (b - a) / 3, a + 2 * (b - a) / 3
        c1, c2 = lerp.curve(i, j, p1, joint), lerp.curve(i, j, p2, joint)
        t1, t2 = float(lerp.period(p1)), float(lerp.period(p2))
        if c1 is None or c2 is None or len(c1.starts) != len(c2.starts) or t1 <= 0 or t2 <= 0:
            continue  # (no member there is a gait: the valid set says so)
        x1, h = float(p1), float(p2 - p1)
        t_aff = (t1 - (t2 - t1) / h * x1, (t2 - t1) / h)
        n1 = (c1.coef[:, 1] + c1.slope) * c1.widths
        n2 = (c2.coef[:, 1] + c2.slope) * c2.widths
        for k in range(len(c1.starts)):
            nb, wb = float(n2[k] - n1[k]) / h, float(c2.widths[k] - c1.widths[k]) / h
            v, at = _sup_on_cell((float(n1[k]) - nb * x1, nb), (float(c1.widths[k]) - wb * x1, wb), t_aff,
                                 float(a), float(b))
            if v > sup:
                sup, sup_at = v, at
    return sup, sup_at


def family_joints(family: Family) -> list[JointOverRange]:
    """Each joint over the range of a one-parameter family (see `JointOverRange`)."""
    robot, par = family.robot, family.params[0]
    lerp = _lerp(family)
    legs = range(len(robot.legs))
    out = []
    for j, joint in enumerate(robot.joints):
        fastest, fastest_point = _fastest_checked(family, j)
        fastest_at = float(fastest_point[0])
        sup: float | None = None
        sup_at: float | None = None
        lowest = highest = None
        exact = True
        outside: list[tuple[float, float]] = []
        if lerp is not None and all(lerp.g1.shapes[i][j].kind != "cubic" for i in legs):
            sup, sup_at = max(_speed_sup(lerp, i, j, joint, family.breakpoints) for i in legs)
        if lerp is not None and joint.kind == "limited":
            keys = [(k1[2], k2[2], lerp.g1.shapes[i][j].kind) for i in legs
                    for k1, k2 in zip(lerp.g1.shapes[i][j].keys, lerp.g2.shapes[i][j].keys, strict=True)]
            exact = all(kind == "linear" for *_, kind in keys)
            vals = [v for v1, v2, _ in keys for x in (par.lo, par.hi) if (v := lerp.num(v1, v2, x)) is not None]
            if vals:
                lowest, highest = min(vals), max(vals)
            if joint.lower is not None and joint.upper is not None:
                outside = _outside(lerp, keys, par, joint.lower, joint.upper)
        out.append(JointOverRange(joint.name, sup, sup_at, fastest, fastest_at, lowest, highest, exact,
                                  tuple(outside)))
    return out


def _outside(lerp: _Lerp, keys, par, lower: float, upper: float) -> list[tuple[float, float]]:
    """The parameter ranges (merged, in order) where some keyframe angle, affine in the
    parameter, is outside [lower, upper] (with the checker's 1e-12 rad tolerance)."""
    lo, hi = float(par.lo), float(par.hi)
    spans = []
    for v1, v2, _ in keys:
        a0 = lerp.num(v1, v2, par.lo)
        a1 = lerp.num(v1, v2, par.hi)
        assert a0 is not None and a1 is not None
        m = (a1 - a0) / (hi - lo) if hi > lo else 0.0
        for bound, above in ((upper + 1e-12, True), (lower - 1e-12, False)):
            bad0, bad1 = (a0 > bound, a1 > bound) if above else (a0 < bound, a1 < bound)
            if bad0 and bad1:
                spans.append((lo, hi))
            elif bad0 or bad1:
                x = lo + (bound - a0) / m
                spans.append((lo, x) if bad0 else (x, hi))
    spans.sort()
    merged: list[tuple[float, float]] = []
    for s in spans:
        if merged and s[0] <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(merged[-1][1], s[1]))
        else:
            merged.append(s)
    return merged


def _joint_diagnostics(family: Family, joints: list[JointOverRange]) -> list[Diagnostic]:
    """G310 where some member is too fast, G311 where some member's keyframes leave a
    limited joint's range, G369 where the speed over the range is not proven within the
    limit (each once, at the family)."""
    from .model import Joint

    by_name: dict[str, Joint] = {j.name: j for j in family.robot.joints}
    p = family.params[0]
    ds = []
    for jr in joints:
        joint = by_name[jr.joint]
        if joint.max_speed is not None:
            limit = joint.max_speed * (1 + 1e-12)
            top, at = (jr.max_speed, jr.max_speed_at) if jr.max_speed is not None else (jr.fastest, jr.fastest_at)
            if top is not None and top > limit:
                reach = ("is unbounded (a segment's duration reaches 0)" if top == math.inf
                         else f"reaches {top:.4g} rad/s")
                ds.append(diag(codes.JOINT_TOO_FAST, f"family {family.name!r}, joint {jr.joint}: its speed {reach} "
                               f"near {p.name} = {at:.6g}; its max speed is {joint.max_speed:.4g} rad/s",
                               family.span, "lengthen the period where the parameter makes it short, or narrow the "
                               "range"))
            elif jr.max_speed is None:
                ds.append(diag(codes.FAMILY_JOINT_BOUND, f"family {family.name!r}, joint {jr.joint}: its speed over "
                               f"{p.name} in [{fmt_value(p.lo)}, {fmt_value(p.hi)}] is not proven within its max "
                               f"speed {joint.max_speed:.4g} rad/s (cubic keyframes or several stance windows; the "
                               f"fastest member checked reaches {jr.fastest:.4g} rad/s at {p.name} = "
                               f"{jr.fastest_at:.6g})", family.span,
                               "use linear keyframes or buehler() so gaitc can bound the speed over the range, or "
                               "check the members you use one by one"))
        if jr.outside:
            lo, hi = float(p.lo), float(p.hi)  # a range's end inside (lo, hi) is a crossing, not itself outside
            where = " ∪ ".join(("[" if a == lo else "(") + f"{a:.6g}, {b:.6g}" + ("]" if b == hi else ")")
                               for a, b in jr.outside)
            assert joint.lower is not None and joint.upper is not None
            ds.append(diag(codes.JOINT_OUT_OF_RANGE, f"family {family.name!r}, joint {jr.joint}: for {p.name} in "
                           f"{where} a keyframe is outside its range [{math.degrees(joint.lower):.4g}°, "
                           f"{math.degrees(joint.upper):.4g}°]", family.span,
                           "narrow the parameter's range, or the keyframe angles' dependence on it"))
    return ds


@dataclass(frozen=True)
class JointOverBox:
    """One joint of a family of several parameters over its whole box (docs/families.md,
    "Joints over the range").

    `speed_bound` is a guaranteed upper bound of the joint's speed over every member of the
    box, where every leg plays a buehler clock or linear keyframes with one stance window:
    each curve segment moves at |N| / (W · T), N its angle change, W its width in phase and
    T the period, each affine in the parameters, so |N| is at most its largest value at a
    corner of the box (|affine| is convex) and W · T at least its least value at a corner
    (both positive at the corners, so over the box; along any line their product is concave
    or monotone; with affine keyframe positions W is itself a product of positive affine
    factors, and a product's logarithm is concave along a line, so its least value is still
    at a corner), raised by 10⁻¹² relative so that float rounding does not put a member above
    it. It is not the supremum: the corner that maximises |N| need not minimise W · T. None
    where it is not proven (cubic keyframes, several windows, a corner member that is not a
    gait, or a period that is not affine, as an affine `frequency` makes it). `fastest` is
    the fastest member checked (a lower bound). The angle range is
    over the keyframes at the box's corners, where an affine angle has its extremes: exact
    for linear keyframes, keyframes only for cubic (`angles_exact` False). A keyframe outside
    a limited joint's range is not reported here: the member there is not a gait, so the
    family's verdict says so, and its valid boxes end where the keyframe meets the limit
    (`check.family` makes that a plane)."""

    joint: str
    speed_bound: float | None  # rad/s; math.inf where a segment's width or the period reaches 0 at a corner
    fastest: float
    fastest_at: tuple[Fraction, ...]
    lowest: float | None  # rad, limited joints
    highest: float | None
    angles_exact: bool


def _segments(g: Gait, i: int, j: int) -> tuple[list[float], list[float]] | None:
    """Each segment's angle change N and width W of leg `i`'s joint `j` curve in member `g`."""
    try:
        c = build_leg_curve(g.shapes[i][j], g.steps(i), g.robot.joints[j])
    except ShapeProblem:
        return None
    n = (c.coef[:, 1] + c.slope) * c.widths
    return [float(x) for x in n], [float(w) for w in c.widths]


def _speed_bound(gs: list[Gait], j: int) -> float | None:
    """The bound of `JointOverBox.speed_bound` for joint `j` from the members at the box's
    corners `gs`: per segment, its largest |N| over its least W·T. W·T is a product of affine
    factors positive at the corners, so positive over the box with its least value at a
    corner (along any line its logarithm is concave). None when the corners' curves do not
    pair up segment for segment."""
    periods = [float(g.period) for g in gs]
    bound = 0.0
    for i in range(len(gs[0].robot.legs)):
        segs = [_segments(g, i, j) for g in gs]
        if any(sg is None for sg in segs):
            return None
        ns, ws = [sg[0] for sg in segs if sg], [sg[1] for sg in segs if sg]
        if len({len(n) for n in ns}) != 1:
            return None
        for k in range(len(ns[0])):
            n_max = max(abs(n[k]) for n in ns)
            if n_max == 0:
                continue
            if min(w[k] for w in ws) <= 0 or min(periods) <= 0:
                return math.inf
            bound = max(bound, n_max / min(w[k] * t for w, t in zip(ws, periods, strict=True)) * (1 + 1e-12))
    return bound


def box_joints(family: Family) -> list[JointOverBox]:
    """Each joint over the box of a family of several parameters (see `JointOverBox`)."""
    import itertools

    robot, params = family.robot, family.params
    by_point = {p.point: p.gait for p in family.probes}
    corners = [by_point.get(c) for c in itertools.product(*((p.lo, p.hi) for p in params))]
    whole = all(g is not None for g in corners) and not any(g.windowed for g in corners if g is not None)
    gs = [g for g in corners if g is not None]
    affine_period = False
    if whole:  # an affine function's value at the centre is the mean of its corners' values
        centre = tuple((p.lo + p.hi) / 2 for p in params)
        mid = by_point.get(centre) or (family.member("centre", centre)[0] if family.member else None)
        affine_period = mid is not None and mid.period * len(gs) == sum((g.period for g in gs), Fraction(0))
    legs = range(len(robot.legs))
    out = []
    for j, joint in enumerate(robot.joints):
        fastest, fastest_at = _fastest_checked(family, j)
        exact = all(g.shapes[i][j].kind != "cubic" for g in gs for i in legs)  # (linear or buehler)
        bound = _speed_bound(gs, j) if whole and affine_period and exact else None
        lowest = highest = None
        if joint.kind == "limited":
            angles = [x[2] for g in gs for i in legs for x in g.shapes[i][j].keys]
            if angles:
                lowest, highest = min(angles), max(angles)
        out.append(JointOverBox(joint.name, bound, fastest, fastest_at, lowest, highest, exact))
    return out


def _box_joint_diagnostics(family: Family, joints: list[JointOverBox]) -> list[Diagnostic]:
    """G310 where a member checked is too fast, G369 where the speed over the box is not
    proven within the limit."""
    by_name = {j.name: j for j in family.robot.joints}
    names = [p.name for p in family.params]

    def at(point: tuple[Fraction, ...]) -> str:
        return ", ".join(f"{n} = {fmt_value(x)}" for n, x in zip(names, point, strict=True))

    ds = []
    for jr in joints:
        joint = by_name[jr.joint]
        if joint.max_speed is not None:
            limit = joint.max_speed * (1 + 1e-12)
            if jr.fastest > limit:
                ds.append(diag(codes.JOINT_TOO_FAST, f"family {family.name!r}, joint {jr.joint}: its speed reaches "
                               f"{jr.fastest:.4g} rad/s at {at(jr.fastest_at)}; its max speed is "
                               f"{joint.max_speed:.4g} rad/s", family.span,
                               "lengthen the period where the parameters make it short, or narrow the ranges"))
            elif jr.speed_bound is None or jr.speed_bound > limit:
                why = ("cubic keyframes, several stance windows, or a corner of the box that is not a gait"
                       if jr.speed_bound is None else f"the bound over the box is {jr.speed_bound:.4g} rad/s")
                ds.append(diag(codes.FAMILY_JOINT_BOUND, f"family {family.name!r}, joint {jr.joint}: its speed over "
                               f"the box is not proven within its max speed {joint.max_speed:.4g} rad/s ({why}; the "
                               f"fastest member checked reaches {jr.fastest:.4g} rad/s at {at(jr.fastest_at)})",
                               family.span, "narrow the ranges, or check the members you use one by one"
                               if jr.speed_bound is not None else "use linear keyframes or buehler() so gaitc can "
                               "bound the speed over the box, or check the members you use one by one"))
    return ds


def _analyse_box(family: Family) -> FamilyAnalysis:
    """A family of several parameters: valid when the member on every face is; else the
    first invalid member found, as a counterexample."""
    out = FamilyAnalysis(family, [])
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
    out.box_joints = box_joints(family)
    out.diagnostics.extend(_box_joint_diagnostics(family, out.box_joints))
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
