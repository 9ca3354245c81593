"""Shapes: `buehler(…)`, `keyframes …` and references to named shapes → model `Shape`s
(G207, G306, G309, G314), and G311 for keyframes outside a limited joint's range."""

from __future__ import annotations

import math
from fractions import Fraction

from .. import ast, codes
from ..model import Joint, Robot, Shape
from .context import Context, WrittenKeyframes
from .names import did_you_mean, lookup
from .units import one_num, unit_hint

BUEHLER_PARAMETERS = ("sweep", "center")


def shape(ctx: Context, expr: ast.ShapeExpr, key: str, seen: tuple[str, ...] = ()) -> Shape | None:
    """The shape `expr` (written in file `key`) means; None after an error. `seen` are the
    named shapes being resolved, to catch a shape defined in terms of itself."""
    match expr:
        case ast.ShapeRef():
            return _named(ctx, expr, key, seen)
        case ast.Buehler():
            return _buehler(ctx, expr)
        case ast.Keyframes():
            return _keyframes(ctx, expr)
    raise AssertionError(f"not a shape: {expr!r}")


def _named(ctx: Context, expr: ast.ShapeRef, key: str, seen: tuple[str, ...]) -> Shape | None:
    name = expr.name.text
    if name in seen:
        ctx.col.add(codes.UNKNOWN_SHAPE, f"shape {name!r} is defined in terms of itself", expr.name.span,
                    "a named shape must end in buehler(…) or keyframes …")
        return None
    if name in ctx.out.shapes:
        return ctx.out.shapes[name]
    d = lookup(ctx, expr.name, "shape", key, codes.UNKNOWN_SHAPE)
    if not isinstance(d, ast.ShapeDecl):  # None after a diagnostic; a found one is a shape
        return None
    return shape(ctx, d.shape, ctx.out.origin[name], seen + (name,))


def _buehler(ctx: Context, expr: ast.Buehler) -> Shape | None:
    col = ctx.col
    vals: dict[str, float] = {}
    ok = True
    for a in expr.args:
        if a.name.text not in BUEHLER_PARAMETERS:
            col.add(codes.BAD_SHAPE_PARAMETER, f"buehler() has no parameter {a.name.text!r}", a.name.span,
                    did_you_mean(a.name.text, list(BUEHLER_PARAMETERS), "parameters: "))
            ok = False
        elif a.name.text in vals:
            col.add(codes.SET_TWICE, f"buehler() {a.name.text} is given twice", a.span, "remove one of the two")
            ok = False
        else:
            v = one_num(col, a.value, a.unit, a.span, "angle", f"buehler {a.name.text}")
            if v is None:
                ok = False
            else:
                vals[a.name.text] = v
    for need in BUEHLER_PARAMETERS:
        if need not in vals and ok:
            col.add(codes.BAD_SHAPE_PARAMETER,
                    f"buehler() needs `{need}`", expr.span, "write e.g. buehler(sweep 40 deg, center 0 deg)")
            ok = False
    if ok and not 0 < vals["sweep"] < 2 * math.pi:
        col.add(codes.BAD_SHAPE_PARAMETER,
                f"buehler sweep must be between 0 and 360 deg, got {math.degrees(vals['sweep']):.6g} deg",
                expr.span, "the leg sweeps S in stance and 360° − S in flight")
        ok = False
    if not ok:
        return None
    return Shape(kind="buehler", sweep=vals["sweep"], center=vals["center"], span=expr.span)


def _keyframes(ctx: Context, expr: ast.Keyframes) -> Shape | None:
    col = ctx.col
    keys = []
    last: dict[str, Fraction] = {}
    ok = True
    for k in expr.keys:
        if not _position_ok(ctx, k, last):
            ok = False
            continue
        last[k.part] = k.at.value
        ang = one_num(col, k.angle, k.unit, k.span, "angle", "keyframe angle")
        if ang is None:
            ok = False
            continue
        keys.append((k.part, k.at.value, ang))
    if ok and not keys:
        col.add(codes.BAD_KEYFRAMES, "keyframes block is empty", expr.span, "add `stance 0: ANGLE` …")
        ok = False
    if not ok:
        return None
    sh = Shape(kind=expr.interp, keys=tuple(keys), span=expr.span)
    ctx.keyframes_written[id(sh)] = WrittenKeyframes(sh, expr)
    return sh


def _position_ok(ctx: Context, k: ast.Keyframe, last: dict[str, Fraction]) -> bool:
    """G309 for a keyframe position outside [0, 1] or not after the part's previous one."""
    U = k.at.value
    if not 0 <= U <= 1:
        ctx.col.add(codes.BAD_KEYFRAMES, f"keyframe position {k.at.text} is outside [0, 1]", k.at.span,
                    f"{k.part} U is the fraction of {k.part} elapsed: 0 at its start, 1 at its end")
        return False
    if k.part in last and U <= last[k.part]:
        ctx.col.add(codes.BAD_KEYFRAMES, f"{k.part} keyframes must be in increasing order; {k.at.text} follows "
                    f"{float(last[k.part]):g}", k.at.span,
                    f"list the {k.part} keyframes by increasing position, each position once")
        return False
    return True


def keyframes_in_range(ctx: Context, gait: str, robot: Robot, table: list[list[Shape | None]], duties) -> None:
    """G311 for keyframes whose written angles lie outside a limited joint's range (the
    curve through them cannot stay inside). Said here, with the source text at hand, so
    the hint can name the unit when that is the slip (`20 rad` for `20 deg`); the
    analysis reports the rest: cubic curves that overshoot between in-range keyframes."""
    problems: dict[tuple, list[str]] = {}
    for i, leg in enumerate(robot.legs):
        for j, joint in enumerate(robot.joints):
            found = _out_of_range(ctx, joint, table[i][j], duties[i])
            if found is not None:
                problems.setdefault(found, []).append(leg.id)
    for (jname, message, span, hint), legs in problems.items():
        who = f"leg{'s' * (len(legs) > 1)} {', '.join(legs)}"
        ctx.col.add(codes.JOINT_OUT_OF_RANGE, f"gait {gait!r}, {who}, joint {jname}: {message}", span, hint)


def _out_of_range(ctx: Context, joint: Joint, sh: Shape | None, duty) -> tuple | None:
    """(joint name, message, span, hint) when shape `sh` of one leg has written keyframes
    outside `joint`'s range; legs with the same problem are reported together."""
    if joint.kind != "limited" or joint.lower is None or joint.upper is None or sh is None or sh.kind == "buehler":
        return None
    written = ctx.keyframes_written.get(id(sh))
    if written is None or written.shape is not sh:
        return None
    lo, hi = joint.lower, joint.upper
    used = {"stance": duty > 0, "flight": duty < 1}  # as shapes.build_curve
    bad = [k for k, (part, _, ang) in zip(written.source.keys, sh.keys, strict=False)
           if used[part] and not lo - 1e-12 <= ang <= hi + 1e-12]
    if not bad:
        return None
    shown = ", ".join(f"`{k.part} {k.at.text}: {k.angle.text} {k.unit.name if k.unit else ''}`" for k in bad[:3])
    shown += " …" if len(bad) > 3 else ""
    rng = f"[{math.degrees(lo):.4g}°, {math.degrees(hi):.4g}°]"
    message = f"keyframe{'s' * (len(bad) > 1)} {shown} {'are' if len(bad) > 1 else 'is'} outside its range {rng}"
    return joint.name, message, sh.span, unit_hint(bad, lo, hi, rng)


def shape_hint(joint: Joint, duties: list | None) -> str:
    """A shape line the joint accepts for these legs (G308 refuses buehler() on a limited
    joint, and on a leg whose duty is 0 or 1): pasted as written, it checks."""
    j = joint.name
    inner = duties is None or all(0 < x < 1 for x in duties)
    if joint.kind == "limited":
        assert joint.lower is not None and joint.upper is not None  # (a limited joint has both)
        lo, hi = math.degrees(joint.lower), math.degrees(joint.upper)
        a, b = f"{lo + (hi - lo) / 4:.4g}", f"{hi - (hi - lo) / 4:.4g}"
        keys = (f"stance 0: {a} deg stance 1: {b} deg flight 1: {a} deg" if inner
                else f"stance 0: {a} deg flight 0.5: {a} deg")
        return (f"add `shape {j} = keyframes linear {{ {keys} }}`, with angles within [{lo:.4g}°, {hi:.4g}°]; "
                "a limited joint takes keyframes, not buehler()")
    if inner:
        return (f"add `shape {j} = buehler(sweep 40 deg, center 0 deg)`, or keyframes: `shape {j} = keyframes "
                "linear { stance 0: -20 deg stance 1: 20 deg flight 1: 340 deg }` (one revolution per cycle)")
    assert duties is not None  # (`inner` when there are none)
    has0, has1 = any(x == 0 for x in duties), any(x == 1 for x in duties)
    keys = ("stance 0: -20 deg stance 1: 340 deg" if has1 and not has0 else
            "flight 0: -20 deg flight 1: 340 deg" if has0 and not has1 else
            "stance 0: -20 deg flight 0: -20 deg")
    why = "duty 1" if has1 and not has0 else "duty 0" if has0 and not has1 else "duty 0 or 1"
    return (f"add `shape {j} = keyframes linear {{ {keys} }}` (one revolution per cycle); buehler() needs "
            f"0 < duty < 1, and {'this leg has' if len(duties) == 1 else 'these legs have'} {why}")
