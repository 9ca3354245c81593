"""The bundled quadruped library (gaits/quad): its OCS2 gaits keep OCS2's own schedules exactly."""

from fractions import Fraction

import pytest

import gaitdsl

LEGS = ["LF", "RF", "LH", "RH"]

# OCS2 ocs2_legged_robot/config/command/gait.info: each gait's modeSequence and switchingTimes
# (the contact sets are OCS2's mode names; STANCE = all four feet down, FLY = none).
OCS2 = {
    "stand": (["STANCE"], ["0.0", "0.5"]),
    "trot": (["LF_RH", "RF_LH"], ["0.0", "0.35", "0.70"]),
    "standing_trot": (["LF_RH", "STANCE", "RF_LH", "STANCE"], ["0.00", "0.30", "0.35", "0.65", "0.70"]),
    "flying_trot": (["LF_RH", "FLY", "RF_LH", "FLY"], ["0.00", "0.27", "0.30", "0.57", "0.60"]),
    "pace": (["LF_LH", "FLY", "RF_RH", "FLY"], ["0.0", "0.28", "0.30", "0.58", "0.60"]),
    "static_walk": (["LF_RF_RH", "RF_LH_RH", "LF_RF_LH", "LF_LH_RH"], ["0.0", "0.3", "0.6", "0.9", "1.2"]),
    "amble": (["RF_LH", "LF_LH", "LF_RH", "RF_RH"], ["0.0", "0.15", "0.40", "0.55", "0.80"]),
    "lindyhop": (["LF_RH", "STANCE", "RF_LH", "STANCE", "LF_LH", "RF_RH", "LF_LH", "STANCE", "RF_RH", "LF_LH",
                  "RF_RH", "STANCE"],
                 ["0.00", "0.35", "0.45", "0.80", "0.90", "1.125", "1.35", "1.70", "1.80", "2.025", "2.25", "2.60",
                  "2.70"]),
    "skipping": (["LF_RH", "FLY", "LF_RH", "FLY", "RF_LH", "FLY", "RF_LH", "FLY"],
                 ["0.00", "0.27", "0.30", "0.57", "0.60", "0.87", "0.90", "1.17", "1.20"]),
}


def _mask(mode: str) -> int:
    if mode == "STANCE":
        return 0b1111
    if mode == "FLY":
        return 0
    return sum(1 << LEGS.index(leg) for leg in mode.split("_"))


def _schedule(modes, times):
    """OCS2's schedule as (start phase, end phase, leg mask), neighbours with one set joined."""
    t = [Fraction(x) for x in times]
    period = t[-1] - t[0]
    out = []
    assert len(times) == len(modes) + 1
    for m, a, b in zip(modes, t, t[1:], strict=False):  # t[1:] is one shorter than t
        piece = ((a - t[0]) / period, (b - t[0]) / period, _mask(m))
        if out and out[-1][2] == piece[2]:
            out[-1] = (out[-1][0], piece[1], piece[2])
        else:
            out.append(piece)
    return period, out


@pytest.fixture(scope="module")
def quad():
    res = gaitdsl.check(["@quad"], transitions=False)
    assert not res.errors
    return res


@pytest.mark.parametrize("name", sorted(OCS2))
def test_ocs2_gaits_have_ocs2s_exact_schedule(quad, name):
    period, expected = _schedule(*OCS2[name])
    a = quad.gaits[name]
    assert [leg.id for leg in a.gait.robot.legs] == LEGS
    assert a.gait.period == period
    assert [(iv.start, iv.end, iv.mask) for iv in a.stance.intervals] == expected


def test_lindyhop_and_skipping_land_legs_several_times(quad):
    windows = {n: quad.gaits[n].report()["stance_windows"] for n in ("lindyhop", "skipping")}
    assert all(len(w) == 4 for w in windows["lindyhop"])
    assert all(len(w) == 2 for w in windows["skipping"])


def test_statically_supported_gaits_are_valid_and_the_rest_dynamic(quad):
    static = {"stand", "static_walk", "trot", "standing_trot"}
    for name, a in quad.gaits.items():
        if name in static:
            assert a.ok and not a.gait.dynamic, name
        else:
            assert a.gait.dynamic, name
    # the trot's diagonals pass through the centre of mass: on the margin rule's edge
    assert quad.gaits["trot"].stance.min_margin == 0
