"""Validity rules (SPEC §3.4) and the exact static stability margin.

A stance set is a bitmask (bit i = leg i in leg order). Rules are evaluated exactly:
stance counts are integers, and `margin` comparisons are decided on the *squared* signed
distance, a rational number, so no rounding can flip a verdict.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Union

Point = tuple[Fraction, Fraction]


@dataclass(frozen=True)
class Always:
    pass


@dataclass(frozen=True)
class AllOf:
    items: tuple["Rule", ...]


@dataclass(frozen=True)
class AnyOf:
    items: tuple["Rule", ...]


@dataclass(frozen=True)
class Not:
    inner: "Rule"


@dataclass(frozen=True)
class Compare:
    quantity: str  # "stance" | "margin"
    op: str
    threshold: Fraction  # legs, or metres for margin
    group: str | None = None
    group_mask: int | None = None


Rule = Union[Always, AllOf, AnyOf, Not, Compare]

DEFAULT_RULE = Compare("stance", ">=", Fraction(3))

_OPS: dict[str, Callable[[Fraction, Fraction], bool]] = {
    ">=": lambda a, b: a >= b,
    ">": lambda a, b: a > b,
    "<=": lambda a, b: a <= b,
    "<": lambda a, b: a < b,
    "==": lambda a, b: a == b,
}
_NEGATED = {">=": "<", ">": "<=", "<=": ">", "<": ">=", "==": "!="}


def _fmt(x: Fraction) -> str:
    if x.denominator == 1:
        return str(x.numerator)
    f = float(x)
    return repr(round(f, 12)) if abs(f) >= 1e-4 else repr(f)


def rule_text(rule: Rule, top: bool = True, number: Callable[[Fraction], str] | None = None) -> str:
    """Canonical text of a rule, as written in a `.gait` file (`number` formats thresholds:
    by default rounded for reading; `transition.exact_text` writes them exactly)."""
    fmt = number or _fmt
    if isinstance(rule, Always):
        return "always"
    if isinstance(rule, Compare):
        q = rule.quantity + (f"({rule.group})" if rule.group else "")
        unit = " m" if rule.quantity == "margin" else ""
        return f"{q} {rule.op} {fmt(rule.threshold)}{unit}"
    if isinstance(rule, Not):
        return "not " + rule_text(rule.inner, top=False, number=number)
    joiner = " and " if isinstance(rule, AllOf) else " or "
    s = joiner.join(rule_text(r, top=False, number=number) for r in rule.items)
    return s if top else f"({s})"


def uses_margin(rule: Rule) -> bool:
    if isinstance(rule, Compare):
        return rule.quantity == "margin"
    if isinstance(rule, Not):
        return uses_margin(rule.inner)
    if isinstance(rule, (AllOf, AnyOf)):
        return any(uses_margin(r) for r in rule.items)
    return False


# ----------------------------------------------------------------- exact margin

def _cross(o: Point, a: Point, b: Point) -> Fraction:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def convex_hull(points: list[Point]) -> list[Point]:
    """Andrew's monotone chain in exact arithmetic; counter-clockwise, no collinear points."""
    pts = sorted(set(points))
    if len(pts) <= 2:
        return pts
    lower: list[Point] = []
    for p in pts:
        while len(lower) >= 2 and _cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[Point] = []
    for p in reversed(pts):
        while len(upper) >= 2 and _cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def _dist2_to_segment(p: Point, a: Point, b: Point) -> Fraction:
    dx, dy = b[0] - a[0], b[1] - a[1]
    px, py = p[0] - a[0], p[1] - a[1]
    L2 = dx * dx + dy * dy
    if L2 == 0:
        return px * px + py * py
    t = (px * dx + py * dy) / L2
    if t <= 0:
        return px * px + py * py
    if t >= 1:
        qx, qy = p[0] - b[0], p[1] - b[1]
        return qx * qx + qy * qy
    c = px * dy - py * dx
    return c * c / L2


@dataclass(frozen=True)
class Margin:
    """Signed static stability margin, kept exact as sign × sqrt(squared)."""

    sign: int  # +1 inside, 0 on the boundary, -1 outside
    squared: Fraction

    @property
    def value(self) -> float:
        return self.sign * math.sqrt(self.squared)

    def compare(self, op: str, t: Fraction) -> bool:
        # compare sign*sqrt(D) with t exactly: map both to "signed squares"
        lhs = self.sign * self.squared
        rhs = (1 if t > 0 else -1 if t < 0 else 0) * t * t
        return _OPS[op](lhs, rhs)


def support_margin(feet: list[Point], com: Point) -> Margin | None:
    """SPEC §3.4 margin of `com` w.r.t. the hull of `feet`; None with no foot down."""
    if not feet:
        return None
    hull = convex_hull(feet)
    if len(hull) == 1:
        dx, dy = com[0] - hull[0][0], com[1] - hull[0][1]
        d2 = dx * dx + dy * dy
        return Margin(-1 if d2 else 0, d2)
    if len(hull) == 2:
        d2 = _dist2_to_segment(com, hull[0], hull[1])
        return Margin(-1 if d2 else 0, d2)
    inside = all(_cross(hull[i], hull[(i + 1) % len(hull)], com) > 0 for i in range(len(hull)))
    if inside:
        best: Fraction | None = None
        for i in range(len(hull)):
            a, b = hull[i], hull[(i + 1) % len(hull)]
            dx, dy = b[0] - a[0], b[1] - a[1]
            c = _cross(a, b, com)
            d2 = c * c / (dx * dx + dy * dy)
            best = d2 if best is None or d2 < best else best
        assert best is not None  # (a hull of three or more points has edges)
        return Margin(1, best)
    d2 = min(_dist2_to_segment(com, hull[i], hull[(i + 1) % len(hull)]) for i in range(len(hull)))
    return Margin(-1 if d2 else 0, d2)


# ----------------------------------------------------------------- evaluation

# margins are exact and costly (rational hulls); every Evaluator of one robot geometry
# shares them: checking a folder of transitions evaluates the same stance sets again and again
_MARGINS: dict[tuple[tuple[Point | None, ...], Point], dict[int, Margin | None]] = {}


@dataclass
class Evaluator:
    """Evaluates one rule on stance masks of one robot, caching margins per mask."""

    rule: Rule
    positions: tuple[Point | None, ...]
    com: Point
    _margins: dict[int, Margin | None] = field(init=False)  # this geometry's entry of _MARGINS

    def __post_init__(self) -> None:
        self._margins = _MARGINS.setdefault((self.positions, self.com), {})

    def margin(self, mask: int) -> Margin | None:
        if mask not in self._margins:
            feet = [p for i, p in enumerate(self.positions) if mask >> i & 1 and p is not None]
            self._margins[mask] = support_margin(feet, self.com)
        return self._margins[mask]

    def holds(self, mask: int, rule: Rule | None = None) -> bool:
        r = self.rule if rule is None else rule
        if isinstance(r, Always):
            return True
        if isinstance(r, Compare):
            if r.quantity == "stance":
                m = mask if r.group_mask is None else mask & r.group_mask
                return _OPS[r.op](Fraction(m.bit_count()), r.threshold)
            mg = self.margin(mask)
            return mg is not None and mg.compare(r.op, r.threshold)
        if isinstance(r, Not):
            return not self.holds(mask, r.inner)
        if isinstance(r, AllOf):
            return all(self.holds(mask, x) for x in r.items)
        return any(self.holds(mask, x) for x in r.items)

    def explain(self, mask: int, rule: Rule | None = None) -> str:
        """Why `rule` fails for `mask`, in words (only called when it fails)."""
        r = self.rule if rule is None else rule
        if isinstance(r, Compare):
            if r.quantity == "stance":
                m = mask if r.group_mask is None else mask & r.group_mask
                q = "stance" + (f"({r.group})" if r.group else "")
                return f"{q} {m.bit_count()} {_NEGATED[r.op]} {_fmt(r.threshold)}"
            mg = self.margin(mask)
            if mg is None:
                return "margin undefined: no foot down"
            return f"margin {mg.value:.4g} m {_NEGATED[r.op]} {_fmt(r.threshold)} m"
        if isinstance(r, Not):
            return f"not ({rule_text(r.inner)}) fails: it holds"
        if isinstance(r, AllOf):
            return "; ".join(self.explain(mask, x) for x in r.items if not self.holds(mask, x))
        if isinstance(r, AnyOf):
            return " and ".join(self.explain(mask, x) for x in r.items)
        return "fails"  # pragma: no cover - Always never fails
