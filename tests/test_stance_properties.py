"""Property tests of the exact stance analysis over random gaits with 1-12 legs."""

from fractions import Fraction as F
from itertools import pairwise

from hypothesis import given, settings
from hypothesis import strategies as st

from gaitdsl.rules import Compare, Evaluator
from gaitdsl.stance import in_stance, stance_intervals

phase = st.fractions(min_value=-2, max_value=3, max_denominator=1000)
duty = st.one_of(st.just(F(0)), st.just(F(1)), st.fractions(min_value=0, max_value=1, max_denominator=1000))


@st.composite
def gaits(draw):
    n = draw(st.integers(1, 12))
    return draw(st.lists(phase, min_size=n, max_size=n)), draw(st.lists(duty, min_size=n, max_size=n))


@settings(max_examples=300, deadline=None)
@given(gaits())
def test_intervals_cover_the_cycle_in_order(g):
    offsets, duties = g
    ivs = stance_intervals(offsets, duties)
    assert ivs[0].start == 0 and ivs[-1].end == 1
    for a, b in pairwise(ivs):
        assert a.end == b.start
        assert a.mask != b.mask  # maximal: neighbours differ
    assert all(iv.start < iv.end for iv in ivs)


@settings(max_examples=300, deadline=None)
@given(gaits())
def test_counts_agree_with_direct_evaluation_inside_every_interval(g):
    offsets, duties = g
    for iv in stance_intervals(offsets, duties):
        for p in (iv.start, (iv.start + iv.end) / 2, iv.end - (iv.end - iv.start) / 1000):
            direct = sum(1 << i for i, (o, d) in enumerate(zip(offsets, duties, strict=True)) if in_stance(p, o, d))
            assert direct == iv.mask


@settings(max_examples=300, deadline=None)
@given(gaits())
def test_each_legs_stance_share_equals_its_duty(g):
    offsets, duties = g
    ivs = stance_intervals(offsets, duties)
    for i, d in enumerate(duties):
        share = sum((iv.end - iv.start for iv in ivs if iv.mask >> i & 1), F(0))
        assert share == d


def test_a_dip_of_one_billionth_of_a_cycle_is_found():
    # two legs overlap everywhere except a 1e-9 gap: count drops to 1 there
    eps = F(1, 10**9)
    offsets = [F(0), F(1, 2)]
    duties = [F(1, 2), F(1, 2) - eps]
    ivs = stance_intervals(offsets, duties)
    gaps = [iv for iv in ivs if iv.count == 0]
    assert [(g.start, g.end) for g in gaps] == [(1 - eps, F(1))]


def test_rule_with_groups_on_masks():
    ev = Evaluator(Compare("stance", ">=", F(1), "left", 0b000111), (None,) * 6, (F(0), F(0)))
    assert ev.holds(0b000001) and not ev.holds(0b111000)
    assert ev.explain(0b111000) == "stance(left) 0 < 1"
