"""Families: a `family` block → a model `Family` (parameters, affine stance events, and its
members at the points that decide validity), and `gait NAME = FAMILY(p = v, …)` → the
member, an ordinary `Gait` built by substituting the values into the family's body and
checking that as a gait block (docs/families.md)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from contextlib import contextmanager
from fractions import Fraction
from typing import Any

from .. import ast, codes
from ..errors import Collector, Diagnostic, diag
from ..model import Affine, Family, Gait, Param, Probe
from .context import Context
from .gait import gait
from .names import did_you_mean, lookup, robot_ref

MAX_BREAKPOINTS = 10_000  # per family: beyond it the member checks would take minutes
MAX_PROBES = 20_000  # members checked for a two-parameter family (each a full gait check)
MAX_BOXES = 8  # valid boxes reported for a two-parameter family


def exact_text(x: Fraction) -> str:
    """`x` as a decimal when it has a finite one, else `p/q`."""
    d = x.denominator
    while d % 2 == 0:
        d //= 2
    while d % 5 == 0:
        d //= 5
    if d != 1:
        return f"{x.numerator}/{x.denominator}"
    if x.denominator == 1:
        return str(x.numerator)
    digits = 0
    while (x * 10**digits).denominator != 1:
        digits += 1
    return f"{float(x):.{digits}f}" if digits <= 15 else f"{x.numerator}/{x.denominator}"


def affine_nums(node: Any) -> Iterator[ast.Num]:
    """Every number of a family's body that depends on a parameter, in source order."""
    if isinstance(node, ast.Num):
        if node.affine is not None:
            yield node
    elif isinstance(node, tuple):
        for x in node:
            yield from affine_nums(x)


def substitute(node: Any, env: dict[str, Fraction]) -> Any:
    """`node` with every affine number replaced by its value at `env` (name -> value)."""
    if isinstance(node, ast.Num):
        if node.affine is None:
            return node
        v = node.affine.const + sum((c * env[n.text] for n, c in node.affine.coefs), Fraction(0))
        return ast.Num(v, exact_text(v), node.span)
    if isinstance(node, tuple):
        items = [substitute(x, env) for x in node]
        return type(node)(*items) if hasattr(node, "_fields") else tuple(items)
    return node


def _params(ctx: Context, d: ast.FamilyDecl) -> tuple[Param, ...] | None:
    """The family's parameters; None after G364."""
    from ..parse import UNITS

    col, ok, seen = ctx.col, True, set()
    out = []
    for p in d.params:
        if p.name.text in seen:
            col.add(codes.BAD_PARAMETER, f"parameter {p.name.text!r} is declared twice", p.name.span,
                    "give each parameter once")
            ok = False
        elif p.name.text in UNITS:
            col.add(codes.BAD_PARAMETER, f"parameter {p.name.text!r} is named like a unit", p.name.span,
                    f"`{p.name.text}` after a number reads as the unit: choose another name")
            ok = False
        elif p.lo.value > p.hi.value:
            col.add(codes.BAD_PARAMETER, f"parameter {p.name.text!r} has an empty range [{p.lo.text}, {p.hi.text}]",
                    p.span, f"write the lower end first: `{p.name.text} in [{p.hi.text}, {p.lo.text}]`")
            ok = False
        seen.add(p.name.text)
        out.append(Param(p.name.text, p.lo.value, p.hi.value, p.span))
    return tuple(out) if ok else None


def _linear(num: ast.Num, names: list[str]) -> Affine:
    coefs = [Fraction(0)] * len(names)
    for n, c in num.affine.coefs if num.affine else ():
        coefs[names.index(n.text)] += c
    return Affine(num.value, tuple(coefs))


def _leg_events(d: ast.FamilyDecl, ids: list[str], names: list[str]) -> tuple[tuple[Affine, ...], ...]:
    """Each leg's touchdown and liftoff phases as affine functions, read as `check.gait` reads
    offsets, duties and windows (a leg the block leaves unset has none: its member fails)."""
    n = len(ids)
    vec: dict[str, list[ast.Num | None]] = {"offset": [None] * n, "duty": [None] * n}
    windows: dict[int, ast.Windows] = {}
    for s in sorted(d.settings, key=lambda s: s.leg is not None):  # per-leg lines win, as in a gait
        if s.leg is not None and s.leg.text not in ids:
            continue
        leg = ids.index(s.leg.text) if s.leg is not None else None
        if s.key in vec and isinstance(s.value, ast.Values):
            nums = s.value.nums
            if leg is not None:
                vec[s.key][leg] = nums[0]
            elif len(nums) in (1, n):
                vec[s.key] = [nums[0] if len(nums) == 1 else nums[i] for i in range(n)]
        elif s.key == "stance" and leg is not None and isinstance(s.value, ast.Windows):
            windows[leg] = s.value
    out = []
    for i in range(n):
        if i in windows:
            out.append(tuple(a for w in windows[i].windows for a in (_linear(w.start, names), _linear(w.end, names))))
            continue
        o, du = vec["offset"][i], vec["duty"][i]
        if o is None or du is None:
            out.append(())
            continue
        lo = _linear(o, names)
        out.append((lo, lo + _linear(du, names)))
    return tuple(out)


def _integer_crossings(a: Affine, lo: Fraction, hi: Fraction) -> set[Fraction]:
    """The p in [lo, hi] where the one-parameter affine `a` is a whole number."""
    c, b = a.const, a.coefs[0]
    if b == 0:
        return set()
    v1, v2 = sorted((c + b * lo, c + b * hi))
    return {(k - c) / b for k in range(math.ceil(v1), math.floor(v2) + 1)}


def breakpoints(events: tuple[tuple[Affine, ...], ...], atoms: list[Affine], param: Param) -> list[Fraction] | None:
    """Every parameter value in [lo, hi] where two events meet (mod 1), an event crosses the
    cycle's origin, or a value crosses 0 or 1; sorted, with lo and hi. Between two of them
    the cyclic order of all events is fixed, so the member's stance sequence is the same
    (docs/families.md). None when there are more than MAX_BREAKPOINTS."""
    lo, hi = param.lo, param.hi
    flat = [e for leg in events for e in leg]
    found: set[Fraction] = {lo, hi}
    for k, a in enumerate(flat):
        found |= _integer_crossings(a, lo, hi)
        for b in flat[k + 1:]:
            found |= _integer_crossings(a - b, lo, hi)
        if len(found) > MAX_BREAKPOINTS:
            return None
    for a in atoms:
        for edge in (0, 1):
            b = a.coefs[0]
            if b != 0 and lo <= (x := (edge - a.const) / b) <= hi:
                found.add(x)
    return sorted(found)


@contextmanager
def _isolated(ctx: Context) -> Iterator[Collector]:
    """Check into a collector of its own (a probe member's errors are findings, not the file's)."""
    saved = ctx.program.diagnostics
    ctx.program.diagnostics = mine = Collector()
    try:
        yield mine
    finally:
        ctx.program.diagnostics = saved


def _as_gait(d: ast.FamilyDecl, name: ast.Name, env: dict[str, Fraction], span) -> ast.GaitDecl:
    return ast.GaitDecl(name, d.robot, substitute(d.settings, env), substitute(d.rules, env), span, d.file)


def _probe(ctx: Context, d: ast.FamilyDecl, names: list[str], point: tuple[Fraction, ...],
           key: str) -> tuple[Probe, list[Diagnostic]]:
    """The member at `point`, and the errors that stop it being a gait there."""
    env = dict(zip(names, point, strict=True))
    with _isolated(ctx) as col:
        g = gait(ctx, _as_gait(d, d.name, env, d.span), key)
    if g is None:
        first = col.errors[0] if col.errors else None
        return Probe(point, None, first.message if first else "the member does not check"), col.errors
    return Probe(point, g), []


def _at_text(names: list[str], point: tuple[Fraction, ...]) -> str:
    return ", ".join(f"{n} = {exact_text(x)}" for n, x in zip(names, point, strict=True))


def family(ctx: Context, d: ast.FamilyDecl) -> Family | None:
    """The family `d` declares; None after an error in its head, its names or its robot."""
    col, n0 = ctx.col, len(ctx.col.errors)
    key = ctx.out.origin[d.name.text]
    params = _params(ctx, d)
    robot = robot_ref(ctx, d.robot, key)
    names = [p.name.text for p in d.params]
    for num in affine_nums((d.settings, d.rules)):
        assert num.affine is not None
        for n, _ in num.affine.coefs:
            if n.text not in names:
                col.add(codes.UNKNOWN_PARAMETER, f"family {d.name.text!r} has no parameter {n.text!r}", n.span,
                        did_you_mean(n.text, names, "parameters: ")
                        or f"declare it: `family {d.name.text}({n.text} in [LO, HI]) on …`")
    if params is None or robot is None or len(col.errors) > n0:
        return None
    events = _leg_events(d, robot.leg_ids, names)
    atoms = [_linear(n, names) for n in affine_nums(d.settings)]
    if len(params) == 1:
        bps = breakpoints(events, atoms, params[0])
        if bps is None:
            col.add(codes.FAMILY_INVALID, f"family {d.name.text!r} has more than {MAX_BREAKPOINTS} points where its "
                    "events change order", d.name.span, "narrow the parameter's range")
            return None
        points = [bps[0]]
        for a, b in zip(bps, bps[1:], strict=False):
            points += [(a + b) / 2, b]
        checked = [_probe(ctx, d, names, (x,), key) for x in points]
        if all(p.gait is None for p, _ in checked):  # no member is a gait: say why, where it is written
            p, ds = checked[0]
            col.extend(diag(x.code, x.message, x.span, x.hint,
                            (*x.notes, f"in family {d.name.text!r} at {_at_text(names, p.point)}: no member is a gait"))
                       for x in ds)
            return None
        probes = tuple(p for p, _ in checked)
        boxes: tuple = ()
    elif len(params) == 2:
        bps = []
        plane = _Plane(ctx, d, names, key, _lines(events, atoms, params))
        box = ((params[0].lo, params[0].hi), (params[1].lo, params[1].hi))
        points = plane.faces(box)
        if points is None:
            col.add(codes.FAMILY_INVALID, f"family {d.name.text!r} has more than {MAX_PROBES} faces in its "
                    "parameter box where its events change order", d.name.span, "narrow the parameters' ranges")
            return None
        probes = tuple(plane.probe(x) for x in points)
        if all(p.gait is None for p in probes):
            return _no_member(ctx, d, names, key, probes[0].point)
        boxes = () if all(plane.valid(x) for x in points) else plane.valid_boxes(box, points)
    else:
        col.add(codes.FAMILY_NOT_DECIDED, f"family {d.name.text!r} has {len(params)} parameters: gaitc decides the "
                "validity of families of one or two parameters", d.span,
                "check members (`gait m = F(…)`) one by one, or fix all but two parameters")
        bps, probes, boxes = [], (), ()
    def build(name: str, point: tuple[Fraction, ...]) -> tuple[Gait | None, list[Diagnostic]]:
        with _isolated(ctx) as mine:
            g = gait(ctx, _as_gait(d, ast.Name(name, d.name.span), dict(zip(names, point, strict=True)), d.span),
                     key)
        return g, mine.items

    return Family(name=d.name.text, source=ctx.display(key), span=d.name.span, robot=robot, params=params,
                  events=events, breakpoints=tuple(bps), probes=probes, rule=robot.rule, boxes=boxes, member=build)


def _no_member(ctx: Context, d: ast.FamilyDecl, names: list[str], key: str, point: tuple[Fraction, ...]) -> None:
    """No member is a gait: its errors, where they are written."""
    _, ds = _probe(ctx, d, names, point, key)
    ctx.col.extend(diag(x.code, x.message, x.span, x.hint,
                        (*x.notes, f"in family {d.name.text!r} at {_at_text(names, point)}: no member is a gait"))
                   for x in ds)


# ------------------------------------------------------------------ two parameters
# The lines a·p = c of the parameter plane where two events meet (mod 1), an event crosses
# the cycle's origin, or a value crosses 0 or 1: validity is constant on each face (vertex,
# edge, open cell) of their arrangement, so one member per face decides the box exactly.

Line = tuple[Fraction, Fraction, Fraction]  # a x + b y = c, scaled so the first nonzero of a, b is 1


def _norm(a: Fraction, b: Fraction, c: Fraction) -> Line:
    k = a if a != 0 else b
    return (a / k, b / k, c / k)


def _lines(events: tuple[tuple[Affine, ...], ...], atoms: list[Affine], params: tuple[Param, ...]) -> list[Line]:
    (x0, x1), (y0, y1) = (params[0].lo, params[0].hi), (params[1].lo, params[1].hi)
    out: set[Line] = set()

    def add(f: Affine, values: range | tuple[int, ...]) -> None:
        a, b = f.coefs
        if a == 0 and b == 0:
            return
        for k in values:
            out.add(_norm(a, b, k - f.const))

    def whole(f: Affine) -> range:
        corners = [f.at((x, y)) for x in (x0, x1) for y in (y0, y1)]
        return range(math.ceil(min(corners)), math.floor(max(corners)) + 1)

    flat = [e for leg in events for e in leg]
    for i, e in enumerate(flat):
        add(e, whole(e))
        for f in flat[i + 1:]:
            add(e - f, whole(e - f))
    for a in atoms:
        add(a, (0, 1))
    return sorted(out)


class _Plane:
    """A two-parameter family's arrangement, and its members checked once per point."""

    def __init__(self, ctx: Context, d: ast.FamilyDecl, names: list[str], key: str, lines: list[Line]):
        self.ctx, self.d, self.names, self.key, self.lines = ctx, d, names, key, lines
        self.cache: dict[tuple[Fraction, ...], Probe] = {}
        self.checked = 0

    def probe(self, x: tuple[Fraction, ...]) -> Probe:
        if x not in self.cache:
            self.cache[x] = _probe(self.ctx, self.d, self.names, x, self.key)[0]
        return self.cache[x]

    def valid(self, x: tuple[Fraction, ...]) -> bool:
        g = self.probe(x).gait
        return g is not None and stance_valid(g)

    def _critical(self, box) -> tuple[list[Line], list[Fraction], list[Fraction]]:
        """The lines with the box's edges, and the sorted x and y coordinates of every vertex
        of their arrangement inside the box (the box's corners among them)."""
        (x0, x1), (y0, y1) = box
        zero, one = Fraction(0), Fraction(1)
        lines = [*self.lines, (zero, one, y0), (zero, one, y1), (one, zero, x0), (one, zero, x1)]
        xs, ys = {x0, x1}, {y0, y1}
        for i, (a, b, c) in enumerate(lines):
            for a2, b2, c2 in lines[i + 1:]:
                det = a * b2 - a2 * b
                if det != 0:
                    x, y = (c * b2 - c2 * b) / det, (a * c2 - a2 * c) / det
                    if x0 <= x <= x1 and y0 <= y <= y1:
                        xs.add(x)
                        ys.add(y)
        return lines, sorted(xs), sorted(ys)

    def faces(self, box) -> list[tuple[Fraction, Fraction]] | None:
        """A point on every face of the arrangement inside `box` (with the box's own edges):
        on the vertical through each vertex and half-way between two such verticals, every
        crossing with a line and the midpoint between two crossings. Between two verticals
        no lines cross, so each open cell and each edge meets a half-way vertical, and every
        vertex and vertical edge lies on a vertical through a vertex."""
        (x0, x1), (y0, y1) = box
        lines, cols, _ = self._critical(box)
        verticals = sorted(cols + [(u + v) / 2 for u, v in zip(cols, cols[1:], strict=False)])
        out: list[tuple[Fraction, Fraction]] = []
        for x in verticals:
            ys = sorted({y0, y1} | {(c - a * x) / b for a, b, c in lines if b != 0 and y0 <= (c - a * x) / b <= y1})
            out += [(x, y) for y in ys] + [(x, (u + v) / 2) for u, v in zip(ys, ys[1:], strict=False)]
            if len(out) > MAX_PROBES:
                return None
        return out

    def box_valid(self, box) -> bool:
        pts = self.faces(box)
        return pts is not None and all(self.valid(p) for p in pts)

    def valid_boxes(self, box, points) -> tuple:
        """Valid boxes on the grid of the probes' coordinates (vertices and the midpoints between
        them): from each valid point not yet covered, the grid cell above and right of it grown
        one grid step at a time, in each direction while the box stays valid (each box decided
        exactly, as the whole box is)."""
        xs, ys = sorted({p[0] for p in points}), sorted({p[1] for p in points})
        found: list = []
        for sx, sy in (p for p in points if self.valid(p)):
            if len(found) >= MAX_BOXES:
                break
            if any(bx[0][0] <= sx <= bx[0][1] and bx[1][0] <= sy <= bx[1][1] for bx in found):
                continue
            i = max(k for k, x in enumerate(xs) if x <= sx)
            j = max(k for k, y in enumerate(ys) if y <= sy)
            at = [i, min(i + 1, len(xs) - 1), j, min(j + 1, len(ys) - 1)]  # grid indices lo x, hi x, lo y, hi y

            def box_of(k: list[int]):
                return ((xs[k[0]], xs[k[1]]), (ys[k[2]], ys[k[3]]))

            if not self.box_valid(box_of(at)):
                continue
            grown = True
            while grown:
                grown = False
                for side, step in ((0, -1), (1, 1), (2, -1), (3, 1)):
                    trial = list(at)
                    trial[side] += step
                    if not (0 <= trial[side] < (len(xs) if side < 2 else len(ys))):
                        continue
                    if self.box_valid(box_of(trial)):
                        at, grown = trial, True
            found.append(box_of(at))
        return tuple(found)


def stance_valid(g: Gait) -> bool:
    """Whether the rule of `g` holds at every phase (the exact sweep `analysis` makes)."""
    from ..rules import Always, Evaluator
    from ..stance import sweep

    if isinstance(g.rule, Always):
        return True
    ev = Evaluator(g.rule, g.robot.positions, g.robot.com)
    intervals = sweep([g.stance_pieces(i) for i in range(len(g.robot.legs))], Fraction(0), Fraction(1))
    return all(ev.holds(iv.mask) for iv in intervals)


def member(ctx: Context, d: ast.MemberDecl) -> Gait | None:
    """The gait `gait NAME = FAMILY(p = v, …)` declares; None after an error."""
    col = ctx.col
    key = ctx.out.origin[d.name.text]
    fd = lookup(ctx, d.family, "family", key, codes.UNKNOWN_FAMILY)
    if fd is None or not isinstance(fd, ast.FamilyDecl):
        return None
    fam = ctx.out.families.get(fd.name.text)
    if fam is None:  # (its own errors were reported)
        return None
    names = [p.name for p in fam.params]
    env: dict[str, Fraction] = {}
    ok = True
    for a in d.args:
        if a.name.text not in names:
            col.add(codes.UNKNOWN_PARAMETER, f"family {fam.name!r} has no parameter {a.name.text!r}", a.name.span,
                    did_you_mean(a.name.text, names, "parameters: "))
            ok = False
        elif a.name.text in env:
            col.add(codes.BAD_MEMBER, f"parameter {a.name.text!r} is given twice", a.span, "give it once")
            ok = False
        else:
            p = fam.params[names.index(a.name.text)]
            if not p.lo <= a.value.value <= p.hi:
                col.add(codes.BAD_MEMBER, f"{a.name.text} = {a.value.text} is outside its range "
                        f"[{exact_text(p.lo)}, {exact_text(p.hi)}]", a.value.span,
                        f"family {fam.name!r} is declared for {a.name.text} in [{exact_text(p.lo)}, {exact_text(p.hi)}]")
                ok = False
            env[a.name.text] = a.value.value
    missing = [n for n in names if n not in env and all(a.name.text != n for a in d.args)]
    if missing:
        col.add(codes.BAD_MEMBER, f"gait {d.name.text!r} gives no value for parameter(s) {', '.join(missing)} of "
                f"family {fam.name!r}", d.span,
                "give every parameter: `" + f"{fam.name}(" + ", ".join(f"{n} = …" for n in names) + ")`")
        ok = False
    if not ok:
        return None
    g = gait(ctx, _as_gait(fd, d.name, env, d.span), ctx.out.origin[fd.name.text])
    # names are read in the family's file, but the gait is declared here: its source is this
    # file (what reports print, and what `gaitc transition` imports a member from)
    return None if g is None else dataclasses.replace(g, source=ctx.display(key))
