"""The runtime family player (`gaitdsl.runtime.FamilyPlayer`) on a family's grid table.

The player is steered with random `set_parameters` commands, in and out of the range, for
10⁵ steps. At every step an oracle independent of the player's code (gaitdsl's exact affine
events of the family, `Fraction`s, and gaitdsl's own stance pieces and rule evaluator) checks
that the player's contact set is the member's stance at the player's parameter and phase,
that it satisfies the family's rule, that the parameter never left the valid interval it
started in, and that it never moved faster than the rate bound."""

from __future__ import annotations

import math
import random
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from conftest import run_gaitc

import gaitdsl
from gaitdsl import runtime as rt
from gaitdsl.rules import Evaluator
from gaitdsl.stance import leg_stance_pieces

# two valid intervals with ends that are not floats: [-4/7, -8/19] ∪ [8/21, 12/19]
FAMILY = """robot r { leg 1 leg 2 leg 3 leg 4 joint hip rotary valid when stance >= 2 }
family walk(k in [-0.9, 0.9]) on r {
    period 1 s - 0.3 s k
    offset 0 (0.5 + 0.5 k) 0.5 (0.5 - 0.5 k)
    duty 0.6 + 0.05 k
    shape hip = buehler(sweep 40 deg + 10 deg k, center 0 deg)
}
"""


@pytest.fixture(scope="module")
def compiled(tmp_path_factory) -> tuple[Path, gaitdsl.api.Result]:
    d = tmp_path_factory.mktemp("fam")
    src = d / "walk.gait"
    src.write_text(FAMILY, encoding="utf-8")
    r = run_gaitc("compile", src, "-f", "npz", "--grid", "k=21", "--allow-invalid", "-o", d / "out")
    assert r.returncode == 0, r.stderr
    return d / "out" / "walk.npz", gaitdsl.check([src.as_posix()])


class Oracle:
    """The member's exact stance at (parameter, phase), from gaitdsl's model of the family."""

    def __init__(self, res):
        fa = res.families["walk"]
        self.family = fa.family
        self.valid = fa.valid_set
        g = next(p.gait for p in fa.family.probes if p.gait is not None)
        self.windowed = [bool(g.windows) and g.windows[i] is not None for i in range(len(g.robot.legs))]
        self.ev = Evaluator(g.robot.rule, g.robot.positions, g.robot.com)
        self._cache: dict[Fraction, list[list[tuple[Fraction, Fraction]]]] = {}

    def pieces(self, p: Fraction) -> list[list[tuple[Fraction, Fraction]]]:
        if p not in self._cache:
            legs = []
            for i, events in enumerate(self.family.events):
                ps: list[tuple[Fraction, Fraction]] = []
                for w in range(len(events) // 2):
                    a, b = events[2 * w].at((p,)), events[2 * w + 1].at((p,))
                    length = b - a if not self.windowed[i] or a < b else b - a + 1
                    ps += leg_stance_pieces(a, length)
                legs.append(sorted(ps))
            self._cache[p] = legs
        return self._cache[p]

    def mask(self, p: Fraction, phase: Fraction) -> int:
        return sum(1 << i for i, ps in enumerate(self.pieces(p)) if any(a <= phase < b for a, b in ps))

    def range_of(self, p: Fraction):
        return next((r for r in self.valid if (r.lo < p or (r.lo_included and r.lo == p))
                     and (p < r.hi or (r.hi_included and p == r.hi))), None)


def test_the_valid_set_travels_exactly_in_the_table(compiled):
    path, res = compiled
    t = rt.load_family(path)
    vs = res.families["walk"].valid_set
    assert [(r.lo, r.hi) for r in vs] == [(Fraction(-4, 7), Fraction(-8, 19)), (Fraction(8, 21), Fraction(12, 19))]
    assert [tuple(Fraction(s) for s in row[0]) for row in t.valid_exact] == [(r.lo, r.hi) for r in vs]
    for b, r in enumerate(vs):  # the float bounds the player uses are inside, and as close as floats go
        lo, hi = float(t.valid_lo[b, 0]), float(t.valid_hi[b, 0])
        assert r.lo <= Fraction(lo) and Fraction(hi) <= r.hi
        assert Fraction(math.nextafter(lo, -math.inf)) < r.lo and Fraction(math.nextafter(hi, math.inf)) > r.hi
    assert Fraction(t.period_const) == 1 and Fraction(t.period_coef[0]) == Fraction(-0.3)


def test_random_steering_keeps_every_instant_exactly_valid(compiled):
    path, res = compiled
    oracle = Oracle(res)
    t = rt.load_family(path)
    rng = random.Random(16)
    rate = 0.4  # parameter units per second
    player = rt.FamilyPlayer(t, rate=rate, k=0.5)
    start_range = oracle.range_of(Fraction(0.5))
    assert start_range is not None
    n = 100_000
    ps, phases, contacts, dts, targets = np.zeros(n), np.zeros(n), np.zeros((n, 4), dtype=np.uint8), np.zeros(n), []
    outside_asked = clamped = 0
    for s in range(n):
        if s % 700 == 0:
            want = rng.uniform(-1.5, 1.5)
            got = player.set_parameters(k=want)["k"]
            outside_asked += oracle.range_of(Fraction(want)) is not start_range
            clamped += got != want
            targets.append((s, got))
        dt = rng.uniform(0.0005, 0.004)
        f = player.step(dt)
        ps[s], phases[s], dts[s] = player.parameters["k"], player.phase, dt
        contacts[s] = f.contact
    assert outside_asked > 20 and clamped > 20  # (the commands did leave the valid interval)
    # the parameter moves at most rate·dt per step, and reaches the (clamped) targets
    moved = np.abs(np.diff(np.concatenate([[0.5], ps])))
    assert np.all(moved <= rate * dts * (1 + 1e-9) + 1e-15)
    reached = sum(ps[s2 - 1] == got for (_, got), (s2, _) in zip(targets, targets[1:], strict=False))
    assert reached > len(targets) // 2
    # every instant: inside the same valid interval, contact = the member's exact stance, rule holds
    for s in range(n):
        p, phase = Fraction(ps[s]), Fraction(phases[s])
        assert oracle.range_of(p) is start_range, (s, ps[s])
        mask = oracle.mask(p, phase)
        got_mask = sum(int(c) << i for i, c in enumerate(contacts[s]))
        assert got_mask == mask, (s, ps[s], phases[s], contacts[s])
        assert oracle.ev.holds(mask), (s, ps[s], phases[s])
    # the oracle reads the family as gaitc builds its members: compare with real members
    for p in sorted(set(Fraction(x) for x in ps[:: n // 40])):
        g, errors = oracle.family.member("m", (p,))
        assert g is not None, errors
        assert [g.stance_pieces(i) for i in range(4)] == oracle.pieces(p)


def test_the_phase_advances_at_the_members_period(compiled):
    path, res = compiled
    t = rt.load_family(path)
    player = rt.FamilyPlayer(t, k=0.5)
    for _ in range(1000):
        player.step(0.001)
    assert player.phase == pytest.approx(1.0 / (1 - 0.3 * 0.5) - 1, rel=1e-9)  # 1 s at T = 0.85 s: 1.176 cycles
    assert np.allclose(player._acc, t.turns)  # one whole cycle wrapped: one turn of the hip added
    assert player.status()["parameter_k"] == 0.5 and player.status()["mode"] == "family"


def test_at_a_grid_member_the_joints_are_its_table(compiled):
    path, res = compiled
    t = rt.load_family(path)
    k = Fraction(9, 20)  # grid value -0.9 + 0.09·15 = 0.45, inside [8/21, 12/19]
    assert float(k) in t.grids[0].tolist()
    g, _ = res.families["walk"].family.member("m", (k,))
    table = gaitdsl.analysis.analyse(g).table(1000)
    player = rt.FamilyPlayer(t, k=float(k))
    for s in (0, 1, 250, 999):
        player._phase = s / 1000  # (a sample's phase: no interpolation in phase either)
        player._acc[:] = 0
        player._evaluate()
        assert np.allclose(player.frame.position, table.position[s], atol=1e-12)
        assert np.allclose(player.frame.velocity, table.velocity[s], atol=1e-9)
        assert (player.frame.contact == table.contact[s]).all()


def test_positions_are_continuous_while_steering(compiled):
    path, _ = compiled
    player = rt.FamilyPlayer(rt.load_family(path), k=0.4)
    player.set_parameters(k=0.6)
    last = player.frame.position.copy()
    for _ in range(3000):
        f = player.step(0.001)
        assert np.abs(f.position - last).max() < 0.1  # (about 12 rad/s · 1 ms, plus the grid blend)
        last = f.position.copy()


def test_bad_commands_and_starts_are_refused(compiled):
    path, _ = compiled
    t = rt.load_family(path)
    with pytest.raises(ValueError, match="outside the valid set"):
        rt.FamilyPlayer(t, k=0.0)
    player = rt.FamilyPlayer(t, k=-0.5)
    with pytest.raises(ValueError, match="no parameter"):
        player.set_parameters(turn=0.1)
    with pytest.raises(ValueError, match="finite"):
        player.set_parameters(k=math.nan)
    assert player.set_parameters(k=0.5)["k"] == t.valid_hi[0, 0]  # clamped in its own interval, not the other
    with pytest.raises(ValueError, match="family"):
        rt.load_table(path)  # a grid table is not a gait table
