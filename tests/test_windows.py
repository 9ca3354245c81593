"""Several stance windows per leg (`leg ID stance A -> B, …`): exact stance, class, validity,
margins and ground speeds, tables in every format, plots, and the refusal of transitions.

The quadruped files are in tests/data/windows/; their expected stance intervals below are
worked out by hand from the windows written there."""

from __future__ import annotations

import json
import math
from fractions import Fraction as F
from pathlib import Path

import numpy as np
import pytest
from conftest import run_gaitc
from hypothesis import given, settings
from hypothesis import strategies as st

import gaitdsl
from gaitdsl.model import Window
from gaitdsl.stance import Interval

DATA = Path(__file__).resolve().parent / "data" / "windows"
LEGS = ("LF", "RF", "LH", "RH")


def analysis(name: str, gait: str | None = None):
    res = gaitdsl.check([str(DATA / f"{name}.gait")])
    assert not res.errors, [d.message for d in res.errors]
    return res.gaits[gait or name]


def intervals(rows: list[tuple[str, str, str]], legs=LEGS) -> list[Interval]:
    """Hand-written intervals: (start, end, 'LF RH') → Interval with the leg bitmask."""
    out = []
    for a, b, down in rows:
        mask = sum(1 << legs.index(x) for x in down.split())
        out.append(Interval(F(a), F(b), mask))
    return out


# ----------------------------------------------------------------- exact stance

def test_skipping_stance_intervals_are_exact():
    a = analysis("skipping")
    assert a.stance.intervals == intervals([
        ("0", "0.225", "LF RH"), ("0.225", "0.25", ""), ("0.25", "0.475", "LF RH"), ("0.475", "0.5", ""),
        ("0.5", "0.725", "RF LH"), ("0.725", "0.75", ""), ("0.75", "0.975", "RF LH"), ("0.975", "1", "")])
    assert (a.stance.min_count, a.stance.max_count, a.stance.class_name) == (0, 2, "aerial")
    g = a.gait
    assert g.leg_windows(0) == (Window(F(0), F(9, 40)), Window(F(1, 4), F(9, 40)))
    assert g.duties == (F(9, 20),) * 4  # each leg's windows' total
    assert g.offsets == (F(0), F(1, 2), F(1, 2), F(0))  # each leg's first window


def test_lindyhop_four_windows_a_wrapping_window_and_an_offset_duty_leg():
    a = analysis("lindyhop")
    assert a.stance.intervals == intervals([
        ("0", "0.1", "LF RF"), ("0.1", "0.25", "RF"), ("0.25", "0.3", "LF RF"), ("0.3", "0.35", "LF RH"),
        ("0.35", "0.4", "RH"), ("0.4", "0.45", "LH RH"), ("0.45", "0.5", "LH"), ("0.5", "0.6", "LF LH"),
        ("0.6", "0.75", "LH RH"), ("0.75", "0.8", "LF LH RH"), ("0.8", "0.85", "LF LH"), ("0.85", "0.9", "LH"),
        ("0.9", "1", "RF")])
    assert a.stance.class_name == "monopod"
    g = a.gait
    assert len(g.leg_windows(0)) == 4
    assert g.windows[2] is None and g.leg_windows(2) == (Window(F(2, 5), F(1, 2)),)  # LH: offset/duty
    # RF's one window 0.9 -> 0.3 wraps: [0.9, 1) ∪ [0, 0.3)
    assert g.stance_pieces(1) == [(F(0), F(3, 10)), (F(9, 10), F(1))]
    # RH's windows were written out of order; the model sorts them
    assert [w.start for w in g.leg_windows(3)] == [F(3, 10), F(3, 5)]
    assert g.several_windows  # LF and RH have several


def _in_stance(windows: list[tuple[F, F]], phase: F) -> bool:
    """Direct membership, independent of the sweep: phase ∈ [A, A + length) mod 1 for a window."""
    return any((phase - a) % 1 < length for a, length in windows)


def test_mixed_frequency_gait_written_as_windows():
    """Cheetah's MixedFrequencyGait: legs stepping every 9 and every 13 of 117 segments."""
    a = analysis("mixed")
    g = a.gait
    assert [len(g.leg_windows(i)) for i in range(4)] == [13, 9, 9, 13]
    assert g.duties == (F(1, 2),) * 4
    # every cut of the sweep is a multiple of 1/234 (half a segment), and each interval's set
    # is what each leg's own periodic schedule says at the interval's midpoint
    own = {0: (9, F(0)), 1: (13, F(0)), 2: (13, F(13, 2)), 3: (9, F(9, 2))}  # period, offset in segments
    for iv in a.stance.intervals:
        assert (iv.start * 234).denominator == 1 and (iv.end * 234).denominator == 1
        mid = (iv.start + iv.end) / 2
        for leg, (period, off) in own.items():
            down = (mid * 117 - off) % period < F(period, 2)
            assert bool(iv.mask >> leg & 1) == down, (iv, leg)
    assert a.stance.min_count == 2 and a.stance.max_count == 2  # always one leg of each pair down


def test_windows_equal_the_same_crawl_at_half_the_period():
    """A crawl stepping twice per cycle, as windows, has the crawl's intervals twice over,
    the same validity, margin and ground speed."""
    two, one = analysis("crawl2"), analysis("crawl2", "crawl")
    doubled = [Interval(iv.start / 2, iv.end / 2, iv.mask) for iv in one.stance.intervals]
    doubled += [Interval(F(1, 2) + iv.start / 2, F(1, 2) + iv.end / 2, iv.mask) for iv in one.stance.intervals]
    assert two.stance.intervals == doubled
    assert two.stance.valid and one.stance.valid
    assert two.stance.min_margin == one.stance.min_margin
    assert two.ground_speed == one.ground_speed == F(1, 10)
    assert two.gait.window_speeds() == ((F(1, 10),) * 2,) * 4


def test_validity_is_decided_on_the_window_intervals(write):
    p = write("bad.gait", f'import "{DATA / "quad.gait"}"\n' + """
gait hop on quad {
    period 1 s
    leg LF stance 0 -> 0.5, 0.6 -> 0.9
    offset 0 0 0 0
    duty 1
    leg RF duty 1
    shape hip = swing_hip
    shape knee = swing_knee
}
""")
    res = gaitdsl.check([str(p)])
    codes = [d.code for d in res.errors]
    assert codes.count("G344") == 1  # offset 0 0 0 0 gives LF an offset it also has windows for
    p2 = write("bad2.gait", f'import "{DATA / "quad.gait"}"\n' + """
gait hop on quad {
    period 1 s
    leg LF stance 0 -> 0.5, 0.6 -> 0.9
    leg RF stance 0 -> 0.5, 0.6 -> 0.9
    offset 0
    duty 1
    shape hip = keyframes linear { stance 0: 0 deg  flight 0.5: 10 deg }
    shape knee = keyframes linear { stance 0: -60 deg }
}
""")
    res = gaitdsl.check([str(p2)])
    assert [d.code for d in res.errors] == ["G320"], [d.message for d in res.errors]
    a = res.gaits["hop"]
    # LF and RF lift together on [0.5, 0.6) and [0.9, 1): 2 legs down there, 4 elsewhere
    assert [(v.start, v.end) for v in a.stance.violations] == [(F(1, 2), F(3, 5)), (F(9, 10), F(1))]
    assert not a.stance.valid
    assert any(d.code == "G320" and "[0.5, 0.6)" in d.message for d in a.diagnostics)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 23), st.integers(1, 23)), min_size=1, max_size=4))
def test_sweep_agrees_with_direct_membership(raw):
    """Random disjoint windows on a grid of 1/24: the swept intervals' sets equal each
    window's own membership test at every interval's midpoint, and cover [0, 1)."""
    taken: set[int] = set()
    ws: list[tuple[F, F]] = []
    for a, n in raw:
        cells = {(a + k) % 24 for k in range(n)}
        # disjoint and not touching: keep a free cell on each side
        guard = {(a - 1) % 24, (a + n) % 24}
        if n >= 24 or cells & taken or guard & taken:
            continue
        taken |= cells | guard
        ws.append((F(a, 24), F(n, 24)))
    if not ws:
        return
    text = ", ".join(f"{a} -> {(a + n) if a + n <= 1 else a + n - 1}" for a, n in ws)
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "w.gait"
        p.write_text(f"robot r {{ leg 1  leg 2  valid when always }}\ngait g on r {{ period 1 s  leg 1 stance {text}"
                     "  leg 2 offset 0  leg 2 duty 0 }\n", encoding="utf-8")
        res = gaitdsl.check([str(p)])
        assert not res.errors, [x.message for x in res.errors]
        a = res.gaits["g"]
    ivs = a.stance.intervals
    assert ivs[0].start == 0 and ivs[-1].end == 1
    assert all(x.end == y.start for x, y in zip(ivs, ivs[1:], strict=False))
    for iv in ivs:
        assert bool(iv.mask & 1) == _in_stance(ws, (iv.start + iv.end) / 2)
    assert a.gait.duties[0] == sum(n for _, n in ws)


# ----------------------------------------------------------------- speeds and shapes

def test_ground_speed_per_window():
    a = analysis("lindyhop")
    f = F(1) / F(6, 5)
    w = a.gait.window_speeds()
    assert w is not None
    assert w[0] == (F(1, 5) / 4 * f / F(1, 10),) * 4  # LF: a quarter of its stride in each 0.1 window
    assert w[3] == (F(1, 10) * f / F(3, 20), F(1, 10) * f / F(1, 5))  # RH: 0.3 -> 0.45, 0.6 -> 0.8
    assert w[2] == (F(1, 5) * f / F(1, 2),)
    # the leg's ground speed is its stance-time mean, τ f / δ
    assert a.ground_speeds[3] == F(1, 5) * f / F(7, 20)
    assert [d.code for d in a.diagnostics] == ["G330"]
    assert "leg RH in its window 0.3 -> 0.45" in a.diagnostics[0].message


def test_keyframes_play_once_per_window():
    a = analysis("lindyhop")
    t = a.table(240)
    lf = t.position[:, 0, 0]  # LF hip, limited: stance 0 at 10°, stance 1 at -10°, flight 0.5 at 20°
    for start in (0, 60, 120, 180):  # LF's touchdowns at 0, 0.25, 0.5, 0.75 of 240 samples
        assert math.isclose(math.degrees(lf[start]), 10, abs_tol=1e-9)
        assert math.isclose(math.degrees(lf[start + 12]), 0, abs_tol=1e-9)  # half way through its 0.1 window
        # flight 0.5: half way through the flight 0.1 -> 0.25
        assert math.isclose(math.degrees(lf[start + 24 + 18]), 20, abs_tol=1e-9)
    assert np.array_equal(t.contact[:, 0], [1 if (k % 60) < 24 else 0 for k in range(240)])
    # RH: windows of different lengths, each the whole stance part: 10° at 0.3 and 0.6, -10° just before 0.45, 0.8
    rh = t.position[:, 3, 0]
    assert math.isclose(math.degrees(rh[72]), 10, abs_tol=1e-9) and math.isclose(math.degrees(rh[144]), 10,
                                                                                   abs_tol=1e-9)
    assert math.isclose(math.degrees(rh[72 + 18]), 0, abs_tol=1e-9)  # mid 0.3 -> 0.45
    assert math.isclose(math.degrees(rh[144 + 24]), 0, abs_tol=1e-9)  # mid 0.6 -> 0.8


def test_buehler_turns_once_per_window_and_sweeps_each():
    a = analysis("rotary", "twostep")
    t = a.table(20)
    hip = np.degrees(t.position[:, 0, 0])
    # leg 1: stance [0, 0.2) and [0.5, 0.8); -30° at each touchdown, +30° at each liftoff,
    # one revolution per step (the flight 0.2 -> 0.5 covers 300°)
    assert hip[0] == pytest.approx(-30) and hip[4] == pytest.approx(30)
    assert hip[2] == pytest.approx(0)
    assert hip[7] == pytest.approx(180)
    assert hip[10] == pytest.approx(330) and hip[13] == pytest.approx(360)  # mid 0.5 -> 0.8
    # velocities: stance 60° over 0.2 s and over 0.3 s; flight 300° over 0.3 and 0.2
    vel = np.degrees(t.velocity[:, 0, 0])
    assert vel[1] == pytest.approx(300) and vel[11] == pytest.approx(200)
    assert vel[5] == pytest.approx(1000) and vel[17] == pytest.approx(1500)
    assert a.curves[0][0].slope == pytest.approx(4 * math.pi)  # two turns per cycle
    # leg 2's `0.8 -> 0` ends at the end of the cycle
    assert a.gait.leg_windows(1)[1] == Window(F(4, 5), F(1, 5))
    assert a.stance.min_count == a.stance.max_count == 1


def test_joint_speed_limit_counts_the_shortest_window(write):
    text = """robot w { leg 1  joint hip rotary max speed 20 rad/s  valid when always }
gait g on w { period 1 s  leg 1 stance 0 -> 0.05, 0.4 -> 0.7  shape hip = buehler(sweep 60 deg, center 0 deg) }
"""
    res = gaitdsl.check([str(write("fast.gait", text))])
    fast = [d for d in res.gaits["g"].diagnostics if d.code == "G310"]
    # 60° in 0.05 s is 20.9 rad/s (over the 0.3 s window 3.5 rad/s; the flights' 300° in
    # 0.35 s and 0.3 s are 15 and 17.5 rad/s)
    assert fast and "20.94 rad/s" in fast[0].message


def test_keyframes_that_depend_on_the_duty_do_not_join(write):
    text = """robot w { leg 1  joint knee limited(-90 deg, 90 deg)  valid when always }
gait g on w { period 1 s  leg 1 stance 0 -> 0.1, 0.5 -> 0.8
    shape knee = keyframes linear { stance 0.5: 10 deg  flight 0.5: -10 deg } }
"""
    res = gaitdsl.check([str(write("nojoin.gait", text))])
    ds = res.gaits["g"].diagnostics
    assert [d.code for d in ds] == ["G309"]
    assert "between stance windows" in ds[0].message and "stance 0" in (ds[0].hint or "")


# ----------------------------------------------------------------- outputs

def test_report_json_has_the_windows():
    a = analysis("lindyhop")
    r = a.report()
    assert r["stance_windows"][0] == [{"start": 0.0, "end": 0.1}, {"start": 0.25, "end": 0.35},
                                      {"start": 0.5, "end": 0.6}, {"start": 0.75, "end": 0.85}]
    assert r["stance_windows"][1] == [{"start": 0.9, "end": 0.3}]
    assert r["stance_windows"][2] is None
    assert len(r["ground_speed_per_window_m_s"][0]) == 4
    from gaitdsl.document import GaitReport

    GaitReport.model_validate(r)
    assert "stance 0 -> 0.1, 0.25 -> 0.35, 0.5 -> 0.6, 0.75 -> 0.85" in a.text()


def test_report_of_offset_duty_gait_has_no_window_keys():
    r = analysis("crawl2", "crawl").report()
    assert "stance_windows" not in r and "ground_speed_per_window_m_s" not in r


@pytest.mark.parametrize("fmt", ["json", "csv", "npz", "c", "yaml"])
def test_compile_every_format(tmp_path, fmt):
    p = run_gaitc("compile", DATA / "lindyhop.gait", DATA / "skipping.gait", DATA / "mixed.gait", "-f", fmt,
                  "-o", tmp_path, "--samples", "234")
    assert p.returncode == 0, p.stderr
    files = sorted(x.name for x in tmp_path.iterdir())
    assert len(files) == 3 and all(x.split(".")[0] in ("lindyhop", "skipping", "mixed") for x in files)
    if fmt == "json":
        doc = json.loads((tmp_path / "mixed.json").read_text())
        contact = np.array(doc["table"]["contact"]) if "table" in doc else None
        if contact is not None:
            # LF steps every 9 of 117 segments: 13 touchdowns in 234 samples
            lf = contact[:, 0]
            assert int(np.sum((lf[1:] == 1) & (lf[:-1] == 0))) + int(lf[0] == 1 and lf[-1] == 0) == 13


def test_runtime_plays_a_windowed_table(tmp_path):
    p = run_gaitc("compile", DATA / "rotary.gait", "-f", "npz", "-o", tmp_path, "--samples", "100")
    assert p.returncode == 0, p.stderr
    from gaitdsl import runtime as rt

    table = rt.load_table(tmp_path / "twostep.npz", name="twostep", period_s=1.0)
    # a rotary joint with two steps a cycle gains two turns a cycle
    assert table.turns is not None and table.turns[0, 0] == pytest.approx(4 * math.pi)


def test_html_report_and_plot(tmp_path):
    out = tmp_path / "r.html"
    p = run_gaitc("report", DATA / "lindyhop.gait", "--html", out)
    assert p.returncode == 0, p.stderr
    html = out.read_text(encoding="utf-8")
    assert "stance windows" in html and "0.9 -&gt; 0.3" in html
    png = tmp_path / "l.png"
    p = run_gaitc("plot", DATA / "lindyhop.gait", "-o", png)
    assert p.returncode == 0, p.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_shades_every_window():
    from gaitdsl.plot import figure_of

    res = gaitdsl.check([str(DATA / "lindyhop.gait")])
    fig = figure_of(res, "lindyhop")
    lf = [ax for ax in fig.axes if ax.get_label() == "leg:LF:hip"][0]
    shaded = sorted((round(float(p.get_x()), 9), round(float(p.get_x() + p.get_width()), 9))
                    for p in lf.patches if "stance" in (p.get_gid() or ""))
    assert shaded == [(0.0, 0.1), (0.25, 0.35), (0.5, 0.6), (0.75, 0.85)]


# ----------------------------------------------------------------- transitions

def test_transition_search_takes_a_windowed_gait(tmp_path):
    """(Refused with G345 before transitions took every window end: tests/test_windows_transitions.py.)"""
    out = tmp_path / "t.gait"
    p = run_gaitc("transition", DATA / "crawl2.gait", DATA / "crawl2.gait", "--from", "crawl2", "--to", "crawl",
                  "-o", out)
    assert p.returncode == 0, p.stderr
    assert "G345" not in p.stderr
    q = run_gaitc("check", "validity", out)
    assert q.returncode == 0 and ": valid" in q.stdout


def test_one_window_per_leg_is_the_offset_duty_form(write):
    """`leg ID stance A -> B` with one window is offset A, duty B − A: same stance, same table."""
    robot = "robot r { leg 1  leg 2  joint hip rotary  valid when always }\n"
    a = write("a.gait", robot + "gait g on r { period 1 s  leg 1 stance 0.7 -> 0.2  leg 2 stance 0.1 -> 0.6\n"
              "  shape hip = buehler(sweep 40 deg, center 0 deg) }\n")
    b = write("b.gait", robot + "gait g on r { period 1 s  offset 0.7 0.1  duty 0.5\n"
              "  shape hip = buehler(sweep 40 deg, center 0 deg) }\n")
    ga, gb = (gaitdsl.check([str(x)]).gaits["g"] for x in (a, b))
    assert ga.stance.intervals == gb.stance.intervals
    assert (ga.gait.offsets, ga.gait.duties) == (gb.gait.offsets, gb.gait.duties)
    ta, tb = ga.table(997), gb.table(997)
    assert np.array_equal(ta.contact, tb.contact)
    assert np.allclose(ta.position, tb.position, atol=1e-12) and np.allclose(ta.velocity, tb.velocity)
    assert not ga.gait.several_windows


def test_transition_all_writes_the_windowed_gait_s_pairs(tmp_path):
    """(Its rows said "not supported yet" (G345) before transitions took every window end.)"""
    p = run_gaitc("transition", "--all", DATA, "-o", tmp_path)
    assert p.returncode == 0, p.stderr
    summary = (tmp_path / "SUMMARY.md").read_text(encoding="utf-8")
    rows = [line for line in summary.splitlines() if line.startswith("| crawl")]
    assert len(rows) == 2 and not any("not supported yet" in r for r in rows)
    assert {f.stem for f in tmp_path.glob("*.gait")} == {"crawl_to_crawl2", "crawl2_to_crawl"}
    q = run_gaitc("check", "validity", tmp_path)
    assert q.returncode == 0 and q.stdout.count(": valid") == 2


@pytest.mark.parametrize("interp", ["linear", "cubic"])
@pytest.mark.parametrize("joint", ["limited(-90 deg, 90 deg)", "rotary"])
def test_equal_steps_play_the_single_window_gait_twice(write, interp, joint):
    """Two windows a cycle, each with the same step, are the offset/duty gait at half the
    period played twice: the same contacts, angles (up to whole turns) and velocities,
    sample for sample, for shapes with and without a keyframe at touchdown."""
    keys = ("stance 0.5: 10 deg  flight 0.5: 200 deg  flight 1: 360 deg" if joint == "rotary"
            else "stance 0.5: 10 deg  flight 0.5: -10 deg  flight 0.75: 5 deg")  # (no keyframe at touchdown)
    shape = f"keyframes {interp} {{ {keys} }}"
    text = f"""robot r {{ leg 1  joint knee {joint}  valid when always }}
gait two on r {{ period 2 s  leg 1 stance 0.1 -> 0.3, 0.6 -> 0.8  shape knee = {shape} }}
gait one on r {{ period 1 s  offset 0.2  duty 0.4  shape knee = {shape} }}
"""
    res = gaitdsl.check([str(write("twice.gait", text))])
    assert not res.errors, [d.message for d in res.errors]
    two, one = res.gaits["two"].table(200), res.gaits["one"].table(100)
    assert np.array_equal(two.contact, np.tile(one.contact, (2, 1)))
    pos_one = np.concatenate([one.position, one.position + (2 * math.pi if joint == "rotary" else 0.0)])
    assert np.allclose(two.position, pos_one, atol=1e-9)
    assert np.allclose(two.velocity, np.tile(one.velocity, (2, 1, 1)), atol=1e-9)  # each step lasts 1 s in both
