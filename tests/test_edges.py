"""Numerical edges, each with the meaning decided in docs/edges.md, checked with exact intervals."""

from __future__ import annotations

from fractions import Fraction as F

import pytest

import gaitdsl
from gaitdsl.api import table_of


def run(tmp_path, legs, offsets, duties, rule="stance >= 0", extra=""):
    text = ("robot r {\n" + "".join(f"  leg {leg}\n" for leg in legs) + f"  valid when {rule}\n}}\n"
            f"gait g on r {{ period 1 s offset {' '.join(offsets)} duty {' '.join(duties)} {extra}}}\n")
    f = tmp_path / "g.gait"
    f.write_text(text, encoding="utf-8")
    return gaitdsl.check([f.as_posix()])


def intervals(res):
    return [(i.start, i.end, i.mask) for i in res.gaits["g"].stance.intervals]


def test_duty_0_never_in_stance_aerial_with_a_warning(tmp_path):
    res = run(tmp_path, ["1"], ["0"], ["0"])
    assert intervals(res) == [(F(0), F(1), 0)]
    assert [(d.code, d.severity) for d in res.diagnostics] == [("G331", "warning")]
    r = res.reports()[0]
    assert r["stance"]["min"] == r["stance"]["max"] == 0 and r["stance"]["class"] == "aerial"
    assert table_of(res, "g", 8).contact[:, 0].tolist() == [0] * 8


@pytest.mark.parametrize("offset", ["0", "0.3", "1", "-0.25"])
def test_duty_1_always_in_stance_whatever_the_offset(tmp_path, offset):
    res = run(tmp_path, ["1"], [offset], ["1"])
    assert intervals(res) == [(F(0), F(1), 1)]
    assert res.diagnostics == []
    assert table_of(res, "g", 8).contact[:, 0].tolist() == [1] * 8


@pytest.mark.parametrize("offset,expect", [
    ("0", [(F(0), F(1, 2), 1), (F(1, 2), F(1), 0)]),
    ("1", [(F(0), F(1, 2), 1), (F(1, 2), F(1), 0)]),  # 1 is 0
    ("2", [(F(0), F(1, 2), 1), (F(1, 2), F(1), 0)]),
    ("-1", [(F(0), F(1, 2), 1), (F(1, 2), F(1), 0)]),
    ("2.5", [(F(0), F(1, 2), 0), (F(1, 2), F(1), 1)]),  # 2.5 is 0.5
    ("-0.25", [(F(0), F(1, 4), 1), (F(1, 4), F(3, 4), 0), (F(3, 4), F(1), 1)]),  # -0.25 is 0.75, wraps
    ("0.75", [(F(0), F(1, 4), 1), (F(1, 4), F(3, 4), 0), (F(3, 4), F(1), 1)]),
])
def test_offsets_are_taken_mod_1(tmp_path, offset, expect):
    assert intervals(run(tmp_path, ["1"], [offset], ["0.5"])) == expect


def test_reported_offsets_are_reduced_mod_1(tmp_path):
    r = run(tmp_path, ["1", "2", "3"], ["-0.25", "1", "2.5"], ["0.5"]).reports()[0]
    assert r["offset"] == [0.75, 0.0, 0.5]


def test_wrapping_interval_is_cut_at_0_even_when_sets_agree(tmp_path):
    # stance [0.75, 1.25): the first and last intervals both hold leg 1 and stay separate
    res = run(tmp_path, ["1"], ["0.75"], ["0.5"])
    assert intervals(res)[0][0] == 0 and intervals(res)[-1][1] == 1
    assert intervals(res)[0][2] == intervals(res)[-1][2] == 1


def test_touchdown_at_exactly_another_legs_liftoff_is_a_handover_not_a_gap(tmp_path):
    """Half-open stance: at φ = 1/2 leg 1 has lifted and leg 2 has touched down, so the
    count is 1 everywhere; `stance >= 1` holds and no zero-length interval appears."""
    res = run(tmp_path, ["1", "2"], ["0", "0.5"], ["0.5"], rule="stance >= 1")
    assert intervals(res) == [(F(0), F(1, 2), 0b01), (F(1, 2), F(1), 0b10)]
    assert res.reports()[0]["validity"]["valid"] is True
    # exactly at the shared instant the table shows leg 2 down and leg 1 up
    t = table_of(res, "g", 4)
    assert t.contact.tolist() == [[1, 0], [1, 0], [0, 1], [0, 1]]


def test_a_gap_of_1e_12_is_found(tmp_path):
    """Leg 2 touches down 1e-12 after leg 1 lifts off: an exact interval of count 0."""
    res = run(tmp_path, ["1", "2"], ["0", "0.500000000001"], ["0.5"], rule="stance >= 1")
    gap = F(1, 10**12)
    # leg 2's stance [1/2 + 1e-12, 1 + 1e-12) wraps, so both legs are down on [0, 1e-12)
    assert intervals(res) == [(F(0), gap, 0b11), (gap, F(1, 2), 0b01), (F(1, 2), F(1, 2) + gap, 0),
                              (F(1, 2) + gap, F(1), 0b10)]
    r = res.reports()[0]
    assert r["validity"]["valid"] is False and r["stance"]["min"] == 0
    (v,) = r["validity"]["violations"]
    assert (v["start"], v["end"]) == (0.5, float(F(1, 2) + gap))


def test_breakpoints_1e_12_apart_overlap(tmp_path):
    res = run(tmp_path, ["1", "2"], ["0", "1e-12"], ["0.5"])
    e = F(1, 10**12)
    assert intervals(res) == [(F(0), e, 0b01), (e, F(1, 2), 0b11), (F(1, 2), F(1, 2) + e, 0b10),
                              (F(1, 2) + e, F(1), 0)]


def test_duty_just_over_a_half_wraps_by_1e_13(tmp_path):
    res = run(tmp_path, ["1", "2"], ["0", "0.5"], ["0.5", "0.5000000000001"])
    e = F(1, 10**13)
    assert intervals(res) == [(F(0), e, 0b11), (e, F(1, 2), 0b01), (F(1, 2), F(1), 0b10)]


def test_one_leg_robot(tmp_path):
    res = run(tmp_path, ["solo"], ["0.2"], ["0.6"], rule="stance >= 1")
    assert intervals(res) == [(F(0), F(1, 5), 0), (F(1, 5), F(4, 5), 1), (F(4, 5), F(1), 0)]
    r = res.reports()[0]
    assert r["legs"] == ["solo"] and r["stance"]["class"] == "aerial" and r["validity"]["valid"] is False


def test_24_legs_in_a_wave(tmp_path):
    legs = [str(i) for i in range(1, 25)]
    offsets = [f"{i}/24" for i in range(24)]
    res = run(tmp_path, legs, offsets, ["1/2"], rule="stance >= 12")
    ivs = intervals(res)
    assert [(a, b) for a, b, _ in ivs] == [(F(k, 24), F(k + 1, 24)) for k in range(24)]
    for k, (_, _, mask) in enumerate(ivs):
        down = {i for i in range(24) if mask >> i & 1}
        assert down == {(k - j) % 24 for j in range(12)}  # legs k-11 .. k (mod 24)
    r = res.reports()[0]
    assert r["stance"]["min"] == r["stance"]["max"] == 12 and r["stance"]["class"] == "12-pod"
    assert r["validity"]["valid"] is True
    t = table_of(res, "g", 48)
    assert t.contact.shape == (48, 24) and t.contact.sum(axis=1).tolist() == [12] * 48


def test_buehler_needs_duty_strictly_between_0_and_1(tmp_path):
    for duty in ("0", "1"):
        f = tmp_path / f"b{duty}.gait"
        f.write_text("robot r { leg 1 joint hip rotary valid when stance >= 0 }\n"
                     f"gait g on r {{ period 1 s offset 0 duty {duty} "
                     "shape hip = buehler(sweep 40 deg, center 0 deg) }\n", encoding="utf-8")
        assert "G308" in [d.code for d in gaitdsl.check([f.as_posix()]).diagnostics]


def test_duty_1_keyframes_stance_1_closes_the_cycle(tmp_path):
    """With duty 1, `stance 1` is the next cycle's start (like `flight 1`): it must close."""
    f = tmp_path / "k.gait"
    f.write_text("robot r { leg 1 joint hip limited(-45 deg, 45 deg) valid when stance >= 1 }\n"
                 "gait g on r { period 1 s offset 0 duty 1 shape hip = keyframes cubic "
                 "{ stance 0: -20 deg stance 0.5: 20 deg stance 1: -20 deg } }\n"
                 "gait h on r { period 1 s offset 0 duty 1 shape hip = keyframes cubic "
                 "{ stance 0: -20 deg stance 1: 20 deg } }\n", encoding="utf-8")
    res = gaitdsl.check([f.as_posix()])
    assert [(d.code, d.span.line) for d in res.diagnostics] == [("G309", 3)]
    assert "stance 1" in res.diagnostics[0].message
    t = table_of(res, "g", 8)
    assert abs(t.position[0, 0, 0] - (-20 * 3.141592653589793 / 180)) < 1e-12


def test_duty_outside_0_1_is_an_error(tmp_path):
    for duty in ("-0.1", "1.0000001", "2"):
        res = run(tmp_path, ["1"], ["0"], [duty])
        assert "G305" in [d.code for d in res.diagnostics], duty
