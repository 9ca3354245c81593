"""Gaits: a `gait` block → a model `Gait`: period, per-leg offset/duty/stride vectors with
`leg ID …` overrides, stance windows (`leg ID stance A -> B, …`, G340–G344), a shape for
every joint of every leg, and the rule."""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from typing import cast

from .. import ast, codes
from .. import rules as R
from ..errors import Collector, Span
from ..model import Gait, Robot, Shape, Window
from ..stance import leg_stance_pieces
from .context import Context
from .names import did_you_mean, robot_ref
from .rules import override
from .shapes import keyframes_in_range, shape, shape_hint
from .units import convert, one

VECTORS = ("offset", "duty", "stride")
UNIT_KIND = {"offset": None, "duty": None, "stride": "length"}


@dataclass(frozen=True)
class _Slot:
    """What a setting sets: two settings of one slot conflict (G306)."""

    setting: str  # period (also for `frequency`), offset, duty, stride, shape
    leg: str | None
    joint: str | None


@dataclass(frozen=True)
class _First:
    """Where a slot was first set, and with which key (`period` or `frequency`)."""

    span: Span
    key: str


@dataclass
class _Parts:
    """A gait block's settings as they are read."""

    robot: Robot
    period: Fraction | None = None
    seen: dict[_Slot, _First] = field(default_factory=dict)
    vectors: dict[str, list | None] = field(default_factory=lambda: dict.fromkeys(VECTORS))
    per_leg: dict[str, dict[int, object]] = field(default_factory=lambda: {k: {} for k in VECTORS})
    shapes: dict[str, Shape | None] = field(default_factory=dict)  # joint -> shape for all legs
    leg_shapes: dict[tuple[int, str], Shape | None] = field(default_factory=dict)  # (leg, joint) -> shape
    vector_values: dict[str, ast.Values] = field(default_factory=dict)  # all-legs line as written
    windows: dict[int, tuple[Window, ...]] = field(default_factory=dict)  # leg -> its checked windows
    windowed: set[int] = field(default_factory=set)  # legs with a `stance` line (even one that did not check)
    ids: list[str] = field(init=False)
    joint_names: list[str] = field(init=False)

    def __post_init__(self) -> None:
        self.ids = self.robot.leg_ids
        self.joint_names = [j.name for j in self.robot.joints]

    def set_anywhere(self, setting: str) -> bool:
        """Whether a line set `setting` (even one that did not check)."""
        return any(slot.setting == setting for slot in self.seen)

    def set_for_all_legs(self, setting: str) -> bool:
        """Whether a line set `setting` for all legs at once (even one that did not check)."""
        return any(slot.setting == setting for slot in self.seen if slot.leg is None)


def gait(ctx: Context, d: ast.GaitDecl, key: str | None = None) -> Gait | None:
    """The gait `d` declares; None after an error in it (or in its robot). `key`: the file
    whose scope its names are read in (a family member's: its family's), default its own."""
    col, n0 = ctx.col, len(ctx.col.errors)
    key = key if key is not None else ctx.out.origin[d.name.text]
    robot = robot_ref(ctx, d.robot, key)
    if robot is None:
        return None
    parts = _Parts(robot)
    for s in d.settings:
        _setting(ctx, parts, s, key)
    if parts.period is None and not parts.set_anywhere("period"):
        col.add(codes.MISSING_SETTING,
                f"gait {d.name.text!r} has no period", d.name.span, "add `period 0.5 s` or `frequency 2 Hz`")
    _mixed(col, parts)
    final = {k: _final_vector(col, d.name, parts, k) for k in VECTORS}
    shape_table = _shape_table(col, d.name, parts, final["duty"])
    if final["duty"] is not None:
        keyframes_in_range(ctx, d.name.text, robot, shape_table, final["duty"])
    if len(d.rules) > 1:
        col.add(codes.SET_TWICE, "`valid when` is set twice", d.rules[1].span, "combine the rules with `and`")
    rule, rule_span = override(col, d.rules, robot)
    if len(col.errors) > n0:
        return None
    offsets, duties = final["offset"], final["duty"]
    assert parts.period is not None and offsets is not None and duties is not None  # (else an error above)
    return Gait(name=d.name.text, source=ctx.display(key), span=d.name.span, robot=robot,
                period=parts.period, offsets=tuple(o % 1 for o in offsets), duties=tuple(duties),
                strides=tuple(final["stride"]) if final["stride"] else None,
                shapes=tuple(tuple(cast("list[Shape]", r)) for r in shape_table), rule=rule, rule_span=rule_span,
                dynamic=isinstance(rule, R.Always),
                windows=tuple(parts.windows.get(i) for i in range(len(parts.ids))) if parts.windows else ())


def _setting(ctx: Context, parts: _Parts, s: ast.GaitSetting, key: str) -> None:
    """Read one line of the gait block into `parts`."""
    col = ctx.col
    if _duplicate(col, parts, s):
        return
    leg_index = None
    if s.leg is not None:
        if s.leg.text not in parts.ids:
            col.add(codes.UNKNOWN_LEG, f"robot {parts.robot.name!r} has no leg {s.leg.text!r}", s.leg.span,
                    did_you_mean(s.leg.text, parts.ids, "legs: "))
            return
        leg_index = parts.ids.index(s.leg.text)
    # the parser gives a value of the key's kind, and a joint exactly for `shape`
    match s.key:
        case "period" | "frequency":
            _period(col, parts, s.key, cast(ast.Values, s.value))
        case "offset" | "duty" | "stride":
            _vector(col, parts, s.key, cast(ast.Values, s.value), leg_index)
        case "shape":
            _shape(ctx, parts, cast(ast.Name, s.joint), cast(ast.ShapeExpr, s.value), leg_index, key)
        case "stance":
            assert leg_index is not None  # (the grammar has `stance` windows only after `leg ID`)
            parts.windowed.add(leg_index)
            ws = _windows(col, cast(ast.Windows, s.value))
            if ws is not None:
                parts.windows[leg_index] = ws


def _duplicate(col: Collector, parts: _Parts, s: ast.GaitSetting) -> bool:
    """G306 when `s` sets what an earlier line set; else remember that it is set."""
    slot = _Slot("period" if s.key in ("period", "frequency") else s.key,
                 s.leg.text if s.leg else None, s.joint.text if s.joint else None)
    first = parts.seen.get(slot)
    if first is None:
        parts.seen[slot] = _First(s.span, s.key)
        return False
    for_leg = f" for leg {s.leg.text}" if s.leg else ""
    if first.key != s.key:  # period and frequency
        col.add(codes.SET_TWICE, f"`{s.key}` and `{first.key}` set the same thing (`{first.key}` is at line "
                f"{first.span.line})" + for_leg, s.span, "give either the period or the frequency, not both")
    else:
        what = s.key if s.joint is None else f"shape {s.joint.text}"
        col.add(codes.SET_TWICE, f"{what} is set twice" + for_leg + f" (first at line {first.span.line})", s.span,
                "remove one of the two lines")
    return True


def _period(col: Collector, parts: _Parts, key: str, value: ast.Values) -> None:
    v = one(col, value, "time" if key == "period" else "frequency", key)
    if v is None:
        return
    if v <= 0:
        col.add(codes.NON_POSITIVE_PERIOD,
                f"{key} must be positive", value.span, "write e.g. `period 0.5 s` or `frequency 2 Hz`")
        return
    parts.period = v if key == "period" else 1 / v


def _vector(col: Collector, parts: _Parts, key: str, value: ast.Values, leg_index: int | None) -> None:
    """An offset, duty or stride line: one value per leg, one for all, or (`leg ID …`) one leg's."""
    vals = convert(col, value, UNIT_KIND[key], key)
    if vals is None:
        return
    if key == "duty" and _duty_out_of_range(col, value, vals):
        return
    n = len(parts.ids)
    if leg_index is not None:
        if len(vals) != 1:
            col.add(codes.WRONG_VALUE_COUNT,
                    f"leg {parts.ids[leg_index]} {key} takes one value, got {len(vals)}", value.span,
                    f"`leg ID {key} X` sets one leg; give all legs at once with `{key} X1 X2 …`")
            return
        parts.per_leg[key][leg_index] = vals[0]
    elif len(vals) not in (1, n):
        col.add(codes.WRONG_VALUE_COUNT, f"{key} has {len(vals)} values but robot {parts.robot.name!r} has {n} legs",
                value.span, f"give one value for all legs or one per leg ({', '.join(parts.ids)})")
    else:
        parts.vectors[key] = vals * n if len(vals) == 1 else vals
        parts.vector_values[key] = value


def _window_text(w: ast.Window) -> str:
    return f"{w.start.text} -> {w.end.text}"


def _windows(col: Collector, value: ast.Windows) -> tuple[Window, ...] | None:
    """A `leg ID stance A -> B, …` line's windows, sorted by start; None after an error.

    A -> B is [A, B) when A < B, and wraps past the end of the cycle, [A, 1) ∪ [0, B),
    when B < A. Windows must be disjoint and must not touch (G340–G343)."""
    ok = True
    read: list[tuple[ast.Window, Window]] = []
    for w in value.windows:
        a, b = w.start.value, w.end.value
        if not 0 <= a < 1:
            col.add(codes.WINDOW_OUT_OF_RANGE, f"stance window {_window_text(w)} starts at phase {w.start.text}, "
                    "outside [0, 1)", w.start.span,
                    "phases are fractions of the cycle: 0 ≤ A < 1" + (f"; {float(a % 1):.6g} is the same phase"
                                                                       if a % 1 != a else ""))
            ok = False
        elif not 0 <= b <= 1:
            col.add(codes.WINDOW_OUT_OF_RANGE, f"stance window {_window_text(w)} ends at phase {w.end.text}, "
                    "outside [0, 1]", w.end.span,
                    f"a window that runs past the end of the cycle wraps: write `{w.start.text} -> {float(b % 1):.6g}`"
                    if b > 1 and b - a < 1 else "phases are fractions of the cycle: 0 ≤ B ≤ 1")
            ok = False
        elif a == b:
            col.add(codes.EMPTY_WINDOW, f"stance window {_window_text(w)} is empty", w.span,
                    "remove it, or give it a length; a leg that never lifts is `stance 0 -> 1`")
            ok = False
        else:
            read.append((w, Window(a, b - a if a < b else b - a + 1)))
    if not ok:
        return None
    if not _apart(col, read):
        return None
    return tuple(sorted((x for _, x in read), key=lambda x: x.start))


def _apart(col: Collector, read: list[tuple[ast.Window, Window]]) -> bool:
    """G342/G343 where a leg's windows overlap or touch; whether none do.

    Sorted by start and unrolled over two cycles, each window must start after the
    furthest end of those before it (that one is the window it would meet); O(k log k)."""
    unrolled = sorted(((x.start + c, x.start + x.length + c, n) for n, (_, x) in enumerate(read) for c in (0, 1)))
    seen: set[tuple[int, int]] = set()
    reach: tuple[Fraction, int] | None = None  # (furthest end so far, its window)
    for start, end, n in unrolled:
        if reach is not None and reach[1] != n and reach[0] >= start:
            seen.add((min(n, reach[1]), max(n, reach[1])))
        if reach is None or end > reach[0]:
            reach = (end, n)
    for a, b in sorted(seen, key=lambda p: (p[1], p[0])):  # in the order the line reads
        _check_pair(col, read, a, b)
    return not seen


def _check_pair(col: Collector, read: list[tuple[ast.Window, Window]], a: int, b: int) -> None:
    """G342 or G343 for windows `a` < `b` (in the order written), which meet."""
    (w1, x1), (w2, x2) = read[a], read[b]
    if _overlap(x1, x2):
        col.add(codes.WINDOWS_OVERLAP, f"stance windows {_window_text(w1)} and {_window_text(w2)} overlap",
                w2.span, "a leg's windows must be disjoint: shorten one, or merge them into one window")
        return
    if (x1.start + x1.length) % 1 == x2.start or (x2.start + x2.length) % 1 == x1.start:
        first, second = (w1, w2) if (x1.start + x1.length) % 1 == x2.start else (w2, w1)
        col.add(codes.WINDOWS_TOUCH, f"stance windows {_window_text(first)} and {_window_text(second)} "
                f"touch at phase {second.start.text}: they are one stance", w2.span,
                f"merge them into one window `{first.start.text} -> {second.end.text}`, or leave a flight between them")


def _overlap(x: Window, y: Window) -> bool:
    """Whether two windows share phases (more than a touching point)."""
    return any(max(a, c) < min(b, d) for a, b in leg_stance_pieces(x.start, x.length)
               for c, d in leg_stance_pieces(y.start, y.length))


def _mixed(col: Collector, parts: _Parts) -> None:
    """G344 where a leg with stance windows is also given an offset or a duty."""
    for key in ("offset", "duty"):
        for i in sorted(parts.windowed):
            first = parts.seen.get(_Slot(key, parts.ids[i], None))
            if first is not None:
                col.add(codes.WINDOWS_WITH_OFFSET_DUTY, f"leg {parts.ids[i]} has stance windows and a {key}",
                        first.span, f"remove `leg {parts.ids[i]} {key} …`: the windows give the leg's whole stance")
        value = parts.vector_values.get(key)
        if value is None or not parts.windowed:
            continue
        if len(value.nums) > 1:
            for i in sorted(parts.windowed):
                col.add(codes.WINDOWS_WITH_OFFSET_DUTY,
                        f"leg {parts.ids[i]} has stance windows, so its {key} {value.nums[i].text} is not used",
                        value.nums[i].span,
                        f"give the legs without windows their {key} with `leg ID {key} X` lines, or one value for "
                        "all of them")
        elif len(parts.windowed) == len(parts.ids):
            col.add(codes.WINDOWS_WITH_OFFSET_DUTY, f"every leg has stance windows, so `{key}` applies to no leg",
                    value.span, f"remove the `{key}` line")


def _duty_out_of_range(col: Collector, value: ast.Values, vals: list) -> bool:
    """G305 for every duty factor outside [0, 1]; whether there was one."""
    bad = [num for num, x in zip(value.nums, vals, strict=False) if not 0 <= x <= 1]
    for num in bad:
        col.add(codes.DUTY_OUT_OF_RANGE, f"duty factor {num.text} is outside [0, 1]", num.span,
                "δ is the fraction of the cycle the leg spends in stance")
    return bool(bad)


def _shape(ctx: Context, parts: _Parts, joint: ast.Name, expr: ast.ShapeExpr, leg_index: int | None,
           key: str) -> None:
    if joint.text not in parts.joint_names:
        ctx.col.add(codes.UNKNOWN_JOINT, f"robot {parts.robot.name!r} has no joint {joint.text!r}", joint.span,
                    did_you_mean(joint.text, parts.joint_names, "joints: ")
                    or "declare it in the robot: `joint NAME rotary`")
        return
    sh = shape(ctx, expr, key)
    if leg_index is None:
        parts.shapes[joint.text] = sh
    else:
        parts.leg_shapes[(leg_index, joint.text)] = sh


def _final_vector(col: Collector, name: ast.Name, parts: _Parts, k: str) -> list | None:
    """Vector `k` with the per-leg overrides applied; None (G307 unless a stride is given
    for no leg at all) when a leg has no value."""
    base = parts.vectors[k]
    vals = [parts.per_leg[k].get(i, base[i] if base else None) for i in range(len(parts.ids))]
    if k in ("offset", "duty"):  # a windowed leg's: its first window's start, its total stance
        for i, ws in parts.windows.items():
            vals[i] = ws[0].start if k == "offset" else sum((w.length for w in ws), Fraction(0))
        vals = [Fraction(0) if v is None and i in parts.windowed else v for i, v in enumerate(vals)]
    missing = [parts.ids[i] for i, v in enumerate(vals) if v is None]
    if missing and k != "stride" and not parts.set_for_all_legs(k):
        col.add(codes.MISSING_SETTING, f"gait {name.text!r} sets no {k} for leg(s) {', '.join(missing)}", name.span,
                f"add `{k} …` with one value for all legs or one per leg")
    elif missing and k == "stride" and any(v is not None for v in vals):
        col.add(codes.MISSING_SETTING, f"gait {name.text!r} sets no stride for leg(s) {', '.join(missing)}", name.span,
                "give every leg a stride, or none")
    return None if missing else vals


def _shape_table(col: Collector, name: ast.Name, parts: _Parts, duties: list | None) -> list[list[Shape | None]]:
    """The shape of every joint of every leg (legs × joints); G307 for joints some legs lack."""
    ids, joint_names = parts.ids, parts.joint_names
    table: list[list[Shape | None]] = []
    unshaped: dict[str, list[str]] = {}
    for i, leg in enumerate(ids):
        row = []
        for j in joint_names:
            if (i, j) not in parts.leg_shapes and j not in parts.shapes:
                unshaped.setdefault(j, []).append(leg)
            row.append(parts.leg_shapes.get((i, j), parts.shapes.get(j)))
        table.append(row)
    for j, legs in unshaped.items():  # one diagnostic per joint, not one per leg
        who = "any leg" if len(legs) == len(ids) else f"leg{'s' * (len(legs) > 1)} {', '.join(legs)}"
        joint = parts.robot.joints[joint_names.index(j)]
        leg_duties = [duties[ids.index(leg)] for leg in legs] if duties else None
        col.add(codes.MISSING_SETTING, f"gait {name.text!r} gives no shape for joint {j!r} of {who}", name.span,
                shape_hint(joint, leg_duties))
    return table
