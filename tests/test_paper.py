"""The paper's numbers, exactly: eqs. 4 and 5 and the stance counts of Figs. 5 and 6."""

from fractions import Fraction as F

import gaitdsl
from gaitdsl.stance import stance_intervals

TRIPOD_RHO = [F(0), F(1, 2), F(0), F(1, 2), F(0), F(1, 2)]
TRIPOD_DELTA = [F(63, 100)] * 6
STAIR_RHO = [F(0), F(75, 100), F(39, 100), F(0), F(75, 100), F(39, 100)]
STAIR_DELTA = [F(75, 100), F(64, 100), F(89, 100), F(75, 100), F(64, 100), F(89, 100)]


def _rows(intervals):
    return [(iv.start, iv.end, iv.count) for iv in intervals]


def test_tripod_fig5_intervals_exact():
    ivs = stance_intervals(TRIPOD_RHO, TRIPOD_DELTA)
    assert _rows(ivs) == [
        (F(0), F(13, 100), 6),
        (F(13, 100), F(1, 2), 3),
        (F(1, 2), F(63, 100), 6),
        (F(63, 100), F(1), 3),
    ]
    assert [iv.mask for iv in ivs] == [0b111111, 0b010101, 0b111111, 0b101010]


def test_stair_fig6_is_a_tetrapod():
    ivs = stance_intervals(STAIR_RHO, STAIR_DELTA)
    assert min(iv.count for iv in ivs) == 4
    assert _rows(ivs) == [
        (F(0), F(28, 100), 6),
        (F(28, 100), F(39, 100), 4),
        (F(39, 100), F(75, 100), 4),
        (F(75, 100), F(1), 4),
    ]


def test_bundled_gaits_carry_the_paper_parameters():
    res = gaitdsl.check(["@rhex"])
    assert not res.errors
    tri, stair = res.gaits["tripod"].gait, res.gaits["stair"].gait
    assert list(tri.offsets) == TRIPOD_RHO and list(tri.duties) == TRIPOD_DELTA
    assert list(stair.offsets) == STAIR_RHO and list(stair.duties) == STAIR_DELTA
    assert res.gaits["tripod"].stance.class_name == "tripod"
    assert res.gaits["stair"].stance.class_name == "tetrapod"


def test_stair_ground_speeds_are_equal():
    res = gaitdsl.check(["@rhex/stair.gait"])
    speeds = res.gaits["stair"].ground_speeds
    assert len(set(speeds)) == 1  # exactly equal: sweep and stride ∝ duty
    assert not [d for d in res.diagnostics if d.code == "G330"]
