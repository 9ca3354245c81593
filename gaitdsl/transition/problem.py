"""The problem and its options: everything about (A, B) that does not depend on the shift.

Ground-speed matching (eq. 9), the integer ticks of 1/Q s that clear every denominator,
each leg's minimum flight time under its joints' `max speed`, the instants where a pause
can end, each leg's switching options at a given shift, and the candidate shifts.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..analysis import GaitAnalysis
from ..model import Gait, Robot
from ..rules import AllOf, AnyOf, Compare, Evaluator, Not, Rule
from ..timeline import FlightProfile, flight_after, flight_before

if TYPE_CHECKING:
    from ..shapes import Curve

DEFAULT_MAX_CYCLES = 3
MAX_MAX_CYCLES = 8
MAX_CELLS = 4_000_000  # combinations x intervals held at once; beyond it the enumeration is truncated
FLIGHT_RESOLUTION = 48_000  # per target period: shortest flights allowed by `max speed` are rounded up to this
FORWARD_CHECK_MIN = 512  # combinations above which options are filtered before enumerating
STRICT_SOLVER = False  # tests set it: a model CP-SAT refuses is then an error, not a fallback
LUT_LEGS = 16  # up to this many legs, validity of every stance set is tabulated once


class NoTransition(Exception):
    """No valid transition exists; `reason` says which constraint blocks it."""

    def __init__(self, reason: str, near_miss: str | None = None):
        super().__init__(reason)
        self.reason, self.near_miss = reason, near_miss
        self.proven = True  # False when some start phase was searched only in part


class GaitBreaksRule(NoTransition):
    """A or B itself breaks the rule the transition is checked against, so no transition
    into or out of it can keep the rule (a dynamic gait under a static rule, or two gaits
    that each break the other's `valid when`)."""


class LegCannotSwitch(NoTransition):
    """Some leg has no way at all to go from A to B (e.g. held down by both gaits at
    different joint angles)."""


class DifferentRobots(NoTransition):
    """A and B are gaits of different robots (G408)."""


class WindowedGait(NoTransition):
    """A or B has a leg with several stance windows where the search cannot take it (G345).
    Not raised since transitions take every window end (docs/language.md §8); kept so that
    callers that catch it keep working."""

    def __init__(self, gait: Gait):
        super().__init__(f"gait {gait.name!r} has a leg with several stance windows, and transitions of such "
                         "gaits are not supported yet")
        self.gait = gait


# a shift's best, as the search compares them: (ratio, -duration, shift, options, start)
Best = tuple[int, int, int, list["LegOption"], int]


@dataclass(frozen=True)
class Option:
    """One way for a leg to switch: flight (liftoff → touchdown) or pause."""

    kind: str  # "flight" | "pause"
    start: int | Fraction  # integer ticks while searching (A at phase 0 at t = 0); seconds in results
    end: int | Fraction
    ratio: Fraction


@dataclass
class Found:
    source: Gait
    target: Gait
    target_period: Fraction
    speed_matched: bool
    source_phase: Fraction
    target_phase: Fraction
    options: list[Option]  # per leg, times relative to the transition's start
    duration: Fraction
    ratio: Fraction
    candidates_tried: int = 0
    simple: bool = False
    notes: list[str] = field(default_factory=list)
    rule: Rule | None = None  # the rule it was checked against (written as its `valid when`)
    # False when some shift's problem was not solved to the end (a work budget ran out without
    # the solver, or numbers too long for it): the result is valid but may not be the best
    proven_optimal: bool = True


def is_monotone(rule: Rule) -> bool:
    """True when adding legs to the stance set can never make the rule fail."""
    if isinstance(rule, Compare):
        return rule.op in (">=", ">")
    if isinstance(rule, (AllOf, AnyOf)):
        return all(is_monotone(r) for r in rule.items)
    if isinstance(rule, Not):
        return False
    return True


def matched_period(A: Gait, B: Gait, aA: GaitAnalysis, aB: GaitAnalysis, speed_match: bool) -> tuple[Fraction, bool]:
    """B's period after ground-speed matching (eq. 9): T_B' = T_B·|γ_B|/|γ_A|.

    Speeds are compared in magnitude (climbing down matches climbing up at the same pace);
    without strides, or with a zero speed, B keeps its own period."""
    gA, gB = aA.ground_speed, aB.ground_speed
    if speed_match and gA and gB:
        return max(B.period * abs(gB) / abs(gA), fastest_period(aB)), True
    return B.period, False


def fastest_period(a: GaitAnalysis) -> Fraction:
    """The shortest period at which gait a's shapes keep every joint within its max speed
    (0 when no joint has one): speed matching never asks for more than the motors give."""
    robot = a.gait.robot
    need = Fraction(0)
    for i in range(len(robot.legs)):
        for j, joint in enumerate(robot.joints):
            if joint.max_speed is not None and a.curves:
                need = max(need, Fraction(a.curves[i][j].max_rate()) / Fraction(joint.max_speed))
    return need


# (id(aA), id(aB), TB) -> (aA, aB, result): the search and the simple switch ask alike
_FLIGHT_TIMES: dict[tuple[int, int, Fraction], tuple[GaitAnalysis, GaitAnalysis, tuple[Fraction, ...]]] = {}


def _min_flight_times(aA: GaitAnalysis, aB: GaitAnalysis, TB: Fraction) -> list[Fraction]:
    """Per leg, the shortest retimed flight (s, exact) that keeps every joint within its max
    speed: the flight profile's peak rate over the joint's limit (`timeline.FlightProfile`,
    the same computation the checker uses)."""
    key = (id(aA), id(aB), TB)
    hit = _FLIGHT_TIMES.get(key)
    if hit is not None and hit[0] is aA and hit[1] is aB:
        return list(hit[2])
    out = _compute_min_flight_times(aA, aB, TB)
    if len(_FLIGHT_TIMES) > 64:
        _FLIGHT_TIMES.pop(next(iter(_FLIGHT_TIMES)))
    _FLIGHT_TIMES[key] = (aA, aB, tuple(out))
    return out


def _compute_min_flight_times(aA: GaitAnalysis, aB: GaitAnalysis, TB: Fraction) -> list[Fraction]:
    robot = aA.gait.robot
    out = []
    for i in range(len(robot.legs)):
        need = Fraction(0)
        # a leg with several windows: the largest over its (A window, B window) pairs, so
        # that every flight the search makes keeps the joints' limits (docs/language.md §8)
        pairs = [(ka, kb) for ka in range(len(aA.gait.leg_windows(i))) for kb in range(len(aB.gait.leg_windows(i)))]
        for j, joint in enumerate(robot.joints):
            if joint.max_speed is None or not aA.curves or not aB.curves:
                continue
            for ka, kb in pairs:
                prof = FlightProfile(aA, aB, i, j, ka, kb)
                need = max(need, Fraction(prof.peak_rate) / Fraction(joint.max_speed) * Fraction(1 + 2e-9))
        out.append(need)
    return out


def _lcm(a: int, b: int) -> int:
    return a * b // math.gcd(a, b)


# (id(curve), window start) -> (curve, window end, u, θ(u)): B's stance, sampled once
_STANCE_SAMPLES: dict[tuple[int, float], tuple[Curve, float, np.ndarray, np.ndarray]] = {}


def _joints_agree(aB: GaitAnalysis, leg: int, angles: list[float], kinds: Sequence[str], u_star: float) -> bool:
    for j in range(1, len(angles)):
        d = aB.curves[leg][j].evaluate(np.array([u_star]))[0][0] - angles[j]
        if kinds[j] == "rotary":
            d = (d + math.pi) % (2 * math.pi) - math.pi
        if abs(d) > 1e-3:
            return False
    return True


def _held_phases(aB: GaitAnalysis, leg: int, angles: list[float], kinds: Sequence[str],
                 runs: list[tuple[Fraction, Fraction]] | None = None) -> list[Fraction]:
    """Every local phase u in B's stance [0, δ) where every joint holds `angles` (mod 2π for
    rotary): the first of each run of samples that equal it, and each crossing between two.
    A leg with several windows: u over each window's stance, in the leg curve's phase."""
    ws = aB.gait.leg_windows(leg)
    if len(ws) == 1:
        return _held_in(aB, leg, angles, kinds, runs, 0.0, float(aB.gait.duties[leg]))
    origin = ws[0].start
    return [u for w in ws
            for u in _held_in(aB, leg, angles, kinds, runs, float((w.start - origin) % 1),
                              float((w.start - origin) % 1 + w.length))]


def _held_in(aB: GaitAnalysis, leg: int, angles: list[float], kinds: Sequence[str],
             runs: list[tuple[Fraction, Fraction]] | None, lo: float, delta: float) -> list[Fraction]:
    """`_held_phases` over the stance [lo, delta) of the leg curve's phase."""
    if delta <= lo or not aB.curves:
        return []
    curve = aB.curves[leg][0]
    key = (id(curve), lo)
    hit = _STANCE_SAMPLES.get(key)
    if hit is None or hit[0] is not curve or hit[1] != delta:  # (the curve itself guards against a reused id)
        u = np.linspace(lo, delta, 2049)[:-1]
        hit = _STANCE_SAMPLES[key] = (curve, delta, u, curve.evaluate(u)[0])
        if len(_STANCE_SAMPLES) > 4096:
            _STANCE_SAMPLES.pop(next(iter(_STANCE_SAMPLES)))
    _, _, u, th = hit
    target = angles[0]
    if kinds[0] == "rotary":
        diff = np.mod(th - target + math.pi, 2 * math.pi) - math.pi
    else:
        diff = th - target
    equal = np.abs(diff) <= 1e-12  # (a held angle equal to B's up to rounding)
    starts = np.nonzero(equal & ~np.concatenate([[False], equal[:-1]]))[0]
    if runs is not None:  # where B's stance holds the angle for a while: (first, last) sample of each run
        ends = np.nonzero(equal & ~np.concatenate([equal[1:], [False]]))[0]
        for a, b in zip(starts, ends, strict=True):  # (one end per run start)
            if b > a and _joints_agree(aB, leg, angles, kinds, float(u[a])) and _joints_agree(
                    aB, leg, angles, kinds, float(u[b])):
                runs.append((Fraction(float(u[a])).limit_denominator(10**7),
                             Fraction(float(u[b])).limit_denominator(10**7)))
    candidates = [float(u[k]) for k in starts]
    flips = np.nonzero(~equal[:-1] & ~equal[1:] & (np.sign(diff[:-1]) != np.sign(diff[1:]))
                       & (np.abs(diff[:-1]) < 1.0))[0]
    candidates += [float(u[a] - diff[a] * (u[a + 1] - u[a]) / (diff[a + 1] - diff[a])) for a in flips]
    out = []
    for u_star in sorted(candidates):
        ok = True
        for j in range(1, len(angles)):
            thj, _ = aB.curves[leg][j].evaluate(np.array([u_star]))
            d = thj[0] - angles[j]
            if kinds[j] == "rotary":
                d = (d + math.pi) % (2 * math.pi) - math.pi
            if abs(d) > 1e-3:
                ok = False
                break
        if ok:
            out.append(Fraction(u_star).limit_denominator(10**7))
    return out


class LegOption(NamedTuple):
    """One way for one leg to switch, while searching: integer ticks with A at phase 0 at
    t = 0, the ratio as an integer over `Problem.L`. `pause`: down from start to end;
    `lift`: joins a flight B never lands. start > end is an instant switch anywhere in
    [end, start] (`_contact_switches`). A leg both gaits hold down (`stand`) has start =
    `Problem.big` and end = -big, beyond every instant of the problem, so min(starts) and
    max(ends) skip it; it is down throughout and placed at the transition's start afterwards."""

    start: int
    end: int
    ratio: int
    pause: bool
    lift: bool = False
    stand: bool = False

    @property
    def flexible(self) -> bool:
        """An instant switch anywhere in [end, start] (start > end), or a standing leg."""
        return self.start > self.end


def _constant_stance(a: GaitAnalysis, leg: int) -> bool:
    """Do all of the leg's joints hold one angle over the whole stance of gait a?"""
    if not a.curves:
        return True
    delta = float(a.gait.duties[leg])
    u = np.linspace(0.0, delta, 257) if delta < 1 else np.linspace(0.0, 1.0, 257)
    for curve in a.curves[leg]:
        th, _ = curve.evaluate(u)
        if float(np.ptp(th)) > 1e-9:
            return False
    return True


def _stance_angles(a: GaitAnalysis, leg: int) -> list[float]:
    return [float(c.evaluate(np.array([0.0]))[0][0]) for c in a.curves[leg]] if a.curves else []


class _Problem:
    """Everything about (A, B) that does not depend on the shift, in integer ticks of 1/Q s.

    Per leg (docs/language.md §8.1), with F_A, F_B the nominal flights and S the speed
    minimum: `lift_mode` is "fixed" (A's liftoffs; a leg A never lands leaves at the start
    of its A cycle), "join" (a leg A always holds down lifts off exactly `floor` before a B
    touchdown, joining B's own flight) or "none" (both gaits hold it down); `land_mode` is
    "touchdown" (B's touchdowns), "free" (a leg B always holds down lands `floor` after its
    liftoff) or "lift" (a leg B never lands joins B's flight at the start of its B cycle).
    """

    # (complex: one search step kept whole; splitting it is a change of its own, not a lint fix)
    def __init__(self, aA: GaitAnalysis, aB: GaitAnalysis, TB: Fraction, max_cycles: int,  # noqa: C901
                 allow_pause: bool, order: list[list[int]] | None, rule: Rule):
        self.aA, self.aB = aA, aB
        self.A, self.B = A, B = aA.gait, aB.gait
        self.robot: Robot = A.robot
        n = self.n = len(self.robot.legs)
        self.TA, self.TB = TA, TB = A.period, TB
        self.K = max_cycles
        # switches start within K cycles of A from the transition's start (docs/language.md
        # §8.2), so the answer does not depend on where A's phase 0 is: by A's periodicity
        # the start can be taken in A's first cycle, so options are generated over K + 1
        # cycles and combinations keep max(start) − min(start) < `span`
        K = max_cycles + 1
        joints = self.robot.joints
        self.jointless = not joints
        have_curves = bool(aA.curves) and bool(aB.curves)
        self.allow_pause = (allow_pause and self.robot.stance_pause_allowed and (self.jointless or have_curves))
        self.order = order
        self.rule = rule
        self.monotone = is_monotone(rule)
        self.ev = Evaluator(rule, self.robot.positions, self.robot.com)
        self.valid_cache: dict[int, bool] = {}
        # (enumeration._shift_grid: A's stance pieces as arrays, made once)
        self._a_arrays: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self.unproven = 0  # shifts whose problem was not solved to the end (docs/language.md §8.2)
        self.lut = (np.array([self.ev.holds(m) for m in range(1 << n)], dtype=bool)
                    if n <= LUT_LEGS else None)
        dA, dB = A.duties, B.duties
        lift_phase = [(o + d) % 1 for o, d in zip(A.offsets, A.duties, strict=True)]
        # legs with several stance windows in A or B (docs/language.md §4.1, §8.5): they lift
        # off at any window end of A, land at any window start of B, and pause from either
        self.windowed = [len(A.leg_windows(i)) > 1 or len(B.leg_windows(i)) > 1 for i in range(n)]
        wA = [A.leg_windows(i) for i in range(n)]
        wB = [B.leg_windows(i) for i in range(n)]
        # how each leg leaves A and enters B (§8.1)
        self.lift_mode, self.land_mode = [], []
        self.stand = [False] * n
        self.blocked: list[str | None] = [None] * n
        for i in range(n):
            # (whether a stance holds one angle matters only for a leg held down throughout)
            const_a = self.jointless or (dA[i] == 1 and have_curves and _constant_stance(aA, i))
            const_b = self.jointless or (dB[i] == 1 and have_curves and _constant_stance(aB, i))
            if dA[i] == 1 and dB[i] == 1:
                self.lift_mode.append("none")
                self.land_mode.append("none")
                same = self.jointless or (const_a and const_b and all(
                    abs(_wrap(x - y, j.kind == "rotary")) <= 1e-9
                    # (strict=False: no angles without curves)
                    for x, y, j in zip(_stance_angles(aA, i), _stance_angles(aB, i), joints, strict=False)))
                self.stand[i] = same
                if not same:
                    self.blocked[i] = (f"leg {self.robot.legs[i].id} is down throughout both {A.name!r} and "
                                       f"{B.name!r} but at different joint angles, and a standing leg has no "
                                       "flight of its own to move between them")
                continue
            self.lift_mode.append("join" if dA[i] == 1 and const_a else "fixed")
            self.land_mode.append("lift" if dB[i] == 0 else "free" if dB[i] == 1 and const_b else "touchdown")
        # pauses: hold A's angle at a liftoff or a touchdown until B's stance reaches it
        # (zero-length ones are instant switches, allowed on every robot); a leg A holds
        # down at one constant angle can switch in stance wherever B's stance reaches it
        self.pause_u: list[list[tuple[Fraction, Fraction]]] = [[] for _ in range(n)]  # (A phase of start, B u*)
        # where B's stance holds the held angle over [lo, hi] of its phase, a pause from t1 has
        # zero length whenever t1 falls in it: (A phase of start, lo, hi)
        self.pause_runs: list[list[tuple[Fraction, Fraction, Fraction]]] = [[] for _ in range(n)]
        self.stay_u: list[list[Fraction]] = [[] for _ in range(n)]  # B u* for a leg A holds at one angle
        self.land_u: list[list[Fraction]] = [[] for _ in range(n)]  # A u* for a leg B holds at one angle
        if joints and have_curves:
            kinds = [j.kind for j in joints]
            for i in range(n):
                if self.stand[i] or dA[i] == 0 or dB[i] == 0:
                    continue
                if dA[i] == 1 and self.lift_mode[i] == "join":
                    self.stay_u[i].extend(_held_phases(aB, i, _stance_angles(aA, i), kinds))
                    continue
                if dA[i] < 1 and len(wB[i]) == 1 and _constant_stance(aB, i):
                    # B holds the leg at one angle: it can switch in stance wherever A's
                    # stance reaches that angle (at its touchdown, or as it sweeps past)
                    self.land_u[i].extend(_held_phases(aA, i, _stance_angles(aB, i), kinds))
                if self.windowed[i]:
                    # several windows: hold A's angle from any window's end or start until
                    # B's stance, in any window, reaches it (u in the leg curves' phases)
                    origin = wA[i][0].start
                    for w in wA[i]:
                        s0 = (w.start - origin) % 1
                        ends = np.array([min(float(s0 + w.length), np.nextafter(1.0, 0.0)), float(s0)])
                        held_w = [c.evaluate(ends)[0] for c in aA.curves[i]]
                        for start_phase, which in (((w.start + w.length) % 1, 0), (w.start % 1, 1)):
                            angles = [float(h[which]) for h in held_w]
                            runs_w: list[tuple[Fraction, Fraction]] = []
                            self.pause_u[i].extend((start_phase, u) for u in _held_phases(aB, i, angles, kinds, runs_w))
                            self.pause_runs[i].extend((start_phase, lo, hi) for lo, hi in runs_w)
                    continue
                # the held angles, in A's local phase: u = δ at its liftoff, u = 0 at its touchdown
                phases = [(lift_phase[i], 0)] if dA[i] == 1 else [(lift_phase[i], 0), (A.offsets[i] % 1, 1)]
                held = [c.evaluate(np.array([min(float(dA[i]), np.nextafter(1.0, 0.0)), 0.0]))[0]
                        for c in aA.curves[i]]
                for start_phase, which in phases:
                    angles = [float(h[which]) for h in held]
                    runs: list[tuple[Fraction, Fraction]] = []
                    self.pause_u[i].extend((start_phase, u) for u in _held_phases(aB, i, angles, kinds, runs))
                    self.pause_runs[i].extend((start_phase, lo, hi) for lo, hi in runs)
        # ticks also resolve TB/48000, the resolution of the shortest flights that joint speed
        # limits allow (those are rounded up to a tick)
        dens = [TA.denominator, TB.denominator, (TB / FLIGHT_RESOLUTION).denominator]
        for i in range(n):
            for x in (A.offsets[i] * TA, A.duties[i] * TA, B.offsets[i] * TB, B.duties[i] * TB):
                dens.append(x.denominator)
            if self.windowed[i]:
                for ws, T in ((wA[i], TA), (wB[i], TB)):
                    dens.extend(x.denominator for w in ws for x in (w.start * T, w.length * T))
            if self.allow_pause:  # lasting pauses end exactly where B's stance meets the angle
                for _, u in self.pause_u[i]:
                    dens.append((u * TB).denominator)
            # instant switches in stance (and pause ends where pauses cannot last) are rounded
            # to the tick instead: B's stance then differs from the held angle by its speed
            # over half a tick, far inside the checker's tolerance, and the ticks stay small
        Q = 1
        for d in dens:
            Q = _lcm(Q, d)
        self.Q = Q

        def tick(x: Fraction) -> int:
            return int(x * Q)  # exact: Q clears every denominator above

        self.tA, self.tB = tick(TA), tick(TB)
        self.window = K * self.tA  # switch options start in [0, window)
        self.span = self.K * self.tA  # and a combination's starts lie within less than this
        self.horizon = tick((K + 2) * TA) + 2 * self.tB
        self.big = 4 * (self.horizon + 3 * self.tB + self.window) + 4  # beyond every instant (LegOption.stand)
        self.min_flight = [math.ceil(x * Q) for x in _min_flight_times(aA, aB, TB)]
        # nominal flights in B, for the ratio: none for a leg B always or never holds down;
        # a windowed leg has one per B window, the flight that precedes it
        self.nominal_b = [tick((1 - d) * TB) if 0 < d < 1 else 0 for d in dB]
        nominal_a = [tick((1 - d) * TA) if 0 < d < 1 else 0 for d in dA]
        self.b_nominals = [[tick(flight_before(B, i, k) * TB) for k in range(len(wB[i]))] if 0 < dB[i] < 1
                           else [self.nominal_b[i]] for i in range(n)]
        a_nominals = [[tick(flight_after(A, i, k) * TA) for k in range(len(wA[i]))] if 0 < dA[i] < 1
                      else [nominal_a[i]] for i in range(n)]
        # (the scalar floor below takes a windowed leg's longest nominal flight: joining a
        # windowed B from standing; `lift_floors` gives a windowed A leg its own per liftoff)
        self.nominal_b = [max(x) for x in self.b_nominals]
        nominal_a = [max(x) for x in a_nominals]
        self.floor = []
        for i in range(n):
            # a leg already up (A never lands it) or lifting into B's flight is never a
            # jump on a robot without joints: it may take no time
            free = self.jointless and (dA[i] == 0 or self.land_mode[i] == "lift")
            f = max(self.min_flight[i], 0 if free else 1)
            if self.land_mode[i] in ("free", "lift") or dB[i] == 1:
                f = max(f, nominal_a[i])
            if dA[i] == 1:
                f = max(f, self.nominal_b[i])
            self.floor.append(f)
        # ratios are integers over L, the lcm of the nominal flights, so comparing them is
        # integer comparison; Fraction(r, L) only in results
        L = 1
        for nbs in self.b_nominals:
            for nb in nbs:
                if nb > 0:
                    L = _lcm(L, nb)
        self.L = L
        self.ratio_scale = [L // nb if nb > 0 else 0 for nb in self.nominal_b]
        self.liftoffs = [([tick((lift_phase[i] + k) * TA) for k in range(K)] if not self.windowed[i] else
                          sorted(tick(((w.start + w.length) % 1 + k) * TA) for w in wA[i] for k in range(K)))
                         if self.lift_mode[i] == "fixed" else [] for i in range(n)]
        span_lo, span_hi = -2 * self.tB, self.horizon + 2 * self.tB
        self.a_pieces = [self._leg_pieces(A, i, self.tA, 0, self.horizon) for i in range(n)]
        self.b_pieces0 = [self._leg_pieces(B, i, self.tB, span_lo, span_hi) for i in range(n)]
        cycles = range(-2, (span_hi // max(self.tB, 1)) + 3)
        self.b_touch0 = [[tick((B.offsets[i] % 1 + k) * TB) for k in cycles] if not self.windowed[i] else
                         sorted(tick((w.start % 1 + k) * TB) for w in wB[i] for k in cycles) for i in range(n)]
        # the start of each of the leg's B cycles (its first window's start), where B's local
        # phase u = 0: pauses end at origin + u; `b_touch0` for a leg with one window in B
        self.b_origin0 = [[tick((B.offsets[i] % 1 + k) * TB) for k in cycles] if self.windowed[i] else
                          self.b_touch0[i] for i in range(n)]
        # a leg with several windows in A whose floor is its nominal flight in A (§8.1): the
        # floor after each liftoff, that of the window it leaves (§8.5); None otherwise
        self.lift_floors: list[list[int] | None] = [None] * n
        for i in range(n):
            if len(wA[i]) > 1 and self.lift_mode[i] == "fixed" and (self.land_mode[i] in ("free", "lift")
                                                                     or dB[i] == 1):
                base = max(self.min_flight[i], 0 if self.jointless and self.land_mode[i] == "lift" else 1)
                by_end = {w.end % 1: na for w, na in zip(wA[i], a_nominals[i], strict=True)}
                self.lift_floors[i] = [max(base, by_end[Fraction(t, Q) / TA % 1]) for t in self.liftoffs[i]]
        # a windowed leg's touchdowns, parallel to `b_touch0`: (nominal flight, ratio scale)
        # of the window each lands in; None for a leg with one window in B
        self.b_touch_nominal: list[list[tuple[int, int]] | None] = []
        for i in range(n):
            if len(wB[i]) == 1:
                self.b_touch_nominal.append(None)
                continue
            by_start = {w.start % 1: nb for w, nb in zip(wB[i], self.b_nominals[i], strict=True)}
            noms = [by_start[Fraction(t, Q) / TB % 1] for t in self.b_touch0[i]]
            self.b_touch_nominal.append([(nb, L // nb if nb > 0 else 0) for nb in noms])
        self.pause_starts = [[(tick(ph * TA) + k * self.tA, round(u * TB * Q)) for ph, u in self.pause_u[i]
                              for k in range(K)] for i in range(n)]
        self.stay_ticks = [[round(u * TB * Q) for u in self.stay_u[i]] for i in range(n)]
        # instants where A's stance reaches the one angle B holds the leg at (within the window)
        self.land_ticks = [sorted({t for u in self.land_u[i] for k in range(-1, K + 1)
                                   if 0 <= (t := round(((A.offsets[i] % 1) + u + k) * TA * Q)) < self.window})
                           for i in range(n)]
        self.b_stance = [(round((B.offsets[i] % 1) * TB * Q), round(B.duties[i] * TB * Q)) for i in range(n)]
        # per leg, what `_options` reads for every shift
        self.leg_facts = [(self.stand[i], self.floor[i], self.land_mode[i], self.lift_mode[i] == "join",
                           self.b_touch0[i], self.liftoffs[i], self.ratio_scale[i], self.nominal_b[i],
                           self.b_touch_nominal[i], self.lift_floors[i]) for i in range(n)]
        # where pauses cannot last, a pause from t1 exists only at the shifts (mod T_B) that
        # bring B's stance to the held angle exactly at t1: shift -> leg -> [t1]
        self.zero_runs = [[(tick(ph * TA) + k * self.tA, math.ceil(lo * TB * Q), math.floor(hi * TB * Q))
                           for ph, lo, hi in self.pause_runs[i] for k in range(K)] for i in range(n)]
        self.zero_pauses: dict[int, dict[int, list[int]]] = {}
        for i in range(n):
            td0 = self.b_origin0[i][0] % self.tB if self.tB else 0
            for t1, u_ticks in self.pause_starts[i]:
                self.zero_pauses.setdefault((t1 - u_ticks - td0) % self.tB, {}).setdefault(i, []).append(t1)
        self.a_events = sorted({x for pcs in self.a_pieces for piece in pcs for x in piece})
        # on a robot without joints a leg may switch in stance wherever both gaits hold it
        # down; with `stance pause allowed` it may also stay down from an A liftoff to the
        # next B touchdown
        self.contact_switch = [self.jointless and not self.stand[i] and dA[i] > 0 and dB[i] > 0 for i in range(n)]
        self.special = any(self.stand) or any(m != "fixed" for m in self.lift_mode) or any(
            m not in ("touchdown",) for m in self.land_mode) or any(self.contact_switch) or any(self.stay_u) or any(
            self.land_u)

    def _leg_pieces(self, g: Gait, leg: int, period: int, lo: int, hi: int) -> list[tuple[int, int]]:
        """Leg `leg`'s stance pieces in g, in ticks inside [lo, hi): every window's."""
        ws = g.leg_windows(leg)
        if len(ws) == 1:
            return self._pieces(g.offsets[leg], g.duties[leg], period, lo, hi)
        out: list[tuple[int, int]] = []
        for a, b in sorted(x for w in ws for x in self._pieces(w.start, w.length, period, lo, hi)):
            if out and a <= out[-1][1]:
                out[-1] = (out[-1][0], max(out[-1][1], b))
            else:
                out.append((a, b))
        return out

    def _pieces(self, offset: Fraction, duty: Fraction, period: int, lo: int, hi: int) -> list[tuple[int, int]]:
        if duty <= 0:
            return []
        if duty >= 1:
            return [(lo, hi)]
        td0 = int((offset % 1) * period)  # offset*period in ticks is exact (Q clears it)
        length = int(duty * period)
        out = []
        k = (lo - td0) // period - 1
        while True:
            td = td0 + k * period
            if td >= hi:
                break
            a, b = max(td, lo), min(td + length, hi)
            if a < b:
                out.append((a, b))
            k += 1
        return out

    def valid(self, mask: int) -> bool:
        v = self.valid_cache.get(mask)
        if v is None:
            v = self.valid_cache[mask] = self.ev.holds(mask)
        return v

    def ratio(self, leg: int, flight: int) -> int:
        """min(1, flight / nominal flight) as an integer numerator over `self.L` (exact)."""
        nominal = self.nominal_b[leg]
        if nominal <= 0 or flight >= nominal:
            return self.L
        return flight * self.ratio_scale[leg]

    def shifts(self) -> list[int]:
        """Candidate shifts of B in [0, T_B') ticks, deterministic and sorted (`shift_tags`)."""
        return sorted(self.shift_tags())

    # (complex: one search step kept whole; splitting it is a change of its own, not a lint fix)
    def shift_tags(self) -> dict[int, int]:  # noqa: C901
        """Candidate shifts of B in [0, T_B') ticks, each with the earliest instant (ticks) at
        which what it marks happens: a shift matters only to combinations whose span reaches
        that instant, so once the best has ratio 1 and duration D, a shift tagged at T_A + D
        or later cannot improve it (the transition starts in A's first cycle).

        Between two shifts at which an A event of one leg coincides with a B event of
        another, the order of all events that matter is fixed, so each combination's
        validity is too; at the coincidence itself the sequence of stance sets is a
        subsequence of either neighbour's, so it is valid whenever a neighbour is. Within
        such a regime every flight lengthens with the shift: the min ratio rises and the
        duration grows, so the best shift of a regime is one of its ends (coincidences) or
        a point where a leg's options change: a flight reaches its nominal length
        (saturation) or its shortest allowed length, or a pause would end at its start.
        These are all the candidates: a point inside a regime is never strictly better
        (tests/test_transitions.py checks the search against a plain grid search).

        Only coincidences that can change a stance set count: leg i's A event at t and
        leg j's B event at t (j ≠ i) with leg i possibly still in A (t ≤ its last switch
        start) and leg j possibly already in B (t ≥ its first switch start).

        Legs whose switch instants move with the shift or stay fixed where a normal
        flight's would move (§8.1: standing legs, free landings, instant switches in
        stance) add every difference between a fixed instant and a B-relative one, of
        any legs (and their neighbours one tick away): at those shifts such an instant
        crosses another, which is where their order, an option's availability or the first
        start or last end can change."""
        tB, TB, Q, B = self.tB, self.TB, self.Q, self.B
        # a pause that cannot last (pauses forbidden) exists only at the isolated shifts where
        # it has zero length, which are candidates of their own (below)
        starts = [self.liftoffs[i] + ([t for t, _ in self.pause_starts[i]] if self.allow_pause else [])
                  for i in range(self.n)]
        first = [min(s) if s else None for s in starts]
        last = [max(s) if s else None for s in starts]
        betas = []  # per leg, B's event times within one cycle, in ticks
        for i in range(self.n):
            td = int((B.offsets[i] % 1) * TB * Q)
            bi = {td, int(((B.offsets[i] + B.duties[i]) % 1) * TB * Q)}
            if self.windowed[i]:
                bi |= {int(x * TB * Q) for w in B.leg_windows(i) for x in (w.start % 1, w.end % 1)}
                bi |= {(int((w.start % 1) * TB * Q) - self.floor[i]) % tB
                       for w in B.leg_windows(i)} if self.lift_mode[i] == "join" else set()
            if self.allow_pause:  # (pauses that cannot last exist only at their own candidates)
                bi |= {(td + int(u * TB * Q)) % tB for _, u in self.pause_u[i]}  # pause ends
            bi |= {(td + u) % tB for u in self.stay_ticks[i]}
            if self.lift_mode[i] == "join":
                bi.add((td - self.floor[i]) % tB)
            betas.append(sorted(bi))
        a_events = [sorted({x for piece in pcs for x in piece}) for pcs in self.a_pieces]
        cands: dict[int, int] = {}  # shift -> the earliest instant at which what it marks happens

        def add(shift: int, at: int) -> None:
            if at < cands.get(shift, at + 1):
                cands[shift] = at

        for i in range(self.n):
            last_i = last[i]
            if last_i is None:
                continue
            for j in range(self.n):
                first_j = first[j]
                if j == i or first_j is None or first_j > last_i:
                    continue
                lo = bisect.bisect_left(a_events[i], first_j)
                hi = bisect.bisect_right(a_events[i], last_i)
                for t in a_events[i][lo:hi]:
                    for b in betas[j]:
                        add((t - b) % tB, t)
        for i in range(self.n):
            td = int((B.offsets[i] % 1) * TB * Q)
            # (a windowed leg: every B window's touchdown with the flight that precedes it)
            tds = [(int((w.start % 1) * TB * Q), nb) for w, nb in zip(B.leg_windows(i), self.b_nominals[i],
                                                                       strict=True)] if self.windowed[i] else []
            floors = self.lift_floors[i] or [self.floor[i]] * len(self.liftoffs[i])
            for t1, fl in zip(self.liftoffs[i], floors, strict=True):
                add((t1 + self.nominal_b[i] - td) % tB, t1)
                add((t1 + fl - td) % tB, t1)
                for tdw, nb in tds:
                    add((t1 + nb - tdw) % tB, t1)
                    add((t1 + fl - tdw) % tB, t1)
            for t1, lo, hi in self.zero_runs[i]:
                for x in (t1 - lo - td, t1 - hi - td):
                    for d in (-1, 0, 1):
                        add((x + d) % tB, t1)
            for t1, u in self.pause_starts[i]:
                add((t1 - u - td) % tB, t1)  # a zero-length pause
                if self.allow_pause:
                    add((t1 - u - td + 1) % tB, t1)
        if self.special:
            # (0 and the window's end too: a moving switch instant enters or leaves the window there)
            # (and A's first cycle's end, where the transition's start must be: `span`)
            fixed = set(self.a_events) | {0, self.window - 1, self.window, self.tA - 1, self.tA}
            for i in range(self.n):
                fixed.update(starts[i])
                fixed.update(self.land_ticks[i])
                if self.land_mode[i] == "free":
                    fixed.update(t1 + fl for t1, fl in zip(self.liftoffs[i], self.lift_floors[i]
                                                             or [self.floor[i]] * len(self.liftoffs[i]), strict=True))
            if any(m == "join" for m in self.lift_mode) or any(self.stay_ticks) or any(self.contact_switch):
                # a switch start that moves with the shift crosses `span` after (or before) a
                # fixed one: the combination's starts then enter or leave the allowed spread
                for t in {t for i in range(self.n) for t in starts[i]} | {t for lt in self.land_ticks for t in lt}:
                    fixed.update((t - self.span, t + self.span))
            moving = {b for bs in betas for b in bs}
            # ±1 tick: stance is half-open, so an instant switch at the end of a stance is
            # available just before such a crossing and not at it
            for f in fixed:  # (the crossing happens at f)
                for m in moving:
                    d = f - m
                    for e in (-1, 0, 1):
                        add((d + e) % tB, f)
        add(0, 0)  # so that there is a candidate even when no event can ever coincide
        return cands


def _wrap(d: float, rotary: bool) -> float:
    return (d + math.pi) % (2 * math.pi) - math.pi if rotary else d


_new = tuple.__new__  # LegOption(...) without its keyword handling: this is the search's hottest loop


# (complex: one search step kept whole; splitting it is a change of its own, not a lint fix)
def _options(p: _Problem, shift: int) -> list[list[LegOption]]:  # noqa: C901
    """Every leg's options for this shift (flights in order of touchdown, then pauses)."""
    out = []
    L = p.L
    W = p.window
    bisect_left = bisect.bisect_left
    zero = p.zero_pauses.get(shift % p.tB, {}) if not p.allow_pause else None
    for i, (stand, floor, land, join, touch, liftoffs, ratio_scale, nominal, noms, lfloors) in enumerate(p.leg_facts):
        if stand:
            out.append([LegOption(p.big, -p.big, L, True, False, True)])
            continue
        opts: list[LegOption] = []
        if lfloors is not None:  # several windows in A: each liftoff's own floor (B lands it once at most)
            for t1, fl in zip(liftoffs, lfloors, strict=True):
                if land == "free":
                    opts.append(LegOption(t1, t1 + fl, L, False))
                    continue
                k = bisect_left(touch, t1 + fl - shift)
                if k < len(touch):  # (B holds it down throughout or never lands it: ratio 1)
                    opts.append(LegOption(t1, touch[k] + shift, L, False, land == "lift"))
        for t1 in liftoffs if lfloors is None else ():
            if land == "free":
                opts.append(LegOption(t1, t1 + floor, L, False))
                continue
            k = bisect_left(touch, t1 + floor - shift)
            if land == "lift":
                if k < len(touch):
                    opts.append(LegOption(t1, touch[k] + shift, L, False, True))
                continue
            if noms is not None:  # several B windows: each touchdown's own nominal flight
                while k < len(touch):
                    t2 = touch[k] + shift
                    nb, scale = noms[k]
                    r = L if nb <= 0 or t2 - t1 >= nb else (t2 - t1) * scale
                    opts.append(_new(LegOption, (t1, t2, r, False, False, False)))
                    if r >= L:
                        break
                    k += 1
                continue
            while k < len(touch):
                t2 = touch[k] + shift
                r = L if nominal <= 0 or t2 - t1 >= nominal else (t2 - t1) * ratio_scale  # Problem.ratio
                opts.append(_new(LegOption, (t1, t2, r, False, False, False)))
                if r >= L:
                    break
                k += 1
        if join:  # lift off `floor` before a B touchdown (or cycle start)
            k = bisect_left(touch, floor - shift)
            while k < len(touch) and touch[k] + shift - floor < W:
                t2 = touch[k] + shift
                opts.append(LegOption(t2 - floor, t2, L, False, land == "lift"))
                k += 1
        if p.zero_runs[i]:  # B's stance holds the angle for a while: instantly, if t1 falls in it
            td0 = p.b_origin0[i][0] % p.tB
            for t1, lo, hi in p.zero_runs[i]:
                if lo <= (t1 - shift - td0) % p.tB <= hi:
                    opts.append(LegOption(t1, t1, L, True))
        if zero is not None:  # pauses cannot last: only those of zero length, at their own shifts
            if i in zero:
                opts.extend(LegOption(t1, t1, L, True) for t1 in zero[i])
        else:
            org = p.b_origin0[i]  # (`touch` but for a leg with several windows in B)
            for t1, u in p.pause_starts[i]:
                k = bisect_left(org, t1 - u - shift)  # first B stance instant td + u >= t1
                if k < len(org):
                    opts.append(LegOption(t1, org[k] + shift + u, L, True))
        if not p.special:
            out.append(opts)
            continue
        org = p.b_origin0[i]
        for u in p.stay_ticks[i]:  # held down at one angle: switch where B's stance reaches it
            k = bisect_left(org, -u - shift)
            while k < len(org) and org[k] + shift + u < W:
                t = org[k] + shift + u
                opts.append(LegOption(t, t, L, True))
                k += 1
        if p.land_ticks[i]:  # where A's stance reaches the angle B holds: instantly, if B holds it down then
            td0, length = p.b_stance[i]
            opts.extend(LegOption(t, t, L, True) for t in p.land_ticks[i] if (t - shift - td0) % p.tB < length)
        if p.contact_switch[i]:
            opts.extend(_contact_switches(p, i, shift))
        out.append(opts)
    return out


def _contact_switches(p: _Problem, i: int, shift: int) -> list[LegOption]:
    """On a robot without joints: instant switches where both gaits hold leg i down and,
    with `stance pause allowed`, pauses from an A liftoff to the next B touchdown.

    Anywhere in an overlap [lo, hi] of an A stance (closed at its liftoff) and a B stance
    (open at its liftoff) the leg is down from its A touchdown to its B liftoff, so the
    instant changes only the duration: the option is flexible, written start = hi,
    end = lo, so that min(starts) and max(ends) give the span when it is placed as well
    as it can be (`search` places it at max(lo, the transition's start))."""
    L, W = p.L, p.window
    b = [(x + shift, y + shift) for x, y in p.b_pieces0[i]]
    out = []
    for a1, a2 in p.a_pieces[i]:
        if a1 >= W:
            break
        real_lift = a2 < p.horizon  # a piece cut at the horizon has no liftoff there
        for b1, b2 in b:
            if b2 <= a1 or b1 > a2:
                continue
            lo = max(a1, b1, 0)
            hi = min(a2 if real_lift else a2 - 1, b2 - 1, W - 1)
            if lo <= hi:
                out.append(LegOption(hi, lo, L, True))
        if p.allow_pause and real_lift and a2 < W and not any(b1 <= a2 < b2 for b1, b2 in b):
            nxt = [b1 for b1, _ in b if b1 > a2]
            if nxt:
                out.append(LegOption(a2, min(nxt), L, True))
    return out
