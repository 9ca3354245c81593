"""Transitions: a `transition` block → a model `Transition`: the two gaits and phases, the
target period, the end, one switch per leg, and the rule. Whether it works in time is
`gaitdsl.timeline`'s."""

from __future__ import annotations

from dataclasses import dataclass

from .. import ast, codes
from ..errors import Collector
from ..model import Gait, LegSwitch, Robot, Transition
from .context import Context
from .names import did_you_mean, gait_ref, robot_ref
from .rules import override
from .units import one, one_num

# The lines a transition needs once each, with the G411 hint when one is missing.
REQUIRED = {"from": "add `from GAIT at PHASE`", "to": "add `to GAIT at PHASE`",
            "target period": "add `target period T s` (the period the target gait runs at)",
            "end": "add `end T s` (at or after the last switch)"}


# The parser gives `from`/`to` lines as (gait Name, phase Num, Span) and `target period`/
# `end` lines as (Values, Span); these are the only places that read them by position.
def transition(ctx: Context, d: ast.TransitionDecl) -> Transition | None:
    """The transition `d` declares; None after an error in it (or in its robot or gaits)."""
    col, n0 = ctx.col, len(ctx.col.errors)
    key = ctx.out.origin[d.name.text]
    robot = robot_ref(ctx, d.robot, key)
    if robot is None:
        return None
    lines = _lines(col, d)
    source, target = (_gait(ctx, line, robot, key) for line in (lines.source, lines.target))
    tper = end = None
    if lines.target_period is not None:
        tper = _target_period(col, lines.target_period.value)
    if lines.end is not None:
        end = one(col, lines.end.value, "time", "end")
    switches = _switches(col, d, robot)
    rule, rule_span = override(col, d.rules, robot)
    if len(col.errors) > n0 or None in (source, target, tper, end):
        return None
    # (no error: every line and value was found)
    assert lines.source is not None and lines.target is not None and source is not None and target is not None
    assert tper is not None and end is not None
    return Transition(name=d.name.text, source=ctx.display(key), span=d.name.span, robot=robot,
                      source_gait=source, target_gait=target,
                      source_phase=lines.source.phase.value, target_phase=lines.target.phase.value,
                      target_period=tper, switches=tuple(switches[i] for i in range(len(robot.legs))),
                      end=end, rule=rule, rule_span=rule_span)


@dataclass(frozen=True)
class _Lines:
    """The first of each required line of a transition (None when missing)."""

    source: ast.GaitAt | None
    target: ast.GaitAt | None
    target_period: ast.ValuesAt | None
    end: ast.ValuesAt | None


def _lines(col: Collector, d: ast.TransitionDecl) -> _Lines:
    """The first of each required line (None when missing: G411); G306 for the others."""
    for label, items in (("from", d.source), ("to", d.target), ("target period", d.target_period), ("end", d.end)):
        if not items:
            col.add(codes.MISSING_TRANSITION_SETTING,
                    f"transition {d.name.text!r} has no `{label}` line", d.name.span, REQUIRED[label])
        for extra in items[1:]:
            col.add(codes.SET_TWICE, f"`{label}` is set twice", extra.span, "remove one of the two lines")
    return _Lines(d.source[0] if d.source else None, d.target[0] if d.target else None,
                  d.target_period[0] if d.target_period else None, d.end[0] if d.end else None)


def _gait(ctx: Context, line: ast.GaitAt | None, robot: Robot, key: str) -> Gait | None:
    """The gait of a `from` or `to` line, which must be on the transition's robot (G408)."""
    if line is None:
        return None
    name = line.gait
    g = gait_ref(ctx, name, key)
    if g is not None and g.robot.name != robot.name:
        ctx.col.add(codes.DIFFERENT_ROBOTS,
                    f"gait {g.name!r} is on robot {g.robot.name!r}, not {robot.name!r}", name.span,
                    "a transition joins two gaits of the same robot")
        return None
    return g


def _target_period(col: Collector, v: ast.Values):
    tper = one(col, v, "time", "target period")
    if tper is not None and tper <= 0:
        col.add(codes.NON_POSITIVE_PERIOD, "target period must be positive", v.span, "write e.g. `target period 0.8 s`")
    return tper


def _switches(col: Collector, d: ast.TransitionDecl, robot: Robot) -> dict[int, LegSwitch]:
    """Leg index -> its switch, for the switch lines that check; G403 for legs with none."""
    ids = robot.leg_ids
    switches: dict[int, LegSwitch] = {}
    for s in d.switches:
        if s.leg.text not in ids:
            col.add(codes.UNKNOWN_LEG, f"robot {robot.name!r} has no leg {s.leg.text!r}", s.leg.span,
                    did_you_mean(s.leg.text, ids, "legs: "))
            continue
        i = ids.index(s.leg.text)
        if i in switches:
            col.add(codes.SWITCH_COUNT, f"leg {s.leg.text} switches twice", s.span, "every leg switches exactly once")
            continue
        sw = _switch(col, s, i, robot)
        if sw is not None:
            switches[i] = sw
    written = {x.leg.text for x in d.switches}
    missing = [leg for leg in ids if leg not in written]  # legs with no switch line at all
    if missing:
        col.add(codes.SWITCH_COUNT, f"leg(s) {', '.join(missing)} never switch", d.name.span,
                "add `leg ID flight T1 -> T2` (or `pause`) for every leg")
    return switches


def _switch(col: Collector, s: ast.Switch, i: int, robot: Robot) -> LegSwitch | None:
    """One leg's switch line (leg `i`); None after an error."""
    t1 = one_num(col, s.start, s.start_unit, s.start.span, "time", "switch time")
    t2 = one_num(col, s.end, s.end_unit, s.end.span, "time", "switch time")
    if t1 is None or t2 is None:
        return None
    # a zero-length pause is an instant switch in stance (a simple transition): the
    # foot never stops, so it is allowed on every robot
    if s.kind == "pause" and not robot.stance_pause_allowed and t2 != t1:
        col.add(codes.PAUSE_FORBIDDEN, f"robot {robot.name!r} forbids stance pauses", s.span,
                "use `flight`, or declare `stance pause allowed` in the robot")
        return None
    if t2 < t1:
        col.add(codes.TOUCHDOWN_BEFORE_LIFTOFF,
                f"leg {s.leg.text} ends its {s.kind} at {float(t2):g} s, before it starts "
                f"({float(t1):g} s)", s.span, "write `leg ID flight LIFTOFF -> TOUCHDOWN` with LIFTOFF ≤ TOUCHDOWN")
        return None
    if t1 < 0:
        col.add(codes.NOT_A_LIFTOFF,
                f"leg {s.leg.text} switches at {float(t1):g} s, before the transition begins", s.span,
                "switch times count from the start of the transition (t = 0)")
        return None
    return LegSwitch(leg=i, kind=s.kind, start=t1, end=t2, span=s.span)
