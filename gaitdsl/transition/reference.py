"""A plain brute-force transition search: the oracle the tests and benchmarks compare with.

It is deliberately naive and is not used by gaitc itself. It tries shifts on a 12-point
grid, every leg's liftoff in each of A's first K cycles (every window end, for a leg with
several stance windows), and the first or second touchdown in B after it (at any window
start; the ratio then compares with the flight that precedes that window,
docs/language.md §8.5). Validity comes from exact stance pieces (`stance.sweep` with the
robot's rule), so what it finds is valid. It is 4ⁿ combinations per shift (more with
windows), for small robots only.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

from ..analysis import GaitAnalysis
from ..rules import Evaluator
from ..stance import sweep
from ..timeline import flight_before, liftoff_phases, stance_pieces_in_time, touchdown_phases


def grid_best(aA: GaitAnalysis, aB: GaitAnalysis, TB: Fraction, K: int = 2,
              shifts: int = 12) -> tuple[Fraction, Fraction] | None:
    """The best (ratio, −duration) over the grid, with B at period TB; None when none is valid."""
    A, B = aA.gait, aB.gait
    robot = A.robot
    n = len(robot.legs)
    ev = Evaluator(robot.rule, robot.positions, robot.com)
    best: tuple[Fraction, Fraction] | None = None
    zero = Fraction(0)
    for k in range(shifts):
        shift = TB * k / shifts
        b0 = -shift / TB
        per_leg = []
        for i in range(n):
            opts = []
            for lift in liftoff_phases(A, i):
                for c in range(K):
                    t1 = (lift % 1 + c) * A.period
                    tds: list[tuple[Fraction, Fraction]] = []  # (touchdown, its nominal flight)
                    for k, td in enumerate(touchdown_phases(B, i)):
                        m = math.floor((t1 - shift) / TB - td)
                        found = 0
                        while found < 2:
                            t2 = (td + m) * TB + shift
                            if t2 > t1:
                                tds.append((t2, flight_before(B, i, k) * TB))
                                found += 1
                            m += 1
                    opts += [(t1, t2, f) for t2, f in sorted(tds)[:2]]
            per_leg.append(opts)
        for combo in itertools.product(*per_leg):
            end = max(t2 for _, t2, _ in combo)
            pieces = [stance_pieces_in_time(A, i, zero, A.period, zero, t1)
                      + stance_pieces_in_time(B, i, b0, TB, t2, end)
                      for i, (t1, t2, _) in enumerate(combo)]
            if not all(ev.holds(iv.mask) for iv in sweep(pieces, zero, end)):
                continue
            ratio = min(min(Fraction(1), (t2 - t1) / f) for t1, t2, f in combo)
            duration = end - min(t1 for t1, _, _ in combo)
            key = (ratio, -duration)
            if best is None or key > best:
                best = key
    return best
