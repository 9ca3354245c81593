"""Units: numbers as written → SI (exact Fractions, floats for angles), with G301–G304."""

from __future__ import annotations

import math
from fractions import Fraction

from .. import ast, codes
from ..errors import Collector

LENGTH = {"m": Fraction(1), "cm": Fraction(1, 100), "mm": Fraction(1, 1000)}
TIME = {"s": Fraction(1), "ms": Fraction(1, 1000)}
FREQUENCY = {"Hz": Fraction(1)}
ANGLE = {"rad": 1.0, "deg": math.pi / 180}
SPEED = {"rad/s": 1.0, "deg/s": math.pi / 180}
KINDS: dict[str, dict[str, Fraction] | dict[str, float]] = {
    "length": LENGTH, "time": TIME, "frequency": FREQUENCY, "angle": ANGLE, "speed": SPEED}
EXAMPLE_UNIT = {"length": "m", "time": "s", "frequency": "Hz", "angle": "deg or rad", "speed": "rad/s"}


def convert(col: Collector, v: ast.Values, kind: str | None, what: str) -> list | None:
    """Numbers of `v` in SI (Fractions, or floats for angles); None after an error."""
    if kind is None:
        if v.unit is not None:
            col.add(codes.UNEXPECTED_UNIT, f"{what} takes no unit, but `{v.unit.name}` was given", v.unit.span,
                    f"write the {what} as a plain number")
            return None
        return [n.value for n in v.nums]
    table = KINDS[kind]
    if v.unit is None:
        col.add(codes.MISSING_UNIT, f"{what} needs a unit ({kind})", v.span,
                f"add a unit after the value(s), e.g. `{v.nums[-1].text} {EXAMPLE_UNIT[kind].split()[0]}`")
        return None
    if v.unit.name not in table:
        col.add(codes.WRONG_UNIT, f"`{v.unit.name}` is not a unit of {kind} (for {what})", v.unit.span,
                f"{kind} units: " + ", ".join(table))
        return None
    scale = table[v.unit.name]
    if isinstance(scale, float):
        return [float(n.value) * scale for n in v.nums]
    return [n.value * scale for n in v.nums]


def one(col: Collector, v: ast.Values, kind: str | None, what: str):
    """The single number of `v` in SI; None after an error (G301 for several)."""
    vals = convert(col, v, kind, what)
    if vals is None:
        return None
    if len(vals) != 1:
        col.add(codes.WRONG_VALUE_COUNT, f"{what} takes one value, got {len(vals)}", v.span,
                f"write a single value, e.g. `{v.nums[0].text}" + (f" {v.unit.name}`" if v.unit else "`"))
        return None
    return vals[0]


def one_num(col: Collector, num: ast.Num, unit: ast.Unit | None, span, kind: str, what: str):
    """`one` for a single number written with its own unit (switch times, shape arguments)."""
    return one(col, ast.Values((num,), unit, span), kind, what)


def point(col: Collector, p: ast.Point, what: str) -> tuple[Fraction, Fraction] | None:
    """An `(x, y) m` position in metres; None after an error."""
    vals = convert(col, ast.Values((p.x, p.y), p.unit, p.span), "length", what)
    return (vals[0], vals[1]) if vals else None


def unit_hint(bad: list[ast.Keyframe], lo: float, hi: float, rng: str) -> str:
    """For G311: when every out-of-range keyframe would be in range in the other angle unit,
    the unit is the slip; otherwise the angles themselves are."""
    other = {"rad": "deg", "deg": "rad"}
    fixed = []
    for k in bad:
        assert k.unit is not None  # (an angle without a unit stopped earlier: G302)
        alt = other[k.unit.name]
        if not lo - 1e-12 <= float(k.angle.value) * ANGLE[alt] <= hi + 1e-12:
            break
        fixed.append(f"`{k.part} {k.at.text}: {k.angle.text} {alt}`")
    else:
        k = bad[0]
        assert k.unit is not None
        ang = float(k.angle.value) * ANGLE[k.unit.name]
        said = f"{math.degrees(ang):.4g}°" if k.unit.name == "rad" else f"{ang:.4g} rad"
        return (f"did you mean {', '.join(fixed[:3])}{' …' if len(fixed) > 3 else ''}? "
                f"`{k.angle.text} {k.unit.name}` is {said}")
    return f"the keyframe angles themselves leave the joint's range: keep each within {rng}"
