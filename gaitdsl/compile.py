"""Stage 4: checked lookup tables.

A `SampledTable` (the compiler's; `gaitdsl.runtime.Table` is the player's) holds plain
numpy arrays with documented shapes:
  grid      [S]        phase k/S (gaits) or time in seconds (transitions)
  position  [S, L, J]  joint angle, rad, unwrapped (a rotary joint gains 2π per cycle)
  velocity  [S, L, J]  exact time derivative of position, rad/s
  contact   [S, L]     uint8, 1 in stance
Before a table is returned it is verified against the exact model (`verify_gait_table`):
contacts against the exact stance intervals computed independently, positions continuous
and periodic. A table that fails verification is a bug in gaitc, never silently written.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .analysis import FamilyAnalysis, GaitAnalysis
from .model import Affine, Gait, Step
from .stance import Interval

DEFAULT_SAMPLES = 1000
MAX_SAMPLES = 1_000_000


class TableError(AssertionError):
    """A compiled table disagrees with the exact model (an internal error)."""


@dataclass(frozen=True)
class SampledTable:
    kind: str  # "gait" | "transition"
    grid: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    contact: np.ndarray
    legs: tuple[str, ...]
    joints: tuple[str, ...]
    period_s: float  # gait period, or the transition's duration

    @property
    def samples(self) -> int:
        return len(self.grid)


def _local_phase(k: np.ndarray, n: int, offset: Fraction, duty: Fraction):
    """Exact local phase of samples k/n: (u as float, in stance, before the offset)."""
    p, q = offset.numerator, offset.denominator
    a, b = duty.numerator, duty.denominator
    big = n * q * max(a, b, 1) > 2 ** 62
    kk = k.astype(object) if big else k.astype(np.int64)
    num = (kk * q - p * n) % (n * q)  # u = num / (n q), exactly
    stance = num * b < a * n * q
    wrapped = kk * q < p * n
    u = (num.astype(float) if not big else np.array([float(Fraction(int(x), n * q)) for x in num]))
    if not big:
        u = u / (n * q)
    return u, np.asarray(stance, dtype=bool), np.asarray(wrapped, dtype=bool)


def _windowed_local_phase(k: np.ndarray, n: int, steps: tuple[Step, ...]):
    """`_local_phase` for a leg with several stance windows: u is the phase since the first
    window's touchdown (the leg curve's origin, `shapes.build_leg_curve`), stance is exact
    (integers on a common denominator), and float u is kept inside the step and part the
    exact test decided."""
    origin = steps[0].start
    q = math.lcm(*(x.denominator for st in steps for x in (st.start, st.stance, st.length)))
    nq = n * q
    p = int(origin * q)  # exact: q is a multiple of origin's denominator
    kk = k.astype(object) if nq > 2 ** 53 else k.astype(np.int64)  # (below 2^53 num / nq rounds once)
    num = (kk * q - p * n) % nq  # u = num / (n q), exactly
    # each step's touchdown and liftoff on the same scale (integers)
    tds = [int((st.start - origin) % 1 * nq) for st in steps]
    lifts = [td + int(st.stance * nq) for td, st in zip(tds, steps, strict=True)]
    which = np.searchsorted(np.array(tds, dtype=kk.dtype), num, side="right") - 1
    stance = np.asarray(num < np.array(lifts, dtype=kk.dtype)[which], dtype=bool)
    wrapped = np.asarray(kk * q < p * n, dtype=bool)
    u = np.array([float(Fraction(int(x), nq)) for x in num]) if kk.dtype == object else num / nq
    lift_f = np.array([float(Fraction(x, nq)) for x in lifts])[which]
    td_f = np.array([float(Fraction(x, nq)) for x in tds])[which]
    u = np.where(stance & (u >= lift_f), np.nextafter(lift_f, 0.0), u)
    u = np.where(~stance & (u < lift_f), lift_f, u)
    u = np.where(u < td_f, td_f, u)
    return u, stance, wrapped


def gait_table(a: GaitAnalysis, samples: int = DEFAULT_SAMPLES) -> SampledTable:
    """Sample a checked gait at phases k/samples, k = 0..samples-1, and verify the result."""
    g = a.gait
    robot = g.robot
    n_legs, n_joints = len(robot.legs), len(robot.joints)
    k = np.arange(samples)
    grid = k / samples
    contact = np.zeros((samples, n_legs), dtype=np.uint8)
    pos = np.zeros((samples, n_legs, n_joints))
    vel = np.zeros((samples, n_legs, n_joints))
    f = float(g.frequency)
    for i in range(n_legs):
        if g.windowed and g.windows[i] is not None:
            u, stance, wrapped = _windowed_local_phase(k, samples, g.steps(i))
        else:
            u, stance, wrapped = _local_phase(k, samples, g.offsets[i], g.duties[i])
            d = float(g.duties[i])
            # keep float u on the side of the liftoff knot that the exact test decided
            u = np.where(stance & (u >= d), np.nextafter(d, 0.0), u)
            u = np.where(~stance & (u < d), d, u)
        contact[:, i] = stance
        for j, joint in enumerate(robot.joints):
            curve = a.curves[i][j]
            theta, dtheta = curve.evaluate(u)
            if joint.kind == "rotary":
                # θ − turn·wrapped, in place (a turn is 2π per step; subtracting 0.0 changes no value)
                np.subtract(theta, curve.slope, out=theta, where=wrapped)
            pos[:, i, j] = theta
            np.multiply(dtheta, f, out=vel[:, i, j])
    table = SampledTable("gait", grid, pos, vel, contact, tuple(robot.leg_ids),
                  tuple(j.name for j in robot.joints), float(g.period))
    verify_gait_table(a, table)
    return table


def contact_from_intervals(intervals: list[Interval], n_legs: int, samples: int, scale: Fraction = Fraction(1),
                           times: list[Fraction] | None = None) -> np.ndarray:
    """Contacts at samples k/samples·scale from swept intervals (independent of per-leg tests)."""
    out = np.zeros((samples, n_legs), dtype=np.uint8)
    for iv in intervals:
        lo = math.ceil(iv.start * samples / scale)
        hi = math.ceil(iv.end * samples / scale)
        lo, hi = max(lo, 0), min(hi, samples)
        if hi > lo:
            bits = np.array([(iv.mask >> i) & 1 for i in range(n_legs)], dtype=np.uint8)
            out[lo:hi] = bits
    return out


def verify_gait_table(a: GaitAnalysis, t: SampledTable) -> None:
    """Check a gait table against the exact model; raise TableError on any disagreement."""
    g = a.gait
    expect = contact_from_intervals(a.stance.intervals, len(g.robot.legs), t.samples)
    if not np.array_equal(expect, t.contact):
        bad = np.argwhere(expect != t.contact)[0]
        raise TableError(f"contact at sample {bad[0]}, leg {t.legs[bad[1]]} disagrees with the exact stance set")
    if t.position.size == 0:
        return
    if not (np.all(np.isfinite(t.position)) and np.all(np.isfinite(t.velocity))):
        raise TableError("non-finite table entry")
    # continuity: consecutive samples move by at most max|θ'|·Δφ, including across the wrap
    f = float(g.frequency)
    for i in range(len(t.legs)):
        for j, joint in enumerate(g.robot.joints):
            col = t.position[:, i, j]
            step = a.curves[i][j].max_rate() / t.samples
            turn = a.curves[i][j].slope  # what one cycle adds: 2π per step of a rotary joint, else 0
            closed = np.append(col, col[0] + turn)
            jumps = np.abs(np.diff(closed))
            # rounding grows with the angles' magnitude (a centre of 1e9 rad has ulps of 1e-7)
            tol = step * (1 + 1e-9) + 1e-9 + 8 * np.finfo(float).eps * float(np.abs(closed).max())
            if jumps.max() > tol:
                k = int(jumps.argmax())
                raise TableError(f"leg {t.legs[i]} joint {joint.name} jumps {jumps.max():.3g} rad at sample {k}")
            if np.abs(t.velocity[:, i, j]).max() > a.curves[i][j].max_rate() * f * (1 + 1e-9) + 1e-9:
                raise TableError(f"leg {t.legs[i]} joint {joint.name} velocity exceeds its exact bound")


def _exact(x: Fraction) -> str:
    return str(x.numerator) if x.denominator == 1 else f"{x.numerator}/{x.denominator}"


def family_schedule(fa: FamilyAnalysis, axes: list[tuple[str, list[Fraction]]], fixed: dict[str, Fraction],
                    members: list[Gait]) -> dict[str, np.ndarray]:
    """What a player needs to steer a family over the gridded parameters (docs/formats.md,
    "Family grids"): each leg's stance windows and the period as affine functions of them
    (the fixed parameters folded into the constants), and the valid set as boxes, float and
    exact. `members` are the grid's members, in grid order (the period's affine function is
    read exactly off them: it is affine, so the first member and one step along each axis fix it)."""
    fam = fa.family
    names = [p.name for p in fam.params]
    gridded = [n for n, _ in axes]
    col = [names.index(n) for n in gridded]
    shape = [len(v) for _, v in axes]

    def restrict(a: Affine) -> tuple[Fraction, list[Fraction]]:
        const = a.const + sum((a.coefs[names.index(n)] * v for n, v in fixed.items()), Fraction(0))
        return const, [a.coefs[k] for k in col]

    n_legs = len(fam.robot.legs)
    windows = [len(ev) // 2 for ev in fam.events]
    most = max(windows, default=0)
    start_c, start_k = np.zeros((n_legs, most)), np.zeros((n_legs, most, len(axes)))
    end_c, end_k = np.zeros((n_legs, most)), np.zeros((n_legs, most, len(axes)))
    exact = np.full((n_legs, most, 2), "", dtype=object)
    g0 = members[0]
    for i, ev in enumerate(fam.events):
        for w in range(len(ev) // 2):
            for which, (c_arr, k_arr) in enumerate(((start_c, start_k), (end_c, end_k))):
                c, ks = restrict(ev[2 * w + which])
                c_arr[i, w] = float(c)
                k_arr[i, w] = [float(x) for x in ks]
                exact[i, w, which] = " ".join([_exact(c), *(_exact(x) for x in ks)])
    # the period: P0 + Σ (P(step along axis k) − P0) / step_k · (p_k − grid_k[0])
    stride = [int(np.prod(shape[k + 1:])) for k in range(len(shape))]
    per_k = [(members[stride[k]].period - g0.period) / (axes[k][1][1] - axes[k][1][0]) for k in range(len(axes))]
    per_c = g0.period - sum((pk * axes[k][1][0] for k, pk in enumerate(per_k)), Fraction(0))
    lo, hi, lo_in, hi_in = _valid_boxes(fa, gridded, fixed)
    return {
        "family": np.array(fam.name, dtype=str),
        "parameters": np.array(gridded, dtype=str),
        "parameter_min": np.array([float(fam.params[k].lo) for k in col]),
        "parameter_max": np.array([float(fam.params[k].hi) for k in col]),
        "period_const": np.array(float(per_c)), "period_coef": np.array([float(x) for x in per_k]),
        "period_exact": np.array(" ".join([_exact(per_c), *(_exact(x) for x in per_k)]), dtype=str),
        "stance_windows": np.array(windows, dtype=np.int64),
        # 1 where a leg's stance is given as windows `A -> B` (length B − A, + 1 when B ≤ A), 0 for
        # offset and duty (start ρ, end ρ + δ: length δ)
        "stance_windowed": np.array([int(g0.windows[i] is not None) if g0.windows else 0 for i in range(n_legs)],
                                    dtype=np.int64),
        "stance_start_const": start_c, "stance_start_coef": start_k,
        "stance_end_const": end_c, "stance_end_coef": end_k,
        "stance_exact": exact.astype(str),
        "valid_min": np.array([[float(x) for x in b] for b in lo]).reshape(len(lo), len(axes)),
        "valid_max": np.array([[float(x) for x in b] for b in hi]).reshape(len(hi), len(axes)),
        "valid_min_included": np.array(lo_in, dtype=bool).reshape(len(lo), len(axes)),
        "valid_max_included": np.array(hi_in, dtype=bool).reshape(len(hi), len(axes)),
        "valid_min_exact": np.array([[_exact(x) for x in b] for b in lo], dtype=str).reshape(len(lo), len(axes)),
        "valid_max_exact": np.array([[_exact(x) for x in b] for b in hi], dtype=str).reshape(len(hi), len(axes)),
    }


def _valid_boxes(fa: FamilyAnalysis, gridded: list[str], fixed: dict[str, Fraction]):
    """The valid set over the gridded parameters as boxes (lo, hi, lo included, hi included per
    parameter): one parameter, its maximal intervals; several, the whole box when it is valid, else
    the valid boxes found (closed), cut at the fixed parameters' values."""
    fam = fa.family
    names = [p.name for p in fam.params]
    if len(fam.params) == 1:
        vs = fa.valid_set
        return ([[r.lo] for r in vs], [[r.hi] for r in vs], [[r.lo_included] for r in vs],
                [[r.hi_included] for r in vs])
    boxes = [tuple((p.lo, p.hi) for p in fam.params)] if fa.stance_ok else list(fam.boxes)
    lo, hi, lo_in, hi_in = [], [], [], []
    for box in boxes:
        if any(not box[names.index(n)][0] <= v <= box[names.index(n)][1] for n, v in fixed.items()):
            continue
        lo.append([box[names.index(n)][0] for n in gridded])
        hi.append([box[names.index(n)][1] for n in gridded])
        lo_in.append([True] * len(gridded))
        hi_in.append([True] * len(gridded))
    return lo, hi, lo_in, hi_in


def family_grid_npz(axes: list[tuple[str, list[Fraction]]], fixed: dict[str, Fraction],
                    tables: list[SampledTable], schedule: dict[str, np.ndarray] | None = None) -> bytes:
    """A family's tables over a parameter grid, for players that interpolate (docs/formats.md):
    `grid_<p>` per gridded parameter, `fixed_<p>` per fixed one, `phase`, and `position`,
    `velocity` (grid…, samples, legs, joints) and `contact` (grid…, samples, legs), every member's
    table verified against its exact model as `gait_table` verifies one; with `schedule`
    (`family_schedule`), what `gaitdsl.runtime.FamilyPlayer` steers with."""
    import io
    import zipfile

    shape = tuple(len(v) for _, v in axes)
    t0 = tables[0]
    arrays: dict[str, np.ndarray] = {f"grid_{n}": np.array([float(x) for x in v]) for n, v in axes}
    arrays.update(schedule or {})
    arrays.update({f"fixed_{n}": np.array(float(x)) for n, x in fixed.items()})
    arrays["phase"] = t0.grid.astype(np.float64)
    for key in ("position", "velocity"):
        arrays[key] = np.stack([getattr(t, key).astype(np.float64) for t in tables]).reshape(
            shape + getattr(t0, key).shape)
    arrays["contact"] = np.stack([t.contact.astype(np.uint8) for t in tables]).reshape(shape + t0.contact.shape)
    arrays["period_s"] = np.array([t.period_s for t in tables]).reshape(shape)
    arrays["legs"] = np.array(t0.legs, dtype=str)
    arrays["joints"] = np.array(t0.joints, dtype=str) if t0.joints else np.zeros(0, dtype="<U1")
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for name, arr in arrays.items():
            member = io.BytesIO()
            np.lib.format.write_array(member, np.ascontiguousarray(arr), allow_pickle=False)
            info = zipfile.ZipInfo(name + ".npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            z.writestr(info, member.getvalue())
    return buf.getvalue()
