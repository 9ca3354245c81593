"""Steering a family live (`gaitc simulate FAMILY.gait --steer "0:0, 2:1, 5:-1"`, gaitdsl.sim.steer).

The parser, the plan (grid, clamping into the valid set) and the player's parameter path need
no MuJoCo; the steered run on @rhex/turn_family.gait is marked `sim` and skipped without it."""

from __future__ import annotations

import json
import math
import random
from fractions import Fraction
from types import SimpleNamespace

import numpy as np
import pytest
from conftest import ROOT, run_gaitc

import gaitdsl
from gaitdsl import runtime as rt
from gaitdsl.analysis import Range, analyse
from gaitdsl.model import Param
from gaitdsl.sim.steer import Command, SteeredPlayer, SteerError, parse_steer, plan

ENV = {"PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl"}
TURN = "@rhex/turn_family.gait"

# a family whose period changes with its parameter, and one of two parameters
FAMILIES = """import "@rhex/rhex.gait"
family slowing(k in [-1, 1]) on rhex {
    period 0.53 s + 0.27 s k
    offset 0 0.5 0 0.5 0 0.5
    duty 0.63
    shape hip = buehler(sweep 0.6981 rad - 0.1 rad k, center -0.175 rad)
}
family two(turn in [-1, 1], k in [0, 1]) on rhex {
    period 0.53 s
    offset 0 0.5 0 0.5 0 0.5
    duty 0.63 + 0.05 k
    shape hip = buehler(sweep 0.6981 rad + 0.1 rad turn, center -0.175 rad)
}
"""


# ------------------------------------------------------------------ the --steer text

@pytest.mark.parametrize("text,want", [
    ("0:0, 2:1, 4:-1", [(0, 0), (2, 1), (4, -1)]),
    ("0:1/2", [(0, Fraction(1, 2))]),
    (" 0 : -0.25 ,1.5:0.3 ", [(0, Fraction(-1, 4)), (1.5, Fraction(3, 10))]),
])
def test_steer_text_is_time_value_pairs(text, want):
    assert parse_steer(text) == [Command(float(t), Fraction(v)) for t, v in want]


@pytest.mark.parametrize("text,says", [
    ("", "empty"),
    ("0:0,,1:1", "empty pair"),
    ("0:0,", "empty pair"),
    ("0;1", "TIME:VALUE"),
    ("0:1:2", "TIME:VALUE"),
    ("x:1", "not a number of seconds"),
    ("-1:0", "not a number of seconds"),
    ("inf:0", "not a number of seconds"),
    ("0:a", "not a number"),
    ("0:1/0", "not a number"),
    ("0:0, 2:1, 1:0", "times must increase"),
    ("0:0, 0:1", "times must increase"),
    ("1:0", "first pair must be at time 0"),
])
def test_malformed_steer_text_says_what_to_write(text, says):
    with pytest.raises(SteerError) as e:
        parse_steer(text)
    assert says in str(e.value)


# ------------------------------------------------------------------ the plan

def _stub(lo, hi, valid):
    """A one-parameter family analysis as `plan` reads it: the range and the valid set."""
    p = Param("k", Fraction(lo), Fraction(hi), None)  # type: ignore[arg-type]
    return SimpleNamespace(family=SimpleNamespace(name="f", params=(p,)),
                           valid_set=[Range(Fraction(a), Fraction(b), ai, bi) for a, b, ai, bi in valid])


def test_commands_outside_the_range_are_clamped_into_it():
    fa = _stub(-1, 1, [(-1, 1, True, True)])
    pl = plan(fa, parse_steer("0:0, 1:2, 2:-3, 3:0.3333"), quanta=400)
    assert [pl.value(i) for i in pl.played] == [0, 1, -1, Fraction(67, 200)]  # 0.3333 to the grid: 0.335
    assert [(c.at_s, c.requested, c.played) for c in pl.clamps] == [(1, 2, 1), (2, -3, -1)]


def test_an_open_end_of_the_valid_set_is_not_played():
    fa = _stub(0, 1, [(Fraction(1, 4), 1, False, True)])
    pl = plan(fa, parse_steer("0:0, 1:1/4, 2:1"), quanta=4)  # grid 0, 1/4, 1/2, 3/4, 1
    assert [pl.value(i) for i in pl.played] == [Fraction(1, 2), Fraction(1, 2), 1]
    assert [c.requested for c in pl.clamps] == [0, Fraction(1, 4)]
    assert all(pl.inside(pl.value(i)) for i in pl.played)


def test_steering_stays_in_the_valid_piece_it_starts_in():
    """The parameter moves continuously, so it cannot cross an invalid gap: a command in
    another valid piece is clamped to the near end of the one the run is in."""
    fa = _stub(-1, 1, [(-1, Fraction(-1, 2), True, True), (Fraction(1, 4), 1, True, True)])
    pl = plan(fa, parse_steer("0:0.5, 1:-1, 2:0.1"), quanta=8)  # grid step 1/4
    assert [pl.value(i) for i in pl.played] == [Fraction(1, 2), Fraction(1, 4), Fraction(1, 4)]
    assert [c.valid.lo for c in pl.clamps] == [Fraction(1, 4), Fraction(1, 4)]
    # the first command places the run: the nearest valid grid value, in whichever piece
    pl = plan(fa, parse_steer("0:-0.3, 1:1"), quanta=8)
    assert pl.value(pl.played[0]) == Fraction(-1, 2) and pl.value(pl.played[1]) == Fraction(-1, 2)


def test_a_family_without_a_valid_grid_value_cannot_be_steered():
    fa = _stub(0, 1, [(Fraction(1, 10), Fraction(1, 10), True, True)])
    with pytest.raises(ValueError, match="nothing to steer"):
        plan(fa, parse_steer("0:0"), quanta=4)


# ------------------------------------------------------------------ the player's parameter path

@pytest.fixture(scope="module")
def families(tmp_path_factory):
    p = tmp_path_factory.mktemp("steer") / "families.gait"
    p.write_text(FAMILIES, encoding="utf-8")
    res = gaitdsl.check([TURN, str(p)])
    assert not res.errors, [d.message for d in res.errors]
    return res


def test_random_commands_move_at_a_bounded_rate_inside_the_valid_set(families):
    """Random commands for 20 s at 1 kHz: the played value moves one grid step at a time, at
    most the whole range per second (plus the one step banked at rest), and every value
    played is a member that checks valid on its own (`analyse`, not the valid set)."""
    fa = families.families["turning"]
    rnd = random.Random(16)
    cmds, t = [Command(0.0, Fraction(0))], 0.0
    while t < 20:
        t += rnd.choice([0.05, 0.2, 0.7, 1.5])
        cmds.append(Command(t, Fraction(rnd.randint(-150, 150), 100)))  # some outside [-1, 1]
    pl = plan(fa, cmds)
    player = SteeredPlayer(fa, pl, samples=200)
    dt = 0.001
    for _ in range(20_000):
        player.step(dt)
    idx = np.array(player.parameter)
    assert np.abs(np.diff(idx)).max() == 1  # it moved, one grid step at a time
    per_s = pl.steps_per_s
    for window in (1, 7, 100, 1000):  # steps
        moved = np.abs(idx[window:] - idx[:-window]).max()
        assert moved <= math.floor(per_s * window * dt + 1e-9) + 1, window
    assert idx.max() == 400 and idx.min() == 0  # the clamped commands reached the ends, no further
    for i in sorted(set(player.parameter)):
        g, errors = fa.family.member("m", (pl.value(i),))
        assert g is not None and not errors and analyse(g).ok


def test_the_player_plays_the_member_at_the_current_value(families):
    """At every step the set points are the current member's table at the current phase (plus
    whole turns), velocities its table's."""
    fa = families.families["turning"]
    pl = plan(fa, parse_steer("0:0, 0.3:1, 0.9:-0.5"))
    player = SteeredPlayer(fa, pl, samples=500)
    for k in range(1500):
        f = player.step(0.001)
        t = player.members[player.index]
        want = rt.gait_position(t, player.phase)
        turns = np.round((f.position - want) / rt.TWO_PI)
        assert np.abs(f.position - want - turns * rt.TWO_PI).max() < 1e-9, k
        assert player.value == pl.value(player.parameter[-1])


def test_the_phase_is_continuous_when_the_period_changes(families):
    """`slowing`'s period runs from 0.26 s to 0.8 s with k: the phase advances by dt over the
    period of the member played, without a jump at a change, and the set points stay continuous."""
    fa = families.families["slowing"]
    pl = plan(fa, parse_steer("0:-1, 0.5:1, 1.5:-1"))
    player = SteeredPlayer(fa, pl, samples=1000)
    dt = 0.001
    phase, pos = player.phase, player.frame.position.copy()
    worst = 0.0
    for k in range(2500):
        period = player.period_s
        f = player.step(dt)
        d = (player.phase - phase - dt / period) % 1.0
        assert min(d, 1 - d) < 1e-9, k
        worst = max(worst, float(np.abs(f.position - pos).max()))
        phase, pos = player.phase, f.position.copy()
    periods = {round(t.period_s, 6) for t in player.members.values()}
    assert min(periods) == pytest.approx(0.26) and max(periods) == pytest.approx(0.8)
    # the fastest hip (about 57 rad/s at 0.26 s) moves 0.06 rad a step: no jump of the set point
    assert worst < 0.1


# ------------------------------------------------------------------ the command line

@pytest.mark.parametrize("args,says", [
    (["@rhex/tripod.gait", "--steer", "0:0"], "declares none"),
    ([TURN, "--name", "turning_left", "--steer", "0:0"], "turning_left is a gait"),
    ([TURN, "--steer", "0:0,2"], "TIME:VALUE"),
    ([TURN, "--steer", "1:0"], "time 0"),
])
def test_steer_usage_errors_exit_2(args, says):
    r = run_gaitc("simulate", *args, env=ENV)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert says in r.stderr and "Traceback" not in r.stderr


def test_steer_refuses_a_two_parameter_family(tmp_path):
    pytest.importorskip("mujoco")  # (the family is found after MuJoCo is: without it, exit 2 anyway)
    p = tmp_path / "two.gait"
    p.write_text(FAMILIES, encoding="utf-8")
    r = run_gaitc("simulate", p, "--name", "two", "--steer", "0:0", env=ENV)
    assert r.returncode == 2 and "one parameter; two has 2 (turn, k)" in r.stderr, r.stderr


@pytest.mark.sim
def test_a_clamped_command_is_a_warning_on_stderr():
    pytest.importorskip("mujoco")
    r = run_gaitc("simulate", TURN, "--steer", "0:0, 0.2:2", "--duration", "0.5", "--json", env=ENV)
    assert r.returncode == 0, r.stderr
    assert "warning: --steer 0.2:2: turn = 2 is outside the valid set [-1, 1]; steering to 1" in r.stderr
    st = json.loads(r.stdout)["steering"]
    assert [c["clamped"] for c in st["commands"]] == [False, True] and st["commands"][1]["played"] == "1"


# ------------------------------------------------------------------ steered in MuJoCo

@pytest.mark.sim
def test_steering_turns_the_robot_as_commanded_without_falling():
    """@rhex/turn_family.gait steered straight, then left (turn = 1), then right (-1): in each
    settled segment the heading rate has the command's sign (and straight, nearly none), the
    parameter stays in the valid set, and the robot does not fall."""
    pytest.importorskip("mujoco")
    from gaitdsl import sim

    res = gaitdsl.check([TURN])
    r, pl = sim.simulate_steered(res, "turning", parse_steer("0:0, 2:1, 5:-1"), duration=8.0)
    assert not r["fell"] and r["max_tilt_deg"] < 30 and r["body_ground_contact_fraction"] == 0.0
    st = r["steering"]
    assert st["always_in_valid_set"] and not pl.clamps
    rates = [g["heading_rate_deg_s"] for g in st["segments"]]
    assert all(x is not None for x in rates), st["segments"]
    straight, left, right = rates
    assert left > 5 and right < -5, rates
    assert abs(straight) < 0.2 * min(left, -right), rates
    # the command was reached as fast as the rate allows (0 -> 1 in 0.5 s, 1 -> -1 in 1 s)
    reached = [g["reached_at_s"] - g["from_s"] for g in st["segments"][1:]]
    assert reached == [pytest.approx(0.5, abs=0.01), pytest.approx(1.0, abs=0.01)]
    # over time: the windows after each settled command turn the same way
    w = {round(x["from_s"], 1): x["heading_rate_deg_s"] for x in st["heading_rate_over_time"]}
    assert w[3.5] > 5 and w[7.0] < -5
