"""Stage 2: syntax trees → the semantic model, collecting every error in every file.

Names are resolved in each file's scope (its own declarations and everything it imports,
transitively) and are unique across the run. Units are checked and converted; vectors are
expanded to one value per leg; per-leg overrides applied. Gait analysis (stance, validity,
joints) is in `gaitdsl.analysis`, transition checking in `gaitdsl.timeline`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

from . import ast
from . import rules as R
from .errors import Collector, Span
from .loader import Program
from .model import Gait, Joint, Leg, LegSwitch, Robot, Shape, Transition

MAX_LEGS = 64
MAX_RULE_DEPTH = 64

LENGTH = {"m": Fraction(1), "cm": Fraction(1, 100), "mm": Fraction(1, 1000)}
TIME = {"s": Fraction(1), "ms": Fraction(1, 1000)}
FREQUENCY = {"Hz": Fraction(1)}
ANGLE = {"rad": 1.0, "deg": math.pi / 180}
SPEED = {"rad/s": 1.0, "deg/s": math.pi / 180}
KINDS = {"length": LENGTH, "time": TIME, "frequency": FREQUENCY, "angle": ANGLE, "speed": SPEED}
EXAMPLE_UNIT = {"length": "m", "time": "s", "frequency": "Hz", "angle": "deg or rad", "speed": "rad/s"}


@dataclass
class Declared:
    """Where each name was declared (for duplicates and scoping)."""

    kind: str
    file: str  # loader key
    span: Span


@dataclass
class Checked:
    """The model of a run: every declaration that checked, keyed by name."""

    program: Program
    robots: dict[str, Robot] = field(default_factory=dict)
    shapes: dict[str, Shape] = field(default_factory=dict)
    gaits: dict[str, Gait] = field(default_factory=dict)
    transitions: dict[str, Transition] = field(default_factory=dict)
    origin: dict[str, str] = field(default_factory=dict)  # name -> loader key of its file
    failed: set[str] = field(default_factory=set)  # declared names whose model failed

    @property
    def diagnostics(self) -> Collector:
        return self.program.diagnostics

    def declared_in(self, key: str) -> list[str]:
        """Names declared in one file, in source order."""
        lf = self.program.files[key]
        return [d.name.text for d in (lf.module.decls if lf.module else ())]


# ----------------------------------------------------------------- units

def convert(col: Collector, v: ast.Values, kind: str | None, what: str) -> list | None:
    """Numbers of `v` in SI (Fractions, or floats for angles); None after an error."""
    if kind is None:
        if v.unit is not None:
            col.add("G304", f"{what} takes no unit, but `{v.unit.name}` was given", v.unit.span,
                    f"write the {what} as a plain number")
            return None
        return [n.value for n in v.nums]
    table = KINDS[kind]
    if v.unit is None:
        col.add("G302", f"{what} needs a unit ({kind})", v.span,
                f"add a unit after the value(s), e.g. `{v.nums[-1].text} {EXAMPLE_UNIT[kind].split()[0]}`")
        return None
    if v.unit.name not in table:
        col.add("G303", f"`{v.unit.name}` is not a unit of {kind} (for {what})", v.unit.span,
                f"{kind} units: " + ", ".join(table))
        return None
    scale = table[v.unit.name]
    if isinstance(scale, float):
        return [float(n.value) * scale for n in v.nums]
    return [n.value * scale for n in v.nums]


def _one(col: Collector, v: ast.Values, kind: str | None, what: str):
    vals = convert(col, v, kind, what)
    if vals is None:
        return None
    if len(vals) != 1:
        col.add("G301", f"{what} takes one value, got {len(vals)}", v.span,
                f"write a single value, e.g. `{v.nums[0].text}" + (f" {v.unit.name}`" if v.unit else "`"))
        return None
    return vals[0]


# ----------------------------------------------------------------- the builder

class Builder:
    def __init__(self, program: Program):
        self.p = program
        self.col = program.diagnostics
        self.out = Checked(program)
        self.declared: dict[str, Declared] = {}
        self.decl_nodes: dict[str, object] = {}
        # id(Shape) -> (the shape, kept alive so its id is not reused; its source), for G311 hints
        self.keyframes_written: dict[int, tuple[Shape, ast.Keyframes]] = {}

    # names ---------------------------------------------------------
    def _declare_all(self) -> None:
        for key in self.p.order():
            lf = self.p.files[key]
            if lf.module is None:
                continue
            for d in lf.module.decls:
                kind = type(d).__name__.removesuffix("Decl").lower()
                name = d.name.text
                if name in self.declared:
                    first = self.declared[name]
                    fs = first.span
                    self.col.add("G203", f"{kind} {name!r} is already declared as a {first.kind} "
                                 f"at {fs.file}:{fs.line}:{fs.column}", d.name.span,
                                 "names of robots, shapes, gaits and transitions are unique in a run")
                    continue
                self.declared[name] = Declared(kind, key, d.name.span)
                self.decl_nodes[name] = d
                self.out.origin[name] = key

    def _import_text(self, target: str, importer: str) -> str:
        """What `importer` would write to import `target`: the bundled name, or a path
        relative to the importing file."""
        display = self.p.files[target].display
        if display.startswith("@"):
            return display
        import os.path

        return os.path.relpath(target, os.path.dirname(importer)).replace(os.sep, "/")

    def lookup(self, ref: ast.Name, kind: str, key: str, code: str) -> object | None:
        """Resolve `ref` to a declaration of `kind` visible from file `key`."""
        d = self.declared.get(ref.text)
        if d is not None and d.kind == kind:
            if d.file in self.p.visible(key):
                return self.decl_nodes[ref.text]
            where = self.p.files[d.file].display
            self.col.add(code, f"{kind} {ref.text!r} is not imported here", ref.span,
                         f"it is declared in {where}: add `import \"{self._import_text(d.file, key)}\"`")
            return None
        if d is not None:
            self.col.add(code, f"{ref.text!r} is a {d.kind}, not a {kind}", ref.span,
                         _did_you_mean(ref.text, sorted(n for n, x in self.declared.items() if x.kind == kind
                                                        and x.file in self.p.visible(key)), f"known {kind}s: "))
            return None
        known = sorted(n for n, x in self.declared.items() if x.kind == kind and x.file in self.p.visible(key))
        hint = self._declared_elsewhere(ref.text, key) if kind == "robot" else None
        self.col.add(code, f"unknown {kind} {ref.text!r}", ref.span,
                     hint or _did_you_mean(ref.text, known, f"known {kind}s: ")
                     or (f"declare it (`robot {ref.text} {{ leg 1 … }}`) or import the file that declares it"
                         if kind == "robot" else None))
        return None

    def _declared_elsewhere(self, robot: str, key: str) -> str | None:
        """A G204 hint for a robot no loaded file declares: the import line, when a `.gait`
        file next to the importing one, or a bundled library file, declares it."""
        from pathlib import Path

        from .loader import bundled_robots, robots_declared_in

        here = Path(key).parent
        near = self.__dict__.setdefault("_near", {})
        if here not in near:
            near[here] = robots_declared_in(here) if Path(key).is_file() else {}
        f = near[here].get(robot)
        if f is not None and str(f.resolve()) != key:
            return f"it is declared in {f.name}, next to this file: add `import \"{f.name}\"`"
        at = bundled_robots().get(robot)
        if at is not None:
            return f"the bundled library declares it in {at}: add `import \"{at}\"`"
        return None

    # robot ---------------------------------------------------------
    def robot(self, d: ast.RobotDecl) -> Robot | None:
        col, n0 = self.col, len(self.col.errors)
        legs: list[Leg] = []
        ids: dict[str, ast.Name] = {}
        joints: list[Joint] = []
        groups: dict[str, int] = {}
        group_spans: dict[str, Span] = {}
        com = None
        rule_decl = None
        pause = None
        missing_at: list[str] = []
        for it in d.items:
            if isinstance(it, ast.LegDecl):
                if it.id.text in ids:
                    first = ids[it.id.text].span
                    col.add("G210", f"leg {it.id.text!r} is declared twice in robot {d.name.text!r} "
                            f"(first at line {first.line})", it.id.span,
                            "leg ids are compared as written; give each leg its own id")
                    continue
                ids[it.id.text] = it.id
                pos = None
                if it.at is not None:
                    pos = self.point(it.at, f"position of leg {it.id.text}")
                else:
                    missing_at.append(it.id.text)
                legs.append(Leg(id=it.id.text, label=it.label, position=pos))
            elif isinstance(it, ast.JointDecl):
                if any(j.name == it.name.text for j in joints):
                    col.add("G210", f"joint {it.name.text!r} is declared twice in robot {d.name.text!r}",
                            it.name.span, "one `joint` line per joint; it applies to every leg")
                    continue
                lo = hi = speed = None
                if it.kind == "limited":
                    lo = _one(col, it.lo, "angle", "joint limit")
                    hi = _one(col, it.hi, "angle", "joint limit")
                    if lo is not None and hi is not None and not lo < hi:
                        col.add("G314", f"joint limits must be increasing, got ({lo:.6g}, {hi:.6g}) rad", it.span,
                                "write limited(LOW, HIGH) with LOW < HIGH")
                if it.max_speed is not None:
                    speed = _one(col, it.max_speed, "speed", "max speed")
                    if speed is not None and speed <= 0:
                        col.add("G314", "max speed must be positive", it.max_speed.span,
                                "omit `max speed` for a joint without a limit")
                joints.append(Joint(name=it.name.text, kind=it.kind, lower=lo, upper=hi, max_speed=speed))
            elif isinstance(it, ast.ComDecl):
                if com is not None:
                    col.add("G306", "com is set twice", it.span, "remove one of the two `com at` lines")
                com = self.point(it.at, "com")
            elif isinstance(it, ast.GroupDecl):
                if it.name.text in groups:
                    col.add("G210", f"group {it.name.text!r} is declared twice in robot {d.name.text!r}",
                            it.name.span, "list all of the group's legs on one `group` line")
                    continue
                mask = 0
                listed: set[str] = set()
                for leg in it.legs:
                    if leg.text in listed:
                        col.add("G210", f"leg {leg.text!r} is listed twice in group {it.name.text!r}", leg.span,
                                "list each leg once")
                        continue
                    listed.add(leg.text)
                    if leg.text not in ids:
                        col.add("G205", f"unknown leg {leg.text!r} in group {it.name.text!r}", leg.span,
                                _did_you_mean(leg.text, list(ids), "legs: "))
                    else:
                        mask |= 1 << list(ids).index(leg.text)
                groups[it.name.text] = mask
                group_spans[it.name.text] = it.name.span
            elif isinstance(it, ast.ValidDecl):
                if rule_decl is not None:
                    col.add("G306", "`valid when` is set twice", it.span, "combine the rules with `and`")
                rule_decl = it
            elif isinstance(it, ast.PauseDecl):
                if pause is not None:
                    col.add("G306", "`stance pause` is set twice", it.span, "keep one `stance pause` line")
                pause = it.allowed
        if not legs:
            col.add("G307", f"robot {d.name.text!r} has no legs", d.name.span, "add `leg 1`, `leg 2`, …")
        if len(legs) > MAX_LEGS:
            col.add("G502", f"robot {d.name.text!r} has {len(legs)} legs; the limit is {MAX_LEGS}", d.name.span,
                    "stance sets are bit masks of at most 64 legs")
        rule = R.DEFAULT_RULE
        if rule_decl is not None:
            rule = self.rule(rule_decl.rule, groups, missing_at, len(legs)) or R.DEFAULT_RULE
        if len(col.errors) > n0:
            return None
        return Robot(name=d.name.text, source=self.p.files[self.out.origin[d.name.text]].display,
                     span=d.name.span, legs=tuple(legs), joints=tuple(joints),
                     com=com or (Fraction(0), Fraction(0)), groups=tuple(groups.items()), rule=rule,
                     rule_span=rule_decl.span if rule_decl else None, stance_pause_allowed=bool(pause))

    def point(self, p: ast.Point, what: str) -> tuple[Fraction, Fraction] | None:
        vals = convert(self.col, ast.Values((p.x, p.y), p.unit, p.span), "length", what)
        return (vals[0], vals[1]) if vals else None

    def rule(self, node: ast.RuleNode, groups: dict[str, int], missing_at: list[str], n_legs: int,
             depth: int = 0) -> R.Rule | None:
        col = self.col
        if depth > MAX_RULE_DEPTH:
            col.add("G504", f"rule nested deeper than {MAX_RULE_DEPTH}", node.span)
            return None
        if isinstance(node, ast.Always):
            return R.Always()
        if isinstance(node, ast.Not):
            inner = self.rule(node.inner, groups, missing_at, n_legs, depth + 1)
            return R.Not(inner) if inner is not None else None
        if isinstance(node, (ast.And, ast.Or)):
            cls = R.AllOf if isinstance(node, ast.And) else R.AnyOf
            # `a and b and c …` is one level however long (as in the parser): flatten the
            # chain iteratively so neither the depth limit nor the stack is spent on it.
            parts, stack = [], [node]
            while stack:
                x = stack.pop()
                if type(x) is type(node):
                    stack.extend((x.right, x.left))
                else:
                    parts.append(x)
            items = []
            ok = True
            for part in parts:
                r = self.rule(part, groups, missing_at, n_legs, depth + 1)
                if r is None:
                    ok = False
                elif isinstance(r, cls):
                    items.extend(r.items)
                else:
                    items.append(r)
            return cls(tuple(items)) if ok else None
        assert isinstance(node, ast.Compare)
        if node.quantity == "stance":
            if node.unit is not None:
                col.add("G304", "a stance count takes no unit", node.unit.span,
                        f"write `stance {node.op} {node.value.text}`")
                return None
            v = node.value.value
            if v.denominator != 1 or v < 0:
                col.add("G315", f"a stance count is a whole number of legs, not {node.value.text}",
                        node.value.span, "compare with a whole number ≥ 0, e.g. `stance >= 3`")
                return None
            gmask = None
            if node.group is not None:
                if node.group.text not in groups:
                    col.add("G206", f"unknown group {node.group.text!r}", node.group.span,
                            _did_you_mean(node.group.text, list(groups), "groups: ") or "declare it with `group NAME = LEG …`")
                    return None
                gmask = groups[node.group.text]
            return R.Compare("stance", node.op, node.value.value,
                             node.group.text if node.group else None, gmask)
        # margin
        if missing_at:
            col.add("G312", "a `margin` rule needs every leg's foot position", node.span,
                    f"add `at (x, y) m` to leg(s) {', '.join(missing_at)}")
            return None
        t = convert(col, ast.Values((node.value,), node.unit, node.span), "length", "margin threshold")
        if t is None:
            return None
        return R.Compare("margin", node.op, t[0])

    # shapes --------------------------------------------------------
    def shape(self, expr: ast.ShapeExpr, key: str, seen: tuple[str, ...] = ()) -> Shape | None:
        col = self.col
        if isinstance(expr, ast.ShapeRef):
            name = expr.name.text
            if name in seen:
                col.add("G207", f"shape {name!r} is defined in terms of itself", expr.name.span,
                        "a named shape must end in buehler(…) or keyframes …")
                return None
            if name in self.out.shapes:
                return self.out.shapes[name]
            d = self.lookup(expr.name, "shape", key, "G207")
            if d is None:
                return None
            return self.shape(d.shape, self.out.origin[name], seen + (name,))
        if isinstance(expr, ast.Buehler):
            vals: dict[str, float] = {}
            ok = True
            for a in expr.args:
                if a.name.text not in ("sweep", "center"):
                    col.add("G314", f"buehler() has no parameter {a.name.text!r}", a.name.span,
                            _did_you_mean(a.name.text, ["sweep", "center"], "parameters: "))
                    ok = False
                    continue
                if a.name.text in vals:
                    col.add("G306", f"buehler() {a.name.text} is given twice", a.span, "remove one of the two")
                    ok = False
                    continue
                v = _one(col, ast.Values((a.value,), a.unit, a.span), "angle", f"buehler {a.name.text}")
                if v is None:
                    ok = False
                    continue
                vals[a.name.text] = v
            for need in ("sweep", "center"):
                if need not in vals and ok:
                    col.add("G314", f"buehler() needs `{need}`", expr.span,
                            "write e.g. buehler(sweep 40 deg, center 0 deg)")
                    ok = False
            if ok and not 0 < vals["sweep"] < 2 * math.pi:
                col.add("G314", f"buehler sweep must be between 0 and 360 deg, got {math.degrees(vals['sweep']):.6g} deg",
                        expr.span, "the leg sweeps S in stance and 360° − S in flight")
                ok = False
            if not ok:
                return None
            return Shape(kind="buehler", sweep=vals["sweep"], center=vals["center"], span=expr.span)
        assert isinstance(expr, ast.Keyframes)
        keys = []
        last: dict[str, Fraction] = {}
        ok = True
        for k in expr.keys:
            U = k.at.value
            if not 0 <= U <= 1:
                col.add("G309", f"keyframe position {k.at.text} is outside [0, 1]", k.at.span,
                        f"{k.part} U is the fraction of {k.part} elapsed: 0 at its start, 1 at its end")
                ok = False
                continue
            if k.part in last and U <= last[k.part]:
                col.add("G309", f"{k.part} keyframes must be in increasing order; {k.at.text} follows "
                        f"{float(last[k.part]):g}", k.at.span,
                        f"list the {k.part} keyframes by increasing position, each position once")
                ok = False
                continue
            last[k.part] = U
            ang = _one(col, ast.Values((k.angle,), k.unit, k.span), "angle", "keyframe angle")
            if ang is None:
                ok = False
                continue
            keys.append((k.part, U, ang))
        if ok and not keys:
            col.add("G309", "keyframes block is empty", expr.span, "add `stance 0: ANGLE` …")
            ok = False
        if not ok:
            return None
        sh = Shape(kind=expr.interp, keys=tuple(keys), span=expr.span)
        self.keyframes_written[id(sh)] = (sh, expr)
        return sh

    def keyframes_in_range(self, gait: str, robot: Robot, table: list[list[Shape | None]], duties) -> None:
        """G311 for keyframes whose written angles lie outside a limited joint's range (the
        curve through them cannot stay inside). Said here, with the source text at hand, so
        the hint can name the unit when that is the slip (`20 rad` for `20 deg`); the
        analysis reports the rest: cubic curves that overshoot between in-range keyframes."""
        problems: dict[tuple, list[str]] = {}
        for i, leg in enumerate(robot.legs):
            for j, joint in enumerate(robot.joints):
                sh = table[i][j]
                if joint.kind != "limited" or joint.lower is None or sh is None or sh.kind == "buehler":
                    continue
                kept, written = self.keyframes_written.get(id(sh), (None, None))
                if kept is not sh:
                    continue
                lo, hi = joint.lower, joint.upper
                used = {"stance": duties[i] > 0, "flight": duties[i] < 1}  # as shapes.build_curve
                bad = [k for k, (part, _, ang) in zip(written.keys, sh.keys)
                       if used[part] and not lo - 1e-12 <= ang <= hi + 1e-12]
                if not bad:
                    continue
                shown = ", ".join(f"`{k.part} {k.at.text}: {k.angle.text} {k.unit.name}`" for k in bad[:3])
                shown += " …" if len(bad) > 3 else ""
                rng = f"[{math.degrees(lo):.4g}°, {math.degrees(hi):.4g}°]"
                message = (f"keyframe{'s' * (len(bad) > 1)} {shown} {'are' if len(bad) > 1 else 'is'} outside "
                           f"its range {rng}")
                problems.setdefault((joint.name, message, sh.span, _unit_hint(bad, lo, hi, rng)), []).append(leg.id)
        for (jname, message, span, hint), legs in problems.items():
            who = f"leg{'s' * (len(legs) > 1)} {', '.join(legs)}"
            self.col.add("G311", f"gait {gait!r}, {who}, joint {jname}: {message}", span, hint)

    # gait ----------------------------------------------------------
    def gait(self, d: ast.GaitDecl) -> Gait | None:
        col, n0 = self.col, len(self.col.errors)
        key = self.out.origin[d.name.text]
        robot = self.robot_ref(d.robot, key)
        if robot is None:
            return None
        n = len(robot.legs)
        ids = robot.leg_ids
        period = None
        seen: dict[tuple, Span] = {}
        vectors: dict[str, list | None] = {"offset": None, "duty": None, "stride": None}
        per_leg: dict[str, dict[int, object]] = {"offset": {}, "duty": {}, "stride": {}}
        shapes: dict[str, Shape | None] = {}
        leg_shapes: dict[tuple[int, str], Shape | None] = {}
        joint_names = [j.name for j in robot.joints]
        kinds = {"offset": None, "duty": None, "stride": "length"}
        for s in d.settings:
            what = s.key if s.joint is None else f"shape {s.joint.text}"
            slot = ("period" if s.key in ("period", "frequency") else s.key,
                    s.leg.text if s.leg else None, s.joint.text if s.joint else None)
            if slot in seen:
                first, first_key = seen[slot]
                if first_key != s.key:  # period and frequency
                    col.add("G306", f"`{s.key}` and `{first_key}` set the same thing (`{first_key}` is at line "
                            f"{first.line})" + (f" for leg {s.leg.text}" if s.leg else ""), s.span,
                            "give either the period or the frequency, not both")
                else:
                    col.add("G306", f"{what} is set twice" + (f" for leg {s.leg.text}" if s.leg else "")
                            + f" (first at line {first.line})", s.span, "remove one of the two lines")
                continue
            seen[slot] = (s.span, s.key)
            leg_index = None
            if s.leg is not None:
                if s.leg.text not in ids:
                    col.add("G205", f"robot {robot.name!r} has no leg {s.leg.text!r}", s.leg.span,
                            _did_you_mean(s.leg.text, ids, "legs: "))
                    continue
                leg_index = ids.index(s.leg.text)
            if s.key in ("period", "frequency"):
                v = _one(col, s.value, "time" if s.key == "period" else "frequency", s.key)
                if v is None:
                    continue
                if v <= 0:
                    col.add("G313", f"{s.key} must be positive", s.value.span,
                            "write e.g. `period 0.5 s` or `frequency 2 Hz`")
                    continue
                period = v if s.key == "period" else 1 / v
            elif s.key in ("offset", "duty", "stride"):
                vals = convert(col, s.value, kinds[s.key], s.key)
                if vals is None:
                    continue
                if s.key == "duty":
                    bad = [num for num, x in zip(s.value.nums, vals) if not 0 <= x <= 1]
                    for num in bad:
                        col.add("G305", f"duty factor {num.text} is outside [0, 1]", num.span,
                                "δ is the fraction of the cycle the leg spends in stance")
                    if bad:
                        continue
                if leg_index is not None:
                    if len(vals) != 1:
                        col.add("G301", f"leg {s.leg.text} {s.key} takes one value, got {len(vals)}", s.value.span,
                                f"`leg ID {s.key} X` sets one leg; give all legs at once with `{s.key} X1 X2 …`")
                        continue
                    per_leg[s.key][leg_index] = vals[0]
                else:
                    if len(vals) not in (1, n):
                        col.add("G301", f"{s.key} has {len(vals)} values but robot {robot.name!r} has {n} legs",
                                s.value.span, f"give one value for all legs or one per leg ({', '.join(ids)})")
                        continue
                    vectors[s.key] = vals * n if len(vals) == 1 else vals
            elif s.key == "shape":
                if s.joint.text not in joint_names:
                    col.add("G209", f"robot {robot.name!r} has no joint {s.joint.text!r}", s.joint.span,
                            _did_you_mean(s.joint.text, joint_names, "joints: ") or "declare it in the robot: `joint NAME rotary`")
                    continue
                sh = self.shape(s.value, key)
                if leg_index is None:
                    shapes[s.joint.text] = sh
                else:
                    leg_shapes[(leg_index, s.joint.text)] = sh
        if period is None and not any(k[0] == "period" for k in seen):
            col.add("G307", f"gait {d.name.text!r} has no period", d.name.span, "add `period 0.5 s` or `frequency 2 Hz`")
        final: dict[str, list | None] = {}
        for k in ("offset", "duty", "stride"):
            base = vectors[k]
            vals = [per_leg[k].get(i, base[i] if base else None) for i in range(n)]
            missing = [ids[i] for i, v in enumerate(vals) if v is None]
            if missing and k != "stride" and not any(sk[0] == k for sk in seen if sk[1] is None):
                col.add("G307", f"gait {d.name.text!r} sets no {k} for leg(s) {', '.join(missing)}", d.name.span,
                        f"add `{k} …` with one value for all legs or one per leg")
            elif missing and k == "stride" and any(v is not None for v in vals):
                col.add("G307", f"gait {d.name.text!r} sets no stride for leg(s) {', '.join(missing)}", d.name.span,
                        "give every leg a stride, or none")
            final[k] = None if missing else vals
        shape_table: list[list[Shape]] = []
        unshaped: dict[str, list[str]] = {}
        for i in range(n):
            row = []
            for j in joint_names:
                sh = leg_shapes.get((i, j), shapes.get(j))
                if (i, j) not in leg_shapes and j not in shapes:
                    unshaped.setdefault(j, []).append(ids[i])
                row.append(sh)
            shape_table.append(row)
        for j, legs in unshaped.items():  # one diagnostic per joint, not one per leg
            who = "any leg" if len(legs) == n else f"leg{'s' * (len(legs) > 1)} {', '.join(legs)}"
            joint = robot.joints[joint_names.index(j)]
            duties = [final["duty"][ids.index(leg)] for leg in legs] if final["duty"] else None
            col.add("G307", f"gait {d.name.text!r} gives no shape for joint {j!r} of {who}",
                    d.name.span, _shape_hint(joint, duties))
        if final["duty"] is not None:
            self.keyframes_in_range(d.name.text, robot, shape_table, final["duty"])
        rule, rule_span = robot.rule, robot.rule_span
        if len(d.rules) > 1:
            col.add("G306", "`valid when` is set twice", d.rules[1].span, "combine the rules with `and`")
        if d.rules:
            groups = dict(robot.groups)
            missing_at = [leg.id for leg in robot.legs if leg.position is None]
            rule = self.rule(d.rules[0].rule, groups, missing_at, n) or robot.rule
            rule_span = d.rules[0].span
        if len(col.errors) > n0:
            return None
        return Gait(name=d.name.text, source=self.p.files[key].display, span=d.name.span, robot=robot,
                    period=period, offsets=tuple(o % 1 for o in final["offset"]), duties=tuple(final["duty"]),
                    strides=tuple(final["stride"]) if final["stride"] else None,
                    shapes=tuple(tuple(r) for r in shape_table), rule=rule, rule_span=rule_span,
                    dynamic=isinstance(rule, R.Always))

    def robot_ref(self, ref: ast.Name, key: str) -> Robot | None:
        if ref.text in self.out.robots:
            if self.out.origin[ref.text] in self.p.visible(key):
                return self.out.robots[ref.text]
        if ref.text in self.out.failed and self.declared[ref.text].kind == "robot":
            return None  # its own errors were reported
        self.lookup(ref, "robot", key, "G204")
        return None

    def gait_ref(self, ref: ast.Name, key: str) -> Gait | None:
        if ref.text in self.out.gaits and self.out.origin[ref.text] in self.p.visible(key):
            return self.out.gaits[ref.text]
        if ref.text in self.out.failed and self.declared[ref.text].kind == "gait":
            return None
        self.lookup(ref, "gait", key, "G208")
        return None

    # transition ----------------------------------------------------
    def transition(self, d: ast.TransitionDecl) -> Transition | None:
        col, n0 = self.col, len(self.col.errors)
        key = self.out.origin[d.name.text]
        robot = self.robot_ref(d.robot, key)
        if robot is None:
            return None
        ends = {}
        for label, items in (("from", d.source), ("to", d.target), ("target period", d.target_period), ("end", d.end)):
            if not items:
                col.add("G411", f"transition {d.name.text!r} has no `{label}` line", d.name.span,
                        {"from": "add `from GAIT at PHASE`", "to": "add `to GAIT at PHASE`",
                         "target period": "add `target period T s` (the period the target gait runs at)",
                         "end": "add `end T s` (at or after the last switch)"}[label])
            for extra in items[1:]:
                col.add("G306", f"`{label}` is set twice", extra[-1], "remove one of the two lines")
            ends[label] = items[0] if items else None
        gaits = {}
        for label in ("from", "to"):
            item = ends[label]
            if item is None:
                continue
            g = self.gait_ref(item[0], key)
            if g is not None and g.robot.name != robot.name:
                col.add("G408", f"gait {g.name!r} is on robot {g.robot.name!r}, not {robot.name!r}", item[0].span,
                        "a transition joins two gaits of the same robot")
                g = None
            gaits[label] = g
        tper = end = None
        if ends["target period"] is not None:
            tper = _one(col, ends["target period"][0], "time", "target period")
            if tper is not None and tper <= 0:
                col.add("G313", "target period must be positive", ends["target period"][0].span,
                        "write e.g. `target period 0.8 s`")
        if ends["end"] is not None:
            end = _one(col, ends["end"][0], "time", "end")
        ids = robot.leg_ids
        switches: dict[int, LegSwitch] = {}
        for s in d.switches:
            if s.leg.text not in ids:
                col.add("G205", f"robot {robot.name!r} has no leg {s.leg.text!r}", s.leg.span,
                        _did_you_mean(s.leg.text, ids, "legs: "))
                continue
            i = ids.index(s.leg.text)
            if i in switches:
                col.add("G403", f"leg {s.leg.text} switches twice", s.span, "every leg switches exactly once")
                continue
            t1 = _one(col, ast.Values((s.start,), s.start_unit, s.start.span), "time", "switch time")
            t2 = _one(col, ast.Values((s.end,), s.end_unit, s.end.span), "time", "switch time")
            if t1 is None or t2 is None:
                continue
            # a zero-length pause is an instant switch in stance (a simple transition): the
            # foot never stops, so it is allowed on every robot
            if s.kind == "pause" and not robot.stance_pause_allowed and t2 != t1:
                col.add("G404", f"robot {robot.name!r} forbids stance pauses", s.span,
                        "use `flight`, or declare `stance pause allowed` in the robot")
                continue
            if t2 < t1:
                col.add("G410", f"leg {s.leg.text} ends its {s.kind} at {float(t2):g} s, before it starts "
                        f"({float(t1):g} s)", s.span, "write `leg ID flight LIFTOFF -> TOUCHDOWN` with LIFTOFF ≤ TOUCHDOWN")
                continue
            if t1 < 0:
                col.add("G401", f"leg {s.leg.text} switches at {float(t1):g} s, before the transition begins", s.span,
                        "switch times count from the start of the transition (t = 0)")
                continue
            switches[i] = LegSwitch(leg=i, kind=s.kind, start=t1, end=t2, span=s.span)
        written = {x.leg.text for x in d.switches}
        missing = [leg for leg in ids if leg not in written]  # legs with no switch line at all
        if missing:
            col.add("G403", f"leg(s) {', '.join(missing)} never switch", d.name.span,
                    "add `leg ID flight T1 -> T2` (or `pause`) for every leg")
        rule, rule_span = robot.rule, robot.rule_span
        if d.rules:
            rule = self.rule(d.rules[0].rule, dict(robot.groups),
                             [leg.id for leg in robot.legs if leg.position is None], len(ids)) or robot.rule
            rule_span = d.rules[0].span
        if len(col.errors) > n0 or None in (gaits.get("from"), gaits.get("to"), tper, end):
            return None
        return Transition(name=d.name.text, source=self.p.files[key].display, span=d.name.span, robot=robot,
                          source_gait=gaits["from"], target_gait=gaits["to"],
                          source_phase=ends["from"][1].value, target_phase=ends["to"][1].value,
                          target_period=tper, switches=tuple(switches[i] for i in range(len(ids))),
                          end=end, rule=rule, rule_span=rule_span)

    # driver --------------------------------------------------------
    def run(self) -> Checked:
        self._declare_all()
        order = {"robot": 0, "shape": 1, "gait": 2, "transition": 3}
        file_rank = {k: i for i, k in enumerate(self.p.order())}
        names = sorted(self.decl_nodes, key=lambda nm: (order[self.declared[nm].kind],
                                                        file_rank[self.declared[nm].file]))
        for name in names:
            d = self.decl_nodes[name]
            kind = self.declared[name].kind
            if kind == "robot":
                m = self.robot(d)
                target = self.out.robots
            elif kind == "shape":
                m = self.shape(d.shape, self.declared[name].file, (name,))
                target = self.out.shapes
            elif kind == "gait":
                m = self.gait(d)
                target = self.out.gaits
            else:
                m = self.transition(d)
                target = self.out.transitions
            if m is None:
                self.out.failed.add(name)
            else:
                target[name] = m
        return self.out


def build(program: Program) -> Checked:
    """Resolve names, units and vectors of every loaded file into model objects."""
    return Builder(program).run()


def _unit_hint(bad: list, lo: float, hi: float, rng: str) -> str:
    """For G311: when every out-of-range keyframe would be in range in the other angle unit,
    the unit is the slip; otherwise the angles themselves are."""
    other = {"rad": "deg", "deg": "rad"}
    fixed = []
    for k in bad:
        alt = other[k.unit.name]
        if not lo - 1e-12 <= float(k.angle.value) * ANGLE[alt] <= hi + 1e-12:
            break
        fixed.append(f"`{k.part} {k.at.text}: {k.angle.text} {alt}`")
    else:
        k = bad[0]
        ang = float(k.angle.value) * ANGLE[k.unit.name]
        said = f"{math.degrees(ang):.4g}°" if k.unit.name == "rad" else f"{ang:.4g} rad"
        return (f"did you mean {', '.join(fixed[:3])}{' …' if len(fixed) > 3 else ''}? "
                f"`{k.angle.text} {k.unit.name}` is {said}")
    return f"the keyframe angles themselves leave the joint's range: keep each within {rng}"


def _shape_hint(joint: Joint, duties: list | None) -> str:
    """A shape line the joint accepts for these legs (G308 refuses buehler() on a limited
    joint, and on a leg whose duty is 0 or 1): pasted as written, it checks."""
    j = joint.name
    inner = duties is None or all(0 < x < 1 for x in duties)
    if joint.kind == "limited":
        lo, hi = math.degrees(joint.lower), math.degrees(joint.upper)
        a, b = f"{lo + (hi - lo) / 4:.4g}", f"{hi - (hi - lo) / 4:.4g}"
        keys = (f"stance 0: {a} deg stance 1: {b} deg flight 1: {a} deg" if inner
                else f"stance 0: {a} deg flight 0.5: {a} deg")
        return (f"add `shape {j} = keyframes linear {{ {keys} }}`, with angles within [{lo:.4g}°, {hi:.4g}°]; "
                "a limited joint takes keyframes, not buehler()")
    if inner:
        return (f"add `shape {j} = buehler(sweep 40 deg, center 0 deg)`, or keyframes: `shape {j} = keyframes "
                "linear { stance 0: -20 deg stance 1: 20 deg flight 1: 340 deg }` (one revolution per cycle)")
    has0, has1 = any(x == 0 for x in duties), any(x == 1 for x in duties)
    keys = ("stance 0: -20 deg stance 1: 340 deg" if has1 and not has0 else
            "flight 0: -20 deg flight 1: 340 deg" if has0 and not has1 else
            "stance 0: -20 deg flight 0: -20 deg")
    why = "duty 1" if has1 and not has0 else "duty 0" if has0 and not has1 else "duty 0 or 1"
    return (f"add `shape {j} = keyframes linear {{ {keys} }}` (one revolution per cycle); buehler() needs "
            f"0 < duty < 1, and {'this leg has' if len(duties) == 1 else 'these legs have'} {why}")


def _did_you_mean(name: str, known: list[str], prefix: str) -> str | None:
    import difflib

    if not known:
        return None
    close = difflib.get_close_matches(name, known, n=1)
    if close:
        return f"did you mean {close[0]!r}?"
    return prefix + ", ".join(known[:12]) + (" …" if len(known) > 12 else "")
