"""A plain brute-force transition search: the oracle the tests and benchmarks compare with.

It is deliberately naive and is not used by gaitc itself. It tries shifts on a 12-point
grid, every leg's liftoff in each of A's first K cycles, and the first or second touchdown
in B after it. Validity comes from exact stance pieces (`stance.sweep` with the robot's
rule), so what it finds is valid. It is 4ⁿ combinations per shift, for small robots only.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

from ..analysis import GaitAnalysis
from ..rules import Evaluator
from ..stance import stance_in_time, sweep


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
            for c in range(K):
                t1 = ((A.offsets[i] + A.duties[i]) % 1 + c) * A.period
                m = math.floor((t1 - shift) / TB - B.offsets[i])
                tds: list[Fraction] = []
                while len(tds) < 2:
                    t2 = (B.offsets[i] + m) * TB + shift
                    if t2 > t1:
                        tds.append(t2)
                    m += 1
                opts += [(t1, t2) for t2 in tds]
            per_leg.append(opts)
        for combo in itertools.product(*per_leg):
            end = max(t2 for _, t2 in combo)
            pieces = [stance_in_time(A.offsets[i], A.duties[i], zero, A.period, zero, t1)
                      + stance_in_time(B.offsets[i], B.duties[i], b0, TB, t2, end)
                      for i, (t1, t2) in enumerate(combo)]
            if not all(ev.holds(iv.mask) for iv in sweep(pieces, zero, end)):
                continue
            ratio = min(min(Fraction(1), (t2 - t1) / ((1 - B.duties[i]) * TB)) for i, (t1, t2) in enumerate(combo))
            duration = end - min(t1 for t1, _ in combo)
            key = (ratio, -duration)
            if best is None or key > best:
                best = key
    return best
