"""Reports: the JSON document of SPEC §4 and the text a person reads (paper Fig. 5/6 as a table).

Exact values (fractions) become floats (the nearest double) only here.
"""

from __future__ import annotations

from fractions import Fraction

from . import codes
from .analysis import GaitAnalysis, StanceAnalysis
from .model import Robot

SCHEMA_VERSION = 1


def _f(x) -> float:
    return float(x)


def legs_of(robot: Robot, mask: int) -> list[str]:
    return [leg.id for i, leg in enumerate(robot.legs) if mask >> i & 1]


def stance_json(s: StanceAnalysis, robot: Robot) -> dict:
    return {
        "min": s.min_count,
        "max": s.max_count,
        "class": s.class_name,
        "intervals": [{"start": _f(iv.start), "end": _f(iv.end), "count": iv.count, "legs": legs_of(robot, iv.mask)}
                      for iv in s.intervals],
    }


def validity_json(s: StanceAnalysis, robot: Robot) -> dict:
    out = {
        "valid": s.valid,
        "rule": s.rule,
        "violations": [{"start": _f(v.start), "end": _f(v.end), "count": v.mask.bit_count(),
                        "legs": legs_of(robot, v.mask), "reason": v.reason} for v in s.violations],
    }
    if s.dynamic:
        out["note"] = "dynamic"
    if s.min_margin is not None:
        out["min_margin_m"] = s.min_margin
    return out


def gait_report(a: GaitAnalysis) -> dict:
    """The §4 report of a gait, without its table."""
    g = a.gait
    r = g.robot
    out: dict = {
        "gaitc": SCHEMA_VERSION,
        "kind": "gait",
        "name": g.name,
        "robot": r.name,
        "source": g.source,
        "legs": r.leg_ids,
        "leg_labels": [leg.label for leg in r.legs],
        "period_s": _f(g.period),
        "frequency_hz": _f(g.frequency),
        "offset": [_f(x) for x in g.offsets],
        "duty": [_f(x) for x in g.duties],
    }
    if g.windowed:
        out["stance_windows"] = [[{"start": _f(w.start), "end": _f(w.end)} for w in ws] if ws is not None else None
                                 for ws in g.windows]
    if g.strides is not None:
        out["stride_m"] = [_f(x) for x in g.strides]
    if a.ground_speeds is not None:
        out["ground_speed_m_s"] = _f(a.ground_speed)
        out["ground_speed_per_leg_m_s"] = [_f(x) for x in a.ground_speeds]
        speeds = g.window_speeds()
        if g.windowed and speeds is not None:
            out["ground_speed_per_window_m_s"] = [[_f(x) for x in row] for row in speeds]
    out["stance"] = stance_json(a.stance, r)
    out["validity"] = validity_json(a.stance, r)
    if r.joints and a.curves:
        f = float(g.frequency)
        joints = []
        for j, joint in enumerate(r.joints):
            peak = max(a.curves[i][j].max_rate() for i in range(len(r.legs))) * f
            entry = {"name": joint.name, "kind": joint.kind, "peak_speed_rad_s": peak}
            if joint.max_speed is not None:
                entry["max_speed_rad_s"] = joint.max_speed
            joints.append(entry)
        out["joints"] = joints
    out["diagnostics"] = [d.to_json() for d in a.diagnostics]
    return out


# ----------------------------------------------------------------- text

def num(x: Fraction | float, digits: int = 6) -> str:
    return f"{float(x):.{digits}g}"


def windows_text(windows) -> str:
    """A leg's stance windows as `A -> B, …` (phases as decimals)."""
    return ", ".join(f"{num(w.start)} -> {num(w.end)}" for w in windows)


def stance_table_text(s: StanceAnalysis, robot: Robot, unit: str = "phase") -> list[str]:
    width = max(4, max(len(" ".join(legs_of(robot, iv.mask))) for iv in s.intervals))
    head = f"    {'start':>10}  {'end':>10}  {'count':>5}  {'legs down':<{width}}"
    lines = [f"  stance intervals ({unit}):", head.rstrip()]
    bad = {(v.start, v.end) for v in s.violations}
    for iv in s.intervals:
        flag = "  ✗ invalid" if (iv.start, iv.end) in bad else ""
        lines.append(f"    {num(iv.start):>10}  {num(iv.end):>10}  {iv.count:>5}  "
                     f"{' '.join(legs_of(robot, iv.mask)) or '—':<{width}}{flag}".rstrip())
    return lines


def stance_range(s: StanceAnalysis) -> str:
    """'3' when the count never changes, else '3–5' (min–max legs down)."""
    return str(s.min_count) if s.min_count == s.max_count else f"{s.min_count}–{s.max_count}"


def airborne_text(s: StanceAnalysis, unit: str = "of the cycle") -> str:
    """'airborne 0.6 of the cycle, in 1 interval' when no foot is down somewhere, else ''."""
    gaps = [iv for iv in s.intervals if not iv.mask]
    if not gaps:
        return ""
    total = sum(iv.end - iv.start for iv in gaps)
    return f"airborne {num(total, 4)} {unit}, in {len(gaps)} interval{'s' * (len(gaps) != 1)}"


def verdict_text(s: StanceAnalysis, short: bool = False) -> str:
    """The verdict in words; `short` drops the explanation of a dynamic gait (figure titles)."""
    if s.dynamic:
        return "dynamic (valid when always)" + ("" if short else ": not statically supported by design")
    if s.valid:
        return "valid"
    return f"INVALID on {len(s.violations)} interval{'s' * (len(s.violations) != 1)}"


def gait_text(a: GaitAnalysis) -> str:
    g, r = a.gait, a.gait.robot
    lines = [f"gait {g.name} on {r.name}  ({g.source})"]
    speed = f", ground speed {num(a.ground_speed, 4)} m/s" if a.ground_speed is not None else ""
    lines.append(f"  period {num(g.period)} s ({num(g.frequency, 4)} Hz){speed}")
    lines.append(f"    {'leg':<8} {'offset':>8} {'duty':>8}" + (f" {'stride m':>9}" if g.strides else ""))
    for i, leg in enumerate(r.legs):
        row = f"    {leg.id:<8} {num(g.offsets[i]):>8} {num(g.duties[i]):>8}"
        if g.strides:
            row += f" {num(g.strides[i]):>9}"
        if g.windowed and g.windows[i] is not None:
            row += f"  stance {windows_text(g.leg_windows(i))}"
        lines.append(row)
    lines += stance_table_text(a.stance, r)
    s = a.stance
    lines.append(f"  stance count: min {s.min_count}, max {s.max_count} → {s.class_name}")
    lines.append(f"  rule: {s.rule}")
    air = airborne_text(s)
    if s.min_margin is not None:  # (over the intervals with a foot down)
        margin = f" (min margin {s.min_margin:.4g} m" + (f" with a foot down; {air})" if air else ")")
    else:
        margin = f" ({air})" if air else ""
    lines.append(f"  verdict: {verdict_text(s)}{margin}")
    for v in s.violations:
        lines.append(f"    [{num(v.start)}, {num(v.end)}): {v.reason}")
    return "\n".join(lines)


def gait_summary_line(a: GaitAnalysis) -> str:
    s = a.stance
    joint_errors = [d for d in a.diagnostics if d.severity == "error" and d.code != codes.GAIT_INVALID]
    verdict = verdict_text(s)
    if joint_errors and s.valid:
        verdict = "joint errors"
    return (f"{a.gait.source}: gait {a.gait.name}: {verdict}, {s.class_name} "
            f"(stance {stance_range(s)}, rule: {s.rule})")


def _exact(x: Fraction) -> str:
    """An exact rational as a string: `-1/4`, `1`."""
    return str(x)


def _range_json(r) -> dict:
    out = {"min": _exact(r.lo), "max": _exact(r.hi), "min_included": r.lo_included, "max_included": r.hi_included}
    return out


def family_report(a) -> dict:
    """The report of a family (`kind: "family"`): its parameters and exact valid set."""
    f = a.family
    return {
        "gaitc": SCHEMA_VERSION,
        "kind": "family",
        "name": f.name,
        "robot": f.robot.name,
        "source": f.source,
        "parameters": [{"name": p.name, "min": _exact(p.lo), "max": _exact(p.hi)} for p in f.params],
        "valid": a.ok,
        "decided": a.decided,
        **(_one_parameter(a) if len(f.params) == 1 else _box_json(a)),
    }


def _finite(x: float | None) -> float | None:
    return None if x is None or x in (float("inf"), float("-inf")) else x


def _joint_json(j) -> dict:
    import math

    return {"joint": j.joint, "max_speed_rad_s": _finite(j.max_speed), "speed_proven": j.max_speed is not None,
            "speed_unbounded": j.max_speed == math.inf, "max_speed_at": j.max_speed_at,
            "fastest_member_rad_s": j.fastest, "fastest_member_at": j.fastest_at,
            "min_deg": None if j.lowest is None else math.degrees(j.lowest),
            "max_deg": None if j.highest is None else math.degrees(j.highest), "angles_exact": j.angles_exact,
            "outside_range": [{"min": a, "max": b} for a, b in j.outside]}


def _one_parameter(a) -> dict:
    return {
        "joints": [_joint_json(j) for j in a.joints],
        "valid_set": [_range_json(r) for r in a.valid_set],
        "class_by_interval": [{**_range_json(r), "class": r.class_name, "valid": r.valid}
                              for r in a.class_by_interval],
        "breakpoints": [_exact(b) for b in a.family.breakpoints],
    }


def _box_json(a) -> dict:
    f = a.family
    ce = a.counterexample
    return {
        "joints": [_box_joint_json(f, j) for j in a.box_joints],
        "counterexample": None if ce is None else {
            "point": {p.name: _exact(x) for p, x in zip(f.params, ce[0], strict=True)}, "reason": ce[1]},
        "valid_boxes": [[{"name": p.name, "min": _exact(lo), "max": _exact(hi)}
                         for p, (lo, hi) in zip(f.params, box, strict=True)] for box in f.boxes],
        "members_checked": len(f.probes),
    }


def _box_joint_json(f, j) -> dict:
    import math

    def point(x):
        return None if x is None else {p.name: _exact(v) for p, v in zip(f.params, x, strict=True)}

    return {"joint": j.joint, "speed_bound_rad_s": _finite(j.speed_bound), "speed_proven": j.speed_bound is not None,
            "speed_unbounded": j.speed_bound == math.inf, "fastest_member_rad_s": j.fastest,
            "fastest_member_at": point(j.fastest_at),
            "min_deg": None if j.lowest is None else math.degrees(j.lowest),
            "max_deg": None if j.highest is None else math.degrees(j.highest), "angles_exact": j.angles_exact}


def _box_text(f, box) -> str:
    from .analysis import fmt_value

    return ", ".join(f"{p.name} in [{fmt_value(lo)}, {fmt_value(hi)}]" for p, (lo, hi) in zip(f.params, box,
                                                                                           strict=True))


def family_summary_line(a) -> str:
    """`family climb: valid for turn in [-1, 0.4]; at turn = 0.7 stance 0 < 3 on [0.47, 0.5)`."""
    from .analysis import fmt_value

    f = a.family
    if len(f.params) != 1:
        return _box_summary(a)
    p = f.params[0]
    vs = a.valid_set
    if a.stance_ok:
        line = f"{f.source}: family {f.name}: valid for every {p.name} in [{fmt_value(p.lo)}, {fmt_value(p.hi)}]"
        joints = [d.message.replace(f"family {f.name!r}, ", "") for d in a.diagnostics if d.severity == "error"]
        return line + "".join(f"; but {m}" for m in joints)
    where = " ∪ ".join(r.text() for r in vs)
    head = f"family {f.name}: valid for {p.name} in {where}" if vs else f"family {f.name}: valid for no {p.name}"
    bad = _first_failure(a)
    return f"{f.source}: {head}; at {p.name} = {fmt_value(bad.point)} {bad.why}"


def _box_summary(a) -> str:
    from .analysis import fmt_value

    f = a.family
    whole = _box_text(f, [(p.lo, p.hi) for p in f.params])
    if a.counterexample is None:
        joints = [d.message.replace(f"family {f.name!r}, ", "") for d in a.diagnostics if d.severity == "error"]
        return f"{f.source}: family {f.name}: valid for every {whole}" + "".join(f"; but {m}" for m in joints)
    point, why = a.counterexample
    at = ", ".join(f"{p.name} = {fmt_value(x)}" for p, x in zip(f.params, point, strict=True))
    boxes = "; ".join(_box_text(f, b) for b in f.boxes) or "none"
    return f"{f.source}: family {f.name}: not valid for every {whole}; at {at} {why}; valid boxes: {boxes}"


def _first_failure(a):
    """The invalid piece to show: a cell (not a lone breakpoint) next to the valid set if
    there is one, else the first invalid piece."""
    bad = [p for p in a.pieces if not p.valid]
    cells = [p for p in bad if p.lo != p.hi]
    return (cells or bad)[0]
