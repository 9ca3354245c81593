"""Physics checks of the @quad library (ANYmal C's geometry) in MuJoCo: legs with a hip and a knee.

Marked `sim`; skipped without MuJoCo (the sim block's parsing and checking runs everywhere).
The claims are the issue's (15). Those the open-loop model does not reach are kept as they are,
marked xfail(strict) with what was measured, so that they start failing loudly the day they
hold; docs/sim.md says why they do not ("What does not work": the open-loop trot rolls over).
"""

import math

import pytest
from conftest import ROOT, run_gaitc

ENV = {"PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl"}

MIXED = """import "@quad/quad.gait"
# The trot with its diagonal pairs mixed up: the left legs together, then the right legs, so
# each half of the cycle stands on one side of the body. `gaitc check` calls it invalid.
gait mixed_trot on quad {
    period 0.7 s
    offset 0 0.5 0 0.5
    duty 0.5
    shape hip = step_hip
    shape knee = step_knee
    stride 0.2618 m
}
"""

TROT_FALLS = ("measured (docs/sim.md): the open-loop trot rolls over to the left within 0.8 s (roll RMS 81 deg, "
              "forward speed -0.01 m/s), at every servo gain, foot friction and body inertia tried")


@pytest.fixture(scope="module")
def sim():
    pytest.importorskip("mujoco")
    from gaitdsl import sim as s

    return s


def simulate(sim, path, name, **kw):
    from gaitdsl.api import check

    return sim.simulate(check([str(path)]), name, **kw)


@pytest.fixture(scope="module")
def trot(sim):
    return simulate(sim, "@quad/trot.gait", "trot", duration=3.0)


# ---------------------------------------------------------------- the sim block (no MuJoCo)

def test_quad_declares_anymal_c_geometry():
    from gaitdsl.api import check

    res = check(["@quad/quad.gait"])
    assert not res.diagnostics
    g = res.checked.robots["quad"].sim
    assert g is not None
    # MuJoCo Menagerie anybotics_anymal_c/anymal_c.xml, as quad.gait cites it
    assert (g.body_mass_kg, g.hip_mass_kg, g.thigh_mass_kg, g.shank_mass_kg) == (19.2035, 2.781, 3.071, 0.58842)
    assert (g.thigh_length_m, g.shank_length_m, g.foot_radius_m, g.foot_friction) == (0.285, 0.31547, 0.03, 0.8)
    assert g.knees == "inward" and g.thigh_pitch_rad == pytest.approx(math.radians(25.8))
    assert "thigh length" in g.declared and "knees" in g.declared


def test_sim_block_defaults_fill_what_it_leaves_out(write):
    from gaitdsl.api import check
    from gaitdsl.model import SimGeometry

    p = write("r.gait", "robot r {\n  leg 1 at (0.2, 0.1) m\n  joint hip limited(-1 rad, 1 rad)\n"
                        "  joint knee limited(0 rad, 2 rad)\n  sim {\n    body (mass 5 kg)\n  }\n}\n")
    res = check([str(p)])
    assert not res.diagnostics
    g = res.checked.robots["r"].sim
    assert g.body_mass_kg == 5.0 and g.declared == frozenset({"body mass"})
    assert g.thigh_length_m == SimGeometry().thigh_length_m and g.knees == "inward"


# ---------------------------------------------------------------- the model

@pytest.mark.sim
def test_stand_puts_the_feet_under_the_hips_with_the_knees_inward(sim):
    """The sign convention (gaitdsl.sim.legged): at the standing pose the feet are under the hips,
    front knees behind the hip-foot line and hind knees ahead of it (ANYmal's X layout)."""
    import mujoco

    from gaitdsl import runtime as rt
    from gaitdsl.api import check
    from gaitdsl.sim import model, tables

    what = tables.played(check(["@quad/stand.gait"]), "stand")
    player = rt.Player(what.library, what.start)
    m = model.load(mujoco, what.robot, sim.SimParams(), "flat", player.frame.position.copy())
    for i, leg in enumerate(what.robot.legs):
        foot = m.data.geom_xpos[mujoco.mj_name2id(m.model, mujoco.mjtObj.mjOBJ_GEOM, f"foot{i}")]
        knee = m.data.xpos[mujoco.mj_name2id(m.model, mujoco.mjtObj.mjOBJ_BODY, f"shank{i}")]
        hip_x = float(leg.position[0])
        assert foot[0] == pytest.approx(hip_x, abs=0.005), leg.id
        assert (knee[0] < hip_x) == (hip_x > 0), leg.id  # front knees point backward, hind forward
        assert foot[2] == pytest.approx(0.03 + 0.002, abs=1e-3)  # the start: feet 2 mm above the ground
    assert m.geometry["knee_sides"] == ["backward", "backward", "forward", "forward"]


@pytest.mark.sim
def test_stand_stands_still(sim):
    r = simulate(sim, "@quad/stand.gait", "stand", duration=1.0)
    assert not r["fell"] and r["max_tilt_deg"] < 1
    assert r["min_body_height_m"] > 0.5  # ANYmal's standing height, on its feet
    assert r["foot_slip_m_s"] < 0.02 and len(r["foot_slip_by_leg_m_s"]) == 4
    assert abs(r["forward_speed_m_s"]) < 0.01


# ---------------------------------------------------------------- the claims

@pytest.mark.sim
@pytest.mark.xfail(strict=True, reason=TROT_FALLS)
def test_trot_moves_forward_at_a_plausible_speed_and_heading(trot):
    r = trot
    table = r["table_ground_speed_m_s"]
    assert table == pytest.approx(0.748, abs=1e-3)
    assert not r["fell"], r["fell_at_s"]
    assert 0.5 * table < r["steady_speed_m_s"] < 2.0 * table, r["steady_speed_m_s"]
    assert abs(r["yaw_change_deg"]) < 10, r["yaw_change_deg"]


@pytest.mark.sim
@pytest.mark.xfail(strict=True,
                   reason=TROT_FALLS + "; the mixed-up trot falls as fast, so it cannot roll twice as much")
def test_mixed_up_trot_rolls_more_than_twice_the_trot(sim, trot, write, gaitc):
    p = write("mixed.gait", MIXED)
    chk = gaitc("check", "validity", p, env={"PYTHONPATH": str(ROOT)})
    assert chk.returncode == 1 and "INVALID" in chk.stdout and "margin" in chk.stdout
    r = simulate(sim, p, "mixed_trot", duration=3.0)
    assert not r["simulated"]["valid"]
    assert r["roll_rms_deg"] > 2 * trot["roll_rms_deg"], (r["roll_rms_deg"], trot["roll_rms_deg"])


@pytest.mark.sim
@pytest.mark.xfail(strict=True, reason="measured (docs/sim.md): after 0.35 s of trot between the two switches "
                                       "the body has rolled past 20 deg and falls at 2.7 s")
def test_stand_trot_stand_through_generated_transitions(sim, tmp_path):
    from gaitdsl.api import check

    for a, b, out in (("stand", "trot", "s2t.gait"), ("trot", "stand", "t2s.gait")):
        g = run_gaitc("transition", f"@quad/{a}.gait", f"@quad/{b}.gait", "-o", tmp_path / out, cwd=tmp_path, env=ENV)
        assert g.returncode == 0, g.stderr
    res = check([str(tmp_path / "s2t.gait"), str(tmp_path / "t2s.gait")])
    r = sim.simulate_plan(res, "stand", [(1.0, "trot"), (2.0, "stand")], duration=4.0)
    went = [(what, name) for _, what, name in r["switches"]]
    assert went == [("gait", "stand"), ("transition", "stand_to_trot"), ("gait", "trot"),
                    ("transition", "trot_to_stand"), ("gait", "stand")]
    assert not r["fell"], r["fell_at_s"]
    assert r["max_tilt_deg"] < 20, r["max_tilt_deg"]


@pytest.mark.sim
def test_pronk_has_a_flight(sim, trot):
    r = simulate(sim, "@quad/pronk.gait", "pronk", duration=1.5)
    # a real flight: nothing touches the ground, before any tumble
    assert r["longest_airborne_s"] >= 0.05, r["longest_airborne_s"]
    assert r["longest_airborne_s"] > trot["longest_airborne_s"]


@pytest.mark.sim
def test_cli_reports_foot_slip_for_the_quad(tmp_path):
    import json

    r = run_gaitc("simulate", "@quad/stand.gait", "--duration", "0.3", "--json", env=ENV)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["model"]["geometry"]["legs"] == "hip_knee" and doc["model"]["geometry"]["body_mass_kg"] == 19.2035
    assert doc["foot_slip_m_s"] is not None and len(doc["foot_slip_by_leg_m_s"]) == 4
    text = run_gaitc("simulate", "@quad/stand.gait", "--duration", "0.3", env=ENV)
    assert text.returncode == 0 and "foot slip" in text.stdout



def test_servo_set_points_are_slewed_at_max_speed_and_held_within_limits():
    """No MuJoCo needed: the control law of gaitdsl.sim.run on two joints, one limited to
    [0, 1] rad at 2 rad/s, one rotary without a max speed."""
    import numpy as np

    from gaitdsl.sim.model import Model
    from gaitdsl.sim.run import set_points

    inf = np.inf
    m = Model(model=None, data=None, joint_qpos=[], torso=0, torso_geom=0, ground=set(), steps=set(),
              kind="hip_knee", geom_leg=np.zeros(0, dtype=np.int64), foot_body=[], foot_point=np.zeros((0, 3)),
              ctrl_lo=np.array([0.0, -inf]), ctrl_hi=np.array([1.0, inf]), max_speed=np.array([2.0, inf]),
              feed_forward=np.array([0.02, 0.02]), geometry={})
    held = np.array([0.5, 0.0])
    held, ctrl = set_points(held, np.array([0.9, 5.0]), np.array([10.0, 3.0]), m, 0.001)
    assert held == pytest.approx([0.502, 5.0])  # 2 rad/s x 1 ms; the rotary one jumps
    assert ctrl == pytest.approx([0.502 + 0.02 * 2.0, 5.0 + 0.02 * 3.0])  # feed-forward capped at 2 rad/s
    for _ in range(1000):
        held, ctrl = set_points(held, np.array([3.0, 5.0]), np.array([0.0, 0.0]), m, 0.001)
    assert held[0] == 1.0  # at the upper limit, not at 3


@pytest.mark.sim
def test_a_robot_with_three_joints_is_refused_with_the_reason(sim, write):
    p = write("r3.gait", """robot r3 {
    leg 1 at (0.2, 0.1) m
    leg 2 at (-0.2, -0.1) m
    joint a limited(-1 rad, 1 rad)
    joint b limited(0 rad, 2 rad)
    joint c rotary
    valid when always
}
gait g on r3 {
    period 1 s
    offset 0 0.5
    duty 0.5
    shape a = keyframes linear { stance 0: 0 rad }
    shape b = keyframes linear { stance 0: 1 rad }
    shape c = buehler(sweep 1 rad, center 0 rad)
}
""")
    with pytest.raises(ValueError, match="a hip pitch then a knee"):
        simulate(sim, p, "g", duration=0.1)
    r = run_gaitc("simulate", p, env=ENV)
    assert r.returncode == 1 and "c rotary" in r.stderr and "Traceback" not in r.stderr
