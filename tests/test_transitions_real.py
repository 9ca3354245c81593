"""Transitions between real robots' gaits (tests/data/real/), against docs/language.md §8.1
(how each leg switches: standing legs, paws held up, instant switches) and §8.2 (the rule).

The fixtures are OCS2's / legged_control's command gaits (stand, trot, standing trot and
pace, static walk, paw-up) on an ANYmal-sized quadruped, once as a contact schedule without
joints (anymal_contacts) and once with a hip and a knee per leg (anymal_joints); MIT
Cheetah-Software's convex-MPC gait table on a Mini Cheetah without joints (mini_cheetah);
and Syropod's tripod and wave gaits generalised to an eight-legged walker that may pause in
stance (octopod). Each file says where its numbers come from.

Transitions are generated with the library (`gaitdsl.transition.generate`, which calls
`best_transition`), written with `transition_source` and re-checked from where they would
live with the independent checker (`recheck`), in a copy of the fixtures."""

from __future__ import annotations

import math
import re
import shutil
from fractions import Fraction as F

import numpy as np
import pytest
from conftest import ROOT

import gaitdsl
from gaitdsl.transition import NoTransition, best_transition, generate, recheck

REAL = ROOT / "tests" / "data" / "real"
FOLDERS = ("anymal_contacts", "anymal_joints", "mini_cheetah", "octopod")
JOINTED = {"anymal_joints", "octopod"}
MS = F(1, 1000)


# ----------------------------------------------------------------- fixtures and helpers

@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    """A copy of tests/data/real (so re-checks write nothing into the repository), and each
    folder's checked result: {folder: (path, result)}."""
    root = tmp_path_factory.mktemp("real")
    out = {}
    for name in FOLDERS:
        dst = root / name
        shutil.copytree(REAL / name, dst)
        out[name] = (dst, gaitdsl.check([str(dst)]))
    return out


def _generate(lib, folder, a, b, **kw):
    """Search a -> b, write it next to the gaits, re-check it there. Returns (found, text, ta)."""
    path, res = lib[folder]
    out = path / f"{a}_to_{b}.gait"
    opts = {"speed_match": True, "max_cycles": 3, "order": None}
    opts.update(kw)
    text, found = generate(res, a, b, out, **opts)
    checked = recheck(text, out)
    assert not checked.errors, [(d.code, d.message) for d in checked.errors]
    ta = checked.transitions[f"{a}_to_{b}"]
    assert ta.ok, [(d.code, d.message) for d in ta.diagnostics]
    assert ta.stance is not None and ta.stance.valid
    return found, text, ta


def _legs(found):
    return [leg.id for leg in found.source.robot.legs]


def _written_kinds(text):
    """{leg id: kind} as written in the generated file (`leg ID KIND T1 s -> T2 s`, its columns
    aligned by the canonical layout, so with one space or more between them)."""
    return dict(re.findall(r"^    leg (\S+) +(\w+) +\S+ s +-> +\S+ s", text, flags=re.MULTILINE))


def _nominal(g, leg, period):
    """A leg's nominal flight (1 - duty) * period, exact."""
    return (1 - g.duties[leg]) * period


def _is_event(phase0, period, t, event_phase):
    """True when the gait, at phase0 + t/period, is exactly at event_phase (mod 1)."""
    return (phase0 + t / period - event_phase) % 1 == 0


def _no_short_flight(found):
    """No flight shorter than 1 ms (an instant switch is a zero-length `pause`), and no lift
    that is neither instant nor at least 1 ms (a tick-long lift is an artefact, not a floor)."""
    for i, (leg, o) in enumerate(zip(_legs(found), found.options, strict=True)):
        length = o.end - o.start
        # a leg A never lands is already up: on a robot without joints it may land at once
        if o.kind == "flight" and not (length == 0 and found.source.duties[i] == 0 and not found.source.robot.joints):
            assert length >= MS, f"leg {leg}: a flight of {float(length) * 1000:.3g} ms"
        elif o.kind == "lift":
            assert length == 0 or length >= MS, f"leg {leg}: a lift of {float(length) * 1000:.3g} ms"


def _angle(res, gait, leg, joint, u):
    """Angle (rad) of a joint of a gait's leg at local phase u (0 touchdown, duty liftoff)."""
    a = res.gaits[gait]
    return float(a.curves[leg][joint].evaluate(np.array([float(u)]))[0][0])


def _speed_minimum_lower_bound(res, a, b, leg, a_u, b_u):
    """A lower bound on the leg's speed minimum S: every joint must cover the angle between
    where A leaves it (local phase a_u of A) and where B takes it (b_u of B) within its max
    speed (the fixtures' joints are limited, so angles are not wrapped)."""
    robot = res.gaits[a].gait.robot
    need = 0.0
    for j, joint in enumerate(robot.joints):
        if joint.max_speed:
            gap = abs(_angle(res, b, leg, j, b_u) - _angle(res, a, leg, j, a_u))
            need = max(need, gap / joint.max_speed)
    return need


def _check_file(path):
    res = gaitdsl.check([str(path)])
    return res, sorted((d.code, d.span.line) for d in res.errors)


def _line_of(text, needle):
    return next(n for n, line in enumerate(text.splitlines(), 1) if needle in line)


# ----------------------------------------------------------------- the fixtures themselves

@pytest.mark.parametrize("folder", FOLDERS)
def test_every_fixture_loads_and_its_gaits_are_valid(lib, folder):
    path, res = lib[folder]
    assert not res.diagnostics, [(d.code, d.message) for d in res.diagnostics]
    assert res.gaits
    for name, a in res.gaits.items():
        assert a.stance.valid, name
    for name, ta in res.transitions.items():
        assert ta.ok, (name, [(d.code, d.message) for d in ta.diagnostics])
    for f in sorted(path.glob("*.gait")):
        assert f.read_text().startswith("#"), f"{f.name} should say where its numbers come from"


def test_the_ocs2_mode_sequences_are_what_the_gaits_say(lib):
    """OCS2's static_walk has the modes LF_RF_RH, RF_LH_RH, LF_RF_LH, LF_LH_RH for 0.3 s
    each; its trot LF_RH then RF_LH for 0.35 s each; its paw-up RF_LH_RH."""
    _, res = lib["anymal_contacts"]

    def modes(name):
        a = res.gaits[name]
        legs = a.gait.robot.leg_ids
        return [("_".join(legs[i] for i in range(4) if iv.mask >> i & 1), iv.end - iv.start)
                for iv in a.stance.intervals]

    assert modes("static_walk") == [("LF_RF_RH", F(1, 4)), ("RF_LH_RH", F(1, 4)), ("LF_RF_LH", F(1, 4)),
                                    ("LF_LH_RH", F(1, 4))]
    assert modes("trot") == [("LF_RH", F(1, 2)), ("RF_LH", F(1, 2))]
    assert modes("pawup") == [("RF_LH_RH", F(1))]
    # standing trot: LF_RH 0.30 s, STANCE 0.05 s, RF_LH 0.30 s, STANCE 0.05 s (of 0.7 s)
    st = modes("standing_trot")
    assert sorted({m for m, _ in st}) == ["LF_RF_LH_RH", "LF_RH", "RF_LH"]
    assert sum(d for m, d in st if m == "LF_RF_LH_RH") == F(1, 7)


# ----------------------------------------------------------------- a. leaving standing

LEAVING = [
    ("anymal_contacts", "stand", "trot"),
    ("anymal_contacts", "stand", "static_walk"),
    ("anymal_joints", "j_stand", "j_trot"),
    ("anymal_joints", "j_stand", "j_static_walk"),
    ("mini_cheetah", "standing", "trotting"),
    ("mini_cheetah", "standing", "pacing"),
]


@pytest.mark.parametrize("folder,a,b", LEAVING)
def test_leaving_standing(lib, folder, a, b):
    """§8.1, a leg always down in A (duty 1) and stepping in B: its liftoff is free, its
    flight lasts at least its floor max(F_B, S) (exactly F_B without joints: it joins B's own
    flight), its ratio is 1; no flight is shorter than 1 ms."""
    _, res = lib[folder]
    found, text, ta = _generate(lib, folder, a, b)
    A, B = found.source, found.target
    TB = found.target_period
    assert found.ratio == 1
    _no_short_flight(found)
    flights = 0
    for i, (leg, o) in enumerate(zip(_legs(found), found.options, strict=True)):
        assert A.duties[i] == 1
        assert o.ratio == 1, leg
        if o.kind != "flight":
            continue
        flights += 1
        floor = _nominal(B, i, TB)
        length = o.end - o.start
        assert length >= floor, f"leg {leg}: flight {float(length):.6g} s < F_B {float(floor):.6g} s"
        # it lands at one of B's touchdowns
        assert _is_event(found.target_phase, TB, o.end, B.offsets[i]), leg
        if folder in JOINTED:
            s_lb = _speed_minimum_lower_bound(res, a, b, i, 0, 0)
            assert float(length) >= s_lb * (1 - 1e-9), leg
        else:
            # no joints: S = 0, so the floor is F_B and the search lifts it off exactly then
            assert length == floor, f"leg {leg}: flight {float(length):.6g} s, floor {float(floor):.6g} s"
    if folder in JOINTED:
        # the stand's pose (knee 60 deg) never occurs in the walking gaits' stance (45 deg) and
        # this robot cannot pause: every leg has to step
        assert flights == len(found.options)
        assert set(_written_kinds(text).values()) == {"flight"}


def test_a_standing_legs_flight_shorter_than_its_floor_is_refused(lib):
    """Hand-written stand -> trot (no joints): RF lifts off the stand at a free instant and
    lands at a trot touchdown. A flight of exactly F_B = 0.35 s checks; 0.15 s is refused at
    its line (G414); landing where the trot never lands a foot is refused too (G402)."""
    path, _ = lib["anymal_contacts"]
    good = """import "stand.gait"
import "trot.gait"

transition stand_to_trot_by_hand on anymal_contacts {
    from stand at 0
    to trot at 0
    target period 0.7 s
    leg LF pause 0 s -> 0 s
    leg RF flight 0 s -> 0.35 s
    leg LH flight 0 s -> 0.35 s
    leg RH pause 0 s -> 0 s
    end 0.35 s
    valid when stance >= 2
}
"""
    p = path / "stand_to_trot_by_hand.gait"
    p.write_text(good)
    res, codes = _check_file(p)
    assert codes == []
    assert res.transitions["stand_to_trot_by_hand"].ok
    short = good.replace("leg RF flight 0 s -> 0.35 s", "leg RF flight 0.2 s -> 0.35 s")
    p.write_text(short)
    _, codes = _check_file(p)
    assert codes == [("G414", _line_of(short, "leg RF"))]
    nowhere = (good.replace("leg RF flight 0 s -> 0.35 s", "leg RF flight 0 s -> 0.5 s")
               .replace("end 0.35 s", "end 0.5 s"))
    p.write_text(nowhere)
    _, codes = _check_file(p)
    assert codes == [("G402", _line_of(nowhere, "leg RF"))]
    p.unlink()


# ----------------------------------------------------------------- b. entering standing

ENTERING = [
    ("anymal_contacts", "trot", "stand"),
    ("anymal_contacts", "static_walk", "stand"),
    ("anymal_contacts", "standing_trot", "stand"),
    ("anymal_joints", "j_trot", "j_stand"),
    ("anymal_joints", "j_static_walk", "j_stand"),
    ("mini_cheetah", "trotting", "standing"),
]


@pytest.mark.parametrize("folder,a,b", ENTERING)
def test_entering_standing(lib, folder, a, b):
    """§8.1, a leg stepping in A and always down in B: it lifts off at an A liftoff, its
    flight lasts at least max(F_A, S) (exactly F_A without joints), its ratio is 1; and
    under a static rule the robot never has every leg in the air."""
    _, res = lib[folder]
    found, text, ta = _generate(lib, folder, a, b)
    A, B = found.source, found.target
    TA = A.period
    assert found.ratio == 1
    _no_short_flight(found)
    rule = ta.stance.rule
    assert rule != "always" and "stance >= 2" in rule
    assert ta.stance.min_count >= 2  # never all legs in the air (nor fewer than the rule's 2)
    flights = 0
    for i, (leg, o) in enumerate(zip(_legs(found), found.options, strict=True)):
        assert B.duties[i] == 1
        assert o.ratio == 1, leg
        if o.kind != "flight":
            continue
        flights += 1
        assert _is_event(found.source_phase, TA, o.start, A.offsets[i] + A.duties[i]), leg
        floor = _nominal(A, i, TA)
        length = o.end - o.start
        assert length >= floor, f"leg {leg}: flight {float(length):.6g} s < F_A {float(floor):.6g} s"
        if folder in JOINTED:
            assert float(length) >= _speed_minimum_lower_bound(res, a, b, i, A.duties[i], 0) * (1 - 1e-9), leg
        else:
            assert length == floor, f"leg {leg}: flight {float(length):.6g} s, floor {float(floor):.6g} s"
    if folder in JOINTED:
        assert flights == len(found.options)  # the walking stance never has the stand's pose


def test_a_flight_into_standing_shorter_than_F_A_is_refused(lib):
    """Hand-written trot -> stand (no joints): LF lifts off at its trot liftoff (0.35 s) and
    lands whenever it likes (the stand holds it down throughout), but not sooner than its
    nominal trot flight F_A = 0.35 s after: 0.7 s and 0.8 s check, 0.5 s is refused at its
    line (G414)."""
    path, _ = lib["anymal_contacts"]
    good = """import "trot.gait"
import "stand.gait"

transition trot_to_stand_by_hand on anymal_contacts {
    from trot at 0
    to stand at 0
    target period 0.5 s
    leg LF flight 0.35 s -> 0.7 s
    leg RF pause 0.35 s -> 0.35 s
    leg LH pause 0.35 s -> 0.35 s
    leg RH pause 0 s -> 0 s
    end 0.8 s
}
"""
    p = path / "trot_to_stand_by_hand.gait"
    for land in ("0.7", "0.8"):
        p.write_text(good.replace("-> 0.7 s", f"-> {land} s"))
        res, codes = _check_file(p)
        assert codes == [], land
        ta = res.transitions["trot_to_stand_by_hand"]
        assert ta.ok and ta.stance.min_count == 2
    short = good.replace("-> 0.7 s", "-> 0.5 s")
    p.write_text(short)
    _, codes = _check_file(p)
    assert codes == [("G414", _line_of(short, "leg LF"))]
    p.unlink()


LEAVING_PAWUP = [
    ("anymal_contacts", "pawup", "trot"),
    ("anymal_contacts", "pawup", "static_walk"),
    ("anymal_joints", "j_pawup", "j_trot"),
    ("anymal_joints", "j_pawup", "j_static_walk"),
]


@pytest.mark.parametrize("folder,a,b", LEAVING_PAWUP)
def test_leaving_pawup(lib, folder, a, b):
    """§8.1, a leg never down in A (duty 0) and stepping in B: its flight starts at the start
    of its cycle in A (phase = its offset) and ends at a B touchdown, at least S later; its
    ratio is min(1, flight / F_B). The standing legs leave the stand as in test a."""
    _, res = lib[folder]
    found, text, ta = _generate(lib, folder, a, b)
    A, B = found.source, found.target
    TA, TB = A.period, found.target_period
    lf = _legs(found).index("LF")
    o = found.options[lf]
    assert _written_kinds(text)["LF"] == "flight"
    assert _is_event(found.source_phase, TA, o.start, A.offsets[lf]), "LF's flight starts where its cycle in A does"
    assert _is_event(found.target_phase, TB, o.end, B.offsets[lf])
    length = o.end - o.start
    assert o.ratio == min(F(1), length / _nominal(B, lf, TB))
    if folder in JOINTED:
        assert float(length) >= _speed_minimum_lower_bound(res, a, b, lf, 0, 0) * (1 - 1e-9)
    _no_short_flight(found)
    for i, oi in enumerate(found.options):
        if i != lf and oi.kind == "flight":
            assert oi.end - oi.start >= _nominal(B, i, TB)
    assert ta.stance.min_count >= 2


@pytest.mark.parametrize("folder,a,b", [("anymal_contacts", "pawup", "stand"), ("anymal_joints", "j_pawup", "j_stand")])
def test_pawup_to_stand_puts_the_paw_down_without_a_tick_long_flight(lib, folder, a, b):
    """The paw (never down in A) lands into the stand (always down in B): its flight starts
    at the start of its cycle in A; with joints it lasts at least S; and no flight anywhere
    is shorter than 1 ms (§8.1's table has no row for duty 0 -> duty 1; a flight of one
    tick is an artefact of the search's time grid, not a floor)."""
    _, res = lib[folder]
    found, text, ta = _generate(lib, folder, a, b)
    A = found.source
    lf = _legs(found).index("LF")
    o = found.options[lf]
    assert o.kind == "flight"
    assert _is_event(found.source_phase, A.period, o.start, A.offsets[lf])
    if folder in JOINTED:
        assert float(o.end - o.start) >= _speed_minimum_lower_bound(res, a, b, lf, 0, 0) * (1 - 1e-9)
    assert found.ratio == 1
    _no_short_flight(found)


# ----------------------------------------------------------------- c. entering paw-up

PAWUP = [
    ("anymal_contacts", "trot", "pawup"),
    ("anymal_contacts", "stand", "pawup"),
    ("anymal_contacts", "static_walk", "pawup"),
    ("anymal_joints", "j_trot", "j_pawup"),
    ("anymal_joints", "j_stand", "j_pawup"),
]


@pytest.mark.parametrize("folder,a,b", PAWUP)
def test_entering_pawup_the_raised_leg_lifts(lib, folder, a, b):
    """§8.1, a leg B never lands (duty 0): the file says `lift`, not `flight`; it has joined
    B's flight at the start of its cycle in B, at least max(F_A, S) after its liftoff; ratio 1.
    Legs both gaits hold down switch in stance at the start (with joints: the same pose)."""
    _, res = lib[folder]
    found, text, ta = _generate(lib, folder, a, b)
    A, B = found.source, found.target
    TA, TB = A.period, found.target_period
    legs = _legs(found)
    lf = legs.index("LF")
    kinds = _written_kinds(text)
    assert kinds["LF"] == "lift", text
    o = found.options[lf]
    assert o.kind == "lift"
    assert o.ratio == 1
    assert _is_event(found.target_phase, TB, o.end, B.offsets[lf]), "lift must end at the start of LF's cycle in B"
    if 0 < A.duties[lf] < 1:
        assert _is_event(found.source_phase, TA, o.start, A.offsets[lf] + A.duties[lf])
    length = o.end - o.start
    floor = _nominal(A, lf, TA)  # F_A (0 out of the stand)
    assert length >= floor
    if folder in JOINTED:
        a_u = A.duties[lf] if A.duties[lf] < 1 else 0
        s_lb = _speed_minimum_lower_bound(res, a, b, lf, a_u, 0)
        assert s_lb > 0.05  # the paw goes up 20 deg at the hip and 50 deg at the knee
        assert float(length) >= s_lb * (1 - 1e-9)
    elif o.end == found.duration:
        # no joints: S = 0 and the floor is F_A. Only LF's lift depends on pawup's phase (the
        # other legs are always down in it) and LF is in the air from its liftoff on either
        # way, so when the lift ends the transition it must last exactly the floor: a longer
        # one only makes the transition longer
        assert length == floor, f"LF lifts for {float(length):.6g} s, floor {float(floor):.6g} s"
    assert found.ratio == 1
    _no_short_flight(found)
    assert ta.stance.min_count >= 2
    if all(d == 1 for d in A.duties):
        # RF, LH, RH are down in both gaits throughout: they switch in stance, instantly, at
        # the start (with joints because both gaits hold the same constant pose)
        for i, leg in enumerate(legs):
            if leg != "LF":
                assert kinds[leg] == "pause" and found.options[i].start == found.options[i].end == 0, (leg, text)


def _trot_to_pawup_by_hand(kind="lift", end="0.7 s"):
    # trot at phase 0: LF and RH down on [0, 0.35) s, RF and LH on [0.35, 0.7) s.
    # pawup at phase 0.65 (period 2 s): LF's cycle in B starts at t = 0.35 * 2 = 0.7 s.
    return f"""import "trot.gait"
import "pawup.gait"

transition trot_to_pawup_by_hand on anymal_contacts {{
    from trot at 0
    to pawup at 0.65
    target period 2 s
    leg LF {kind} 0.35 s -> {end}
    leg RF pause 0.35 s -> 0.35 s
    leg LH pause 0.35 s -> 0.35 s
    leg RH pause 0 s -> 0 s
    end 0.7 s
}}
"""


def test_hand_written_pawup_transitions(lib):
    """A hand-written trot -> pawup: LF `lift` from its trot liftoff (0.35 s) to the start of
    its cycle in pawup (0.7 s, exactly F_A later) checks valid under the robot's rule (LF and
    RH down, then RF LH RH); `flight` for LF is refused at its line (G402: pawup never lands
    it); a lift that ends where LF's cycle in pawup does not start is refused at its line."""
    path, _ = lib["anymal_contacts"]
    p = path / "trot_to_pawup_by_hand.gait"
    text = _trot_to_pawup_by_hand()
    p.write_text(text)
    res, codes = _check_file(p)
    assert codes == []
    ta = res.transitions["trot_to_pawup_by_hand"]
    assert ta.ok and ta.stance.valid and ta.stance.min_count == 2
    assert ta.stance.rule == "stance >= 2 and margin >= 0 m"
    text = _trot_to_pawup_by_hand(kind="flight")
    p.write_text(text)
    _, codes = _check_file(p)
    assert codes == [("G402", _line_of(text, "leg LF"))]
    text = _trot_to_pawup_by_hand(end="1 s")
    p.write_text(text)
    _, codes = _check_file(p)
    assert [line for _, line in codes] == [_line_of(text, "leg LF")]
    p.unlink()


def test_static_walk_to_pawup_is_no_longer_than_a_hand_written_one(lib):
    """At static_walk phase 0.25 LF lifts off and RF LH RH are down (RF_LH_RH, margin 0):
    they can switch to the paw-up in stance at once, and LF can join pawup's cycle exactly
    F_A = 0.3 s later. That checks valid with ratio 1 and lasts 0.3 s; the search must do at
    least as well."""
    path, res = lib["anymal_contacts"]
    p = path / "static_walk_to_pawup_by_hand.gait"
    p.write_text("""import "static_walk.gait"
import "pawup.gait"

transition static_walk_to_pawup_by_hand on anymal_contacts {
    from static_walk at 0.25
    to pawup at 0.85
    target period 2 s
    leg LF lift 0 s -> 0.3 s
    leg RF pause 0 s -> 0 s
    leg LH pause 0 s -> 0 s
    leg RH pause 0 s -> 0 s
    end 0.3 s
}
""")
    checked, codes = _check_file(p)
    p.unlink()
    assert codes == []
    hand = checked.transitions["static_walk_to_pawup_by_hand"]
    assert hand.ok and hand.ratio == 1 and hand.duration == F(3, 10)
    found = best_transition(res.gaits["static_walk"], res.gaits["pawup"])
    assert (found.ratio, -found.duration) >= (F(1), -hand.duration), (found.ratio, found.duration)


# ----------------------------------------------------------------- d. stance pauses on eight legs

def test_octopod_every_leg_pausing_from_touchdown_to_touchdown_checks(lib):
    path, res = lib["octopod"]
    ta = res.transitions["tetrapod_to_wave8_paused"]
    assert ta.ok and ta.stance.valid
    assert ta.ratio == 1
    assert ta.duration == 4
    assert all(s.kind == "pause" for s in ta.switches)
    assert ta.stance.min_count == 4


def test_octopod_search_finds_a_transition_at_least_as_good_as_pausing(lib):
    """The issue: a hand-written transition in which every leg pauses from A's touchdown to
    B's touchdown checks valid with ratio 1, and the search must find it (or better): ratio
    1, and no longer than the hand-written 4 s."""
    path, res = lib["octopod"]
    hand = res.transitions["tetrapod_to_wave8_paused"]
    found, text, ta = _generate(lib, "octopod", "tetrapod", "wave8")
    assert found.ratio == 1
    assert (found.ratio, -found.duration) >= (F(1), -hand.duration)
    assert ta.ratio == 1
    _no_short_flight(found)
    # flights, where there are any, respect the hip's max speed: 300 deg at 12 rad/s
    for o in found.options:
        if o.kind == "flight":
            assert float(o.end - o.start) >= math.radians(300) / 12 * (1 - 1e-6)


# ----------------------------------------------------------------- e. zero-length switches

def test_cheetah_trotting_to_pacing_switches_in_stance(lib):
    """Mini Cheetah trotting -> pacing under `stance >= 2`: exactly two feet down at every
    instant in both gaits, so a leg whose foot is down in both (a contact schedule: no
    joint angles to match) switches in stance, instantly (`pause T -> T`); a flight-only
    transition within 3 cycles does not exist (the search at a1167cf said none)."""
    found, text, ta = _generate(lib, "mini_cheetah", "trotting", "pacing")
    assert "    valid when stance >= 2\n" in text
    assert ta.stance.min_count >= 2
    zero = [leg for leg, o in zip(_legs(found), found.options, strict=True) if o.kind == "pause" and o.start == o.end]
    assert zero, text
    assert re.search(r"^    leg \S+ +pause +(\S+) s +-> +\1 s$", text, flags=re.MULTILINE)
    _no_short_flight(found)
    A, B = found.source, found.target
    for i, o in enumerate(found.options):
        if o.kind == "pause":
            # down in both gaits at that instant (A's stance closed at its liftoff, B's open)
            ua = (found.source_phase + o.start / A.period - A.offsets[i]) % 1
            ub = (found.target_phase + o.end / found.target_period - B.offsets[i]) % 1
            assert ua <= A.duties[i] and ub < B.duties[i]


def test_a_zero_length_flight_between_different_angles_is_refused(lib):
    """With joints, `flight t -> t` jumps: j_trot lifts LF off at hip -15 deg and
    j_static_walk lands it at hip 10 deg. Refused at its line (G414), even where the rule
    (`always` here) and every other leg are fine."""
    path, _ = lib["anymal_joints"]
    # j_trot at phase 0: LF/RH lift off at 0.35 s, RF/LH at 0 and 0.7 s. j_static_walk at
    # phase 5/24, period 1.2 s: touchdowns LF 0.35 s, RF 0.95 s, LH 0.05 and 1.25 s, RH 0.65
    # and 1.85 s.
    text = """import "j_trot.gait"
import "j_static_walk.gait"

transition jump on anymal_joints {
    from j_trot at 0
    to j_static_walk at 5/24
    target period 1.2 s
    leg LF flight 0.35 s -> 0.35 s
    leg RF flight 0 s -> 0.95 s
    leg LH flight 0 s -> 1.25 s
    leg RH flight 0.35 s -> 1.85 s
    end 1.85 s
    valid when always
}
"""
    p = path / "jump.gait"
    p.write_text(text)
    _, codes = _check_file(p)
    line = _line_of(text, "leg LF")
    assert ("G414", line) in codes, codes
    assert all(n == line for _, n in codes), codes
    # the same file with LF landing one static-walk cycle later checks
    p.write_text(text.replace("leg LF flight 0.35 s -> 0.35 s", "leg LF flight 0.35 s -> 1.55 s"))
    _, codes = _check_file(p)
    assert codes == []
    p.unlink()


# ----------------------------------------------------------------- f. the rule

RULE_PAIRS = [
    ("anymal_contacts", "trot", "standing_pace"),
    ("anymal_contacts", "standing_pace", "trot"),
    ("mini_cheetah", "trotting", "pacing"),
    ("mini_cheetah", "pacing", "trotting"),
]


@pytest.mark.parametrize("folder,a,b", RULE_PAIRS)
def test_trot_and_pace_are_checked_by_their_own_rule(lib, folder, a, b):
    """§8.2: both gaits declare `valid when stance >= 2` (a pace has both feet of one side
    down: margin < 0, so the robot's `stance >= 2 and margin >= 0 m` does not hold for it).
    Their common rule is the transition's, by default, and the file says so."""
    _, res = lib[folder]
    assert res.gaits[a].gait.rule == res.gaits[b].gait.rule
    found, text, ta = _generate(lib, folder, a, b)
    assert re.findall(r"^    valid when (.*)$", text, flags=re.MULTILINE) == ["stance >= 2"]
    assert ta.stance.rule == "stance >= 2"
    assert found.ratio > 0
    _no_short_flight(found)


def test_a_pace_breaks_the_robots_rule_so_none_under_it(lib):
    """Under the robot's own rule the pace itself breaks `margin >= 0 m`: gaitc says so
    rather than searching."""
    _, res = lib["anymal_contacts"]
    robot_rule = res.gaits["stand"].gait.rule
    with pytest.raises(NoTransition) as e:
        best_transition(res.gaits["trot"], res.gaits["standing_pace"], rule=robot_rule)
    assert "standing_pace" in e.value.reason and "margin" in e.value.reason


def _summary_rows(out):
    summary = (out / "SUMMARY.md").read_text()
    rows = [[c.strip() for c in line.strip().strip("|").split("|")]
            for line in summary.splitlines() if line.startswith("| ") and "---" not in line]
    return {(r[0], r[1]): r for r in rows[1:]}


@pytest.mark.parametrize("folder,pairs", [
    ("anymal_contacts", [("trot", "standing_pace"), ("standing_pace", "trot"), ("stand", "trot"),
                         ("trot", "stand"), ("trot", "pawup")]),
    ("mini_cheetah", [("trotting", "pacing"), ("pacing", "trotting"), ("standing", "trotting"),
                      ("trotting", "standing")]),
])
def test_transition_all_includes_the_trot_and_pace_pairs(tmp_path, gaitc, folder, pairs):
    out = tmp_path / "out"
    r = gaitc("transition", "--all", REAL / folder, "-o", out)
    assert r.returncode == 0, r.stdout + r.stderr
    rows = _summary_rows(out)
    for a, b in pairs:
        assert (a, b) in rows, sorted(rows)
        assert rows[(a, b)][2] != "—", rows[(a, b)]
        f = out / f"{a}_to_{b}.gait"
        assert f.exists()
        if {a, b} <= {"trot", "standing_pace", "trotting", "pacing"}:
            assert "    valid when stance >= 2\n" in f.read_text()
    r = gaitc("check", "validity", *sorted(out.glob("*.gait")))
    assert r.returncode == 0, r.stdout + r.stderr
    # no flight shorter than 1 ms in any pair (and no tick-long lift)
    short = []
    for f in sorted(out.glob("*.gait")):
        moves = re.findall(r"^    leg (\S+) +(flight|lift) +(\S+) s +-> +(\S+) s", f.read_text(), flags=re.MULTILINE)
        for leg, kind, t1, t2 in moves:
            length = F(t2) - F(t1)
            if (kind == "flight" and 0 < length < MS) or (kind == "lift" and 0 < length < MS):
                short.append(f"{f.stem}: leg {leg} {kind} {float(length) * 1000:.3g} ms")
    assert not short, short
