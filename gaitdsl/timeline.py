"""Transitions as timelines (SPEC §3.5): exact checking, sampling, tables and reports.

With t the time since the transition began, gait A runs at phase a₀ + t/T_A and gait B at
b₀ + t/T_B. Leg i follows A until t₁, then either recirculates (`flight`, touching down at
t₂ in B's configuration) or holds still in stance (`pause`), and follows B from t₂ on.
Its stance set is therefore A's stance on [0, t₁), stance on [t₁, t₂) for a pause, and B's
stance from t₂: exact half-open pieces in rational seconds, swept like a gait's
(`gaitdsl.stance.sweep`). Nothing about validity is sampled. A leg with several stance
windows lifts off at any window's end and touches down at any window's start
(docs/language.md §8.5).

A retimed flight blends the two gaits' own flights: with s ∈ [0, 1] the flight fraction,
θ(s) = (1 − s)·θ_A(t₁ + s F_A) + s·θ_B(t₂ − (1 − s) F_B) (F = each gait's nominal flight
time), so it leaves A's liftoff angle and velocity and meets B's touchdown angle: the
endpoint constraints (paper eqs. 11–12) hold by construction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, ClassVar, Literal

import numpy as np

from . import codes
from .analysis import GaitAnalysis, StanceAnalysis, analyse_intervals
from .compile import SampledTable, TableError
from .errors import Diagnostic, Span, diag
from .model import Gait, LegSwitch, Robot, Transition
from .report import (
    SCHEMA_VERSION,
    legs_of,
    num,
    stance_json,
    stance_range,
    stance_table_text,
    validity_json,
    verdict_text,
)
from .stance import Interval, merge_pieces, stance_in_time, sweep

MATCH_TOLERANCE = Fraction(1, 1000)  # s: a written instant matches an event within 1 ms
MAX_CYCLES = 1000  # a transition longer than this many cycles of its faster gait is refused (G505)
FLIGHT_SPEED_SAMPLES = 257  # points per retimed flight where the joint speed bound is evaluated


# ----------------------------------------------------------------- gait events in time

def phase_at(phase0: Fraction, period: Fraction, t: Fraction) -> Fraction:
    return phase0 + t / period


def stance_pieces_in_time(g: Gait, leg: int, phase0: Fraction, period: Fraction,
                          lo: Fraction, hi: Fraction) -> list[tuple[Fraction, Fraction]]:
    """Leg `leg` of gait g, run at phase0 + t/period: its stance pieces inside [lo, hi)."""
    ws = g.leg_windows(leg)
    if len(ws) == 1:
        return stance_in_time(g.offsets[leg], g.duties[leg], phase0, period, lo, hi)
    return merge_pieces(p for w in ws for p in stance_in_time(w.start, w.length, phase0, period, lo, hi))


def liftoff_phases(g: Gait, leg: int) -> list[Fraction]:
    """The phases at which leg `leg` lifts off in g: every window's end (one for an
    offset/duty leg, its offset + duty, not reduced mod 1)."""
    ws = g.leg_windows(leg)
    if len(ws) == 1:
        return [g.offsets[leg] + g.duties[leg]]
    return [w.start + w.length for w in ws]


def touchdown_phases(g: Gait, leg: int) -> list[Fraction]:
    """The phases at which leg `leg` touches down in g: every window's start."""
    ws = g.leg_windows(leg)
    return [g.offsets[leg]] if len(ws) == 1 else [w.start for w in ws]


def flight_after(g: Gait, leg: int, k: int) -> Fraction:
    """The leg's flight (a fraction of the cycle) after its window k, up to its next
    touchdown: 1 − δ for an offset/duty leg."""
    ws = g.leg_windows(leg)
    if len(ws) == 1:
        return 1 - g.duties[leg]
    w, nxt = ws[k], ws[(k + 1) % len(ws)]
    return (nxt.start - w.start - w.length) % 1


def flight_before(g: Gait, leg: int, k: int) -> Fraction:
    """The leg's flight (a fraction of the cycle) that precedes its window k: its nominal
    flight into that touchdown (docs/language.md §8.1)."""
    ws = g.leg_windows(leg)
    return 1 - g.duties[leg] if len(ws) == 1 else flight_after(g, leg, (k - 1) % len(ws))


def window_of(phases: list[Fraction], phase: Fraction) -> int:
    """The index of the event phase (mod 1) nearest `phase` (0 with one)."""
    if len(phases) == 1:
        return 0
    return min(range(len(phases)), key=lambda k: abs((phase - phases[k] + Fraction(1, 2)) % 1 - Fraction(1, 2)))


def flight_u(g: Gait, leg: int, k: int, into: bool) -> tuple[float, float]:
    """The local phases (the leg curve's u) of the leg's flight after window k (`into`
    False) or before window k (`into` True): (δ, 1) for an offset/duty leg."""
    ws = g.leg_windows(leg)
    if len(ws) == 1:
        return float(g.duties[leg]), 1.0
    if into:
        k = (k - 1) % len(ws)
    origin = ws[0].start
    lo = (ws[k].start - origin) % 1 + ws[k].length
    hi = (ws[k + 1].start - origin) % 1 if k + 1 < len(ws) else Fraction(1)
    return float(lo), float(hi)


def _t(x: Fraction) -> str:
    return f"{float(x):.6g} s"


def flight_floor(A: Gait, B: Gait, TA: Fraction, TB: Fraction, leg: int, kind: str = "flight",
                 fa: Fraction | None = None, fb: Fraction | None = None) -> tuple[Fraction, str]:
    """The shortest flight leg `leg` may make from A to B, apart from its joints' speed
    minimum (G409), and why (docs/language.md §8.1): its nominal flight in A when B holds it
    down throughout or never lands it, and its nominal flight in B when A holds it down.
    `fa` / `fb` are the nominal flights (fractions of a cycle) after the lifted window of A
    and before the landing window of B (1 − δ by default)."""
    dA, dB = A.duties[leg], B.duties[leg]
    fa = 1 - dA if fa is None else fa
    fb = 1 - dB if fb is None else fb
    floor, whose = Fraction(0), ""
    if (dB == 1 or kind == "lift") and 0 < dA < 1:
        floor, whose = fa * TA, f"its nominal flight in {A.name!r}"
    if dA == 1 and 0 < dB < 1 and fb * TB > floor:
        floor, whose = fb * TB, f"its nominal flight in {B.name!r}, which it joins from standing"
    return floor, whose


def nearest_event(t: Fraction, phase0: Fraction, period: Fraction, event_phase: Fraction | list[Fraction]) -> Fraction:
    """The instant closest to t at which phase0 + t/period ≡ event_phase (mod 1) (or any
    of a list of event phases; the first of equally close ones)."""
    if isinstance(event_phase, list):
        return min((nearest_event(t, phase0, period, e) for e in event_phase), key=lambda x: abs(x - t))
    k = round(phase_at(phase0, period, t) - event_phase)
    return (event_phase + k - phase0) * period


def in_gait_stance(g: Gait, leg: int, phase0: Fraction, period: Fraction, t: Fraction,
                   closed: bool = False) -> bool:
    ws = g.leg_windows(leg)
    if len(ws) > 1:
        phase = phase_at(phase0, period, t)
        return any((phase - w.start) % 1 < w.length or (closed and (phase - w.start) % 1 == w.length) for w in ws)
    u = (phase_at(phase0, period, t) - g.offsets[leg]) % 1
    return u <= g.duties[leg] if closed else u < g.duties[leg]


# ----------------------------------------------------------------- joint angles in time

def gait_angles(a: GaitAnalysis, leg: int, joint: int, phase0: Fraction, period: Fraction,
                times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unwrapped angle (rad) and velocity (rad/s) of one joint while running gait a."""
    g = a.gait
    phi = float(phase0) + times / float(period)
    rel = phi - float(g.offsets[leg])
    cycles = np.floor(rel)
    u = rel - cycles
    u = np.clip(u, 0.0, np.nextafter(1.0, 0.0))
    theta, dtheta = a.curves[leg][joint].evaluate(u)
    if g.robot.joints[joint].kind == "rotary":
        # (a leg with k windows turns k times a cycle: its curve's slope is 2πk)
        theta = theta + (2 * math.pi if len(g.leg_windows(leg)) == 1 else a.curves[leg][joint].slope) * cycles
    return theta, dtheta / float(period)


def flight_turns(theta_a: float, theta_b: float) -> int:
    """Whole turns added to B's angles so B's flight starts within half a turn of A's
    liftoff angle (ties round up: the leg goes the longer way forward)."""
    return math.floor((theta_a - theta_b) / (2 * math.pi) + 0.5)


@dataclass
class LegPlan:
    """How one leg moves through the transition, ready to sample."""

    switch: LegSwitch
    flight_a: float  # nominal flight time in A (s)
    flight_b: float  # nominal flight time in B (s)
    b_shift: list[float]  # per joint: added to B's angles so the leg is continuous at t₂
    ratio: float
    profiles: list = field(default_factory=list)  # per joint: FlightProfile (flights) or None
    offsets: list = field(default_factory=list)  # per joint: turns from profile to table angles


@dataclass
class TransitionAnalysis:
    """A checked transition; it offers the `gaitdsl.analysis.Analysis` interface."""

    kind: ClassVar[Literal["transition"]] = "transition"

    transition: Transition
    source: GaitAnalysis
    target: GaitAnalysis
    switches: list[LegSwitch]  # snapped to exact instants
    stance: StanceAnalysis | None
    duration: Fraction
    plans: list[LegPlan] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)

    @property
    def name(self) -> str:
        return self.transition.name

    @property
    def robot(self) -> Robot:
        return self.transition.robot

    @property
    def span(self) -> Span:
        return self.transition.span

    def report(self) -> dict[str, Any]:
        """The transition's report (docs/formats.md)."""
        return transition_report(self)

    def text(self) -> str:
        """The `gaitc report` text of the transition."""
        return transition_text(self)

    def summary_lines(self) -> list[str]:
        """The `gaitc check validity` line."""
        return [transition_summary_line(self)]

    def table(self, samples: int) -> SampledTable:
        """The checked lookup table over the transition's duration."""
        return transition_table(self, samples)

    @property
    def ratio(self) -> float:
        return min((p.ratio for p in self.plans), default=1.0)

    @property
    def ok(self) -> bool:
        return self.stance is not None and not any(d.severity == "error" for d in self.diagnostics)


def _a_b(ta: TransitionAnalysis):
    t = ta.transition
    return (t.source_gait, t.source_phase, t.source_gait.period,
            t.target_gait, t.target_phase, t.target_period)


def analyse_transition(t: Transition, gaits: dict[str, GaitAnalysis]) -> TransitionAnalysis:  # noqa: C901  (each check of a switch reports and moves on; splitting it is a change of its own)
    """Check a transition fully: switch instants, pauses, speeds, validity at every instant."""
    A, B = t.source_gait, t.target_gait
    aA, aB = gaits[A.name], gaits[B.name]
    TA, TB = A.period, t.target_period
    a0, b0 = t.source_phase, t.target_phase
    robot = t.robot
    ds: list[Diagnostic] = []
    snapped: list[LegSwitch] = []
    for sw in t.switches:
        i, leg = sw.leg, robot.legs[sw.leg].id
        t1, t2 = sw.start, sw.end
        if sw.kind in ("flight", "lift"):
            dA, dB = A.duties[i], B.duties[i]
            if sw.kind == "flight" and dB == 0:
                ds.append(diag(codes.NOT_A_TOUCHDOWN,
                               f"leg {leg} never touches down in {B.name!r} (duty 0), so it cannot touch down "
                               f"at {float(t2):.6g} s", sw.span,
                               f"write `leg {leg} lift {_t(t1)} -> T2`: it lifts off and joins {B.name!r}'s flight at "
                               "T2, the start of its cycle there"))
                continue
            if sw.kind == "lift" and dB != 0:
                ds.append(diag(codes.NOT_A_TOUCHDOWN,
                               f"`lift` is for a leg the target gait never lands, but {B.name!r} lands leg "
                               f"{leg} (duty {float(dB):g})", sw.span,
                               f"write `leg {leg} flight LIFTOFF -> TOUCHDOWN`"))
                continue
            # a leg A always holds down may lift off at any instant (§8.1); one A never
            # lands leaves A's flight at the start of its cycle (phase = its offset)
            lifts = liftoff_phases(A, i)
            lift = t1 if dA == 1 else nearest_event(t1, a0, TA, lifts)
            if abs(lift - t1) > MATCH_TOLERANCE:
                ds.append(diag(codes.NOT_A_LIFTOFF,
                               f"leg {leg} lifts off at {float(t1):.6g} s, but in {A.name!r} it lifts off "
                               f"at {float(lift):.6g} s (nearest)", sw.span,
                               f"liftoffs of leg {leg} are {float(A.duties[i] * TA):.6g} s after its touchdowns, "
                               f"every {float(TA):.6g} s" if len(lifts) == 1 else
                               f"leg {leg} lifts off {len(lifts)} times a cycle in {A.name!r}, at the ends of its "
                               f"stance windows (phases {', '.join(str(x % 1) for x in lifts)}), every "
                               f"{float(TA):.6g} s"))
                continue
            # a leg B always holds down may land at any instant; a lift joins B's flight at
            # the start of the leg's B cycle
            tds = touchdown_phases(B, i)
            td = t2 if dB == 1 else nearest_event(t2, b0, TB, tds)
            if abs(td - t2) > MATCH_TOLERANCE:
                ds.append(diag(codes.NOT_A_TOUCHDOWN,
                               f"leg {leg} touches down at {float(t2):.6g} s, but in {B.name!r} it touches "
                               f"down at {float(td):.6g} s (nearest)", sw.span,
                               f"touchdowns of leg {leg} in {B.name!r} come every {float(TB):.6g} s" if len(tds) == 1
                               else f"leg {leg} touches down {len(tds)} times a cycle in {B.name!r}, at the starts "
                               f"of its stance windows (phases {', '.join(str(x) for x in tds)}), every "
                               f"{float(TB):.6g} s"))
                continue
            if td < lift:
                ds.append(diag(codes.TOUCHDOWN_BEFORE_LIFTOFF,
                               f"leg {leg} touches down ({float(td):.6g} s) before it lifts off "
                               f"({float(lift):.6g} s)", sw.span))
                continue
            fa = flight_after(A, i, window_of(lifts, phase_at(a0, TA, lift)))
            fb = flight_before(B, i, window_of(tds, phase_at(b0, TB, td)))
            floor, whose = flight_floor(A, B, TA, TB, i, sw.kind, fa, fb)
            if td - lift < floor - MATCH_TOLERANCE:
                ds.append(diag(codes.FLIGHT_TOO_SHORT,
                               f"leg {leg}'s flight lasts {float(td - lift):.6g} s, shorter than its floor "
                               f"{float(floor):.6g} s ({whose})", sw.span,
                               f"give it at least {float(floor):.6g} s (docs/language.md §8.1)"))
                continue
            snapped.append(LegSwitch(leg=i, kind=sw.kind, start=lift, end=td, span=sw.span))
        else:
            if not in_gait_stance(A, i, a0, TA, t1, closed=True):
                ds.append(diag(codes.PAUSE_DOES_NOT_JOIN,
                               f"leg {leg} is not in stance in {A.name!r} at {float(t1):.6g} s, so it "
                               "cannot pause there", sw.span, "a pause starts while the leg is in stance"))
                continue
            if not in_gait_stance(B, i, b0, TB, t2):
                ds.append(diag(codes.PAUSE_DOES_NOT_JOIN,
                               f"leg {leg} is not in stance in {B.name!r} at {float(t2):.6g} s, so the "
                               "pause cannot end there", sw.span, "a pause ends inside the target gait's stance"))
                continue
            snapped.append(LegSwitch(leg=i, kind="pause", start=t1, end=t2, span=sw.span))
    if len(snapped) != len(t.switches):
        return TransitionAnalysis(t, aA, aB, snapped, None, t.end, [], ds)
    last = max(s.end for s in snapped)
    longest = max(t.end, last)
    if longest / min(TA, TB) > MAX_CYCLES:
        ds.append(diag(codes.TRANSITION_TOO_LONG,
                       f"the transition lasts {float(longest):.4g} s, over {MAX_CYCLES} cycles of its gaits",
                       t.span, "a transition lasts a few cycles; check the units of its times"))
        return TransitionAnalysis(t, aA, aB, snapped, None, t.end, [], ds)
    if t.end < last - MATCH_TOLERANCE:
        ds.append(diag(codes.END_BEFORE_LAST_SWITCH,
                       f"end {float(t.end):.6g} s is before the last switch ({float(last):.6g} s)",
                       t.span, f"write `end {float(last):.6g} s` or later"))
        return TransitionAnalysis(t, aA, aB, snapped, None, t.end, [], ds)
    end = max(t.end, last)
    pieces = []
    for s in snapped:
        p = stance_pieces_in_time(A, s.leg, a0, TA, Fraction(0), s.start)
        if s.kind == "pause" and s.end > s.start:
            p.append((s.start, s.end))
        p += stance_pieces_in_time(B, s.leg, b0, TB, s.end, end)
        pieces.append(merge_pieces(p))
    if end > 0:
        intervals = sweep(pieces, Fraction(0), end)
    else:
        # an instant switch: the one configuration at t = 0 (B's, which equals A's there)
        mask = sum(1 << s.leg for s in snapped if in_gait_stance(B, s.leg, b0, TB, Fraction(0)))
        intervals = [Interval(Fraction(0), Fraction(0), mask)]
    stance = analyse_intervals(intervals, robot, t.rule, False) if intervals else None
    ta = TransitionAnalysis(t, aA, aB, snapped, stance, end, [], ds)
    if stance is not None and stance.violations:
        v = stance.violations[0]
        more = len(stance.violations) - 1
        ds.append(diag(codes.TRANSITION_INVALID,
                       f"transition {t.name!r} is invalid: {v.reason} on [{float(v.start):.6g} s, "
                       f"{float(v.end):.6g} s) with legs {{{', '.join(legs_of(robot, v.mask))}}} down"
                       + (f" (and {more} more)" if more else ""), t.span,
                       f"the rule is `{stance.rule}`"))
    if (aA.curves is not None and aB.curves is not None
            and (aA.curves or not robot.joints) and (aB.curves or not robot.joints)):
        ta.plans = [_plan(ta, s) for s in snapped]
        _check_flight_speeds(ta)
        _check_pause_angles(ta)
        _check_flight_joins(ta)
        _check_target_speed(ta)
    else:
        ta.plans = [LegPlan(s, 0.0, 0.0, [], _ratio(B, b0, TB, s)) for s in snapped]
    return ta


def _windows_of(ta: TransitionAnalysis, s: LegSwitch) -> tuple[int, int]:
    """The A window a flight lifts off from and the B window it lands in (0, 0 with one)."""
    A, a0, TA, B, b0, TB = _a_b(ta)
    return (window_of(liftoff_phases(A, s.leg), phase_at(a0, TA, s.start)),
            window_of(touchdown_phases(B, s.leg), phase_at(b0, TB, s.end)))


def _ratio(B: Gait, b0: Fraction, TB: Fraction, s: LegSwitch) -> float:
    if s.kind in ("pause", "lift") or B.duties[s.leg] == 0:
        return 1.0
    # a windowed leg's nominal flight is the one that precedes its landing window (§8)
    nominal = flight_before(B, s.leg, window_of(touchdown_phases(B, s.leg), phase_at(b0, TB, s.end))) * TB
    if nominal <= 0:
        return 1.0
    return float(min(Fraction(1), (s.end - s.start) / nominal))


class FlightProfile:
    """A leg's retimed flight for one joint, as a function of the flight fraction s ∈ [0, 1].

    Both gaits' flights are taken in local phase (A from liftoff u = δ_A, B up to touchdown
    u = 1), so the profile does not depend on when the flight happens, only on the shapes:
    θ(s) = (1 − s)·a(s) + s·b(s). The search and the checker use this same object, so they
    agree exactly on a flight's peak speed, which is `peak_rate / flight time`.
    """

    def __init__(self, aA: GaitAnalysis, aB: GaitAnalysis, leg: int, joint: int, a_window: int = 0,
                 b_window: int = 0):
        # A's flight after its window `a_window`, B's before its window `b_window` (one
        # window: u from δ to 1 in both)
        self.da, self.ea = flight_u(aA.gait, leg, a_window, into=False)
        self.db, self.eb = flight_u(aB.gait, leg, b_window, into=True)
        self.ca, self.cb = aA.curves[leg][joint], aB.curves[leg][joint]
        rotary = aA.gait.robot.joints[joint].kind == "rotary"
        a0 = self.ca.evaluate(np.array([self.da]))[0][0]
        b0 = self.cb.evaluate(np.array([self.db]))[0][0]
        self.b_turn = 2 * math.pi * flight_turns(a0, b0) if rotary else 0.0
        self.a0 = a0
        # dθ/ds is smooth between the shapes' knots: sample densely and at every knot
        da, ea, db, eb = self.da, self.ea, self.db, self.eb
        knots = [(u - da) / (ea - da) for u in self.ca.starts if da < ea and da <= u < ea]
        knots += [(u - db) / (eb - db) for u in self.cb.starts if db < eb and db <= u < eb]
        grid = np.unique(np.concatenate([np.linspace(0.0, 1.0, FLIGHT_SPEED_SAMPLES), np.clip(knots, 0, 1),
                                         np.clip(np.array(knots) - 1e-12, 0, 1)]))
        self.peak_rate = float(np.abs(self.evaluate(grid)[1]).max())

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """θ(s) (relative to A's curve at liftoff, unwrapped) and dθ/ds."""
        ua = self.da + s * (self.ea - self.da)
        ub = self.db + s * (self.eb - self.db)
        a, da = self.ca.evaluate(ua)
        b, db = self.cb.evaluate(ub)
        b = b + self.b_turn
        theta = (1 - s) * a + s * b
        dtheta = b - a + (1 - s) * da * (self.ea - self.da) + s * db * (self.eb - self.db)
        return theta, dtheta


def _plan(ta: TransitionAnalysis, s: LegSwitch) -> LegPlan:
    A, a0, TA, B, b0, TB = _a_b(ta)
    i = s.leg
    ka, kb = _windows_of(ta, s)
    fa = float(flight_after(A, i, ka) * TA)
    fb = float(flight_before(B, i, kb) * TB)
    shifts: list[float] = []
    offsets: list[float] = []
    profiles: list[FlightProfile | None] = []
    for j, joint in enumerate(ta.transition.robot.joints):
        held = _angle_a(ta, i, j, s)
        th_b = gait_angles(ta.target, i, j, b0, TB, np.array([float(s.end)]))[0][0]
        rotary = joint.kind == "rotary"
        if s.kind != "pause":
            prof = FlightProfile(ta.source, ta.target, i, j, ka, kb)
            # the profile is in A's curve coordinates; `offset` moves it to the table's turns
            offset = 2 * math.pi * round((held - prof.a0) / (2 * math.pi)) if rotary else 0.0
            end = prof.evaluate(np.array([1.0]))[0][0] + offset
            profiles.append(prof)
            offsets.append(offset)
        else:
            end = held
            profiles.append(None)
            offsets.append(0.0)
        shifts.append(2 * math.pi * round((end - th_b) / (2 * math.pi)) if rotary else 0.0)
    plan = LegPlan(s, fa, fb, shifts, _ratio(B, b0, TB, s))
    plan.profiles, plan.offsets = profiles, offsets
    return plan


def _angle_a(ta: TransitionAnalysis, i: int, j: int, s: LegSwitch) -> float:
    A, a0, TA, *_ = _a_b(ta)
    return gait_angles(ta.source, i, j, a0, TA, np.array([float(s.start)]))[0][0]


def _flight(ta: TransitionAnalysis, plan: LegPlan, j: int, times: np.ndarray):
    s = plan.switch
    t1, t2 = float(s.start), float(s.end)
    length = t2 - t1
    prof = plan.profiles[j]
    if length <= 0:
        th, _ = prof.evaluate(np.ones_like(times))
        return th + plan.offsets[j], np.zeros_like(times)
    frac = np.clip((times - t1) / length, 0.0, 1.0)
    theta, dtheta_ds = prof.evaluate(frac)
    return theta + plan.offsets[j], dtheta_ds / length


def _check_flight_speeds(ta: TransitionAnalysis) -> None:
    robot = ta.transition.robot
    for plan in ta.plans:
        s = plan.switch
        if s.kind == "pause" or s.end <= s.start:
            continue
        for j, joint in enumerate(robot.joints):
            if joint.max_speed is None:
                continue
            # a flight shorter than a float resolves (exact fractions of hundreds of digits)
            # is as fast as it gets, not a division by zero
            length = float(s.end - s.start)
            peak = plan.profiles[j].peak_rate / length if length > 0 else math.inf
            if peak > joint.max_speed * (1 + 1e-9):
                ta.diagnostics.append(diag(
                    codes.FLIGHT_TOO_FAST,
                    f"leg {robot.legs[s.leg].id}'s retimed flight reaches {peak:.4g} rad/s on joint "
                    f"{joint.name}; its max speed is {joint.max_speed:.4g} rad/s", s.span or ta.span,
                    "give the flight more time (a later touchdown)"))


JOIN_TOLERANCE = 1e-6  # rad: a flight's ends meet the gaits' angles this closely


def _check_flight_joins(ta: TransitionAnalysis) -> None:
    """A flight must leave A's angle at its liftoff and meet B's at its touchdown: it does
    by construction at a liftoff and touchdown of the gaits, so this bites where an instant
    is free (§8.1) or the flight has no length (a zero-length flight is a jump unless the
    angles agree)."""
    A, a0, TA, B, b0, TB = _a_b(ta)
    robot = ta.transition.robot
    for plan in ta.plans:
        s = plan.switch
        if s.kind == "pause":
            continue
        for j, joint in enumerate(robot.joints):
            prof = plan.profiles[j]
            start = float(prof.evaluate(np.array([0.0]))[0][0]) + plan.offsets[j]
            end = float(prof.evaluate(np.array([1.0]))[0][0]) + plan.offsets[j]
            held = _angle_a(ta, s.leg, j, s)
            th_b = float(gait_angles(ta.target, s.leg, j, b0, TB, np.array([float(s.end)]))[0][0]) + plan.b_shift[j]
            gaps = [("at its liftoff", abs(held - start), held, start),
                    ("at its touchdown", abs(end - th_b), end, th_b)]
            if s.end == s.start:
                gaps.append(("in no time", abs(end - start), start, end))
            for where, gap, x, y in gaps:
                if gap > JOIN_TOLERANCE:
                    ta.diagnostics.append(diag(
                        codes.FLIGHT_TOO_SHORT,
                        f"leg {robot.legs[s.leg].id}'s {s.kind} jumps {math.degrees(gap):.4g}° on joint "
                        f"{joint.name} {where} ({math.degrees(x):.4g}° to {math.degrees(y):.4g}°)",
                        s.span or ta.span,
                        "a flight starts at a liftoff and ends at a touchdown of the gaits, where the angles meet; "
                        "give it time (a later touchdown), or use `pause T -> T` where the angles agree"))
                    break
            else:
                continue
            break


def _check_target_speed(ta: TransitionAnalysis) -> None:
    """Warn when the target gait, run at the transition's target period, outruns a joint."""
    robot, B, TB = ta.transition.robot, ta.transition.target_gait, ta.transition.target_period
    for j, joint in enumerate(robot.joints):
        if joint.max_speed is None:
            continue
        peak = max(ta.target.curves[i][j].max_rate() for i in range(len(robot.legs))) / float(TB)
        if peak > joint.max_speed * (1 + 1e-9):
            ta.diagnostics.append(diag(
                codes.TARGET_TOO_FAST,
                f"at the target period {float(TB):.4g} s, {B.name!r} drives joint {joint.name} at "
                f"{peak:.4g} rad/s; its max speed is {joint.max_speed:.4g} rad/s", ta.span,
                f"a target period of at least {float(TB) * peak / joint.max_speed:.4g} s keeps it within the limit"))


def _check_pause_angles(ta: TransitionAnalysis) -> None:
    """A pause must end where B's stance has the leg at the angle it holds."""
    A, a0, TA, B, b0, TB = _a_b(ta)
    robot = ta.transition.robot
    for plan in ta.plans:
        s = plan.switch
        if s.kind != "pause":
            continue
        for j, joint in enumerate(robot.joints):
            held = _angle_a(ta, s.leg, j, s)
            th_b, v_b = gait_angles(ta.target, s.leg, j, b0, TB, np.array([float(s.end)]))
            gap = abs(held - (th_b[0] + plan.b_shift[j]))
            tol = abs(v_b[0]) * float(MATCH_TOLERANCE) + 1e-6
            if gap > tol:
                ta.diagnostics.append(diag(
                    codes.PAUSE_DOES_NOT_JOIN,
                    f"leg {robot.legs[s.leg].id} pauses at {math.degrees(held):.4g}° on joint {joint.name}, "
                    f"but {B.name!r} has it at {math.degrees(th_b[0] + plan.b_shift[j]):.4g}° at "
                    f"{float(s.end):.6g} s", s.span or ta.span,
                    "end the pause when the target gait's stance reaches the held angle"))


def sample_transition(ta: TransitionAnalysis, times: np.ndarray):
    """Positions [S, L, J], velocities [S, L, J] and contacts [S, L] at arbitrary times (s).

    Before 0 the robot runs pure A; after the end, pure B (with each leg's continuity shift).
    """
    A, a0, TA, B, b0, TB = _a_b(ta)
    robot = ta.transition.robot
    times = np.asarray(times, dtype=float)
    S, L, J = len(times), len(robot.legs), len(robot.joints)
    pos, vel = np.zeros((S, L, J)), np.zeros((S, L, J))
    contact = np.zeros((S, L), dtype=np.uint8)
    for plan in ta.plans:
        s = plan.switch
        i = s.leg
        t1, t2 = float(s.start), float(s.end)
        before, after = times < t1, times >= t2
        during = ~before & ~after
        contact[:, i] = _contacts_float(A, i, a0, TA, times) * before + _contacts_float(B, i, b0, TB, times) * after
        if s.kind == "pause":
            contact[during, i] = 1
        for j in range(J):
            tha, va = gait_angles(ta.source, i, j, a0, TA, times)
            thb, vb = gait_angles(ta.target, i, j, b0, TB, times)
            thb = thb + plan.b_shift[j]
            if s.kind != "pause":
                thf, vf = _flight(ta, plan, j, times)
            else:
                thf = np.full(S, _angle_a(ta, i, j, s))
                vf = np.zeros(S)
            pos[:, i, j] = np.where(before, tha, np.where(after, thb, thf))
            vel[:, i, j] = np.where(before, va, np.where(after, vb, vf))
    return pos, vel, contact


def _contacts_float(g: Gait, leg: int, phase0: Fraction, period: Fraction, times: np.ndarray) -> np.ndarray:
    """Contacts for plotting at float times (tables use the exact version)."""
    ws = g.leg_windows(leg)
    if len(ws) > 1:
        phi = float(phase0) + times / float(period)
        down = np.zeros(len(times), dtype=bool)
        for w in ws:
            down |= np.mod(phi - float(w.start), 1.0) < float(w.length)
        return down.astype(np.uint8)
    u = np.mod(float(phase0) + times / float(period) - float(g.offsets[leg]), 1.0)
    return (u < float(g.duties[leg])).astype(np.uint8)


def exact_contacts(ta: TransitionAnalysis, times: list[Fraction]) -> np.ndarray:
    """Contacts at exact sample times, from each leg's stance function."""
    A, a0, TA, B, b0, TB = _a_b(ta)
    out = np.zeros((len(times), len(ta.transition.robot.legs)), dtype=np.uint8)
    for s in ta.switches:
        for k, t in enumerate(times):
            if t < s.start:
                c = in_gait_stance(A, s.leg, a0, TA, t)
            elif t < s.end:
                c = s.kind == "pause"
            else:
                c = in_gait_stance(B, s.leg, b0, TB, t)
            out[k, s.leg] = c
    return out


def transition_table(ta: TransitionAnalysis, samples: int = 1000) -> SampledTable:
    """Sample a checked transition at times k·D/(N−1), k = 0..N−1, and verify it."""
    robot = ta.transition.robot
    n = max(samples, 2)
    exact_times = [ta.duration * k / (n - 1) for k in range(n)]
    grid = np.array([float(t) for t in exact_times])
    pos, vel, _ = sample_transition(ta, grid)
    contact = exact_contacts(ta, exact_times)
    table = SampledTable("transition", grid, pos, vel, contact, tuple(robot.leg_ids),
                  tuple(j.name for j in robot.joints), float(ta.duration))
    _verify(ta, table, exact_times)
    return table


def _verify(ta: TransitionAnalysis, t: SampledTable, exact_times: list[Fraction]) -> None:
    if ta.stance is None:
        return
    # contacts against the swept intervals (independent of the per-leg evaluation)
    ivs = ta.stance.intervals
    j = 0
    for k, time in enumerate(exact_times):
        if time >= ta.duration:
            break
        while ivs[j].end <= time:
            j += 1
        bits = [(ivs[j].mask >> i) & 1 for i in range(len(t.legs))]
        if list(t.contact[k]) != bits:
            raise TableError(f"transition contact at sample {k} disagrees with the exact stance set")
    if t.position.size and not np.all(np.isfinite(t.position)):
        raise TableError("non-finite transition table entry")
    # continuity: no jump larger than the fastest motion over one sample step allows
    if t.position.size and len(t.grid) > 1:
        dt = t.grid[1] - t.grid[0]
        steps = np.abs(np.diff(t.position, axis=0))
        bound = np.abs(t.velocity).max() * dt * 2 + 1e-6
        if steps.max() > bound:
            raise TableError(f"transition position jumps {steps.max():.3g} rad between samples")


# ----------------------------------------------------------------- reports

def transition_report(ta: TransitionAnalysis, proven_optimal: bool | None = None) -> dict:
    t = ta.transition
    r = t.robot
    out = {
        "gaitc": SCHEMA_VERSION,
        "kind": "transition",
        "name": t.name,
        "robot": r.name,
        "source": t.source,
        "legs": r.leg_ids,
        "leg_labels": [leg.label for leg in r.legs],
        "from": t.source_gait.name,
        "to": t.target_gait.name,
        "source_phase": float(t.source_phase),
        "target_phase": float(t.target_phase),
        "source_period_s": float(t.source_gait.period),
        "target_period_s": float(t.target_period),
        "duration_s": float(ta.duration),
        "legs_schedule": [{"leg": r.legs[p.switch.leg].id, "kind": p.switch.kind, "start_s": float(p.switch.start),
                           "end_s": float(p.switch.end), "ratio": p.ratio} for p in ta.plans],
        "recirculation_ratio": ta.ratio,
        # true/false where `gaitc transition` has just searched it (`Found.proven_optimal`);
        # a transition read from a file carries no proof: null (docs/language.md §8.3)
        "proven_optimal": proven_optimal,
    }
    if ta.stance is not None:
        out["stance"] = stance_json(ta.stance, r)
        out["validity"] = validity_json(ta.stance, r)
    else:
        out["validity"] = {"valid": False, "rule": "", "violations": []}
    out["diagnostics"] = [d.to_json() for d in ta.diagnostics]
    return out


def transition_text(ta: TransitionAnalysis) -> str:
    t = ta.transition
    r = t.robot
    lines = [f"transition {t.name} on {r.name}  ({t.source})",
             f"  from {t.source_gait.name} at phase {num(t.source_phase)} (period {num(t.source_gait.period)} s) "
             f"to {t.target_gait.name} at phase {num(t.target_phase)} (period {num(t.target_period)} s)",
             f"  duration {num(ta.duration)} s, recirculation ratio {ta.ratio:.4g}",
             f"    {'leg':<8} {'kind':<7} {'start s':>10} {'end s':>10} {'ratio':>7}"]
    for p in ta.plans:
        s = p.switch
        lines.append(f"    {r.legs[s.leg].id:<8} {s.kind:<7} {num(s.start):>10} {num(s.end):>10} {p.ratio:>7.4g}")
    if ta.stance is not None:
        lines += stance_table_text(ta.stance, r, "seconds")
        lines.append(f"  stance count: min {ta.stance.min_count}, max {ta.stance.max_count}")
        lines.append(f"  rule: {ta.stance.rule}")
        lines.append(f"  verdict: {verdict_text(ta.stance)}")
    else:
        lines.append("  verdict: not checked (see errors)")
    return "\n".join(lines)


def transition_summary_line(ta: TransitionAnalysis) -> str:
    t = ta.transition
    if ta.stance is None:
        return f"{t.source}: transition {t.name}: errors"
    verdict = verdict_text(ta.stance) if ta.ok or not ta.stance.valid else "errors"
    return (f"{t.source}: transition {t.name} ({t.source_gait.name} -> {t.target_gait.name}): {verdict}, "
            f"stance {stance_range(ta.stance)}, {num(ta.duration, 4)} s, "
            f"ratio {ta.ratio:.3g}")
