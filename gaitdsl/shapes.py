"""Joint trajectories as functions of a leg's local phase u ∈ [0, 1) (SPEC §3.3).

Every shape becomes a periodic piecewise cubic in u: θ(u) = r(u) + k·u with k = 2π for a
rotary joint (one revolution per cycle) and 0 for a limited one, r periodic. A segment j
covers [uⱼ, uⱼ₊₁) and stores r(uⱼ + t) = a + b t + c t² + d t³. Buehler clocks and linear
keyframes have c = d = 0; cubic keyframes are a periodic spline. Derivatives are exact
(the polynomial's), so tables hold true velocities, not finite differences.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from . import codes
from .model import Joint, Shape, Step

TWO_PI = 2 * math.pi
CLOSE_TOL = 1e-9  # rad; keyframes given at both ends of a seam must agree this well


class ShapeProblem(Exception):
    """A shape that cannot be built for a leg; `code` is the diagnostic code."""

    def __init__(self, code: str, message: str, hint: str | None = None):
        super().__init__(message)
        self.code, self.message, self.hint = code, message, hint


@dataclass(frozen=True)
class Curve:
    """θ(u) = r(u) + slope·u; arrays have shape [segments]."""

    starts: np.ndarray  # uⱼ, increasing, starts[0] >= 0, all < 1
    widths: np.ndarray  # hⱼ (last one wraps to starts[0] + 1)
    coef: np.ndarray  # [segments, 4]: a, b, c, d
    slope: float  # 2π (rotary) or 0 (limited)
    # lookup tables derived from the above in __post_init__ (not compared, not shown)
    _linear: bool = field(init=False, repr=False, compare=False)
    _tables: tuple[np.ndarray, ...] = field(init=False, repr=False, compare=False)
    _b0: np.ndarray = field(init=False, repr=False, compare=False)
    _starts: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # Per-segment lookup rows for `evaluate`, built once: gathering from 1-D tables with
        # np.take is several times faster than fancy-indexing columns of `coef` per call.
        coef = np.asarray(self.coef, dtype=float)
        linear = bool(np.all(coef[:, 2:] == 0) and not np.any(np.signbit(coef[:, 2:])))
        object.__setattr__(self, "_linear", linear)
        object.__setattr__(self, "_tables", tuple(np.ascontiguousarray(coef[:, i]) for i in range(4)))
        # b + 0.0 is what the cubic form's inner term reduces to when c = d = 0 (it only
        # turns -0.0 into 0.0), so the linear fast path gives bit-identical results.
        object.__setattr__(self, "_b0", np.ascontiguousarray(coef[:, 1] + 0.0))
        object.__setattr__(self, "_starts", np.ascontiguousarray(self.starts, dtype=float))

    def evaluate(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position θ(u) (rad) and dθ/du (rad per cycle) for u in [0, 1)."""
        starts = self._starts
        seg = np.searchsorted(starts, u, side="right") - 1
        # seg = -1 (u before the first knot) is the last segment, entered one cycle early;
        # np.take's mode="wrap" maps -1 to it
        t = u - np.take(starts, seg, mode="wrap")
        t += seg < 0
        a = np.take(self._tables[0], seg, mode="wrap")
        # r is periodic, so on the wrapped segment r(u) = r(u + 1); θ(u) = r(u) + slope·u
        if self._linear:
            b = np.take(self._b0, seg, mode="wrap")
            pos = a + t * b + self.slope * u
            vel = b + self.slope
            return pos, vel
        b, c, d = (np.take(self._tables[i], seg, mode="wrap") for i in (1, 2, 3))
        pos = a + t * (b + t * (c + t * d)) + self.slope * u
        vel = b + t * (2 * c + 3 * d * t) + self.slope
        return pos, vel

    def _extrema(self, derivative_of_position: bool) -> tuple[float, float]:
        lo, hi = math.inf, -math.inf
        for (a, b, c, d), h in zip(self.coef, self.widths, strict=True):
            if derivative_of_position:
                # speed b + 2ct + 3dt² + slope; extreme at ends or at t = -c / (3d)
                ts = [0.0, float(h)]
                if d != 0:
                    ts.append(-c / (3 * d))
                f = [b + 2 * c * t + 3 * d * t * t + self.slope for t in ts if 0 <= t <= h]
            else:
                ts = [0.0, float(h)]
                if d != 0:
                    disc = 4 * c * c - 12 * d * b
                    if disc >= 0:
                        r = math.sqrt(disc)
                        ts += [(-2 * c + r) / (6 * d), (-2 * c - r) / (6 * d)]
                elif c != 0:
                    ts.append(-b / (2 * c))
                f = [a + b * t + c * t * t + d * t ** 3 for t in ts if 0 <= t <= h]
            lo, hi = min(lo, *f), max(hi, *f)
        return lo, hi

    def max_rate(self) -> float:
        """max |dθ/du| in rad per cycle (multiply by f for rad/s)."""
        lo, hi = self._extrema(True)
        return max(abs(lo), abs(hi))

    def angle_range(self) -> tuple[float, float]:
        """min and max of θ over a cycle (limited joints, where slope = 0)."""
        return self._extrema(False)


def _linear(us: list[float], rs: list[float], slope: float) -> Curve:
    starts = np.array(us, dtype=float)
    widths = np.diff(np.append(starts, starts[0] + 1.0))
    nxt = rs[1:] + rs[:1]
    coef = np.zeros((len(us), 4))
    coef[:, 0] = rs
    coef[:, 1] = (np.array(nxt) - np.array(rs)) / widths
    return Curve(starts, widths, coef, slope)


def _cubic(us: list[float], rs: list[float], slope: float) -> Curve:
    n = len(us)
    starts = np.array(us, dtype=float)
    h = np.diff(np.append(starts, starts[0] + 1.0))
    r = np.array(rs, dtype=float)
    if n == 1:
        coef = np.array([[r[0], 0.0, 0.0, 0.0]])
        return Curve(starts, h, coef, slope)
    A = np.zeros((n, n))
    rhs = np.zeros(n)
    for j in range(n):
        jm, jp = (j - 1) % n, (j + 1) % n
        A[j, jm] += h[jm]
        A[j, j] += 2 * (h[jm] + h[j])
        A[j, jp] += h[j]
        rhs[j] = 6 * ((r[jp] - r[j]) / h[j] - (r[j] - r[jm]) / h[jm])
    M = np.linalg.solve(A, rhs)
    Mn = np.roll(M, -1)
    rn = np.roll(r, -1)
    coef = np.column_stack([
        r,
        (rn - r) / h - h * (2 * M + Mn) / 6,
        M / 2,
        (Mn - M) / (6 * h),
    ])
    return Curve(starts, h, coef, slope)


def build_curve(shape: Shape, duty: Fraction, joint: Joint) -> Curve:
    """The curve of `shape` for a leg with duty factor `duty`; raises ShapeProblem."""
    slope = TWO_PI if joint.kind == "rotary" else 0.0
    d = float(duty)
    if shape.kind == "buehler":
        if joint.kind != "rotary":
            raise ShapeProblem(codes.SHAPE_NOT_USABLE, f"buehler() needs a rotary joint; {joint.name!r} is limited",
                               "use keyframes for a limited joint")
        if not 0 < duty < 1:
            raise ShapeProblem(codes.SHAPE_NOT_USABLE, f"buehler() needs 0 < duty < 1, got duty {float(duty):g}",
                               "a clock needs both a stance and a flight part")
        S, C = shape.sweep, shape.center
        assert S is not None and C is not None  # (check gives every buehler() both)
        return _linear([0.0, d], [C - S / 2, C + S / 2 - slope * d], slope)
    knots: dict[float, float] = {}
    closing: float | None = None
    closing_key = "flight 1"
    for part, U, angle in shape.keys:
        if part == "stance":
            if duty == 0:
                continue
            if duty == 1 and U == 1:  # u = 1 is the next cycle's u = 0: it closes the cycle
                closing, closing_key = angle, "stance 1"
                continue
            u = float(U * duty)
        else:
            if duty == 1:
                continue
            if U == 1:
                closing, closing_key = angle, "flight 1"
                continue
            u = float(duty + U * (1 - duty))
        if u in knots and abs(knots[u] - angle) > CLOSE_TOL:
            raise ShapeProblem(codes.BAD_KEYFRAMES, f"the shape jumps at liftoff: stance 1 is {knots[u]:.6g} rad "
                               f"but flight 0 is {angle:.6g} rad",
                               "give the same angle, or only one of the two keyframes")
        knots[u] = angle
    if closing is not None:
        expect = closing - slope
        if 0.0 in knots and abs(knots[0.0] - expect) > CLOSE_TOL:
            what = "one revolution more than stance 0" if slope else "stance 0"
            raise ShapeProblem(codes.BAD_KEYFRAMES, f"the shape does not close: {closing_key} is {closing:.6g} rad, "
                               f"but it must equal {what} ({knots[0.0] + slope:.6g} rad)",
                               "the end of flight joins the start of the next stance")
        knots.setdefault(0.0, expect)
    if not knots:
        raise ShapeProblem(codes.BAD_KEYFRAMES, "keyframes give no point for this leg",
                           "add at least one `stance U: ANGLE` or `flight U: ANGLE`")
    us = sorted(knots)
    rs = [knots[u] - slope * u for u in us]
    return (_linear if shape.kind == "linear" else _cubic)(us, rs, slope)


def build_leg_curve(shape: Shape, steps: tuple[Step, ...], joint: Joint) -> Curve:
    """The curve of `shape` for a leg whose cycle is `steps` (`Gait.steps`), over the leg's
    local phase u = φ − (first step's start) mod 1; raises ShapeProblem.

    One step (an offset/duty leg) is `build_curve` with its duty. With several stance
    windows the shape plays once per step: its stance part stretched over the step's window,
    its flight part over the flight to the next window (each step is `build_curve` with that
    step's own duty, rescaled in time), and a rotary joint turns once per step."""
    if len(steps) == 1:
        return build_curve(shape, steps[0].stance, joint)
    k = len(steps)
    slope = TWO_PI * k if joint.kind == "rotary" else 0.0
    one = TWO_PI if joint.kind == "rotary" else 0.0
    origin = steps[0].start
    starts: list[float] = []
    rows: list[tuple[float, float, float, float]] = []
    joins: list[tuple[float, float]] = []  # each step's angle at its touchdown and at its end
    for n, st in enumerate(steps):
        c = build_curve(shape, st.duty, joint)
        a0 = float((st.start - origin) % 1)
        big_l = float(st.length)
        u_starts, coef = _from_zero(c)
        ends = c.evaluate(np.array([0.0, np.nextafter(1.0, 0.0)]))[0]
        joins.append((float(ends[0]) + one * n, float(ends[1]) + one * n))
        for u0, (a, b, cc, d) in zip(u_starts, coef, strict=True):
            # θ = r_c(u0 + t) + one·(u0 + t) + one·n over step-local t = t′ / L; as a piece
            # of the leg's curve: r(u′) = θ − slope·u′ at u′ = a0 + L·u0 + t′
            at = a0 + big_l * float(u0)
            starts.append(at)
            rows.append((a + one * float(u0) + one * n - slope * at,
                         (b + one) / big_l - slope, cc / big_l ** 2, d / big_l ** 3))
    for n in range(k):
        end, nxt = joins[n][1], joins[(n + 1) % k][0] + (slope if n == k - 1 else 0.0)
        if abs(end - nxt) > CLOSE_TOL * 1e3 + 1e-9 * abs(end):
            raise ShapeProblem(codes.BAD_KEYFRAMES, f"the shape does not join between stance windows: it ends one "
                               f"step at {end:.6g} rad and starts the next at {nxt:.6g} rad (the windows have "
                               "different duties, and the angle at touchdown depends on the duty)",
                               "give a `stance 0` keyframe, so that every step starts at the same angle")
    order = np.argsort(starts, kind="stable")
    st_arr = np.array(starts)[order]
    # widths up to the next knot (the last wraps), so float rounding cannot open gaps
    w_arr = np.diff(np.append(st_arr, st_arr[0] + 1.0))
    return Curve(st_arr, w_arr, np.array(rows)[order], slope)


def _from_zero(c: Curve) -> tuple[list[float], list[tuple[float, float, float, float]]]:
    """The curve's segments with the first starting at u = 0: a last segment that wraps
    past u = 1 is split, its wrapped part moved to the front (r is periodic)."""
    starts = [float(x) for x in c.starts]
    coef = [(float(a), float(b), float(cc), float(d)) for a, b, cc, d in c.coef]
    if starts[0] <= 0.0:
        return starts, coef
    a, b, cc, d = coef[-1]
    t0 = 1.0 - starts[-1]  # the wrapped part starts this far into the last segment
    shifted = (a + b * t0 + cc * t0 ** 2 + d * t0 ** 3, b + 2 * cc * t0 + 3 * d * t0 ** 2, cc + 3 * d * t0, d)
    return [0.0] + starts, [shifted] + coef
