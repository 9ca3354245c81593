"""Completeness of the transition search (docs/language.md §8.1): never worse than a brute force.

On random small problems (4–6 legs, legs at duty 0 or 1 in A or B, robots with and without
joints, with stance pauses allowed or forbidden, count, group and margin rules), the best
transition `best_transition(aA, aB, max_cycles=K)` returns, by (recirculation ratio, then
shortest duration), must never be worse than what a plain brute force finds. The brute force
is written here from the language reference alone (it calls nothing private of
`gaitdsl.transition`); it is a lower bound on the true optimum because it looks only at a
grid of relative start phases, so the property holds for a complete search.

`max_cycles = K` means (issue 19): every leg's switch starts within K cycles of A of the
transition's start s0, the earliest switch start: s_i < s0 + K·T_A for every leg, i.e.
max s_i − min s_i < K·T_A, wherever A's phase 0 is. A switch starts at its liftoff (a flight
or a `lift`, also a standing leg's flight lifting off before a B touchdown) or its instant (a
pause, or a zero-length switch); legs both gaits hold down (an instant switch at the start)
do not count. An instant switch that may happen anywhere in a stretch [lo, hi] (on a robot
without joints, wherever both gaits hold the leg down) is placed at max(lo, s0) and counts
with lo for the window and with hi for s0. By A's periodicity s0 can be taken in [0, T_A), so
all starts lie in [0, (K + 1)·T_A).

The brute force, for gait A at phase 0 at t = 0 and B shifted by `shift` (B's phase at t is
(t − shift)/T_B', T_B' the ground-speed matched period), generates every option starting in
the window [0, (K + 1)·T_A) and keeps the combinations whose starts lie within less than
K·T_A of each other. It enumerates per leg (δ a duty factor, F = (1 − δ)·T a nominal flight,
S the speed minimum = max over joints of FlightProfile.peak_rate / max speed):

- steps → steps: flights from each A liftoff to each B touchdown at least max(S, >0) later,
  up to the first one whose ratio min(1, flight / F_B) is 1;
- stands (δ_A = 1) → steps: flights lifting off exactly max(F_B, S) before a B touchdown,
  ratio 1;
- steps → stands (δ_B = 1): flights from each A liftoff landing exactly max(F_A, S) later;
- up (δ_A = 0) → steps: flights from each start of the leg's A cycle (phase = offset) to B
  touchdowns, as steps → steps (at once, too, on a robot without joints);
- up → stands: from each start of its A cycle, landing the floor S later (at least a little
  later with joints);
- steps or stands → up (δ_B = 0): `lift` from an A liftoff (or, standing, exactly max(F_A, S)
  before) to the first start of the leg's B cycle at least that floor later, ratio 1 (a
  `lift` lasts a little at least where the leg has joints, else its blend would jump);
- stands → stands: an instant switch at the start of the transition (no joints, or the same
  constant angle on a limited joint);
- a standing leg whose stance angle varies (a rotary joint turns through its stance; keyframes
  out and back) has no free instant: a retimed flight starts and ends at the gait's own angle
  at the start of its cycle (FlightProfile), anywhere else is a jump (G414). So it lifts off at
  the start of its A cycle, or lands at the first start of its B cycle at least the floor later;
- pauses (joints and `stance pause allowed`): from each A liftoff and A touchdown (a standing
  leg whose angle varies: the starts of its A cycle), holding A's angle there, to the first
  instant at or after it where B's stance has that angle (a zero-length one is allowed on
  every robot); without joints and pauses allowed, from each A liftoff where B has the leg up
  to the next B touchdown (across the gap);
- zero-length switches (every robot): instants where both gaits hold the leg down (A's
  stance closed at its liftoff, B's half-open) and, with joints, the angles agree (exact
  roots of piecewise-linear angles, mod 360° on a rotary joint) at an A liftoff or touchdown,
  or anywhere when one of the two gaits holds the leg at one constant angle; without joints
  anywhere in each such overlap [lo, hi], as one flexible option (placed as above): lo the
  later touchdown, hi A's liftoff when B still holds the leg down, else a tick T_B'/48000
  before B's liftoff (the overlap is open there). Instants where two moving stances cross
  mid-stance are valid too (the checker accepts them) but §8.1 says the search does not try
  them: the property leaves them out, and `test_crossings_mid_stance_check` shows one the
  checker accepts.

Not enumerated (so never claimed): positive pauses of a leg standing at one angle (its start
is free and the best one is not attained), pause ends after the first matching instant,
zero-length flights, and legs never down in A that B holds down, or never down in either.
Angles are exact: shapes are buehler clocks and linear keyframes in whole degrees, read back
from the model and cross-checked against the library's curves.

Every combination is checked exactly: each leg's up-time is a bit set over the elementary
intervals (cut at every event, exact Fractions), and a combination is invalid when the legs
of some minimal failing up-set (from `Evaluator(rule).holds` on every stance set) are all up
in one interval. The rules generated are all monotone (asserted), which is what makes the
truncations above (first touchdown at ratio 1, first angle match) lossless. Where the search
rounds a speed-limited flight up to a tick, the brute force takes a slightly longer floor
(S·(1 + 10⁻⁶) + T_B'/48000) and, for the window, the latest start the search's own option
could have (a standing leg lifting off the exact floor before a B touchdown), so every
combination it keeps is one the search has too. The brute force's best is then re-checked
by `gaitdsl.stance.sweep` on stance pieces built from scratch, and written as a transition
file (docs/language.md §8) that `gaitdsl.check` must accept.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from fractions import Fraction as F
from itertools import pairwise
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, given, note, settings
from hypothesis import strategies as st

import gaitdsl
from gaitdsl.rules import AllOf, Compare, Evaluator, rule_text
from gaitdsl.stance import stance_intervals, sweep
from gaitdsl.timeline import FlightProfile
from gaitdsl.transition import (
    NoTransition,
    best_transition,
    choose_rule,
    exact_text,
    matched_period,
    recheck,
    transition_source,
)

DATA = Path(__file__).parent / "data" / "completeness"
SHIFTS = 240  # grid of B shifts in [0, T_B')
# Durations are compared with this slack (× the longer period): the search rounds speed-limited
# flights up to T_B'/48000 and finds angle matches in floats; the grid is ~1/240 of a period.
DURATION_SLACK = F(1, 10000)

STEP, STAND, UP = "step", "stand", "up"  # 0 < δ < 1, δ = 1, δ = 0


# ----------------------------------------------------------------- problems

@dataclass(repr=False)
class Spec:
    text: str  # robot `bot`, gaits A and B
    n: int
    K: int

    def __repr__(self):
        return f"Spec(K={self.K}, text={self.text!r})"


POSITIONS = {
    4: [("0.2", "0.1"), ("-0.2", "0.1"), ("0.2", "-0.1"), ("-0.2", "-0.1")],
    5: [("0.2", "0.1"), ("0", "0.15"), ("-0.2", "0.1"), ("0.2", "-0.1"), ("-0.2", "-0.1")],
    6: [("0.2", "0.1"), ("0", "0.15"), ("-0.2", "0.1"), ("0.2", "-0.1"), ("0", "-0.15"), ("-0.2", "-0.1")],
}
ANGLES = [-20, -10, 0, 10, 20]


def _shape(draw, joint: str, kind: str, constant: int | None = None) -> str:
    """A shape for one leg: buehler clocks (rotary) or linear keyframes (limited) while it
    steps; keyframes for a leg at duty 1 (constant, or out and back on a limited joint; a
    rotary one turns once per cycle, all of it in stance) or 0."""
    if kind == STEP:
        if joint == "rotary":
            sw, c = draw(st.sampled_from([30, 40, 60])), draw(st.sampled_from([-10, 0, 10]))
            return f"buehler(sweep {sw} deg, center {c} deg)"
        a, b = draw(st.lists(st.sampled_from(ANGLES), min_size=2, max_size=2, unique=True))
        c = draw(st.sampled_from([-30, 0, 30]))
        return f"keyframes linear {{ stance 0: {a} deg stance 1: {b} deg flight 0.5: {c} deg }}"
    if kind == STAND:
        x = constant if constant is not None else draw(st.sampled_from(ANGLES))
        if joint == "limited" and constant is None and draw(st.booleans()):
            y = draw(st.sampled_from([v for v in ANGLES if v != x]))
            return f"keyframes linear {{ stance 0: {x} deg stance 0.5: {y} deg }}"
        return f"keyframes linear {{ stance 0: {x} deg }}"
    x = draw(st.sampled_from(ANGLES))
    y = x + 180 if joint == "rotary" else draw(st.sampled_from([-30, 30]))
    return f"keyframes linear {{ flight 0: {x} deg flight 0.5: {y} deg }}"


PAIRS = [(STAND, STEP), (STEP, STAND), (UP, STEP), (STEP, UP), (STAND, UP), (UP, STAND), (STAND, STAND)]


def _rules(n: int, left: int):
    """Candidate rules as (text, rule object) for the generator's filter."""
    lmask, rmask = (1 << left) - 1, ((1 << n) - 1) ^ ((1 << left) - 1)
    groups = AllOf((Compare("stance", ">=", F(1), "left", lmask), Compare("stance", ">=", F(1), "right", rmask)))
    out = []
    for k in range(1, n - 1):
        count = Compare("stance", ">=", F(k))
        out.append((f"stance >= {k}", count))
        out.append((f"stance >= {k} and stance(left) >= 1 and stance(right) >= 1", AllOf((count,) + groups.items)))
    out.append(("stance(left) >= 1 and stance(right) >= 1", groups))
    for x in ("0", "0.005", "0.01", "0.02"):
        mg = Compare("margin", ">=", F(x))
        out.append((f"margin >= {x} m", mg))
        for k in (2, 3):
            out.append((f"stance >= {k} and margin >= {x} m", AllOf((Compare("stance", ">=", F(k)), mg))))
    return out


@st.composite
def problems(draw, legs=(4, 6), cycles=(1, 2)):
    n = draw(st.integers(*legs))
    joint = draw(st.sampled_from([None, "rotary", "limited"]))
    speed = draw(st.sampled_from([None, "1.05", "1.5"])) if joint else None  # × the gaits' own peak speed
    pause = draw(st.booleans())
    kinds = [(STEP, STEP)] * n
    pairs = [p for p in PAIRS if not (p == (STAND, STAND) and joint == "rotary")]  # never one constant angle
    for i in draw(st.lists(st.integers(0, n - 1), max_size=2, unique=True)):
        kinds[i] = draw(st.sampled_from(pairs))
    com = draw(st.sampled_from([("0", "0"), ("0.01", "0")]))
    K = draw(st.integers(*cycles))
    left = (n + 1) // 2
    gaits, stance_sets = [], []
    stand_angle: dict[int, int] = {}
    for g, side in (("A", 0), ("B", 1)):
        period = draw(st.sampled_from(["0.5", "0.8", "1", "1.2"]))
        order = draw(st.permutations(range(n)))
        offs = [F(order[i], n) + F(draw(st.integers(0, 5)), 100) for i in range(n)]
        duties = []
        for i in range(n):
            kind = kinds[i][side]
            duties.append(F(1) if kind == STAND else F(0) if kind == UP else F(draw(st.integers(11, 17)), 20))
        stance_sets.append({iv.mask for iv in stance_intervals(offs, duties)})
        lines = [f"gait {g} on bot {{", f"    period {period} s",
                 f"    offset {' '.join(map(str, offs))}", f"    duty {' '.join(map(str, duties))}"]
        if all(d > 0 for d in duties) and draw(st.booleans()):
            c = F(draw(st.sampled_from(["0.1", "0.15", "0.2"])))
            lines.append(f"    stride {' '.join(str(c * d) for d in duties)} m")  # equal ground speeds
        for i in range(n):
            if not joint:
                continue
            constant = None
            if kinds[i] == (STAND, STAND) and joint == "limited":
                # mostly the same constant angle in both gaits (so the leg can switch at all)
                constant = stand_angle.setdefault(i, draw(st.sampled_from(ANGLES)))
                if side and draw(st.integers(0, 3)) == 0:
                    constant = draw(st.sampled_from(ANGLES))
            lines.append(f"    leg {i + 1} shape hip = {_shape(draw, joint, kinds[i][side], constant)}")
        lines.append("}")
        gaits.append("\n".join(lines))
    # a rule both gaits keep (else there is nothing to search for)
    positions = tuple((F(x), F(y)) for x, y in POSITIONS[n])
    masks = stance_sets[0] | stance_sets[1]
    ok = [text for text, r in _rules(n, left)
          if all(Evaluator(r, positions, (F(com[0]), F(com[1]))).holds(m) for m in masks)]
    assume(ok)
    rule = draw(st.sampled_from(ok))
    robot = ["robot bot {"]
    robot += [f"    leg {i + 1} at ({x}, {y}) m" for i, (x, y) in enumerate(POSITIONS[n])]
    if joint:
        robot.append("    joint hip " + ("rotary" if joint == "rotary" else "limited(-45, 45) deg")
                     + ("" if speed is None else "{SPEED:" + speed + "}"))
    robot += [f"    com at ({com[0]}, {com[1]}) m",
              f"    group left = {' '.join(str(i + 1) for i in range(left))}",
              f"    group right = {' '.join(str(i + 1) for i in range(left, n))}",
              f"    valid when {rule}",
              f"    stance pause {'allowed' if pause else 'forbidden'}",
              "}"]
    text = "\n".join(robot) + "\n" + "\n".join(gaits) + "\n"
    return Spec(text, n, K)


def _finish_speed(spec: Spec, tmp_path: Path) -> str:
    """Resolve `{SPEED:factor}`: the joint's max speed is factor × the fastest either gait
    itself drives it (so both gaits are within the limit and retimed flights are bounded)."""
    text = spec.text
    if "{SPEED:" not in text:
        return text
    head, rest = text.split("{SPEED:", 1)
    factor, tail = rest.split("}", 1)
    p = tmp_path / "probe.gait"
    p.write_text(head + tail)
    res = gaitdsl.check([str(p)])
    peak = 0.0
    for a in res.gaits.values():
        if a.curves:
            peak = max(peak, max(a.curves[i][0].max_rate() for i in range(spec.n)) / float(a.gait.period))
    limit = math.ceil(peak * float(factor) * 100) / 100
    return head + f" max speed {limit} rad/s" + tail


# ----------------------------------------------------------------- the brute force

@dataclass
class Opt:
    """One way for one leg to switch. A flexible one (`flex`) is an instant switch anywhere in
    [end, start] (start ≥ end, as the search writes it): the leg is down in both gaits there,
    so the instant changes only the duration; it is placed at max(end, the transition's start)
    and its switch starts then at max(end, s0). So for the transition's start s0 = min(starts)
    it counts with `start` and for the switching window with `end`."""

    kind: str  # "flight" | "pause" | "lift" | "stand" (both gaits hold it down: instant, duration-neutral)
    start: F | None
    end: F | None
    ratio: F
    up: int = 0  # bit set over the shift's elementary intervals: where this leg is up
    flex: bool = False
    # the latest the search's own start for this option can be (its start rounded to a tick
    # is at most this): what counts for the window (see `BruteForce.spread`)
    late: F | None = None

    def __post_init__(self):
        if self.late is None:
            self.late = self.end if self.flex else self.start

    @property
    def point(self) -> F | None:
        """An instant of the switch that gives its up-set (any instant of a flexible one)."""
        return self.end if self.flex else self.start


@dataclass
class Best:
    ratio: F
    duration: F
    shift: F
    opts: list[Opt]


def _deg(x: float) -> F:
    """An angle in radians (as the model holds it) back to the exact degrees it was written in."""
    return F(math.degrees(x)).limit_denominator(10**6)


def _stance_points(shape, duty: F, rotary: bool) -> list[tuple[F, F]] | None:
    """Stance angle (degrees) as points (u, θ) over [0, δ], linear between (docs §5): a
    buehler clock sweeps C − S/2 → C + S/2; linear keyframes are joined by straight lines,
    the end of flight joining the next stance one revolution later on a rotary joint."""
    if duty == 0:
        return None
    if shape.kind == "buehler":
        c, s = _deg(shape.center), _deg(shape.sweep)
        return [(F(0), c - s / 2), (duty, c + s / 2)]
    assert shape.kind == "linear", "the brute force models buehler and linear keyframe shapes"
    slope = 360 if rotary else 0
    knots: dict[F, F] = {}
    closing = None
    for part, U, angle in shape.keys:
        a = _deg(angle)
        if part == "stance":
            if duty == 1 and U == 1:
                closing = a
                continue
            knots[U * duty] = a
        elif duty < 1:
            if U == 1:
                closing = a
                continue
            knots[duty + U * (1 - duty)] = a
    if closing is not None:
        knots.setdefault(F(0), closing - slope)
    us = sorted(knots)
    ring = [(u, knots[u]) for u in us] + [(us[0] + 1, knots[us[0]] + slope)]

    def at(u):  # θ(u) for u in [us[0], us[0] + 1], the limit from the left at a knot
        for (u0, y0), (u1, y1) in pairwise(ring):
            if u0 < u <= u1 or (u == u0 == ring[0][0]):
                return y0 + (y1 - y0) * (u - u0) / (u1 - u0)
        raise AssertionError(u)

    def theta(u):
        return at(u) if u >= us[0] else at(u + 1) - slope

    inner = [u for u in us if 0 < u < duty]
    return [(F(0), theta(F(0)) if F(0) not in knots else knots[F(0)])] + [(u, knots[u]) for u in inner] \
        + [(duty, theta(duty))]


def _interp(points, u):
    for (u0, y0), (u1, y1) in pairwise(points):
        if u0 <= u <= u1:
            return y0 + (y1 - y0) * (u - u0) / (u1 - u0)
    raise AssertionError((points, u))


class BruteForce:
    """Every §8.1 option of every leg at each of `shifts` start phases, all combinations."""

    # Option families. The property uses FAMILIES: what §8.1 says the search tries. "zero-any"
    # adds instant switches where two moving stances cross mid-stance (the checker accepts
    # them; the search does not try them). For diagnosis a family can be left out: "edge"
    # (pauses and switches ending exactly at a B touchdown, at B's touchdown angle), "stand-b"
    # (pauses and switches into a leg B always holds down, other than at its B cycle starts),
    # "multi" (pauses and switches ending at any but the first angle match of B's cycle),
    # "early" (instant switches into a constant B stance in an A stance begun before t = 0).
    FAMILIES = frozenset({"flight", "pause", "zero", "edge", "stand-b", "multi", "early"})
    ALL = FAMILIES | {"zero-any"}

    def __init__(self, aA, aB, K: int, shifts: int = SHIFTS, families=FAMILIES):
        self.aA, self.aB = aA, aB
        self.families = families  # option families to enumerate (all of them in the tests)
        self.A, self.B = A, B = aA.gait, aB.gait
        robot = self.robot = A.robot
        self.n = n = len(robot.legs)
        self.K = K
        self.TA = A.period
        self.TB, _ = matched_period(A, B, aA, aB, True)
        # every switch starts within K cycles of A of the transition's start (the earliest
        # switch start): max(start) − min(start) < spread. By A's periodicity the start can be
        # taken in [0, T_A), so options are generated over the window [0, (K + 1)·T_A)
        self.spread = self.K * self.TA
        self.window = (self.K + 1) * self.TA
        self.rule = choose_rule(aA, aB)
        ev = Evaluator(self.rule, robot.positions, robot.com)
        self.valid = [ev.holds(m) for m in range(1 << n)]
        full = (1 << n) - 1
        for m in range(1 << n):  # the brute force's truncations need a monotone rule
            for i in range(n):
                assert not self.valid[m] or self.valid[m | 1 << i], ("rule not monotone", m, i)
        # minimal sets X of legs such that X all up (the others down) breaks the rule
        failing = [x for x in range(1 << n) if not self.valid[full ^ x]]
        self.fail_sets = [x for x in failing if not any(y != x and y & x == y for y in failing)]
        assert len(robot.joints) <= 1, "the brute force models one joint"
        self.joint = robot.joints[0].kind if robot.joints else None
        self.rotary = self.joint == "rotary"
        def kind(d):
            return STAND if d == 1 else UP if d == 0 else STEP

        self.kinds = [(kind(A.duties[i]), kind(B.duties[i])) for i in range(n)]
        self.points = {g: [_stance_points(gait.shapes[i][0], gait.duties[i], self.rotary) if self.joint else None
                           for i in range(n)] for g, gait in (("A", A), ("B", B))}
        self.const = {g: [pts is None or all(y == pts[0][1] for _, y in pts) for pts in self.points[g]]
                      for g in ("A", "B")}
        self.FA = [(1 - d) * self.TA for d in A.duties]
        self.FB = [(1 - d) * self.TB for d in B.duties]
        # speed minimum per leg, made a little stricter than the search's (which rounds its
        # float up to a tick of at most T_B'/48000): every flight kept here is one it has too
        self.S = [F(0)] * n
        self.S_strict = [F(0)] * n
        for i in range(n):
            for j, joint in enumerate(robot.joints):
                if joint.max_speed is not None:
                    s = F(FlightProfile(aA, aB, i, j).peak_rate / joint.max_speed)
                    if s > self.S[i]:
                        self.S[i] = s
                        self.S_strict[i] = s * (1 + F(1, 10**6)) + self.TB / 48000
        self._check_angle_model()
        self._prepare_events()
        self.shifts = [self.TB * k / shifts for k in range(shifts)]

    # -- joint angles (exact, degrees) ------------------------------------------------

    def _check_angle_model(self):
        """My exact stance angles agree with the library's curves (a brute-force self-check)."""
        if not self.joint:
            return
        for g, a in (("A", self.aA), ("B", self.aB)):
            for i, pts in enumerate(self.points[g]):
                if pts is None:
                    continue
                hi = pts[-1][0]
                for k in range(9):
                    u = hi * k / 9
                    mine = math.radians(float(_interp(pts, u)))
                    theirs = float(a.curves[i][0].evaluate(np.array([float(u)]))[0][0])
                    d = mine - theirs
                    if self.rotary:
                        d = (d + math.pi) % (2 * math.pi) - math.pi
                    assert abs(d) < 1e-9, (g, i, float(u), mine, theirs)

    def _same(self, d: F) -> bool:
        return d % 360 == 0 if self.rotary else d == 0

    def _angle_pieces(self, g: str, i: int, phase_time: F, T: F, lo: F, hi: F):
        """Linear pieces (t0, t1, θ0, θ1) of leg i's stance angle in gait g over [lo, hi];
        `phase_time` is a time at which the leg's local phase is 0 (a touchdown)."""
        pts = self.points[g][i]
        out = []
        m = math.floor((lo - phase_time) / T) - 1
        while phase_time + m * T <= hi:
            td = phase_time + m * T
            for (u0, y0), (u1, y1) in pairwise(pts):
                t0, t1 = td + u0 * T, td + u1 * T
                if t1 >= lo and t0 <= hi:
                    out.append((t0, t1, y0, y1))
            m += 1
        return out

    def _matches(self, pa, pb, segments=None):
        """Instants where two piecewise-linear angles agree (mod 360° on a rotary joint); each
        list holds pieces (t0, t1, θ0, θ1) sorted in time, not overlapping. Where they agree
        on a whole stretch, its ends (and the stretch, appended to `segments`)."""
        out = set()
        j = 0
        for a0, a1, x0, x1 in pa:
            while j < len(pb) and pb[j][1] < a0:
                j += 1
            k = j
            while k < len(pb) and pb[k][0] <= a1:
                b0, b1, y0, y1 = pb[k]
                k += 1
                lo, hi = max(a0, b0), min(a1, b1)
                if lo > hi:
                    continue
                sa = (x1 - x0) / (a1 - a0)
                sb = (y1 - y0) / (b1 - b0) if b1 > b0 else 0
                d0 = x0 - y0 + sa * (lo - a0) - sb * (lo - b0)
                d1 = d0 + (sa - sb) * (hi - lo)
                if d0 == d1:
                    if self._same(d0):
                        out |= {lo, hi}
                        if segments is not None:
                            segments.append((lo, hi))
                    continue
                if self.rotary:
                    ms = range(math.ceil(min(d0, d1) / 360), math.floor(max(d0, d1) / 360) + 1)
                else:
                    ms = [0] if min(d0, d1) <= 0 <= max(d0, d1) else []
                for m in ms:
                    out.add(lo + (360 * m - d0) * (hi - lo) / (d1 - d0))
        return sorted(out)

    # -- events ---------------------------------------------------------------------

    def _stances(self, gait, T: F, i: int, lo: F, hi: F):
        rho, d = gait.offsets[i], gait.duties[i]
        m = math.floor(lo / T - rho) - 1
        out = []
        while (rho + m) * T <= hi:
            out.append(((rho + m) * T, (rho + m + d) * T))
            m += 1
        return out

    def _prepare_events(self):
        """Each leg's stances over a span that covers every option (B's at shift 0), and
        B's angle pieces at shift 0; options translate B's by the shift."""
        self.span = self.window + 6 * self.TB + 4 * max(max(self.S), self.TA) + 2 * self.TA
        self._A = [self._stances(self.A, self.TA, i, -3 * self.TA, self.span) for i in range(self.n)]
        self._B0 = [self._stances(self.B, self.TB, i, -4 * self.TB, self.span + self.TB) for i in range(self.n)]
        self._Atd = [[td for td, _ in x] for x in self._A]
        self._Bpieces0 = [self._angle_pieces("B", i, self.B.offsets[i] * self.TB, self.TB, -4 * self.TB,
                                             self.span + self.TB) if self.points["B"][i] else []
                          for i in range(self.n)]
        self._Apieces = [[x for x in self._angle_pieces("A", i, self.A.offsets[i] * self.TA, self.TA, F(0),
                                                        self.window) if x[1] >= 0 and x[0] < self.window]
                         if self.points["A"][i] else [] for i in range(self.n)]
        self._taus: dict = {}
        self._cache_shift, self._cache = None, {}

    def _shifted(self, key: str, i: int, shift: F):
        if shift != self._cache_shift:
            self._cache_shift, self._cache = shift, {}
        c = self._cache.get((key, i))
        if c is None:
            if key == "B":
                c = [(a + shift, b + shift) for a, b in self._B0[i]]
                c = (c, [td for td, _ in c])
            else:
                c = [(a + shift, b + shift, x, y) for a, b, x, y in self._Bpieces0[i]]
            self._cache[(key, i)] = c
        return c

    @staticmethod
    def _slice(lst, tds, lo, hi, T):
        a = max(bisect.bisect_left(tds, lo - T) - 1, 0)
        return lst[a:bisect.bisect_right(tds, hi)]

    def _a_times(self, i: int, lo: F, hi: F):
        """(touchdown, liftoff) of leg i's A stances meeting [lo, hi] (and maybe one before)."""
        assert -2 * self.TA <= lo and hi <= self.span
        return self._slice(self._A[i], self._Atd[i], lo, hi, self.TA)

    def _b_times(self, i: int, shift: F, lo: F, hi: F):
        assert -2 * self.TB <= lo and hi <= self.span
        lst, tds = self._shifted("B", i, shift)
        return self._slice(lst, tds, lo, hi, self.TB)

    def _a_event(self, i: int, t: F) -> bool:
        """Is t a liftoff or touchdown of leg i in A (a cycle start for a standing leg)?"""
        if self.kinds[i][0] == STAND:
            return ((t / self.TA) - self.A.offsets[i]).denominator == 1
        return any(t in (td, lo) for td, lo in self._a_times(i, t, t))

    def _in_window(self, t: F) -> bool:
        return 0 <= t < self.window

    def _a_down(self, i: int, t: F) -> bool:  # closed at liftoff: a pause may start there
        k = self.kinds[i][0]
        if k != STEP:
            return k == STAND
        return any(td <= t <= lo for td, lo in self._a_times(i, t, t))

    def _b_down(self, i: int, t: F, shift: F) -> bool:
        k = self.kinds[i][1]
        if k != STEP:
            return k == STAND
        return any(td <= t < lo for td, lo in self._b_times(i, shift, t, t))

    # -- options ----------------------------------------------------------------------

    # (complex: the brute-force oracle stays one literal reading of the rules, so it can be checked by eye)
    def options(self, i: int, shift: F) -> list[Opt]:  # noqa: C901
        kA, kB = self.kinds[i]
        K, TA, TB, W = self.K, self.TA, self.TB, self.window
        horizon = W + 3 * TB + 2 * max(self.S[i], TA)
        out: list[Opt] = []
        S, Ss = self.S[i], self.S_strict[i]
        lifts = [lo for _, lo in self._a_times(i, F(0), W) if self._in_window(lo)] if kA == STEP else []
        downs = [td for td, _ in self._a_times(i, F(0), W) if self._in_window(td)] if kA == STEP else []
        b_td = [td for td, _ in self._b_times(i, shift, -TB, horizon)]
        joints = bool(self.joint)
        cyc_a = [(self.A.offsets[i] % 1 + k) * TA for k in range(K + 1)]  # starts of its A cycles, in the window
        # a standing leg whose stance angle varies can only leave or join it without a jump
        # where its angle is its cycle's start angle (where a retimed flight starts or ends)
        free_a = kA == STAND and self.const["A"][i]
        free_b = kB == STAND and self.const["B"][i]
        if kA == STAND and kB == STAND:
            same = free_a and free_b and (not joints or self.points["A"][i][0][1] == self.points["B"][i][0][1])
            return [Opt("stand", None, None, F(1))] if same else []
        # flights
        if kB == STEP and kA in (STEP, UP) and "flight" in self.families:
            starts = lifts if kA == STEP else cyc_a
            for t1 in starts:
                for t2 in b_td:
                    instant = kA == UP and not joints and t2 == t1  # already up: it may land at once
                    if (t2 <= t1 and not instant) or t2 - t1 < Ss:
                        continue
                    r = min(F(1), (t2 - t1) / self.FB[i])
                    out.append(Opt("flight", t1, t2, r))
                    if r == 1:
                        break
        if kA == STAND and kB in (STEP, UP) and "flight" in self.families:
            kind = "flight" if kB == STEP else "lift"
            fb = self.FB[i] if kB == STEP else F(0)
            floor, exact = max(fb, Ss), max(fb, S)
            if joints and floor == 0:
                # instant, the retimed flight would jump between two angles (G414); the search
                # flies at least a tick: here a little more, which only lifts the leg earlier
                floor = TB / 10000
            if free_a:  # lift off exactly the floor before a B touchdown (or cycle start)
                for t2 in b_td:
                    # (the search's own liftoff, its floor rounded up to a tick, is in [t1, t2 − exact])
                    t1 = t2 - floor
                    if 0 <= t1 and t2 - exact < W:
                        out.append(Opt(kind, t1, t2, F(1), late=t2 - exact))
            else:
                for t1 in cyc_a:
                    out.append(Opt(kind, t1, next(t for t in b_td if t >= t1 + floor and t > t1), F(1)))
        if kA == STEP and kB == STAND and "flight" in self.families:
            floor = max(self.FA[i], Ss)
            for t1 in lifts:
                t2 = t1 + floor if free_b else next(t for t in b_td if t >= t1 + floor)
                out.append(Opt("flight", t1, t2, F(1)))
        if kA == UP and kB == STAND and "flight" in self.families:
            # from the start of its A cycle, landing the floor S later (at once without joints;
            # with joints at least a tick: here a little more, which only stands the leg later)
            floor = max(Ss, TB / 10000) if joints else Ss
            for t1 in cyc_a:
                t2 = t1 + floor if free_b else next(t for t in b_td if t >= t1 + floor)
                out.append(Opt("flight", t1, t2, F(1)))
        if kA == STEP and kB == UP and "flight" in self.families:
            floor = max(self.FA[i], Ss)
            for t1 in lifts:
                out.append(Opt("lift", t1, next(t for t in b_td if t >= t1 + floor), F(1)))
        if kA == UP or kB == UP:
            return out
        # pauses
        allow = self.robot.stance_pause_allowed
        if joints and kA != UP and "pause" in self.families:
            ls = self.points["A"][i]
            held = [(t, ls[-1][1]) for t in lifts] + [(t, ls[0][1]) for t in downs]
            if kA == STAND and not free_a:
                held = [(t, ls[0][1]) for t in cyc_a]  # (a leg standing at one angle: zero-length ones below)
            for t1, theta in held:
                t2 = self._first_match(i, shift, t1, theta)
                if t2 is not None and (allow or t2 == t1):
                    out.append(Opt("pause", t1, t2, F(1)))
        if not joints and allow and kA == STEP and kB == STEP and "pause" in self.families:
            for t1 in lifts:  # across the gap to the next B touchdown
                if not self._b_down(i, t1, shift):
                    out.append(Opt("pause", t1, next(t for t in b_td if t > t1), F(1)))
        # zero-length switches
        if "zero" in self.families:
            if joints:
                for t in self._zero_length(i, shift):
                    out.append(Opt("pause", t, t, F(1)))
            else:
                for hi, lo in self._overlaps(i, shift):
                    out.append(Opt("pause", hi, lo, F(1), flex=True))
        if kB == STAND and "stand-b" not in self.families:  # (for diagnosis only)
            out = [o for o in out if o.kind != "pause" or ((o.end - shift) / TB - self.B.offsets[i]).denominator == 1]
        return out

    def _first_match(self, i: int, shift: F, t1: F, theta: F) -> F | None:
        """The first instant ≥ t1 at which B's stance has leg i at angle theta."""
        got = self._taus.get((i, theta))
        if got is None:  # times after a touchdown at which B's stance has that angle
            TB, d = self.TB, self.B.duties[i]
            one = self._angle_pieces("B", i, F(0), TB, F(0), d * TB)
            one = [x for x in one if 0 <= x[0] and x[1] <= d * TB]
            segs: list = []
            taus = [t for t in self._matches([(F(0), TB, theta, theta)], one, segs) if t < d * TB]
            got = self._taus[(i, theta)] = (taus, segs)
        taus, segs = got
        if "multi" not in self.families:  # (for diagnosis only: the first match of B's cycle)
            taus = taus[:1]
        if not taus:
            return None
        base = shift + self.B.offsets[i] * self.TB
        m = math.floor((t1 - base) / self.TB) - 1
        for k in range(m, m + 5):
            c = base + k * self.TB
            for lo, hi in segs:  # the angle held throughout a stretch of B's stance
                if c + lo <= t1 <= c + hi and self._b_down(i, t1, shift):
                    return t1
            for tau in taus:
                if c + tau >= t1:
                    if tau == 0 and "edge" not in self.families:
                        return None  # (for diagnosis only: not at B's touchdown angle)
                    return c + tau
        return None

    def _zero_length(self, i: int, shift: F) -> list[F]:
        """With joints: the instants where leg i may switch in stance at zero length."""
        kA, kB = self.kinds[i]
        assert self.joint
        ts = self._matches(self._Apieces[i], self._shifted("Bp", i, shift))
        ts = [t for t in ts if self._in_window(t) and self._a_down(i, t) and self._b_down(i, t, shift)]
        if "edge" not in self.families:
            ts = [t for t in ts if not any(t == td for td, _ in self._b_times(i, shift, t, t))]
        if "zero-any" not in self.families:
            # the search tries A's events (where a pause starts) and every instant where a
            # moving stance reaches the one angle the other gait holds the leg at, not two
            # moving stances crossing mid-stance (docs/language.md §8.1)
            fixed = (kA == STAND and self.const["A"][i]) or (kB == STAND and self.const["B"][i])
            ts = [t for t in ts if fixed or self._a_event(i, t)]
            if fixed and kA == STEP and "early" not in self.families:  # (diagnosis: A stances from t >= 0)
                ts = [t for t in ts if any(0 <= td <= t <= lo for td, lo in self._a_times(i, t, t))]
            if not fixed and "multi" not in self.families:  # (diagnosis: as a pause would end)
                pts = self.points["A"][i]
                ts = [t for t in ts if self._first_match(i, shift, t, pts[-1][1] if kA == STEP and any(
                    t == lo for _, lo in self._a_times(i, t, t)) else pts[0][1]) == t]
        return ts

    def _overlaps(self, i: int, shift: F) -> list[tuple[F, F]]:
        """On a robot without joints: (hi, lo), each stretch [lo, hi] of the window where
        both gaits hold leg i down (A's stance closed at its liftoff, B's half-open: where
        B's liftoff ends it, hi is a fine tick T_B'/48000 before, which is on the search's
        grid of ticks and not after its own last instant)."""
        kA, kB = self.kinds[i]
        W, fine = self.window, self.TB / 48000
        out = set()
        a_st = self._a_times(i, -self.TA, W + self.TA) if kA == STEP else [(None, None)]
        b_st = self._b_times(i, shift, -self.TB, W + self.TB) if kB == STEP else [(None, None)]
        for ad, al in a_st:
            for bd, bl in b_st:
                lo = max(t for t in (ad, bd) if t is not None)  # the later touchdown
                if not ((al is None or lo <= al) and (bl is None or lo < bl)):
                    continue
                if bl is not None and (al is None or bl <= al):
                    hi = max(lo, bl - fine)
                else:
                    hi = al  # A's liftoff, B still down
                lo = max(lo, F(0))
                hi = max(lo, min(hi, W - fine))
                if lo < W and (lo <= hi) and (al is None or lo <= al) and (bl is None or lo < bl):
                    out.add((hi, lo))
        return sorted(out, key=lambda x: x[1])

    # -- one shift: the elementary intervals and the combinations ---------------------

    def _bits(self, shift: F, opts: list[list[Opt]]):
        ends = [o.end for leg in opts for o in leg if o.end is not None]
        H = max(ends + [self.window])
        events = {F(0), H}
        for leg in opts:
            for o in leg:
                if o.start is not None:
                    events |= {o.start, o.end}
        a_up, b_up = [], []
        for i in range(self.n):
            kA, kB = self.kinds[i]
            sa = self._a_times(i, F(0), H + self.TA)
            sb = self._b_times(i, shift, F(0), H + self.TB)
            ua = [(lo, td) for (_, lo), (td, _) in pairwise(sa)] if kA == STEP else [(F(0), H)] if kA == UP else []
            ub = [(lo, td) for (_, lo), (td, _) in pairwise(sb)] if kB == STEP else [(F(0), H)] if kB == UP else []
            ua = [(max(a, F(0)), min(b, H)) for a, b in ua if b > 0 and a < H]
            ub = [(max(a, F(0)), min(b, H)) for a, b in ub if b > 0 and a < H]
            for a, b in ua + ub:
                events |= {a, b}
            a_up.append(ua)
            b_up.append(ub)
        grid = sorted(events)
        idx = {t: k for k, t in enumerate(grid)}
        cells = (1 << (len(grid) - 1)) - 1

        def span(a, b):
            return (1 << idx[b]) - (1 << idx[a])

        A_up = [sum(span(a, b) for a, b in ua) for ua in a_up]
        B_up = [sum(span(a, b) for a, b in ub) for ub in b_up]
        for i, leg in enumerate(opts):
            for o in leg:
                if o.kind == "stand":
                    o.up = 0
                    continue
                before = (1 << idx[o.point]) - 1
                after = cells & ~((1 << idx[o.end]) - 1)
                o.up = (A_up[i] & before) | (B_up[i] & after) | (span(o.start, o.end) if o.kind != "pause" else 0)

    def run(self) -> Best | None:
        best: Best | None = None
        for shift in self.shifts:
            opts = [self.options(i, shift) for i in range(self.n)]
            if not all(opts):
                continue
            self._bits(shift, opts)
            best = self._combinations(shift, opts, best)
        if best is not None:  # flexible switches placed at max(their earliest instant, the start)
            s0 = self.start(best)
            best.opts = [Opt(o.kind, max(o.end, s0), max(o.end, s0), o.ratio, o.up) if o.flex else o
                         for o in best.opts]
        return best

    # (complex: the brute-force oracle stays one literal reading of the rules, so it can be checked by eye)
    def _combinations(self, shift: F, opts: list[list[Opt]], best: Best | None) -> Best | None:  # noqa: C901
        n = self.n
        order = sorted(range(n), key=lambda i: len(opts[i]))
        depth = {leg: k for k, leg in enumerate(order)}
        checks = [[] for _ in range(n)]  # failing up-sets complete once the leg at this depth is chosen
        for x in self.fail_sets:
            legs = [i for i in range(n) if x >> i & 1]
            checks[max(depth[i] for i in legs)].append(legs)
        ub = [F(1)] * (n + 1)  # best ratio the legs from this depth on can reach
        for k in range(n - 1, -1, -1):
            ub[k] = min(ub[k + 1], max(o.ratio for o in opts[order[k]]))
        for leg in opts:
            leg.sort(key=lambda o: (-o.ratio, (o.end - o.start) if o.start is not None else 0))
        ups = [0] * n
        chosen: list[Opt | None] = [None] * n
        state = {"best": best}
        spread = self.spread

        # lo, hi: the earliest start and latest end so far (a flexible switch counts as
        # start ≥ end, so hi − lo is a lower bound on the duration, which is ≥ 0); late: the
        # latest start so far, which must stay within `spread` of the earliest
        def rec(k, lo, hi, late, r):
            b = state["best"]
            if k == n:
                dur = max(hi - lo, F(0)) if lo is not None else F(0)
                if b is None or (r, -dur) > (b.ratio, -b.duration):
                    state["best"] = Best(r, dur, shift, list(chosen))
                return
            leg = order[k]
            for o in opts[leg]:
                r2 = min(r, o.ratio)
                if b is not None and min(r2, ub[k + 1]) < b.ratio:
                    continue
                if o.start is None:
                    lo2, hi2, late2 = lo, hi, late
                else:
                    lo2 = o.start if lo is None else min(lo, o.start)
                    hi2 = o.end if hi is None else max(hi, o.end)
                    late2 = o.late if late is None else max(late, o.late)
                    if late2 - lo2 >= spread:
                        continue
                if b is not None and min(r2, ub[k + 1]) == b.ratio and lo2 is not None and hi2 - lo2 >= b.duration:
                    continue
                ups[leg] = o.up
                ok = True
                for legs in checks[k]:
                    common = -1
                    for j in legs:
                        common &= ups[j]
                    if common:
                        ok = False
                        break
                if ok:
                    chosen[leg] = o
                    rec(k + 1, lo2, hi2, late2, r2)
                    b = state["best"]

        rec(0, None, None, None, F(1))
        return state["best"]

    # -- the best, independently re-checked and written as a transition -------------

    def start(self, best: Best) -> F:
        starts = [o.start for o in best.opts if o.start is not None]
        return min(starts)

    def recheck_with_sweep(self, best: Best) -> None:
        """Re-check the best combination on stance pieces built from scratch (exact sweep)."""
        s0 = self.start(best)
        end = s0 + best.duration
        if end == s0:
            return
        ev = Evaluator(self.rule, self.robot.positions, self.robot.com)
        pieces = []
        for i, o in enumerate(best.opts):
            if o.kind == "stand":
                pieces.append([(s0, end)])
                continue
            p = []
            if self.kinds[i][0] == STEP:
                p += [(max(td, s0), min(lo, o.start)) for td, lo in self._a_times(i, s0, end)]
            elif self.kinds[i][0] == STAND:
                p.append((s0, o.start))
            if o.kind == "pause":
                p.append((o.start, o.end))
            if self.kinds[i][1] == STEP:
                p += [(max(td, o.end), min(lo, end)) for td, lo in self._b_times(i, best.shift, o.end, end)]
            elif self.kinds[i][1] == STAND:
                p.append((o.end, end))
            p = sorted((a, b) for a, b in p if a < b)
            merged = []
            for a, b in p:
                if merged and a <= merged[-1][1]:
                    merged[-1] = (merged[-1][0], max(merged[-1][1], b))
                else:
                    merged.append((a, b))
            pieces.append(merged)
        bad = [iv for iv in sweep(pieces, s0, end) if not ev.holds(iv.mask)]
        assert not bad, ("brute force's best is invalid", bad[:3])

    def source(self, best: Best, name: str, imports: list[str]) -> str:
        s0 = self.start(best)
        lines = [f'import "{imp}"' for imp in imports]
        lines += ["", f"transition {name} on {self.robot.name} {{",
                  f"    from {self.A.name} at {exact_text((s0 / self.TA) % 1)}",
                  f"    to {self.B.name} at {exact_text(((s0 - best.shift) / self.TB) % 1)}",
                  f"    target period {exact_text(self.TB)} s"]
        for leg, o in zip(self.robot.legs, best.opts, strict=True):
            if o.kind == "stand":
                lines.append(f"    leg {leg.id} pause 0 s -> 0 s")
            else:
                lines.append(f"    leg {leg.id} {o.kind} {exact_text(o.start - s0)} s -> {exact_text(o.end - s0)} s")
        lines += [f"    end {exact_text(best.duration)} s",
                  f"    valid when {rule_text(self.rule, number=exact_text)}", "}"]
        return "\n".join(lines) + "\n"


def describe(best: Best | None, bf: BruteForce | None = None) -> str:
    if best is None:
        return "none"
    s0 = min(o.start for o in best.opts if o.start is not None)
    legs = ", ".join(f"{o.kind} {float(o.start - s0):.6g}->{float(o.end - s0):.6g}" if o.start is not None
                     else o.kind for o in best.opts)
    return f"ratio {best.ratio} ({float(best.ratio):.6g}), duration {float(best.duration):.6g} s, shift " \
           f"{float(best.shift):.6g}: {legs}"


def describe_found(found) -> str:
    legs = ", ".join(f"{o.kind} {float(o.start):.6g}->{float(o.end):.6g}" for o in found.options)
    return (f"ratio {found.ratio} ({float(found.ratio):.6g}), duration {float(found.duration):.6g} s"
            f"{' (simple)' if found.simple else ''}: {legs}")


# ----------------------------------------------------------------- the property

def _load(text: str, tmp_path: Path):
    p = tmp_path / "pair.gait"
    p.write_text(text)
    res = gaitdsl.check([str(p)])
    if res.errors:
        return None
    aA, aB = res.gaits["A"], res.gaits["B"]
    try:
        choose_rule(aA, aB)
    except NoTransition:  # a gait breaks the rule: no transition to look for
        return None
    return aA, aB


def check_complete(text: str, K: int, tmp_path: Path, shifts: int = SHIFTS, note=print,
                   families=BruteForce.FAMILIES) -> str:
    """The property on one problem (gaits A and B in `text`); returns what happened."""
    note(f"K = {K}\n{text}")
    ab = _load(text, tmp_path)
    if ab is None:
        return "skipped"
    aA, aB = ab
    bf = BruteForce(aA, aB, K, shifts, families)
    best = bf.run()
    note(f"brute force: {describe(best)}")
    if best is not None:
        bf.recheck_with_sweep(best)
    try:
        found = best_transition(aA, aB, max_cycles=K)
    except NoTransition as e:
        assert best is None, f"the search raised {type(e).__name__}({e.reason!r}) but the brute force found " \
                             f"{describe(best)}\n{text}"
        return "none"
    note(f"search: {describe_found(found)}")
    slack = DURATION_SLACK * max(bf.TA, bf.TB)
    if best is not None:
        assert found.ratio >= best.ratio and (found.ratio > best.ratio or found.duration <= best.duration + slack), \
            f"K = {K}: search {describe_found(found)}\nbrute force {describe(best)}\n{text}"
    if best is None or found.ratio > best.ratio or found.duration < best.duration - slack:
        # the search did strictly better than the brute force: its transition must check
        src = transition_source(found, "A_to_B", ["pair.gait"])
        checked = recheck(src, tmp_path / "A_to_B.gait")
        assert not checked.errors and checked.transitions["A_to_B"].ok, \
            (f"the search's better transition does not check: {[d.message for d in checked.errors]}\n"
             f"{src}\n{text}")
    if best is not None:
        src = bf.source(best, "bf", ["pair.gait"])
        p = tmp_path / "bf.gait"
        p.write_text(src)
        checked = gaitdsl.check([str(p)])
        assert not checked.errors and checked.transitions["bf"].ok, \
            (f"the brute force's best does not check: {[(d.code, d.message) for d in checked.errors]}\n"
             f"{src}\n{text}")
    return "compared"


FAST = {"deadline": None, "suppress_health_check": [HealthCheck.function_scoped_fixture, HealthCheck.too_slow]}


# Each example costs up to about a second (the brute force dominates), so the quick run does
# not shrink a failure (that takes minutes); it reports the example as found (K and the .gait
# text are printed). The long run shrinks.
# derandomize: the README's test command (CI) sees the same 30 problems every run; the long
# run below explores new ones (`pytest -m fuzz`)
@settings(max_examples=30, phases=[Phase.explicit, Phase.reuse, Phase.generate], derandomize=True, **FAST)
@given(problems())
def test_search_is_never_worse_than_a_brute_force(tmp_path, spec):
    check_complete(_finish_speed(spec, tmp_path), spec.K, tmp_path, note=note)


@pytest.mark.fuzz  # 300 random problems, about 6 minutes: run with `pytest -m fuzz`
@settings(max_examples=300, **FAST)
@given(problems())
def test_search_is_never_worse_than_a_brute_force_long(tmp_path, spec):
    check_complete(_finish_speed(spec, tmp_path), spec.K, tmp_path, shifts=400, note=note)


def _recorded(path: Path) -> tuple[str, int]:
    text = path.read_text()
    return text, int(text.split("\n", 1)[0].removeprefix("# K = "))


@pytest.mark.parametrize("path", sorted((DATA / "crossings").glob("*.gait")), ids=lambda p: p.stem)
def test_crossings_mid_stance_check(tmp_path, path):
    """An instant switch where two moving stances cross mid-stance, which the search does not
    try (docs/language.md §8.1): the brute force with those finds it, the checker accepts it,
    and the search's own answer checks too."""
    text, K = _recorded(path)
    aA, aB = _load(text, tmp_path)
    bf = BruteForce(aA, aB, K, families=BruteForce.ALL)
    best = bf.run()
    assert best is not None
    bf.recheck_with_sweep(best)
    assert any(o.start == o.end and o.kind == "pause" and not bf._a_event(i, o.start)
               for i, o in enumerate(best.opts) if o.start is not None), describe(best)
    (tmp_path / "bf.gait").write_text(bf.source(best, "bf", ["pair.gait"]))
    checked = gaitdsl.check([str(tmp_path / "bf.gait")])
    assert not checked.errors and checked.transitions["bf"].ok, [d.message for d in checked.errors]
    found = best_transition(aA, aB, max_cycles=K)
    checked = recheck(transition_source(found, "A_to_B", ["pair.gait"]), tmp_path / "A_to_B.gait")
    assert not checked.errors and checked.transitions["A_to_B"].ok


@pytest.mark.parametrize("path", sorted(DATA.glob("*.gait")), ids=lambda p: p.stem)
def test_recorded_problems(tmp_path, path):
    """Problems where the search was once worse than the brute force (the first line says K)."""
    text, K = _recorded(path)
    assert check_complete(text, K, tmp_path) == "compared"
