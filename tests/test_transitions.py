"""Transitions (SPEC §3.5, §5): the search, the independent checker, and the CLI."""

import math
from fractions import Fraction as F

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gaitdsl
from gaitdsl.rules import Evaluator
from gaitdsl.timeline import sample_transition, transition_table
from gaitdsl.transition import NoTransition, recheck, search, transition_source
from gaitdsl.transition.reference import grid_best


def _generate_and_recheck(res, a, b, tmp_path, **kw):
    found = search(res.gaits[a], res.gaits[b], **kw)
    src = {g.source for g in (found.source, found.target)}
    imports = sorted(src)
    text = transition_source(found, f"{a}_to_{b}", imports)
    checked = recheck(text, tmp_path / f"{a}_to_{b}.gait")
    assert not checked.errors, [d.message for d in checked.errors]
    ta = checked.transitions[f"{a}_to_{b}"]
    assert ta.ok
    return found, ta


def test_paper_tripod_to_stair_gets_a_valid_transition(tmp_path):
    res = gaitdsl.check(["@rhex"])
    found, ta = _generate_and_recheck(res, "tripod", "stair", tmp_path)
    assert ta.stance.valid and ta.stance.min_count >= 3
    assert found.ratio > 0
    # ground-speed matching (eq. 9): the stair gait runs so its ground speed equals the tripod's
    gA = res.gaits["tripod"].ground_speed
    gB = res.gaits["stair"].ground_speed * res.gaits["stair"].gait.period / found.target_period
    assert gA == gB


def test_endpoint_constraints_and_continuity(tmp_path):
    """Eqs. 11-12: the transition starts in A's configuration and ends in B's; no jumps."""
    res = gaitdsl.check(["@rhex"])
    found, ta = _generate_and_recheck(res, "stair", "tripod", tmp_path)
    t = ta.transition
    eps = 1e-9
    pos, vel, contact = sample_transition(ta, np.array([-eps, 0.0, float(ta.duration), float(ta.duration) + eps]))
    # just before 0 is pure A; at 0 the transition: same configuration
    assert np.allclose(pos[0], pos[1], atol=1e-6)
    assert np.allclose(pos[2], pos[3], atol=1e-6)
    # the end configuration is B's at the matching phase (angles mod 2π)
    from gaitdsl.timeline import gait_angles
    for i in range(6):
        th_b = gait_angles(ta.target, i, 0, t.target_phase, t.target_period, np.array([float(ta.duration)]))[0][0]
        d = (pos[2, i, 0] - th_b + math.pi) % (2 * math.pi) - math.pi
        assert abs(d) < 1e-6
    table = transition_table(ta, 4000)
    steps = np.abs(np.diff(table.position, axis=0))
    assert steps.max() <= np.abs(table.velocity).max() * (table.grid[1] - table.grid[0]) * 1.01 + 1e-9


def test_hand_written_transition_errors_are_located(write):
    res = gaitdsl.check(["@rhex"])
    p = write("t.gait", """import "@rhex/tripod.gait"
import "@rhex/stair.gait"
transition t on rhex {
    from tripod at 0
    to stair at 0
    target period 0.8 s
    leg 1 flight 0.2 s -> 0.5 s
    leg 2 flight 0.0 s -> 0.6 s
    leg 3 flight 0.0 s -> 0.6 s
    leg 4 flight 0.265 s -> 0.6 s
    leg 5 pause 0.1 s -> 0.3 s
    leg 6 flight 0.63 s -> 0.6 s
    end 0.1 s
}
""")
    res = gaitdsl.check([str(p)])
    codes = sorted((d.code, d.span.line) for d in res.errors)
    assert codes == [("G410", 12)]  # leg 6 lands before it lifts: the builder stops here
    p.write_text(p.read_text().replace("    leg 6 flight 0.63 s -> 0.6 s\n", ""))
    res = gaitdsl.check([str(p)])
    assert sorted((d.code, d.span.line) for d in res.errors) == [("G403", 3)]  # leg 6 never switches
    p.write_text(p.read_text().replace("    leg 5 pause", "    leg 6 flight 0.0 s -> 0.6 s\n    leg 5 pause"))
    res = gaitdsl.check([str(p)])
    codes = sorted((d.code, d.span.line) for d in res.errors)
    assert ("G401", 7) in codes  # 0.2 s is no liftoff of leg 1 in the tripod (0.3339 s is)
    assert ("G402", 7) not in codes


def test_standing_legs_join_the_targets_flights_and_land_into_standing(write, gaitc):
    """A leg that is always down can lift off at any instant: it joins B's own flight
    (lifting off its nominal flight before a B touchdown); into standing, a flight lasts
    the leg's nominal flight in A (docs/language.md §8.1)."""
    p = write("q.gait", """robot quad {
    leg 1
    leg 2
    leg 3
    leg 4
    valid when stance >= 3
}
gait stand on quad { period 1 s offset 0 duty 1 }
gait walk on quad { period 1 s offset 0 0.25 0.5 0.75 duty 0.75 }
""")
    res = gaitdsl.check([str(p)])
    for a, b in (("stand", "walk"), ("walk", "stand")):
        found = search(res.gaits[a], res.gaits[b])
        flights = [o for o in found.options if o.kind == "flight"]
        assert found.ratio == 1  # (legs may also stay down until the walk's stance takes them over)
        assert all(o.end - o.start == F(1, 4) for o in flights)  # the walk's own flight
        text = transition_source(found, f"{a}_to_{b}", [str(p)])
        checked = recheck(text, p.parent / f"{a}_to_{b}.gait")
        assert not checked.errors and checked.transitions[f"{a}_to_{b}"].ok
    r = gaitc("transition", p, p, "--from", "stand", "--to", "walk", "-o", p.parent / "x.gait")
    assert r.returncode == 0, r.stderr


def test_a_flight_shorter_than_its_floor_is_refused(write):
    p = write("q.gait", """robot quad {
    leg 1
    leg 2
    leg 3
    leg 4
    valid when stance >= 3
}
gait stand on quad { period 1 s offset 0 duty 1 }
gait walk on quad { period 1 s offset 0 0.25 0.5 0.75 duty 0.75 }
transition t on quad {
    from stand at 0
    to walk at 0
    target period 1 s
    leg 1 pause 0 s -> 0 s
    leg 2 flight 0.24 s -> 0.25 s
    leg 3 pause 0 s -> 0 s
    leg 4 pause 0 s -> 0 s
    end 0.25 s
}
""")
    res = gaitdsl.check([str(p)])
    assert [(d.code, d.span.line) for d in res.errors] == [("G414", 15)]
    assert "floor 0.25 s" in res.errors[0].message


def test_a_dynamic_target_is_reached_under_its_own_rule_and_the_robots_rule_explains_why_not(write, gaitc):
    # the robot needs 3 of 4 legs; the trot lifts two legs at once and declares `valid when
    # always`: by default the transition is checked by the trot's own rule (the walk keeps it),
    # and the file says so; under the robot's rule the trot itself breaks it
    p = write("r.gait", """robot quad {
    leg 1
    leg 2
    leg 3
    leg 4
    valid when stance >= 3
}
gait walk on quad { period 1 s offset 0 0.25 0.5 0.75 duty 0.75 }
gait trot on quad { period 1 s offset 0 0.5 0.5 0 duty 0.5 valid when always }
""")
    r = gaitc("transition", p, p, "--from", "walk", "--to", "trot", "-o", p.parent / "x.gait")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "    valid when always\n" in (p.parent / "x.gait").read_text()
    res = gaitdsl.check([str(p)])
    from gaitdsl.transition import GaitBreaksRule
    with pytest.raises(GaitBreaksRule) as e:
        search(res.gaits["walk"], res.gaits["trot"], rule=res.gaits["walk"].gait.robot.rule)
    assert "stance 2 < 3" in e.value.reason and "trot" in e.value.reason


def test_cli_writes_a_transition_file_that_checks(tmp_path, gaitc):
    out = tmp_path / "t2s.gait"
    r = gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "-o", out, "--format", "json")
    assert r.returncode == 0, r.stderr
    import json
    doc = json.loads(r.stdout)
    rep = doc["reports"][0]
    assert rep["kind"] == "transition" and rep["validity"]["valid"]
    for key in ("from", "to", "source_phase", "target_phase", "source_period_s", "target_period_s",
                "duration_s", "legs_schedule", "recirculation_ratio"):
        assert key in rep
    text = out.read_text()
    assert 'import "@rhex/tripod.gait"' in text and "# Optimised:" in text
    r = gaitc("check", "validity", out)
    assert r.returncode == 0, r.stderr
    r = gaitc("compile", out, "-o", tmp_path / "o", "-f", "json", "-f", "c")
    assert r.returncode == 0 and (tmp_path / "o" / "tripod_to_stair.h").exists()


# ----------------------------------------------------------------- property tests

def _robot_text(n):
    legs = "\n".join(f"    leg {i + 1}" for i in range(n))
    return f"robot bot {{\n{legs}\n    valid when stance >= {max(1, n // 2)}\n}}\n"


@st.composite
def gait_pairs(draw, legs=(4, 8)):
    n = draw(st.integers(*legs))
    rows = []
    for _ in range(2):
        per = draw(st.sampled_from(["0.5", "0.8", "1", "1.2"]))
        # spread offsets (a random wave order, jittered) and duties >= 0.6 keep most gaits valid
        order = draw(st.permutations(range(n)))
        offs = [F(order[i], n) + F(draw(st.integers(0, 5)), 100) for i in range(n)]
        offs = [float(o) for o in offs]
        duty = [draw(st.integers(12, 17)) / 20 for _ in range(n)]
        stride = draw(st.sampled_from(["0.1", "0.15", "0.2"]))
        rows.append((per, offs, duty, stride))
    return n, rows


def _write_pair(tmp_path, n, rows):
    text = _robot_text(n)
    for name, (per, offs, duty, stride) in zip("AB", rows, strict=True):
        strides = " ".join(str(F(stride) * F(d).limit_denominator(100)) for d in duty)  # equal ground speeds
        text += (f"gait {name} on bot {{ period {per} s offset {' '.join(map(str, offs))} "
                 f"duty {' '.join(map(str, duty))} stride {strides} m }}\n")
    p = tmp_path / "pair.gait"
    p.write_text(text)
    return p


def _valid_pair(tmp_path, pair):
    """The analyses of a generated pair's gaits A and B, or None when either is invalid."""
    n, rows = pair
    p = _write_pair(tmp_path, n, rows)
    res = gaitdsl.check([str(p)])
    aA, aB = res.gaits["A"], res.gaits["B"]
    return (aA, aB) if aA.stance.valid and aB.stance.valid else None


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(gait_pairs())
def test_every_generated_transition_rechecks_valid(tmp_path, pair):
    ab = _valid_pair(tmp_path, pair)
    if ab is None:
        return
    p = tmp_path / "pair.gait"
    try:
        found = search(*ab, max_cycles=2)
    except NoTransition:
        return
    text = transition_source(found, "A_to_B", ["pair.gait"])
    checked = recheck(text, p.parent / "A_to_B.gait")
    assert not checked.errors, [d.message for d in checked.errors]
    assert checked.transitions["A_to_B"].ok


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(gait_pairs(legs=(4, 4)))
def test_search_is_never_worse_than_a_grid_search(tmp_path, pair):
    ab = _valid_pair(tmp_path, pair)
    if ab is None:
        return
    aA, aB = ab
    from gaitdsl.transition import matched_period
    TB, _ = matched_period(aA.gait, aB.gait, aA, aB, True)
    grid = grid_best(aA, aB, TB)
    try:
        found = search(aA, aB, max_cycles=2)
    except NoTransition:
        assert grid is None
        return
    if grid is not None:
        assert (found.ratio, -found.duration) >= grid


def _no_shift_beats_the_candidates(aA, aB, max_cycles, rng, extra=300):
    """The search evaluates only event coincidences and option-change points (no grid);
    evaluate the same per-shift problem at many other shifts, including both neighbours of
    every candidate, and check that none is strictly better than what the search returned."""
    from gaitdsl.transition import enumeration as E
    from gaitdsl.transition import problem as T
    try:
        found = search(aA, aB, max_cycles=max_cycles)
    except NoTransition:
        found = None
    TB, _ = T.matched_period(aA.gait, aB.gait, aA, aB, True)
    p = T._Problem(aA, aB, TB, max_cycles, True, None, aA.gait.robot.rule)
    cands = p.shifts()
    # both neighbours of every candidate; where that is very many (robots without joints,
    # whose instant switches add candidates), a seeded sample of `extra` of them
    near = sorted({(c + d) % p.tB for c in cands for d in (-1, 1)} - set(cands))
    if len(near) > extra:
        near = [near[k] for k in sorted(rng.choice(len(near), extra, replace=False))]
    others = {int(x) for x in rng.integers(0, p.tB, extra)} | set(near)
    best = None if found is None else (int(found.ratio * p.L), int(-found.duration * p.Q))
    for s in sorted(others):
        # with the search's best as the bar, the evaluation returns only what could beat it
        # (its bounds are exact), which is far faster than each shift's full optimum
        res, _ = E._evaluate_shift(p, s, best, T._options(p, s))
        if res is not None:
            assert best is not None and (res[0], res[1]) <= best, (s, res[:2], best)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
# 7 contact-only legs over 3 cycles: issue 19
@given(gait_pairs(legs=(4, 6)), st.integers(1, 3), st.integers(0, 2**32 - 1))
def test_no_shift_between_candidate_shifts_is_better(tmp_path, pair, max_cycles, seed):
    ab = _valid_pair(tmp_path, pair)
    if ab is not None:
        _no_shift_beats_the_candidates(*ab, max_cycles, np.random.default_rng(seed))


@pytest.mark.parametrize("lib,a,b", [
    ("@rhex", "tripod", "stair"),  # stance pauses
    ("@rhex", "stair", "tripod"),
    ("@rise", "pentapod_down", "pentapod_left"),  # flights limited by the cranks' max speed
    ("@rise", "tripod_up_wide", "tetrapod_up"),
])
def test_no_shift_between_candidate_shifts_is_better_in_the_libraries(lib, a, b):
    res = gaitdsl.check([lib])
    _no_shift_beats_the_candidates(res.gaits[a], res.gaits[b], 3, np.random.default_rng(1))


# ----------------------------------------------------------------- simple transitions (§5.5)

def test_simple_switch_found_where_configurations_coincide(tmp_path):
    """RiSE's tripods share timing; tripod_up (±30°) and tripod_turn_left (±20° left, ±40°
    right) coincide at mid-stance of one tripod = mid-flight of the other: phase 0.275."""
    from gaitdsl.transition import best_transition, simple_switches
    res = gaitdsl.check(["@rise/tripod_up.gait", "@rise/tripod_turn_left.gait", "@rise/tripod_down.gait"])
    a, b = res.gaits["tripod_up"], res.gaits["tripod_turn_left"]
    phases = [(float(x), float(y)) for x, y in simple_switches(a, b)]
    assert phases == [(0.275, 0.275), (0.775, 0.775)]
    assert simple_switches(a, res.gaits["tripod_down"]) == []  # stance arcs half a turn apart
    found = best_transition(a, b)
    assert found.simple
    text = transition_source(found, "s", ["@rise/tripod_up.gait", "@rise/tripod_turn_left.gait"])
    checked = recheck(text, tmp_path / "s.gait")
    assert not checked.errors and checked.transitions["s"].ok
    # legs down at the switch switch in stance, instantly (zero-length pauses on a robot
    # that forbids pauses); the others fly from their last liftoff to their next touchdown
    kinds = [(o.kind, o.end - o.start == 0) for o in found.options]
    assert kinds.count(("pause", True)) == 3 and all(k == "flight" for k, z in kinds if not z)


def test_positive_pause_still_refused_where_pauses_are_forbidden(write):
    p = write("t.gait", """import "@rise/tripod_up.gait"
import "@rise/tripod_turn_left.gait"
transition t on rise {
    from tripod_up at 0
    to tripod_turn_left at 0
    target period 1.2 s
    leg 1 pause 0.1 s -> 0.2 s
    leg 2 pause 0.1 s -> 0.1 s
    leg 3 flight 0.66 s -> 1.2 s
    leg 4 flight 0.06 s -> 0.6 s
    leg 5 flight 0.66 s -> 1.2 s
    leg 6 flight 0.06 s -> 0.6 s
    end 1.2 s
}
""")
    res = gaitdsl.check([str(p)])
    assert [(d.code, d.span.line) for d in res.errors] == [("G404", 7)]


# ----------------------------------------------------------------- --all

def test_transition_all_writes_every_pair_rechecked_and_the_same_in_parallel(tmp_path, gaitc):
    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "quad.gait").write_text("""robot quad {
    leg 1
    leg 2
    leg 3
    leg 4
    valid when stance >= 2
}
gait walk on quad { period 1 s offset 0 0.25 0.5 0.75 duty 0.75 stride 0.1 m }
gait crawl on quad { period 1.2 s offset 0 0.5 0.25 0.75 duty 0.8 stride 0.1 m }
gait slow on quad { period 2 s offset 0.75 0.5 0.25 0 duty 0.85 stride 0.1 m }
gait pace on quad { period 1 s offset 0 0 0.5 0.5 duty 0.55 stride 0.1 m }
gait stand on quad { period 1 s offset 0 duty 1 }
gait trot on quad { period 1 s offset 0 0.5 0.5 0 duty 0.5 valid when always }
""")
    outs = []
    for jobs in ("1", "2"):
        out = tmp_path / f"out{jobs}"
        (out).mkdir()
        (out / ".walk_to_slow.staged.gait").write_text("left by a killed run")
        r = gaitc("transition", "--all", lib, "-o", out, "--jobs", jobs)
        assert r.returncode == 0, r.stderr
        files = sorted(p.name for p in out.iterdir())
        # 5 non-dynamic gaits: 20 ordered pairs (trot, `valid when always`, is skipped), all
        # found: out of the stand too (its legs join the target's flights, or stay down until
        # the target's stance takes them over); nothing staged is left
        summary = (out / "SUMMARY.md").read_text()
        rows = [line.split(" | ") for line in summary.splitlines() if line.startswith("| ") and "---" not in line][1:]
        assert len(rows) == 20
        assert [r for r in rows if r[2] == "—"] == []
        written = sorted(f"{r[0][2:]}_to_{r[1]}.gait" for r in rows if r[2] != "—")
        assert files == sorted(written + ["SUMMARY.md"]), files
        outs.append({name: (out / name).read_bytes() for name in files})
    assert outs[0] == outs[1]
    r = gaitc("check", "validity", *sorted(str(p) for p in (tmp_path / "out2").glob("*.gait")))
    assert r.returncode == 0, r.stderr


def test_exact_text_is_exact_and_short():
    from gaitdsl.transition import exact_text
    for x, text in [(F(1, 8), "0.125"), (F(-3, 2), "-1.5"), (F(7), "7"), (F(1, 3), "1/3"), (F(0), "0"),
                    (F(0.1), "3602879701896397/36028797018963968")]:  # a float's exact value: the fraction is shorter
        assert exact_text(x) == text
        assert F(text) == x


def test_vectorised_count_rules_agree_with_the_evaluator():
    """Over 16 legs there is no validity table; stance-count rules are evaluated on whole
    mask arrays at once. They must agree exactly with the rule evaluator."""
    import random

    from gaitdsl.rules import AllOf, AnyOf, Compare, Not
    from gaitdsl.transition.enumeration import _rule_array

    rng = random.Random(3)
    n = 20
    positions = tuple((F(i), F(i % 3)) for i in range(n))

    def rule(depth=0):
        k = rng.random()
        if depth < 2 and k < 0.3:
            return (AllOf if rng.random() < 0.5 else AnyOf)(tuple(rule(depth + 1) for _ in range(rng.randint(1, 3))))
        if depth < 2 and k < 0.4:
            return Not(rule(depth + 1))
        return Compare("stance", rng.choice([">=", ">", "<=", "<", "=="]),
                       F(rng.randint(-2, 22), rng.choice([1, 2, 3])), None, rng.choice([None, rng.getrandbits(n)]))

    for _ in range(200):
        r = rule()
        masks = np.array([[rng.getrandbits(n) for _ in range(7)] for _ in range(30)], dtype=np.uint32)
        ev = Evaluator(r, positions, (F(0), F(0)))
        assert (_rule_array(r, masks) == np.array([[ev.holds(int(m)) for m in row] for row in masks])).all(), r
    assert _rule_array(Compare("margin", ">=", F(1, 100)), masks) is None  # margins: the exact path


def test_truncated_enumeration_still_returns_a_valid_transition(tmp_path, monkeypatch):
    """With the memory bound forced down, the enumeration is cut (also while durations prune
    it); what comes out is still a transition the checker accepts."""
    from gaitdsl.transition import problem as T

    n = 16
    legs = "\n".join(f"    leg {i + 1}" for i in range(n))
    p = tmp_path / "wave.gait"
    p.write_text(f"robot wave {{\n{legs}\n    valid when stance >= {n // 2}\n}}\n"
                 f"gait A on wave {{ period 1 s offset {' '.join(f'{i}/{n}' for i in range(n))} "
                 "duty 3/4 stride 0.075 m }\n"
                 f"gait B on wave {{ period 1.2 s offset {' '.join(f'{(n - 1 - i) * 2 % n}/{n}' for i in range(n))} "
                 "duty 2/3 stride 0.08 m }\n")
    res = gaitdsl.check([str(p)])
    monkeypatch.setattr(T, "MAX_CELLS", 1)
    found = search(res.gaits["A"], res.gaits["B"], max_cycles=2)
    checked = recheck(transition_source(found, "A_to_B", ["wave.gait"]), tmp_path / "A_to_B.gait")
    assert not checked.errors and checked.transitions["A_to_B"].ok


def test_gaits_of_different_robots_are_refused_before_anything_reads_their_legs(write):
    """Before: a quad with two speed-limited joints against the 6-leg, 1-joint RHex reached the
    joint speed limits of the simple-transition path and ended in an IndexError (exit 3)."""
    from gaitdsl.transition import DifferentRobots, best_transition

    p = write("quad.gait", """robot quad {
    leg LF at (0.3, 0.2) m
    leg RF at (0.3, -0.2) m
    leg LH at (-0.3, 0.2) m
    leg RH at (-0.3, -0.2) m
    joint hip limited(-30 deg, 30 deg) max speed 10 rad/s
    joint knee limited(0 deg, 90 deg) max speed 10 rad/s
    valid when stance >= 2
}
gait trot on quad {
    period 0.6 s
    offset 0 0.5 0.5 0
    duty 0.6
    shape hip = keyframes linear { stance 0: 10 deg stance 1: -10 deg flight 0.5: 0 deg }
    shape knee = keyframes linear { stance 0: 40 deg stance 1: 40 deg flight 0.5: 70 deg }
}
""")
    res = gaitdsl.check([str(p), "@rhex/tripod.gait"])
    for a, b in (("trot", "tripod"), ("tripod", "trot")):
        with pytest.raises(DifferentRobots):
            best_transition(res.gaits[a], res.gaits[b])
