"""Robots: a `robot` block → a model `Robot` (legs, joints, groups, com, rule, pauses)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

from .. import ast, codes
from .. import rules as R
from ..errors import Collector, Span
from ..model import Joint, Leg, Robot, SimGeometry
from .context import Context
from .names import did_you_mean
from .rules import RuleScope, rule
from .units import one, point

MAX_LEGS = 64


@dataclass
class _Parts:
    """A robot block's items as they are read, in order."""

    name: str
    legs: list[Leg] = field(default_factory=list)
    ids: dict[str, ast.Name] = field(default_factory=dict)
    joints: list[Joint] = field(default_factory=list)
    groups: dict[str, int] = field(default_factory=dict)
    com: tuple[Fraction, Fraction] | None = None
    valid: ast.ValidDecl | None = None
    pause: bool | None = None
    missing_at: list[str] = field(default_factory=list)  # legs without `at (x, y)`
    sim: SimGeometry | None = None
    sim_span: Span | None = None


def robot(ctx: Context, d: ast.RobotDecl) -> Robot | None:
    """The robot `d` declares; None after an error in it."""
    col, n0 = ctx.col, len(ctx.col.errors)
    parts = _Parts(d.name.text)
    for it in d.items:
        _item(col, it, parts)
    _count_legs(col, d.name, len(parts.legs))
    robot_rule: R.Rule = R.DEFAULT_RULE
    if parts.valid is not None:
        robot_rule = rule(col, parts.valid.rule, RuleScope(parts.groups, parts.missing_at)) or R.DEFAULT_RULE
    if len(col.errors) > n0:
        return None
    return Robot(name=d.name.text, source=ctx.display(ctx.out.origin[d.name.text]),
                 span=d.name.span, legs=tuple(parts.legs), joints=tuple(parts.joints),
                 com=parts.com or (Fraction(0), Fraction(0)), groups=tuple(parts.groups.items()), rule=robot_rule,
                 rule_span=parts.valid.span if parts.valid else None, stance_pause_allowed=bool(parts.pause),
                 sim=parts.sim)


def _item(col: Collector, it, parts: _Parts) -> None:
    """Read one item of the robot block into `parts`."""
    match it:
        case ast.LegDecl():
            _leg(col, it, parts)
        case ast.JointDecl():
            _joint(col, it, parts)
        case ast.ComDecl():
            if parts.com is not None:  # (not after a first `com` that did not check)
                col.add(codes.SET_TWICE, "com is set twice", it.span, "remove one of the two `com at` lines")
            parts.com = point(col, it.at, "com")
        case ast.GroupDecl():
            _group(col, it, parts)
        case ast.ValidDecl():
            if parts.valid is not None:
                col.add(codes.SET_TWICE, "`valid when` is set twice", it.span, "combine the rules with `and`")
            parts.valid = it
        case ast.SimDecl():
            if parts.sim_span is not None:
                col.add(codes.SET_TWICE, f"the sim block is written twice (first at line {parts.sim_span.line})",
                        it.span, "put all the sim entries in one `sim { … }` block")
            else:
                parts.sim, parts.sim_span = _sim(col, it), it.span
        case ast.PauseDecl():
            if parts.pause is not None:
                col.add(codes.SET_TWICE, "`stance pause` is set twice", it.span, "keep one `stance pause` line")
            parts.pause = it.allowed


def _count_legs(col: Collector, name: ast.Name, n: int) -> None:
    if not n:
        col.add(codes.MISSING_SETTING, f"robot {name.text!r} has no legs", name.span, "add `leg 1`, `leg 2`, …")
    if n > MAX_LEGS:
        col.add(codes.TOO_MANY_LEGS, f"robot {name.text!r} has {n} legs; the limit is {MAX_LEGS}", name.span,
                "stance sets are bit masks of at most 64 legs")


def _leg(col: Collector, it: ast.LegDecl, parts: _Parts) -> None:
    if it.id.text in parts.ids:
        first: Span = parts.ids[it.id.text].span
        col.add(codes.DUPLICATE_ROBOT_PART, f"leg {it.id.text!r} is declared twice in robot {parts.name!r} "
                f"(first at line {first.line})", it.id.span,
                "leg ids are compared as written; give each leg its own id")
        return
    parts.ids[it.id.text] = it.id
    pos = None
    if it.at is not None:
        pos = point(col, it.at, f"position of leg {it.id.text}")
    else:
        parts.missing_at.append(it.id.text)
    parts.legs.append(Leg(id=it.id.text, label=it.label, position=pos))


def _joint(col: Collector, it: ast.JointDecl, parts: _Parts) -> None:
    if any(j.name == it.name.text for j in parts.joints):
        col.add(codes.DUPLICATE_ROBOT_PART, f"joint {it.name.text!r} is declared twice in robot {parts.name!r}",
                it.name.span, "one `joint` line per joint; it applies to every leg")
        return
    lo = hi = speed = None
    if it.kind == "limited":
        assert it.lo is not None and it.hi is not None  # (the grammar writes both for `limited`)
        lo = one(col, it.lo, "angle", "joint limit")
        hi = one(col, it.hi, "angle", "joint limit")
        if lo is not None and hi is not None and not lo < hi:
            col.add(codes.BAD_SHAPE_PARAMETER,
                    f"joint limits must be increasing, got ({lo:.6g}, {hi:.6g}) rad", it.span,
                    "write limited(LOW, HIGH) with LOW < HIGH")
    if it.max_speed is not None:
        speed = one(col, it.max_speed, "speed", "max speed")
        if speed is not None and speed <= 0:
            col.add(codes.BAD_SHAPE_PARAMETER, "max speed must be positive", it.max_speed.span,
                    "omit `max speed` for a joint without a limit")
    parts.joints.append(Joint(name=it.name.text, kind=it.kind, lower=lo, upper=hi, max_speed=speed))


def _group(col: Collector, it: ast.GroupDecl, parts: _Parts) -> None:
    if it.name.text in parts.groups:
        col.add(codes.DUPLICATE_ROBOT_PART, f"group {it.name.text!r} is declared twice in robot {parts.name!r}",
                it.name.span, "list all of the group's legs on one `group` line")
        return
    mask = 0
    listed: set[str] = set()
    ids = list(parts.ids)
    for leg in it.legs:
        if leg.text in listed:
            col.add(codes.DUPLICATE_ROBOT_PART, f"leg {leg.text!r} is listed twice in group {it.name.text!r}", leg.span,
                    "list each leg once")
            continue
        listed.add(leg.text)
        if leg.text not in parts.ids:
            col.add(codes.UNKNOWN_LEG, f"unknown leg {leg.text!r} in group {it.name.text!r}", leg.span,
                    did_you_mean(leg.text, ids, "legs: "))
        else:
            mask |= 1 << ids.index(leg.text)
    parts.groups[it.name.text] = mask


# The sim block's entries: (part, property) -> (unit kind, SimGeometry field, lowest, highest, lowest allowed).
# A kind of None takes a plain number; "mass" takes kg.
_SIM_NUMBERS: dict[tuple[str, str], tuple[str | None, str, float, float, bool]] = {
    ("body", "mass"): ("mass", "body_mass_kg", 0.0, 1e4, False),
    ("hip", "mass"): ("mass", "hip_mass_kg", 0.0, 1e3, True),
    ("thigh", "length"): ("length", "thigh_length_m", 0.0, 10.0, False),
    ("thigh", "mass"): ("mass", "thigh_mass_kg", 0.0, 1e3, False),
    ("thigh", "pitch"): ("angle", "thigh_pitch_rad", -math.pi / 2, math.pi / 2, False),
    ("shank", "length"): ("length", "shank_length_m", 0.0, 10.0, False),
    ("shank", "mass"): ("mass", "shank_mass_kg", 0.0, 1e3, False),
    ("foot", "radius"): ("length", "foot_radius_m", 0.0, 1.0, False),
    ("foot", "friction"): (None, "foot_friction", 0.0, 10.0, False),
}
KNEE_LAYOUTS = ("inward", "outward", "backward", "forward")
_SIM_UNITS = {"mass": "kg", "length": "m", "angle": "deg", None: ""}


def _sim(col: Collector, d: ast.SimDecl) -> SimGeometry | None:
    """The geometry a `sim { … }` block declares over the defaults; None after an error in it."""
    n0 = len(col.errors)
    values: dict[str, object] = {}
    seen: dict[str, ast.SimEntry] = {}
    for e in d.entries:
        key = f"{e.part.text} {e.prop.text}" if e.part.text != "knees" else "knees"
        if key in seen:
            col.add(codes.SET_TWICE, f"`{key}` is set twice in the sim block (first at line {seen[key].span.line})",
                    e.span, "keep one of the two lines")
            continue
        seen[key] = e
        if e.part.text == "knees":
            _sim_knees(col, e, values)
            continue
        spec = _SIM_NUMBERS.get((e.part.text, e.prop.text))
        if spec is None:
            _unknown_sim_entry(col, e)
            continue
        kind, name, lo, hi, closed = spec
        if e.value is None:
            col.add(codes.SIM_VALUE_MISSING, f"`{key}` needs a value", e.span,
                    f"write e.g. `{e.part.text} ({e.prop.text} {_example(kind)})`")
            continue
        v = _sim_mass(col, e.value, key) if kind == "mass" else one(col, e.value, kind, key)
        if v is None:
            continue
        v = float(v)
        if not ((lo <= v if closed else lo < v) and v <= hi):
            col.add(codes.SIM_VALUE_OUT_OF_RANGE, f"`{key}` is {e.value.nums[0].text}"
                    + (f" {e.value.unit.name}" if e.value.unit else "")
                    + f"; it must be {'at least' if closed else 'more than'} {_shown(lo, kind)} and at most "
                    f"{_shown(hi, kind)}", e.value.span, _range_hint(key, kind))
            continue
        values[name] = v
    if len(col.errors) > n0:
        return None
    g = SimGeometry(**values, declared=frozenset(seen))  # type: ignore[arg-type]
    if not g.foot_radius_m < g.shank_length_m / 2:
        at = seen.get("foot radius") or seen.get("shank length")
        assert at is not None  # (the defaults fit together)
        col.add(codes.SIM_GEOMETRY_INCONSISTENT,
                f"the foot's radius ({g.foot_radius_m:.4g} m) is not smaller than half the shank "
                f"({g.shank_length_m:.4g} m)", at.span,
                "the foot is a sphere at the shank's end: make its radius smaller than half the shank's length")
        return None
    return g


def _sim_knees(col: Collector, e: ast.SimEntry, values: dict[str, object]) -> None:
    if e.prop.text not in KNEE_LAYOUTS:
        col.add(codes.UNKNOWN_SIM_ENTRY, f"unknown knee layout `{e.prop.text}`", e.prop.span,
                did_you_mean(e.prop.text, list(KNEE_LAYOUTS), "layouts: ") or "")
    elif e.value is not None:
        col.add(codes.SIM_VALUE_MISSING, "`knees` takes a layout word, not a number", e.value.span,
                f"write `knees {e.prop.text}`")
    else:
        values["knees"] = e.prop.text


def _unknown_sim_entry(col: Collector, e: ast.SimEntry) -> None:
    parts = sorted({p for p, _ in _SIM_NUMBERS} | {"knees"})
    if e.part.text not in parts:
        col.add(codes.UNKNOWN_SIM_ENTRY, f"unknown part `{e.part.text}` in the sim block", e.part.span,
                did_you_mean(e.part.text, parts, "parts: ") or "")
        return
    props = [p for (part, p) in _SIM_NUMBERS if part == e.part.text]
    col.add(codes.UNKNOWN_SIM_ENTRY, f"the {e.part.text} has no `{e.prop.text}` in the sim block", e.prop.span,
            did_you_mean(e.prop.text, props, f"the {e.part.text}'s entries: ") or "")


def _sim_mass(col: Collector, v: ast.Values, what: str) -> float | None:
    """A mass in kg (the only mass unit)."""
    if v.unit is None:
        col.add(codes.MISSING_UNIT, f"{what} needs a unit (mass)", v.span, f"add the unit: `{v.nums[0].text} kg`")
        return None
    if v.unit.name != "kg":
        col.add(codes.WRONG_UNIT, f"`{v.unit.name}` is not a unit of mass (for {what})", v.unit.span,
                "mass units: kg")
        return None
    return float(v.nums[0].value)


def _example(kind: str | None) -> str:
    return {"mass": "1 kg", "length": "0.2 m", "angle": "30 deg", None: "0.8"}[kind]


def _shown(x: float, kind: str | None) -> str:
    if kind == "angle":
        return f"{math.degrees(x):g} deg"
    return f"{x:g}" + (f" {_SIM_UNITS[kind]}" if _SIM_UNITS[kind] else "")


def _range_hint(key: str, kind: str | None) -> str:
    if kind == "angle":
        return "the thigh's pitch at hip angle 0 is measured from vertical, toward the knee's side"
    if key == "hip mass":
        return "the hip's mass may be 0 (then it is counted in the body's)"
    if key == "foot friction":
        return "a Coulomb friction coefficient, about 0.5-1.0 on most floors"
    return f"give the {key.split()[0]}'s {key.split()[1]} as a positive number in {_SIM_UNITS[kind]}"
