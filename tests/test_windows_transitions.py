"""Transitions from and to gaits with several stance windows per leg (issue 14,
docs/language.md §8): every window end of A is a liftoff, every window start of B a
touchdown; the search finds them, the independent checker re-checks them exactly, and the
brute-force oracle (`reference.grid_best`, generalised to windows) never beats the search."""

from __future__ import annotations

import dataclasses
from fractions import Fraction as F
from pathlib import Path

import pytest
from conftest import run_gaitc

import gaitdsl
from gaitdsl.timeline import TransitionAnalysis, phase_at
from gaitdsl.transition import NoTransition, best_transition, matched_period, recheck, search, transition_source
from gaitdsl.transition.problem import _min_flight_times, _Problem
from gaitdsl.transition.reference import grid_best
from gaitdsl.transition.search import choose_rule

DATA = Path(__file__).resolve().parent / "data" / "windows_transitions"
W4 = DATA / "w4.gait"


@pytest.fixture(scope="module")
def w4():
    return gaitdsl.check([str(W4)])


@pytest.fixture(scope="module")
def quad():
    return gaitdsl.check(["@quad"])


def _recheck(found, name: str, imports: list[str], tmp_path: Path):
    text = transition_source(found, name, imports)
    return recheck(text, tmp_path / f"{name}.gait")


def _contact(g, leg: int, phase: F, closed: bool = False) -> bool:
    """Leg `leg` of g down at `phase`, straight from its windows (not the checker's code);
    `closed`: also at a window's end (a leg switches in stance up to its liftoff)."""
    return any((phase - w.start) % 1 < w.length or closed and (phase - w.start) % 1 == w.length
               for w in g.leg_windows(leg))


def _assert_exact(ta: TransitionAnalysis) -> None:
    """Every interval the checker swept has, at its midpoint, the stance set that the
    gaits' windows give leg by leg: A before a leg's switch, B from its end."""
    t = ta.transition
    A, B = t.source_gait, t.target_gait
    for iv in ta.stance.intervals:
        mid = (iv.start + iv.end) / 2
        mask = 0
        for s in ta.switches:
            if mid < s.start:
                down = _contact(A, s.leg, phase_at(t.source_phase, A.period, mid))
            elif mid < s.end:
                down = s.kind == "pause"
            else:
                down = _contact(B, s.leg, phase_at(t.target_phase, t.target_period, mid))
            mask |= down << s.leg
        assert mask == iv.mask, (float(iv.start), float(iv.end))


def _assert_at_window_events(ta: TransitionAnalysis) -> None:
    """Each flight lifts off exactly at one of A's window ends and lands exactly at one of
    B's window starts (mod 1)."""
    t = ta.transition
    A, B = t.source_gait, t.target_gait
    for s in ta.switches:
        if s.kind != "flight":
            continue
        lift = phase_at(t.source_phase, A.period, s.start) % 1
        land = phase_at(t.target_phase, t.target_period, s.end) % 1
        if A.duties[s.leg] < 1:
            assert lift in {w.end % 1 for w in A.leg_windows(s.leg)}
        if B.duties[s.leg] < 1:
            assert land in {w.start % 1 for w in B.leg_windows(s.leg)}


PAIRS = [("skip2", "hop2"), ("hop2", "skip2"), ("skip2", "walk"), ("walk", "skip2"), ("hop2", "trot"),
         ("trot", "skip2"), ("skip2", "trot"), ("walk", "hop2")]


@pytest.mark.parametrize("a,b", PAIRS)
def test_windowed_pairs_are_found_and_recheck_valid(w4, tmp_path, a, b):
    found = best_transition(w4.gaits[a], w4.gaits[b], max_cycles=2)
    checked = _recheck(found, f"{a}_to_{b}", [str(W4)], tmp_path)
    assert not checked.errors, [d.message for d in checked.errors]
    ta = checked.transitions[f"{a}_to_{b}"]
    assert ta.ok and ta.stance.valid and ta.stance.min_count >= 2
    assert F(ta.ratio).limit_denominator(10**6) == found.ratio.limit_denominator(10**6)
    _assert_exact(ta)
    _assert_at_window_events(ta)


@pytest.mark.parametrize("a,b", [("skip2", "hop2"), ("hop2", "walk"), ("trot", "skip2")])
def test_contact_schedules_switch_windowed_legs_in_stance(tmp_path, a, b):
    """On a robot without joints (c4.gait: w4's stances) windowed legs switch where both
    gaits hold them down (docs/language.md §8.1), and the re-check agrees exactly."""
    res = gaitdsl.check([str(DATA / "c4.gait")])
    found = best_transition(res.gaits[a], res.gaits[b], max_cycles=2)
    checked = _recheck(found, f"{a}_to_{b}", [str(DATA / "c4.gait")], tmp_path)
    assert not checked.errors, [d.message for d in checked.errors]
    ta = checked.transitions[f"{a}_to_{b}"]
    assert ta.ok and ta.stance.valid and found.ratio == 1
    for s in ta.switches:  # in stance in both gaits at the switch
        t = ta.transition
        assert _contact(t.source_gait, s.leg, phase_at(t.source_phase, t.source_gait.period, s.start), closed=True)
        assert _contact(t.target_gait, s.leg, phase_at(t.target_phase, t.target_period, s.end))
    _assert_exact(ta)


def test_options_take_every_window_end_and_start(w4):
    aA, aB = w4.gaits["skip2"], w4.gaits["hop2"]
    A, B = aA.gait, aB.gait
    p = _Problem(aA, aB, B.period, 2, True, None, choose_rule(aA, aB, None))
    for i in range(4):
        lifts = {F(t, p.Q) / A.period % 1 for t in p.liftoffs[i]}
        assert lifts == {w.end % 1 for w in A.leg_windows(i)}
        lands = {F(t, p.Q) / B.period % 1 for t in p.b_touch0[i]}
        assert lands == {w.start for w in B.leg_windows(i)}
        # each touchdown's ratio compares with the flight that precedes its own window
        by_start = {w.start: F(nb, p.Q) for w, nb in zip(B.leg_windows(i), p.b_nominals[i], strict=True)}
        ws = B.leg_windows(i)
        for k, w in enumerate(ws):
            prev = ws[k - 1]
            assert by_start[w.start] == ((w.start - prev.start - prev.length) % 1) * B.period


# the oracle is 4ⁿ-ish combinations per shift: a few pairs, K = 1
@pytest.mark.parametrize("a,b", [("skip2", "trot"), ("hop2", "trot"), ("walk", "hop2"), ("trot", "skip2")])
def test_search_is_never_worse_than_the_windowed_oracle(w4, a, b):
    aA, aB = w4.gaits[a], w4.gaits[b]
    TB, _ = matched_period(aA.gait, aB.gait, aA, aB, True)
    grid = grid_best(aA, aB, TB, K=1)
    try:
        found = search(aA, aB, max_cycles=1)
    except NoTransition:
        assert grid is None
        return
    assert grid is not None  # (these pairs have grid solutions: the comparison must bite)
    assert (found.ratio, -found.duration) >= grid


def test_a_touchdown_between_windows_is_refused_with_the_windows_named(w4, tmp_path):
    found = best_transition(w4.gaits["walk"], w4.gaits["skip2"], max_cycles=2)
    leg = next(i for i, o in enumerate(found.options) if o.kind == "flight")
    opts = list(found.options)
    opts[leg] = dataclasses.replace(opts[leg], end=opts[leg].end + F(1, 10))
    bad = dataclasses.replace(found, options=opts, duration=max(found.duration, opts[leg].end))
    checked = _recheck(bad, "walk_to_skip2", [str(W4)], tmp_path)
    codes = [d.code for d in checked.errors]
    assert codes == ["G402"], [d.message for d in checked.errors]
    assert "2 times a cycle" in checked.errors[0].hint and "stance windows" in checked.errors[0].hint


QUAD_PAIRS = [("lindyhop", "trot"), ("trot", "lindyhop"), ("skipping", "static_walk"), ("static_walk", "skipping"),
              ("lindyhop", "skipping"), ("skipping", "lindyhop"), ("stand", "lindyhop"), ("skipping", "stand")]


@pytest.mark.parametrize("a,b", QUAD_PAIRS)
def test_quad_lindyhop_and_skipping_transition_without_microsecond_flights(quad, tmp_path, a, b):
    aA, aB = quad.gaits[a], quad.gaits[b]
    found = best_transition(aA, aB)
    checked = _recheck(found, f"{a}_to_{b}", [aA.gait.source, aB.gait.source], tmp_path)
    assert not checked.errors, [d.message for d in checked.errors]
    ta = checked.transitions[f"{a}_to_{b}"]
    assert ta.ok and ta.stance.valid
    _assert_exact(ta)
    _assert_at_window_events(ta)
    # the joints' speed minimum, over every (A window, B window) pair of the leg, holds
    # every flight: none is a jump of a few ticks
    need = _min_flight_times(aA, aB, found.target_period)
    for s in ta.switches:
        if s.kind == "pause":
            continue
        assert s.end - s.start >= need[s.leg] > F(1, 1000)


def test_windowed_legs_pause_exactly_where_the_target_reaches_the_held_angle(quad, tmp_path):
    """skipping -> trot on @quad (stance pauses allowed): the windowed legs switch in stance,
    from a window end or start of skipping, and the re-check finds each pause's end at
    trot's angle (G405 otherwise)."""
    found = best_transition(quad.gaits["skipping"], quad.gaits["trot"])
    checked = _recheck(found, "s2t", ["@quad/skipping.gait", "@quad/trot.gait"], tmp_path)
    assert not checked.errors, [d.message for d in checked.errors]
    ta = checked.transitions["s2t"]
    assert ta.ok and ta.stance.valid
    t = ta.transition
    pauses = [s for s in ta.switches if s.kind == "pause"]
    assert pauses
    for s in pauses:
        phase = phase_at(t.source_phase, t.source_gait.period, s.start) % 1
        ws = t.source_gait.leg_windows(s.leg)
        assert phase in {w.start for w in ws} | {w.end % 1 for w in ws}
    # with pauses it is shorter than by flights alone
    flights_only = best_transition(quad.gaits["skipping"], quad.gaits["trot"], allow_pause=False)
    assert found.duration < flights_only.duration


def test_cli_transitions_a_windowed_gait(tmp_path):
    out = tmp_path / "t.gait"
    p = run_gaitc("transition", "@quad/skipping.gait", "@quad/trot.gait", "-o", out)
    assert p.returncode == 0, p.stderr
    assert "G345" not in p.stderr
    q = run_gaitc("check", "validity", out)
    assert q.returncode == 0 and ": valid" in q.stdout


def _random_windows(rng, k: int) -> str:
    """k disjoint, non-touching windows over a cycle of 20 steps, as `A -> B` text."""
    cuts = sorted(rng.sample(range(20), 2 * k))
    rot = rng.randrange(20)
    ws = [((cuts[2 * j] + rot) % 20, (cuts[2 * j + 1] + rot) % 20) for j in range(k)]
    return ", ".join(f"{a}/20 -> {b if b else 20}/20" for a, b in ws)


def _random_pairs(tmp_path: Path, count: int, seed: int) -> list[tuple]:
    """Valid random pairs of 4-leg gaits (rule `stance >= 1`) where A and B have legs with
    two windows (and some with one), for the oracle comparison."""
    import random

    rng = random.Random(seed)
    out = []
    for n in range(400):
        if len(out) == count:
            break
        text = ["robot r { leg 1 leg 2 leg 3 leg 4 joint knee limited(-90 deg, 90 deg) valid when stance >= 1 }",
                "shape s = keyframes linear { stance 0: 0 deg  stance 1: -10 deg  flight 0.5: 20 deg }"]
        for name in ("A", "B"):
            legs = [f"leg {i + 1} stance {_random_windows(rng, 2 if i < 2 else 1)}" for i in range(4)]
            text.append(f"gait {name} on r {{ period {rng.choice(['1', '0.8', '1.2'])} s "
                        + " ".join(legs) + " shape knee = s }")
        p = tmp_path / f"pair{n}.gait"
        p.write_text("\n".join(text) + "\n")
        res = gaitdsl.check([str(p)])
        if res.errors or not all(res.gaits[g].stance.valid for g in "AB"):
            continue
        out.append((res.gaits["A"], res.gaits["B"]))
    return out


def test_random_windowed_pairs_match_the_oracle_and_recheck(tmp_path):
    pairs = _random_pairs(tmp_path, 6, seed=14)
    assert len(pairs) == 6
    compared = 0
    for aA, aB in pairs:
        TB, _ = matched_period(aA.gait, aB.gait, aA, aB, True)
        grid = grid_best(aA, aB, TB, K=1, shifts=6)
        try:
            found = search(aA, aB, max_cycles=1)
        except NoTransition:
            assert grid is None
            continue
        if grid is not None:
            assert (found.ratio, -found.duration) >= grid
            compared += 1
        checked = _recheck(found, "A_to_B", [aA.gait.source], tmp_path)
        assert not checked.errors, [d.message for d in checked.errors]
        ta = checked.transitions["A_to_B"]
        assert ta.ok and ta.stance.valid
        _assert_exact(ta)
        _assert_at_window_events(ta)
    assert compared >= 3


@pytest.mark.parametrize("c", [F(1, 10), F(3, 8)])
def test_shifting_every_window_gives_the_same_transitions(quad, tmp_path, c):
    """skipping with every window moved by c is the same gait (at another phase), whichever
    window comes first in the cycle (at c = 3/8 RF's first window is another one), so its
    transitions have the same ratio and duration (docs/language.md §8.4)."""
    import re

    src = (Path(gaitdsl.__file__).parent.parent / "gaits" / "quad" / "skipping.gait").read_text()

    def moved(m: re.Match) -> str:
        a, b = (F(m.group(1)) + c) % 1, (F(m.group(2)) + c) % 1
        return f"{a} -> {b or 1}"

    text = re.sub(r"([0-9.]+)\s*->\s*([0-9.]+)", moved, src).replace('"quad.gait"', '"@quad/quad.gait"')
    (tmp_path / "moved.gait").write_text(text.replace("gait skipping", "gait moved"))
    res = gaitdsl.check([str(tmp_path / "moved.gait"), "@quad/trot.gait", "@quad/lindyhop.gait"])
    assert not res.errors, [d.message for d in res.errors]
    assert res.gaits["moved"].gait.offsets != quad.gaits["skipping"].gait.offsets
    for other in ("trot", "lindyhop"):
        for a, b, ref in ((res.gaits["moved"], res.gaits[other], (quad.gaits["skipping"], quad.gaits[other])),
                          (res.gaits[other], res.gaits["moved"], (quad.gaits[other], quad.gaits["skipping"]))):
            f, g = best_transition(a, b), best_transition(*ref)
            assert (f.ratio, f.duration) == (g.ratio, g.duration)
