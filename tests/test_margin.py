"""The exact support margin (SPEC §3.4)."""

import math
from fractions import Fraction as F

from hypothesis import given, settings
from hypothesis import strategies as st

from gaitdsl.rules import support_margin

ORIGIN = (F(0), F(0))


def test_square_inside():
    feet = [(F(1), F(1)), (F(-1), F(1)), (F(-1), F(-1)), (F(1), F(-1))]
    m = support_margin(feet, ORIGIN)
    assert m.sign == 1 and m.squared == 1


def test_outside_triangle_is_negative_distance():
    feet = [(F(1), F(0)), (F(2), F(1)), (F(2), F(-1))]
    m = support_margin(feet, ORIGIN)
    assert m.sign == -1 and m.squared == 1


def test_segment_and_point():
    m = support_margin([(F(-1), F(1)), (F(1), F(1))], ORIGIN)
    assert m.value == -1.0
    m = support_margin([(F(0), F(-1)), (F(0), F(1))], ORIGIN)  # com on the segment
    assert m.sign == 0 and m.value == 0.0
    assert support_margin([(F(3), F(4))], ORIGIN).value == -5.0
    assert support_margin([], ORIGIN) is None


def test_exact_comparison_at_the_threshold():
    feet = [(F(1), F(1)), (F(-1), F(1)), (F(-1), F(-1)), (F(1), F(-1))]
    m = support_margin(feet, ORIGIN)
    assert m.compare(">=", F(1)) and not m.compare(">", F(1))
    assert m.compare(">", F(-3))


def _seg_dist(p, a, b):
    ax, ay, bx, by = *a, *b
    dx, dy = bx - ax, by - ay
    L2 = dx * dx + dy * dy
    t = 0.0 if L2 == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / L2))
    return math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(-20, 20), st.integers(-20, 20)), min_size=1, max_size=8))
def test_margin_matches_brute_force_float_geometry(pts):
    """|margin| is the distance to the hull boundary; brute force: an edge is on the hull
    when every foot lies on one side of it."""
    feet = [(F(x), F(y)) for x, y in pts]
    m = support_margin(feet, ORIGIN)
    uniq = sorted(set(pts))
    edges = []
    for a in uniq:
        for b in uniq:
            if a < b:
                side = [(b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]) for q in uniq]
                if all(s >= 0 for s in side) or all(s <= 0 for s in side):
                    edges.append((a, b))
    d = min((_seg_dist((0, 0), a, b) for a, b in edges), default=math.hypot(*uniq[0]))
    assert abs(abs(m.value) - d) < 1e-9
