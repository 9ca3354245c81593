"""Simple transitions (SPEC §5.5, paper III-A): an instant switch where both gaits share a configuration."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from ..analysis import GaitAnalysis
from .problem import Found, Option

SIMPLE_TOL = 1e-9  # rad: joint angles this close count as one configuration


def _wrapped(d: np.ndarray, rotary: bool) -> np.ndarray:
    return (d + math.pi) % (2 * math.pi) - math.pi if rotary else d


# (complex: one search step kept whole; splitting it is a change of its own, not a lint fix)
def simple_switches(aA: GaitAnalysis, aB: GaitAnalysis, samples: int = 4096) -> list[tuple[Fraction, Fraction]]:  # noqa: C901
    """Phase pairs (φ_A, φ_B) where both gaits put the robot in the same configuration
    (paper III-A, g_A(φ_A) = g_B(φ_B)): the same legs down and every joint at the same angle.

    Found where both gaits share their timing up to a constant phase shift Δ (same duties,
    offsets differing by Δ), so the contacts agree at every φ_B = φ_A + Δ; the angles are
    compared per leg in local phase, with roots refined by bisection (floats, 1e-9 rad).
    """
    A, B = aA.gait, aB.gait
    if A.robot.name != B.robot.name or not aA.curves and A.robot.joints or not aB.curves and B.robot.joints:
        return []
    if A.duties != B.duties:
        return []
    if A.several_windows or B.several_windows:  # (instant switches are searched for one-window legs only: §8)
        return []
    shifts = {(b - a) % 1 for a, b in zip(A.offsets, B.offsets, strict=True)}
    if len(shifts) != 1:
        return []
    delta = shifts.pop()
    joints = A.robot.joints
    u = np.linspace(0.0, 1.0, samples, endpoint=False)

    def diff(i: int, j: int, uu: np.ndarray) -> np.ndarray:
        d = aA.curves[i][j].evaluate(uu)[0] - aB.curves[i][j].evaluate(uu)[0]
        return _wrapped(d, joints[j].kind == "rotary")

    def worst(i: int, uu: np.ndarray) -> np.ndarray:
        m: np.ndarray = np.max([np.abs(diff(i, j, uu)) for j in range(len(joints))], axis=0)
        return m

    candidates: set[float] = set()
    constrained = False
    for i in range(len(A.robot.legs)):
        if not joints:
            break
        # the first joint of this leg that moves differently in the two gaits gives the roots
        j = next((j for j in range(len(joints)) if np.abs(diff(i, j, u)).max() >= SIMPLE_TOL), None)
        if j is None:
            continue  # this leg moves alike in both gaits: no constraint
        constrained = True
        d = diff(i, j, u)
        roots = list(u[np.abs(d) < SIMPLE_TOL])
        for k in np.nonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0)[0]:
            lo, hi = u[k], u[k + 1]
            if abs(d[k]) > 1.0 or abs(d[k + 1]) > 1.0:
                continue  # a wrap of the angle difference, not a crossing
            for _ in range(60):
                mid = (lo + hi) / 2
                if np.sign(diff(i, j, np.array([mid]))[0]) == np.sign(d[k]):
                    lo = mid
                else:
                    hi = mid
            roots.append((lo + hi) / 2)
        for r in roots:
            candidates.add(round((float(A.offsets[i]) + r) % 1, 9))
    if not joints or not constrained:
        # identical motion for every leg: any phase works, and between two events of A the
        # switch is the same; offer every event (a touchdown or a liftoff of some leg), so
        # that the choice does not depend on where A's phase 0 is
        events = sorted({o % 1 for o in A.offsets} | {(o + d) % 1 for o, d in zip(A.offsets, A.duties, strict=True)})
        return [(phi, (phi + delta) % 1) for phi in events]
    out = []
    for phi in sorted(candidates):
        ok = True
        for i in range(len(A.robot.legs)):
            ui = np.array([(phi - float(A.offsets[i])) % 1])
            if worst(i, ui).max() > 1e-6:
                ok = False
                break
        if ok:
            fa = Fraction(phi).limit_denominator(10**9)
            out.append((fa, (fa + delta) % 1))
    return out


def simple_found(aA: GaitAnalysis, aB: GaitAnalysis, phase: tuple[Fraction, Fraction], TB: Fraction,
                 matched: bool) -> Found:
    """The instant switch at a shared configuration, in the transition format: legs down
    at the switch switch in stance (a zero-length pause), legs up fly from their last A
    liftoff to their next B touchdown."""
    A, B = aA.gait, aB.gait
    phi_a, phi_b = phase
    TA = A.period
    before, after = [], []
    for i in range(len(A.robot.legs)):
        ua = (phi_a - A.offsets[i]) % 1
        if ua < A.duties[i]:
            before.append(Fraction(0))
            after.append(Fraction(0))
        else:
            before.append((ua - A.duties[i]) * TA)  # time since its last A liftoff
            after.append(((B.offsets[i] - phi_b) % 1) * TB)  # time to its next B touchdown
    t_s = max(before)
    opts = []
    for i in range(len(A.robot.legs)):
        if before[i] == 0 and after[i] == 0:
            opts.append(Option("pause", t_s, t_s, Fraction(1)))
        else:
            flight = before[i] + after[i]
            nominal = (1 - B.duties[i]) * TB
            ratio = Fraction(1) if nominal <= 0 or flight >= nominal else flight / nominal
            opts.append(Option("flight", t_s - before[i], t_s + after[i], ratio))
    start = min(o.start for o in opts)
    opts = [Option(o.kind, o.start - start, o.end - start, o.ratio) for o in opts]
    t_s -= start
    duration = max(o.end for o in opts)
    assert isinstance(duration, Fraction)  # (seconds here, not search ticks)
    source_phase = (phi_a - t_s / TA) % 1
    target_phase = (phi_b - t_s / TB) % 1
    found = Found(A, B, TB, matched, source_phase, target_phase, opts, duration,
                  min(o.ratio for o in opts), 0, simple=True)
    found.notes.append(f"simple transition: {A.name} at phase {float(phi_a):.6g} and {B.name} at phase "
                       f"{float(phi_b):.6g} share a configuration (paper III-A); the switch is instant at "
                       f"{float(t_s):.6g} s")
    return found

