"""Physics checks in MuJoCo (`gaitc simulate`, gaitdsl.sim). Marked `sim`; skipped without MuJoCo.

Install the extra and run them with: pip install -e '.[sim,test]' && pytest -m sim tests/test_sim.py
"""

import json

import pytest
from conftest import ROOT, run_gaitc

ENV = {"PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl"}

MIXED = """import "@rhex/rhex.gait"
# The tripod with its groups mixed up: all left legs together, then all right legs, so
# half the cycle one side of the body has no support. `gaitc check` calls it invalid.
gait mixed_tripod on rhex {
    period 0.53 s
    offset 0 0 0 0.5 0.5 0.5
    duty   0.63
    shape hip = buehler(sweep 0.6981 rad, center -0.175 rad)
    stride 0.118677 m
}
"""

PRONK = """import "@rhex/rhex.gait"
gait test_pronk on rhex {
    period 0.4 s
    offset 0
    duty 0.4
    shape hip = buehler(sweep 0.8 rad, center 0 rad)
    valid when always
}
"""


def test_simulate_without_mujoco_says_install_the_extra(tmp_path):
    (tmp_path / "mujoco.py").write_text("raise ImportError('no mujoco here')\n")
    r = run_gaitc("simulate", "@rhex/tripod.gait", env={"PYTHONPATH": f"{tmp_path}:{ROOT}"})
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert "pip install '.[sim]'" in r.stderr and "Traceback" not in r.stderr




def _need_mujoco():
    return pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def sim():
    _need_mujoco()
    from gaitdsl import sim as s

    return s


def simulate(sim, path, name, **kw):
    """Check `path` and simulate its declaration `name` (the library does not pick one)."""
    from gaitdsl.api import check

    return sim.simulate(check([str(path)]), name, **kw)


@pytest.fixture(scope="module")
def tripod(sim):
    return simulate(sim, "@rhex/tripod.gait", "tripod", duration=3.0)


@pytest.mark.sim
def test_tripod_walks_forward_at_a_plausible_speed(tripod):
    r = tripod
    table = r["table_ground_speed_m_s"]
    assert table == pytest.approx(0.3554, abs=1e-3)
    # forward, within a factor of two of what the tables promise (legs slip, bounce and lag)
    assert 0.5 * table < r["steady_speed_m_s"] < 2.0 * table, r["steady_speed_m_s"]
    assert r["final_x_m"] > 0.5
    # it walks straight: open loop, its two tripods' yaw kicks cancel (the C legs roll on their
    # arc; with them bulging forward it veered by up to 70 degrees, docs/sim.md)
    assert abs(r["yaw_change_deg"]) < 10 and abs(r["lateral_drift_m"]) < 0.15, \
        (r["yaw_change_deg"], r["lateral_drift_m"])
    assert not r["fell"] and r["body_ground_contact_fraction"] == 0.0
    assert r["min_body_height_m"] > 0.1  # standing on its legs, not dragging its belly
    assert r["roll_max_deg"] < 30 and r["pitch_max_deg"] < 30
    assert r["simulated"]["valid"] and r["model"]["body_mass_kg"] > 0


def test_tripod_stride_matches_a_rolling_c():
    """No MuJoCo needed: the tables' stride (0.17 m per radian of sweep) is what a rigid C rolling
    without slip gives over the tripod's stance, so its missing speed is not the stride's
    definition (docs/sim.md, "Why the tripod is slower than its tables")."""
    from gaitdsl.sim import SimParams
    from gaitdsl.sim.model import c_leg_advance

    p = SimParams()
    per_rad = c_leg_advance(p, -0.175 - 0.6981 / 2, -0.175 + 0.6981 / 2)
    assert per_rad == pytest.approx(0.118677 / 0.6981, rel=0.03)
    # and it is a real computation: a C bulging forward over the same angles vaults on its toe
    assert c_leg_advance(SimParams(leg_bulge="forward"), -0.524, 0.174) != pytest.approx(per_rad, rel=0.03)


@pytest.mark.sim
def test_tripods_missing_speed_is_foot_slip(sim, tripod):
    """The tripod's feet slide backward in stance at a good part of the speed it is missing, and
    with a grippier floor it is no longer slower than its tables."""
    r = tripod
    missing = r["table_ground_speed_m_s"] - r["steady_speed_m_s"]
    assert missing > 0.05
    assert 0.5 * missing < r["foot_slip_touching_m_s"] < 3 * missing, (r["foot_slip_touching_m_s"], missing)
    assert len(r["foot_slip_by_leg_m_s"]) == 6 and r["stance_touch_fraction"] < 0.9
    grip = simulate(sim, "@rhex/tripod.gait", "tripod", duration=3.0, params=sim.SimParams(friction=3.0))
    assert grip["foot_slip_touching_m_s"] < r["foot_slip_touching_m_s"]
    assert grip["steady_speed_m_s"] > r["table_ground_speed_m_s"]


@pytest.mark.sim
def test_mixed_up_tripod_rolls_or_pitches_more(sim, tripod, write, gaitc):
    p = write("mixed.gait", MIXED)
    chk = gaitc("check", "validity", p, env={"PYTHONPATH": str(ROOT)})
    assert chk.returncode == 1 and "INVALID" in chk.stdout
    r = simulate(sim, p, "mixed_tripod", duration=3.0)
    assert not r["simulated"]["valid"]
    worse_roll = r["roll_rms_deg"] > 2 * tripod["roll_rms_deg"]
    worse_pitch = r["pitch_rms_deg"] > 2 * tripod["pitch_rms_deg"]
    assert worse_roll or worse_pitch, (r["roll_rms_deg"], tripod["roll_rms_deg"],
                                       r["pitch_rms_deg"], tripod["pitch_rms_deg"])
    assert r["roll_max_deg"] > tripod["roll_max_deg"] + 10


@pytest.mark.sim
def test_pronk_leaves_the_ground(sim, tripod, write):
    lib = ROOT / "gaits" / "rhex" / "pronk.gait"
    path, name = (lib, "pronk") if lib.exists() else (write("pronk.gait", PRONK), "test_pronk")
    r = simulate(sim, path, name, duration=1.5)
    # a real flight: no foot and no body on the ground, before any tumble, longer than the walk's hops
    assert r["longest_airborne_s"] >= 0.1, r["longest_airborne_s"]
    assert r["longest_airborne_s"] > tripod["longest_airborne_s"]
    assert r["first_airborne_at_s"] is not None and r["first_airborne_at_s"] < 0.5


@pytest.mark.sim
def test_generated_transition_does_not_topple_the_body(sim, tmp_path):
    out = tmp_path / "t2s.gait"
    g = run_gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "-o", out, cwd=tmp_path, env=ENV)
    assert g.returncode == 0, g.stderr
    r = simulate(sim, out, "tripod_to_stair")
    t = r["transition"]
    assert t["started_at_s"] is not None
    assert t["ended_at_s"] == pytest.approx(t["started_at_s"] + t["duration_s"], abs=2e-3)
    assert t["started_at_s"] >= t["requested_at_s"]
    assert not r["fell"]
    d = t["during"]
    assert d["max_tilt_deg"] < 30 and d["min_body_height_m"] > 0.1
    assert r["final_x_m"] > 0.5  # kept walking: tripod, the switch, then stair


@pytest.mark.sim
def test_cli_json_report_and_render(tmp_path):
    png = tmp_path / "frame.png"
    r = run_gaitc("simulate", "@rhex/stair.gait", "--duration", "1", "--json", "--render", png, env=ENV)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    for k in ("forward_speed_m_s", "roll_mean_deg", "roll_max_deg", "pitch_mean_deg", "pitch_max_deg",
              "min_body_height_m", "fell", "model", "simulated"):
        assert k in doc
    assert doc["simulated"]["name"] == "stair" and doc["simulated"]["duration_s"] == 1.0
    if doc["render"]["ok"]:
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    else:  # no GL on this machine: the failure is reported, not raised
        assert "error" in doc["render"]
    bad = run_gaitc("simulate", "@rhex/tripod.gait", "--terrain", "mud", env=ENV)
    assert bad.returncode == 2 and "flat or stairs" in bad.stderr
    several = run_gaitc("simulate", "@rhex/walks.gait", env=ENV)
    assert several.returncode == 2 and "--name" in several.stderr


@pytest.mark.sim
def test_cli_video(tmp_path):
    gif = tmp_path / "walk.gif"
    r = run_gaitc("simulate", "@rhex/tripod.gait", "--duration", "0.8", "--json", "--video", gif, env=ENV)
    assert r.returncode == 0, r.stderr
    v = json.loads(r.stdout)["video"]
    if not v["ok"]:  # no GL on this machine: the failure is reported, not raised, and nothing is written
        assert "error" in v and not gif.exists()
        return
    from PIL import Image

    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == v["frames"] == 20  # 0.8 s at 25 frames per second
        first = im.convert("RGB").tobytes()
        im.seek(im.n_frames - 1)
        assert im.convert("RGB").tobytes() != first  # the robot moved
    assert not list(tmp_path.glob(".*tmp*"))  # written through a temp file, nothing left behind
    mp4 = tmp_path / "walk.mp4"
    r = run_gaitc("simulate", "@rhex/tripod.gait", "--duration", "0.2", "--json", "--video", mp4, env=ENV)
    assert r.returncode == 0, r.stderr
    v = json.loads(r.stdout)["video"]
    assert v["ok"] == mp4.exists()
    if not v["ok"]:
        assert "ffmpeg" in v["error"] or "GL" in v["error"]
    bad = run_gaitc("simulate", "@rhex/tripod.gait", "--video", tmp_path / "walk.avi", env=ENV)
    assert bad.returncode == 2 and ".gif or .mp4" in bad.stderr


STAIRS_TRANSITION = ROOT / "gaits" / "rhex" / "transitions" / "walk_to_stair_left.gait"


@pytest.mark.sim
def test_stair_gait_climbs_the_test_stairs(sim):
    r = simulate(sim, "@rhex/stair.gait", "stair", duration=5.0, terrain="stairs")
    st = r["stairs"]
    # climbed step k: body centre past the step's front edge, the whole body within the stairs'
    # width, at least 0.1 m above the step's top, before any fall (docs/sim.md)
    assert st["clearance_m"] == 0.1 and st["start_m"] == 0.6 and st["rise_m"] == 0.05
    assert r["steps_climbed"] == st["steps_climbed"] == len(st["climbed_at_s"]) >= 2, st
    assert st["climbed_at_s"] == sorted(st["climbed_at_s"])
    assert not r["fell"]


@pytest.mark.sim
def test_walk_to_stair_transition_switches_on_flat_ground_before_the_stairs(sim):
    r = simulate(sim, STAIRS_TRANSITION, "walk_to_stair_left", terrain="stairs")
    t, st = r["transition"], r["stairs"]
    assert t["from"] == "tripod" and t["to"] == "stair"
    assert st["start_m"] == 1.3  # the transitions' flat run-up, longer than a gait's
    assert t["x_at_end_m"] < st["start_m"]
    # walk on flat, switch, then meet the stairs: no leg touched a step before the switch ended
    assert st["first_step_contact_s"] is None or st["first_step_contact_s"] > t["ended_at_s"]
    assert r["simulated"]["duration_s"] == pytest.approx(t["ended_at_s"] + 10.0, abs=2e-3)


@pytest.mark.sim
@pytest.mark.parametrize("side", ["left", "right"])
def test_walk_to_stair_transition_climbs_two_steps(sim, side):
    name = f"walk_to_stair_{side}"
    r = simulate(sim, STAIRS_TRANSITION.with_name(f"{name}.gait"), name, terrain="stairs")
    assert not r["fell"]
    assert r["steps_climbed"] >= 2, r["stairs"]


@pytest.mark.sim
def test_summary_of_a_run_that_ends_before_the_switch(sim):
    r = simulate(sim, STAIRS_TRANSITION, "walk_to_stair_left", duration=1.2)  # requested at 1 s, starts at 1.39 s
    assert r["transition"]["started_at_s"] is None and r["transition"]["ended_at_s"] is None
    assert "not finished when the run ended" in sim.summary_text(r)


def test_metrics_read_the_trace_by_name():
    """No MuJoCo needed: the metrics of a made-up trace that falls at its fourth sample."""
    import numpy as np

    from gaitdsl.sim import SimParams, Trace, metrics

    tr = Trace.zeros(5)
    tr.time[:] = np.arange(1, 6) * 0.001
    tr.tilt[3:] = np.radians(70)  # past fall_tilt_deg (60) from the fourth sample on
    tr.feet_down[:] = [True, False, False, True, False]
    m = metrics.motion(tr, SimParams(), duration=0.005)
    assert m["fell"] and m["fell_at_s"] == pytest.approx(0.004)
    # a flight counts only before the fall: samples 2 and 3, not the last one
    assert m["airborne_fraction"] == pytest.approx(0.4)
    assert m["longest_airborne_s"] == pytest.approx(0.002) and m["first_airborne_at_s"] == pytest.approx(0.002)
    assert m["max_tilt_deg"] == pytest.approx(70)
    assert metrics.angles(tr, np.zeros(5, dtype=bool)) is None


@pytest.mark.sim
def test_the_library_refuses_a_file_with_errors(sim, write):
    from gaitdsl.api import check

    res = check([str(write("bad.gait", 'import "@rhex/rhex.gait"\ngait bad on rhex {\n    period -1 s\n}\n'))])
    with pytest.raises(sim.SimSourceError) as e:
        sim.simulate(res, "bad")
    assert e.value.res is res
