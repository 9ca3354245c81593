"""The bundled RHex and RiSE libraries (gaits/rhex, gaits/rise): the paper's numbers and claims."""

from pathlib import Path

import pytest

import gaitdsl

ROOT = Path(__file__).resolve().parent.parent
RISE_TRANSITIONS = ROOT / "gaits" / "rise" / "transitions"


@pytest.fixture(scope="module")
def gaits_only():
    return gaitdsl.check(["@rhex/rhex.gait", "@rhex/tripod.gait", "@rhex/stair.gait", "@rhex/walks.gait",
                          "@rhex/turns.gait", "@rhex/pronk.gait", "@rhex/turn_family.gait",
                          *sorted(str(p) for p in (ROOT / "gaits" / "rise").glob("*.gait"))])


def test_every_bundled_gait_checks(gaits_only):
    assert not gaitdsl.check(["@rhex", "@rise/rise.gait"]).errors
    assert not gaits_only.errors
    assert not [d for d in gaits_only.diagnostics if d.severity == "warning"]
    classes = {a.stance.class_name for a in gaits_only.gaits.values()}
    assert {"tripod", "tetrapod", "pentapod"} <= classes


def test_rise_has_the_families_of_section_iv_b(gaits_only):
    rise = {n: a for n, a in gaits_only.gaits.items() if a.gait.robot.name == "rise"}
    assert len(rise) >= 19
    by_class = {}
    for n, a in rise.items():
        by_class.setdefault(a.stance.class_name, []).append(n)
    assert len(by_class["tripod"]) >= 5 and len(by_class["pentapod"]) >= 5 and len(by_class["tetrapod"]) >= 5
    robot = next(iter(rise.values())).gait.robot
    assert [j.kind for j in robot.joints] == ["rotary", "limited"]
    assert not robot.stance_pause_allowed
    assert max(float(a.gait.duties[0]) for a in rise.values()) >= 0.9  # the high-duty pentapod


def test_rhexlib_walking_speeds(gaits_only):
    from fractions import Fraction as F
    expect = {"walk_slow": ("0.9", "0.6875", 0.6, -0.15), "walk": ("0.8", "0.69", 0.6109, -0.15),
              "walk_fast": ("0.53", "0.6226", 0.6981, -0.175), "jog": ("0.53", "0.56", 0.6981, -0.175)}
    for name, (period, duty, sweep, center) in expect.items():
        g = gaits_only.gaits[name].gait
        assert g.period == F(period) and set(g.duties) == {F(duty)}
        assert {s[0].sweep for s in g.shapes} == {sweep} and {s[0].center for s in g.shapes} == {center}
    assert gaits_only.gaits["pronk"].gait.dynamic and gaits_only.gaits["pronk"].stance.min_count == 0


@pytest.mark.parametrize("name, first", [("walk_to_stair_left", "1"), ("walk_to_stair_right", "4")])
def test_walk_to_stair_transitions_fig7(name, first):
    res = gaitdsl.check([f"@rhex/transitions/{name}.gait"])
    assert not res.errors, [d.message for d in res.errors]
    ta = res.transitions[name]
    assert ta.ok and ta.stance.valid
    assert ta.stance.min_count >= 3  # Fig. 7: never fewer than three legs down
    t = ta.transition
    assert (t.source_gait.name, t.target_gait.name) == ("tripod", "stair")
    start = {t.robot.legs[s.leg].id: s.start for s in ta.switches}
    # the paper's structure: a front leg first, then its partner, then the middles, then the rears
    assert start[first] == min(start.values())
    fronts, middles, rears = ["1", "4"], ["2", "5"], ["3", "6"]
    assert max(start[x] for x in fronts) <= min(start[x] for x in middles)
    assert max(start[x] for x in middles) <= min(start[x] for x in rears)


def test_rise_transitions_are_committed_and_all_check():
    files = sorted(RISE_TRANSITIONS.glob("*.gait"))
    assert len(files) >= 200
    res = gaitdsl.check([str(RISE_TRANSITIONS)])
    assert not res.errors, [d.message for d in res.errors][:5]
    assert len(res.transitions) == len(files)
    assert all(ta.ok for ta in res.transitions.values())
    assert (RISE_TRANSITIONS / "SUMMARY.md").exists()


def test_fig9_tripod_to_high_duty_pentapod_is_valid():
    res = gaitdsl.check([str(RISE_TRANSITIONS / "tripod_up_to_pentapod_high_duty.gait")])
    ta = res.transitions["tripod_up_to_pentapod_high_duty"]
    assert ta.ok and ta.stance.valid
    assert ta.stance.min_count >= 3
    # RiSE forbids stance pauses: flights, and at most instant switches in stance (zero length)
    assert all(s.kind == "flight" or s.end == s.start for s in ta.switches)
    assert sum(s.kind == "flight" for s in ta.switches) >= 5


def test_gaits_readme_lists_every_gait(gaits_only):
    text = (ROOT / "gaits" / "README.md").read_text()
    for name, a in gaits_only.gaits.items():
        row = next((line for line in text.splitlines() if line.startswith(f"| `{name}` ")), None)
        assert row is not None, name
        assert a.stance.class_name in row


QUAD_TRANSITIONS = ROOT / "gaits" / "quad" / "transitions"


def test_quad_transitions_are_committed_and_all_check():
    """Every ordered pair of @quad (`gaitc transition --all @quad --include-dynamic`), including
    to and from lindyhop (4 stance windows per leg) and skipping (2), checks valid."""
    gaits = [p.stem for p in (ROOT / "gaits" / "quad").glob("*.gait") if p.stem != "quad"]
    files = sorted(QUAD_TRANSITIONS.glob("*.gait"))
    assert {p.stem for p in files} == {f"{a}_to_{b}" for a in gaits for b in gaits if a != b}
    res = gaitdsl.check([str(QUAD_TRANSITIONS)])
    assert not res.errors, [d.message for d in res.errors][:5]
    assert len(res.transitions) == len(files)
    assert all(ta.ok and ta.stance.valid for ta in res.transitions.values())
    windowed = [ta for ta in res.transitions.values()
                if ta.transition.source_gait.several_windows or ta.transition.target_gait.several_windows]
    assert len(windowed) == 2 * 2 * 11 + 2
    assert (QUAD_TRANSITIONS / "SUMMARY.md").exists()
