"""Families: a `family` block → a model `Family` (parameters, affine stance events, and its
members at the points that decide validity), and `gait NAME = FAMILY(p = v, …)` → the
member, an ordinary `Gait` built by substituting the values into the family's body and
checking that as a gait block (docs/families.md)."""

from __future__ import annotations

import dataclasses
import itertools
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
MAX_PROBES = 20_000  # members checked for a family of several parameters (each a full gait check)
MAX_BOXES = 8  # valid boxes reported for a family of several parameters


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


def _limit_atoms(d: ast.FamilyDecl, robot: Any, names: list[str]) -> list[Affine]:
    """Each keyframe angle of a limited joint that depends on a parameter, less each of the
    joint's limits (in the angle's own unit): where one is 0 the member's keyframe check
    (G311) changes its verdict, so it is a breakpoint as an event's crossing is. A limit is
    read back in the keyframe's unit to the nearest fraction of denominator at most 10⁶, so
    `40 deg` against keyframes in deg is exactly 40 (against rad, within 10⁻¹² of it, the
    tolerance a gait's own check allows)."""
    from .units import ANGLE

    limited = {j.name: j for j in robot.joints if j.kind == "limited" and j.lower is not None}
    zero = (Fraction(0),) * len(names)
    out: list[Affine] = []
    for st in d.settings:
        if st.key != "shape" or not isinstance(st.value, ast.Keyframes):
            continue
        joints = [limited[st.joint.text]] if st.joint is not None and st.joint.text in limited else \
            list(limited.values()) if st.joint is None else []
        for k in st.value.keys:
            if k.angle.affine is None or k.unit is None or k.unit.name not in ANGLE:
                continue
            for j in joints:
                for limit in (j.lower, j.upper):
                    level = Fraction(limit / ANGLE[k.unit.name]).limit_denominator(10**6)
                    out.append(_linear(k.angle, names) - Affine(level, zero))
    return out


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
            slope = a.coefs[0]
            if slope != 0 and lo <= (x := (edge - a.const) / slope) <= hi:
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
    atoms = [_linear(n, names) for n in affine_nums(d.settings)] + _limit_atoms(d, robot, names)
    if len(params) == 1:
        bps = breakpoints(events, atoms, params[0])
        if bps is None:
            col.add(codes.FAMILY_TOO_BIG, f"family {d.name.text!r} has more than {MAX_BREAKPOINTS} points where its "
                    "events change order", d.name.span, "narrow the parameter's range")
            return None
        xs = [bps[0]]
        for a, b in zip(bps, bps[1:], strict=False):
            xs += [(a + b) / 2, b]
        checked = [_probe(ctx, d, names, (x,), key) for x in xs]
        if all(p.gait is None for p, _ in checked):  # no member is a gait: say why, where it is written
            p, ds = checked[0]
            col.extend(diag(x.code, x.message, x.span, x.hint,
                            (*x.notes, f"in family {d.name.text!r} at {_at_text(names, p.point)}: no member is a gait"))
                       for x in ds)
            return None
        probes = tuple(p for p, _ in checked)
        boxes: tuple[Box, ...] = ()
    else:
        bps = []
        arr = _Arrangement(ctx, d, names, key, _planes(events, atoms, params))
        box = tuple((p.lo, p.hi) for p in params)
        points = arr.faces(box)
        if points is None:
            col.add(codes.FAMILY_TOO_BIG, f"family {d.name.text!r} has more than {MAX_PROBES} faces in its "
                    "parameter box where its events change order", d.name.span,
                    "narrow the parameters' ranges" + (", or fix some of them" if len(params) > 2 else ""))
            return None
        probes = tuple(arr.probe(x) for x in points)
        if all(p.gait is None for p in probes):
            _no_member(ctx, d, names, key, probes[0].point)
            return None
        arr.index(box, points)
        boxes = () if not arr.bad else arr.valid_boxes(box, points)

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


# ------------------------------------------------------------------ several parameters
# The hyperplanes a·p = c of the parameter box where two events meet (mod 1), an event
# crosses the cycle's origin, or a value crosses 0 or 1: validity is constant on each face
# (vertex, edge, …, open cell) of their arrangement, so one member per face decides the box
# exactly. A point on every face comes from slicing: fix the first parameter at the first
# coordinate of every vertex and half-way between two of them; each slice is an arrangement
# of one dimension less (docs/families.md).

Plane = tuple[tuple[Fraction, ...], Fraction]  # a·p = c, scaled so the first nonzero of a is 1
Box = tuple[tuple[Fraction, Fraction], ...]  # (lo, hi) per parameter
Point = tuple[Fraction, ...]
MAX_SYSTEMS = 2_000_000  # d×d systems solved for one box's vertices: beyond it, say it is too big


def _norm(a: tuple[Fraction, ...], c: Fraction) -> Plane:
    k = next(x for x in a if x != 0)
    return (tuple(x / k for x in a), c / k)


def _planes(events: tuple[tuple[Affine, ...], ...], atoms: list[Affine], params: tuple[Param, ...]) -> list[Plane]:
    """Where an event, or the difference of two, is a whole number inside the box (the whole
    numbers between its least and greatest value at the box's corners), and where a value
    is 0 or 1."""
    corners = list(itertools.product(*((p.lo, p.hi) for p in params)))
    out: set[Plane] = set()

    def add(f: Affine, values: range | tuple[int, ...]) -> None:
        if all(x == 0 for x in f.coefs):
            return
        for k in values:
            out.add(_norm(f.coefs, k - f.const))

    def whole(f: Affine) -> range:
        at = [f.at(x) for x in corners]
        return range(math.ceil(min(at)), math.floor(max(at)) + 1)

    flat = [e for leg in events for e in leg]
    for i, e in enumerate(flat):
        add(e, whole(e))
        for f in flat[i + 1:]:
            add(e - f, whole(e - f))
    for a in atoms:
        add(a, (0, 1))
    return sorted(out)


def _solve(rows: tuple[Plane, ...]) -> Point | None:
    """The one point on every plane of `rows` (d planes in d dimensions), exactly; None when
    they are not independent."""
    n = len(rows)
    m = [[*a, c] for a, c in rows]
    for col in range(n):
        piv = next((r for r in range(col, n) if m[r][col] != 0), None)
        if piv is None:
            return None
        m[col], m[piv] = m[piv], m[col]
        head = m[col][col]
        m[col] = [x / head for x in m[col]]
        for r in range(n):
            if r != col and m[r][col] != 0:
                k = m[r][col]
                m[r] = [x - k * y for x, y in zip(m[r], m[col], strict=True)]
    return tuple(m[r][n] for r in range(n))


def _meets(plane: Plane, box: Box) -> bool:
    """Whether the plane meets the closed box."""
    a, c = plane
    lo = sum((min(x * b0, x * b1) for x, (b0, b1) in zip(a, box, strict=True)), Fraction(0))
    hi = sum((max(x * b0, x * b1) for x, (b0, b1) in zip(a, box, strict=True)), Fraction(0))
    return lo <= c <= hi


def _inside(x: Point, box: Box) -> bool:
    return all(b0 <= v <= b1 for v, (b0, b1) in zip(x, box, strict=True))


def _walls(box: Box) -> list[Plane]:
    d = len(box)
    unit = [tuple(Fraction(int(i == k)) for i in range(d)) for k in range(d)]
    return [(unit[k], v) for k, (lo, hi) in enumerate(box) for v in (lo, hi)]


def _between(xs: list[Fraction]) -> list[Fraction]:
    return [(u + v) / 2 for u, v in zip(xs, xs[1:], strict=False)]


class _Arrangement:
    """A family's arrangement of planes over its box of two or more parameters, and its
    members checked once per point."""

    def __init__(self, ctx: Context, d: ast.FamilyDecl, names: list[str], key: str, planes: list[Plane]):
        self.ctx, self.d, self.names, self.key, self.planes = ctx, d, names, key, planes
        self.cache: dict[Point, Probe] = {}
        self.solved: dict[tuple[Plane, ...], Point | None] = {}
        self.box: Box = ()
        self.by_sign: dict[tuple[int, ...], bool] = {}
        self.bad: list[Point] = []
        self.boxes_seen: dict[Box, bool] = {}
        self.live: list[Plane] = []
        self.signs: dict[Point, tuple[int, ...]] = {}

    def probe(self, x: Point) -> Probe:
        if x not in self.cache:
            self.cache[x] = _probe(self.ctx, self.d, self.names, x, self.key)[0]
        return self.cache[x]

    def valid(self, x: Point) -> bool:
        g = self.probe(x).gait
        return g is not None and stance_valid(g)

    def _vertex(self, rows: tuple[Plane, ...]) -> Point | None:
        if rows not in self.solved:
            self.solved[rows] = _solve(rows)
        return self.solved[rows]

    def _critical(self, planes: list[Plane], box: Box) -> list[Fraction] | None:
        """The sorted first coordinates of every vertex inside `box` of the arrangement of
        `planes` with the box's walls (d independent planes meeting in one point; the box's
        corners among them). None when there are more than MAX_SYSTEMS systems to solve."""
        d = len(box)
        rows = [*planes, *_walls(box)]
        if math.comb(len(rows), d) > MAX_SYSTEMS:
            return None
        xs = {box[0][0], box[0][1]}
        for sub in itertools.combinations(rows, d):
            x = self._vertex(sub) if d > 2 else _solve(sub)  # (a slice's planes are new each time)
            if x is not None and _inside(x, box):
                xs.add(x[0])
        return sorted(xs)

    def faces(self, box: Box, planes: list[Plane] | None = None) -> list[Point] | None:
        """A point on every face of the arrangement inside `box` (with the box's own walls):
        every slice at the first coordinate of a vertex, and half-way between two such, and
        on each slice (an arrangement of one dimension less) a point on each of its faces;
        in one dimension, every root and the midpoint between two. Between two slices through
        vertices the first coordinate of no vertex lies, so a face whose first coordinates
        span an interval has a vertex at each end (the least and greatest first coordinate of
        its closure, a polytope) and meets a half-way slice; a face of one first coordinate
        lies in the slice through its vertices. A face met by a slice is a face of the
        slice's arrangement, which the slice's points meet. None past MAX_PROBES points."""
        planes = [p for p in (self.planes if planes is None else planes) if _meets(p, box)]
        (x0, x1), rest = box[0], box[1:]
        if not rest:
            roots = sorted({x0, x1} | {c / a[0] for a, c in planes if x0 <= c / a[0] <= x1})
            return [(x,) for x in roots + _between(roots)]
        cols = self._critical(planes, box)
        if cols is None:
            return None
        out: list[Point] = []
        for x in sorted(cols + _between(cols)):
            cut = {_norm(a[1:], c - a[0] * x) for a, c in planes if any(v != 0 for v in a[1:])}
            inner = self.faces(rest, sorted(cut))
            if inner is None:
                return None
            out += [(x, *p) for p in inner]
            if len(out) > MAX_PROBES:
                return None
        return out

    def index(self, box: Box, points: list[Point]) -> None:
        """Record the verdict of the member at each of `points` (one on every face of the
        whole box) by its face's sign vector: a face is the set of points on one side of, or
        on, each plane and wall (convex, so one face per sign vector), and validity is the
        same all over it. A sub-box's faces are then decided by lookup, with no member built."""
        self.box = box
        self.live = [p for p in self.planes if _meets(p, box)]  # the others keep one side
        self.by_sign = {self._sign(x): self.valid(x) for x in points}
        self.bad = [x for x in points if not self.by_sign[self._sign(x)]]

    def _sign(self, x: Point) -> tuple[int, ...]:
        if x in self.signs:
            return self.signs[x]
        out = []
        for a, c in self.live:
            v = sum((ai * xi for ai, xi in zip(a, x, strict=True)), Fraction(0)) - c
            out.append((v > 0) - (v < 0))
        out += [(v > lo) - (v < lo) + (v > hi) - (v < hi) for v, (lo, hi) in zip(x, self.box, strict=True)]
        self.signs[x] = sign = tuple(out)
        return sign

    def _valid_at(self, x: Point) -> bool:
        sign = self._sign(x)
        return self.by_sign[sign] if sign in self.by_sign else self.valid(x)

    def box_valid(self, box: Box) -> bool:
        if any(_inside(x, box) for x in self.bad):
            return False
        if box not in self.boxes_seen:
            pts = self.faces(box)
            self.boxes_seen[box] = pts is not None and all(self._valid_at(p) for p in pts)
        return self.boxes_seen[box]

    def valid_boxes(self, box: Box, points: list[Point]) -> tuple[Box, ...]:
        """Valid boxes on the grid of the probes' coordinates (vertices and the midpoints between
        them): from each valid point not yet covered, the grid cell above it in every
        coordinate, each of its 2·d sides in turn pushed out as far as the box stays valid
        (a binary search: a box inside a valid box is valid), until no side moves. Each box
        is decided exactly, as the whole box is. Maximal on that grid, not necessarily among
        all boxes."""
        d = len(box)
        grid = [sorted({p[k] for p in points}) for k in range(d)]
        found: list[Box] = []

        def box_of(ix: list[int]) -> Box:
            return tuple((grid[k][ix[2 * k]], grid[k][ix[2 * k + 1]]) for k in range(d))

        for start in (p for p in points if self._valid_at(p)):
            if len(found) >= MAX_BOXES:
                break
            if any(_inside(start, bx) for bx in found):
                continue
            at: list[int] = []  # grid indices: lo, hi of the first coordinate, lo, hi of the second, …
            for k in range(d):
                i = max(n for n, v in enumerate(grid[k]) if v <= start[k])
                at += [i, min(i + 1, len(grid[k]) - 1)]
            if not self.box_valid(box_of(at)):
                continue
            grown = True
            while grown:
                grown = False
                for side in range(2 * d):
                    up = side % 2 == 1
                    ok, far = at[side], len(grid[side // 2]) - 1 if up else 0  # ok is valid; is far?
                    while ok != far:
                        mid = (ok + far + 1) // 2 if up else (ok + far) // 2
                        trial = list(at)
                        trial[side] = mid
                        if self.box_valid(box_of(trial)):
                            ok = mid
                        else:
                            far = mid - 1 if up else mid + 1
                    if ok != at[side]:
                        at[side], grown = ok, True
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
                        f"family {fam.name!r} is declared for {a.name.text} in "
                        f"[{exact_text(p.lo)}, {exact_text(p.hi)}]")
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
