"""Robots: a `robot` block → a model `Robot` (legs, joints, groups, com, rule, pauses)."""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

from .. import ast, codes
from .. import rules as R
from ..errors import Collector, Span
from ..model import Joint, Leg, Robot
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
                 rule_span=parts.valid.span if parts.valid else None, stance_pause_allowed=bool(parts.pause))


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
