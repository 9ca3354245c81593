"""Figures (paper Figs. 3-7, 9): `gaitc plot`, `gaitc report --html`, and what is drawn.

Layout checks read the plotted data (line vertices, shaded spans), not pixels, and compare it
with the exact model: the tripod's stance count is the step function 6, 3, 6, 3 with steps at
phases 0, .13, .5, .63 (paper Fig. 5); the leg diagram has one panel per leg whose shaded
spans are exactly the leg's stance intervals (eq. 8), and each rotary leg wraps once per cycle.
"""

import struct
import subprocess
import sys
from fractions import Fraction as F

import numpy as np
import pytest
from conftest import ROOT, run_gaitc

import gaitdsl
from gaitdsl import plot
from gaitdsl.stance import leg_stance_pieces

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

TRANSITION = """\
import "@rhex/tripod.gait"
import "@rhex/stair.gait"

transition tripod_to_stair on rhex {
    from tripod at 0.0
    to stair at 0.35
    target period 0.8 s
    leg 1 flight 0.3339 s -> 0.52 s
    leg 2 flight 0.0689 s -> 0.32 s
    leg 3 flight 0.3339 s -> 0.832 s
    leg 4 flight 0.5989 s -> 1.32 s
    leg 5 flight 0.8639 s -> 1.12 s
    leg 6 flight 0.5989 s -> 0.832 s
    end 1.32 s
}
"""

INVALID = """\
import "@rhex/rhex.gait"

gait hop on rhex {
    period 0.5 s
    offset 0 0.5 0 0.5 0 0.5
    duty   0.4
    shape hip = buehler(sweep 30 deg, center 0 deg)
}
"""

HAS_TIMELINE = (ROOT / "gaitdsl" / "timeline.py").exists()
needs_timeline = pytest.mark.skipif(not HAS_TIMELINE, reason="gaitdsl/timeline.py not there yet")


def png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == PNG_MAGIC
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


@pytest.fixture(scope="module")
def rhex():
    res = gaitdsl.check(["@rhex"])
    assert not res.errors
    return res


@pytest.fixture(scope="module")
def tripod_fig(rhex):
    return plot.gait_figure(rhex.gaits["tripod"])


def axes_labelled(fig, prefix):
    return [ax for ax in fig.axes if ax.get_label().startswith(prefix)]


def flat(pairs):
    return [v for pair in pairs for v in pair]


def same_spans(got, expect, tol=1e-12):
    got, expect = sorted(got), sorted(expect)
    return len(got) == len(expect) and flat(got) == pytest.approx(flat(expect), abs=tol)


def span_of(patch):
    """(x0, x1) of an axvspan patch (a Rectangle, or a Polygon on older matplotlib)."""
    if hasattr(patch, "get_x") and hasattr(patch, "get_width"):
        return patch.get_x(), patch.get_x() + patch.get_width()
    xy = np.asarray(patch.get_xy())
    return float(xy[:, 0].min()), float(xy[:, 0].max())


# ----------------------------------------------------------------- the CLI writes real images

@pytest.mark.parametrize("gait", ["tripod", "stair"])
def test_cli_writes_png_of_sane_size(tmp_path, gait):
    out = tmp_path / f"{gait}.png"
    r = run_gaitc("plot", f"@rhex/{gait}.gait", "-o", out)
    assert r.returncode == 0, r.stderr
    assert f"wrote {out}" in r.stdout
    data = out.read_bytes()
    w, h = png_size(data)
    assert 800 <= w <= 2000 and 800 <= h <= 2000, (w, h)
    assert 20_000 < len(data) < 2_000_000


def test_cli_writes_svg(tmp_path):
    out = tmp_path / "stair.svg"
    r = run_gaitc("plot", "@rhex/stair.gait", "-o", out)
    assert r.returncode == 0, r.stderr
    text = out.read_text(encoding="utf-8")
    assert text.startswith("<?xml") and "<svg" in text and text.rstrip().endswith("</svg>")
    assert "stair:stance-count-0" in text  # the tagged step line made it into the file
    assert "<dc:date>" not in text and "Matplotlib v" not in text


def test_png_bytes_are_deterministic_across_processes(tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert run_gaitc("plot", "@rhex/tripod.gait", "-o", a).returncode == 0
    assert run_gaitc("plot", "@rhex/tripod.gait", "-o", b).returncode == 0
    assert a.read_bytes() == b.read_bytes()


@pytest.mark.parametrize("fmt", ["png", "svg"])
def test_renders_are_byte_identical(rhex, fmt):
    one = plot.render(rhex, "stair", fmt)
    two = plot.render(rhex, "stair", fmt)
    assert one == two
    other = plot.render(rhex, "tripod", fmt)
    assert other != one  # not trivially constant


def test_png_metadata_has_no_software_or_time(rhex):
    data = plot.render(rhex, "tripod", "png")
    assert b"Software" not in data and b"Creation Time" not in data and b"matplotlib" not in data.lower()


# ----------------------------------------------------------------- stance count (Fig. 5/6)

def test_tripod_stance_count_is_the_exact_step_function(tripod_fig):
    (ax,) = axes_labelled(tripod_fig, "stance-count")
    (line,) = plot.tagged(ax, "stance-count")
    x = list(line.get_xdata())
    y = list(line.get_ydata())
    assert line.get_drawstyle() == "steps-post"
    # paper Fig. 5: 6 legs on [0, .13), 3 on [.13, .5), 6 on [.5, .63), 3 on [.63, 1)
    assert x == [0.0, 0.13, 0.5, 0.63, 1.0]
    assert y[:-1] == [6, 3, 6, 3]
    (thr,) = plot.tagged(ax, "threshold")
    assert list(thr.get_ydata()) == [3.0, 3.0]  # `stance >= 3`, the rule's stance part
    assert plot.tagged(ax, "invalid") == []


def test_stair_stance_count_and_its_own_threshold(rhex):
    fig = plot.gait_figure(rhex.gaits["stair"], parts=("stance",))
    (ax,) = axes_labelled(fig, "stance-count")
    (line,) = plot.tagged(ax, "stance-count")
    # Fig. 6: six legs until .28, then four to the end (sets change at .39 and .75, counts don't)
    assert list(line.get_xdata()) == [0.0, 0.28, 1.0]
    assert list(line.get_ydata())[:-1] == [6, 4]
    (thr,) = plot.tagged(ax, "threshold")
    assert thr.get_ydata()[0] == 4.0
    assert axes_labelled(fig, "leg:") == [] and axes_labelled(fig, "footfall") == []


def test_step_function_sees_a_dip_sampling_would_miss(write):
    # legs 1 and 2 overlap by 1e-9 cycles only: l(φ) = 2 there and the plot must show it
    p = write("dip.gait", """
robot r { leg 1  leg 2  leg 3  valid when stance >= 1 }
gait g on r { period 1 s  offset 0 0.5 0  duty 0.500000001 0.5 1 }
""")
    res = gaitdsl.check([str(p)])
    assert not res.errors, res.errors
    fig = plot.gait_figure(res.gaits["g"])
    (line,) = plot.tagged(fig, "stance-count")
    assert list(line.get_ydata())[:-1] == [2, 3, 2]
    assert line.get_xdata()[1] == 0.5 and line.get_xdata()[2] == float(F(500000001, 10 ** 9))


def test_invalid_gait_is_drawn_with_red_intervals_and_exit_1(tmp_path, write):
    src = write("hop.gait", INVALID)
    out = tmp_path / "hop.png"
    r = run_gaitc("plot", src, "-o", out)
    assert r.returncode == 1
    assert "G320" in r.stderr and out.exists()
    png_size(out.read_bytes())
    res = gaitdsl.check([str(src)])
    a = res.gaits["hop"]
    fig = plot.gait_figure(a)
    red = sorted(span_of(p) for p in plot.tagged(fig, "invalid"))
    expect = sorted((float(v.start), float(v.end)) for v in a.stance.violations)
    assert expect and same_spans(red, expect)  # [.4, .5) and [.9, 1): nobody down


def test_thresholds_from_rules():
    res = gaitdsl.check(["@rhex/tripod.gait"])
    rule = res.gaits["tripod"].gait.rule
    assert [(op, k) for op, k in plot.stance_thresholds(rule)] == [(">=", 3)]


# ----------------------------------------------------------------- leg diagram (Fig. 3/4)

def test_leg_diagram_has_one_panel_per_leg_with_exact_stance_shading(rhex, tripod_fig):
    g = rhex.gaits["tripod"].gait
    panels = axes_labelled(tripod_fig, "leg:")
    assert [ax.get_label() for ax in panels] == [f"leg:{i}:hip" for i in "123456"]
    for i, ax in enumerate(panels):
        shaded = sorted(span_of(p) for p in plot.tagged(ax, "stance"))
        exact = [(float(a), float(b)) for a, b in leg_stance_pieces(g.offsets[i], g.duties[i])]
        assert same_spans(shaded, exact)
    # legs of tripod a {1,3,5} stand on [0, .63); tripod b {2,4,6} on [0, .13) and [.5, 1)
    assert same_spans([span_of(p) for p in plot.tagged(panels[1], "stance")], [(0.0, 0.13), (0.5, 1.0)])


def test_leg_diagram_wraps_once_per_cycle_at_the_right_phase(rhex, tripod_fig):
    a = rhex.gaits["tripod"]
    for i, ax in enumerate(axes_labelled(tripod_fig, "leg:")):
        (pos,) = plot.tagged(ax, "position")
        wraps = plot.tagged(ax, "wrap")
        assert len(wraps) == 1  # a rotary hip gains exactly 2π per cycle
        (w,) = wraps
        assert w.get_linestyle() == "--"
        x, y = w.get_xdata(), w.get_ydata()
        assert x[0] == x[1] and abs(abs(y[0] - y[1]) - 2 * np.pi) < 1e-12  # a vertical jump of 2π
        ys = np.asarray(pos.get_ydata(), dtype=float)
        lo = min(y)
        assert np.nanmin(ys) >= lo - 1e-9 and np.nanmax(ys) <= lo + 2 * np.pi + 1e-9
        # the wrap lies in flight, where the true angle crosses the window edge
        g = a.gait
        u = (x[0] - float(g.offsets[i])) % 1
        assert u > float(g.duties[i])
        theta, _ = a.curves[i][0].evaluate(np.array([u]))
        assert abs(((theta[0] - lo) + np.pi) % (2 * np.pi) - np.pi) < 1e-6


def test_leg_diagram_angles_match_the_shape(rhex, tripod_fig):
    # buehler(sweep 0.6981 rad, center -0.175 rad): mid-stance (u = δ/2) is at the centre
    panels = axes_labelled(tripod_fig, "leg:")
    for i, ax in enumerate(panels):
        (pos,) = plot.tagged(ax, "position")
        x = np.asarray(pos.get_xdata(), dtype=float)
        y = np.asarray(pos.get_ydata(), dtype=float)
        mid = (float(rhex.gaits["tripod"].gait.offsets[i]) + 0.315) % 1
        k = np.nanargmin(np.abs(x - mid))
        assert abs(x[k] - mid) < 1e-3 and abs(y[k] - (-0.175)) < 2e-3


def test_stair_legs_recirculate_back_to_front(rhex):
    fig = plot.gait_figure(rhex.gaits["stair"], parts=("legs",))
    lift = {}
    for ax in axes_labelled(fig, "leg:"):
        spans = sorted(span_of(p) for p in plot.tagged(ax, "stance"))
        lift[ax.get_label().split(":")[1]] = max(b for a, b in spans if b < 1.0)
    # Fig. 4, a metachronal wave: rear (3, 6) lifts first, then middle (2, 5), then front (1, 4)
    assert lift["3"] == lift["6"] == 0.28 and lift["2"] == lift["5"] == 0.39 and lift["1"] == lift["4"] == 0.75


def test_wrap_path_places_the_jump_exactly():
    x = np.array([0.0, 1.0])
    xs, ys, wraps = plot.wrap_path(x, np.array([0.0, 2.0]), lo=-1.0)  # stays inside [-1, 2π-1)
    assert wraps == [] and not np.isnan(ys).any()
    xs, ys, wraps = plot.wrap_path(x, np.array([0.0, 6.0]), lo=-1.0)  # crosses 2π-1 at x = (2π-1)/6
    ((xc, leave, enter),) = wraps
    assert xc == pytest.approx((2 * np.pi - 1) / 6)
    assert (leave, enter) == pytest.approx((2 * np.pi - 1, -1.0))
    assert np.isnan(ys).sum() == 1


# ----------------------------------------------------------------- footfalls (Hildebrand)

def test_footfalls_group_left_above_right_with_exact_bars(rhex, tripod_fig):
    (ax,) = axes_labelled(tripod_fig, "footfall")
    labels = [t.get_text() for t in ax.get_yticklabels()]
    assert labels == ["1  left front", "2  left middle", "3  left rear",
                      "4  right front", "5  right middle", "6  right rear"]
    ticks = list(ax.get_yticks())
    assert ticks[3] - ticks[2] > ticks[1] - ticks[0]  # a gap between the sides
    g = rhex.gaits["tripod"].gait
    for i, leg in enumerate("123456"):
        (bars,) = plot.tagged(ax, f"footfall:{leg}")
        got = sorted((float(p[:, 0].min()), float(p[:, 0].max())) for p in (path.vertices for path in bars.get_paths()))
        exact = sorted((float(a), float(b)) for a, b in leg_stance_pieces(g.offsets[i], g.duties[i]))
        assert same_spans(got, exact)


def test_sides_fall_back_to_leg_order(write):
    p = write("q.gait", """
robot quad { leg fl  leg fr  leg hl  leg hr  valid when stance >= 2 }
gait trot on quad { period 0.4 s  offset 0 0.5 0.5 0  duty 0.6 }
""")
    res = gaitdsl.check([str(p)])
    assert not res.errors
    fig = plot.gait_figure(res.gaits["trot"])
    assert axes_labelled(fig, "leg:") == []  # no joints, no leg diagram
    (ax,) = axes_labelled(fig, "footfall")
    assert [t.get_text() for t in ax.get_yticklabels()] == ["fl", "fr", "hl", "hr"]


# ----------------------------------------------------------------- transitions (Fig. 7/9)

@needs_timeline
def test_transition_figure(write):
    p = write("t.gait", TRANSITION)
    res = gaitdsl.check([str(p)])
    assert not res.errors, [d.message for d in res.errors]
    ta = res.transitions["tripod_to_stair"]
    fig = plot.transition_figure(ta)
    panels = axes_labelled(fig, "leg:")
    assert len(panels) == 6
    (count_ax,) = axes_labelled(fig, "stance-count")
    lo, hi = count_ax.get_xlim()
    assert lo == pytest.approx(-0.53) and hi == pytest.approx(1.32 + 0.8)  # one cycle either side
    for ax in panels + [count_ax]:
        (start,) = plot.tagged(ax, "transition-start")
        (end,) = plot.tagged(ax, "transition-end")
        assert start.get_xdata()[0] == 0.0 and end.get_xdata()[0] == pytest.approx(1.32)
        assert start.get_linestyle() == ":"
    for sw in ta.switches:
        (dark,) = plot.tagged(panels[sw.leg], "retimed")
        assert span_of(dark) == pytest.approx((float(sw.start), float(sw.end)))
    # the stance count inside the transition is the exact one of the analysis
    (line,) = plot.tagged(count_ax, "stance-count")
    x, y = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
    for iv in ta.stance.intervals:
        mid = float(iv.start + iv.end) / 2
        k = np.searchsorted(x, mid, side="right") - 1
        assert y[k] == iv.count
    # before 0 the tripod runs: 6, 3, 6, 3 … with the tripod's own steps, one cycle long
    before = [(xx, yy) for xx, yy in zip(x, y, strict=True) if xx < 0]
    assert [yy for _, yy in before] == [6, 3, 6, 3]
    assert [xx for xx, _ in before] == pytest.approx([-0.53, -0.53 + 0.13 * 0.53, -0.53 + 0.5 * 0.53,
                                                      -0.53 + 0.63 * 0.53])


@needs_timeline
def test_transition_stance_spans_agree_with_sampled_contacts(write):
    from gaitdsl.timeline import sample_transition

    res = gaitdsl.check([str(write("t.gait", TRANSITION))])
    ta = res.transitions["tripod_to_stair"]
    spans, _ = plot.transition_stance_spans(ta)
    lo, hi = plot.transition_window(ta)
    times = np.linspace(float(lo), float(hi), 4001)[:-1]  # spans are half-open: [lo, hi)
    _, _, contact = sample_transition(ta, times)
    for i, legs in enumerate(spans):
        exact = np.zeros(len(times), dtype=bool)
        for a, b in legs:
            exact |= (times >= float(a)) & (times < float(b))
        near = np.zeros(len(times), dtype=bool)  # forgive samples within 1e-9 s of an edge
        for a, b in legs:
            near |= (np.abs(times - float(a)) < 1e-9) | (np.abs(times - float(b)) < 1e-9)
        assert np.array_equal(exact[~near], contact[~near, i].astype(bool)), f"leg {i + 1}"


@needs_timeline
def test_cli_plots_a_transition_and_all(tmp_path, write):
    src = write("t.gait", TRANSITION)
    out = tmp_path / "tr.png"
    r = run_gaitc("plot", src, "-o", out)
    assert r.returncode == 0, r.stderr
    w, h = png_size(out.read_bytes())
    assert w >= 1000 and h >= 800


# ----------------------------------------------------------------- command line

def test_plot_all_writes_one_figure_per_gait(tmp_path):
    out = tmp_path / "figs"
    r = run_gaitc("plot", "--all", "@rhex", "-o", out)
    assert r.returncode == 0, r.stderr
    # one per gait and transition in the library
    import gaitdsl
    res = gaitdsl.check(["@rhex"])
    expect = sorted(f"{n}.png" for n in res.reported)
    assert sorted(p.name for p in out.iterdir()) == expect
    assert {"stair.png", "tripod.png", "walk_to_stair_left.png"} <= set(expect)
    for p in out.iterdir():
        png_size(p.read_bytes())


@pytest.mark.parametrize("args", [
    [],                                                  # nothing to plot
    ["@rhex/tripod.gait", "-o", "x.jpg"],                # unknown format
    ["@rhex", "-o", "x.png"],                            # two gaits, no --name
    ["@rhex/tripod.gait", "--name", "nope", "-o", "x.png"],
    ["@rhex/tripod.gait", "--all", "@rhex"],
    ["no/such/file.gait"],
])
def test_bad_usage_exits_2_and_writes_nothing(tmp_path, args):
    r = run_gaitc("plot", *args, cwd=tmp_path, env={"PYTHONPATH": str(ROOT)})
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_name_picks_one_of_several(tmp_path):
    out = tmp_path / "s.png"
    r = run_gaitc("plot", "@rhex", "--name", "stair", "-o", out)
    assert r.returncode == 0, r.stderr
    assert out.read_bytes() == gaitdsl_render("stair")


def gaitdsl_render(name):
    return plot.render(gaitdsl.check(["@rhex"]), name, "png")


def test_source_error_exits_1_and_writes_nothing(tmp_path, write):
    src = write("bad.gait", 'import "@rhex/rhex.gait"\ngait g on rhex { period 0.5 s offset 0 duty 1.5 '
                            'shape hip = buehler(sweep 30 deg, center 0 deg) }\n')
    out = tmp_path / "bad.png"
    r = run_gaitc("plot", src, "-o", out)
    assert r.returncode == 1
    assert "error[" in r.stderr and not out.exists()


def _cli_imports_matplotlib(*argv) -> tuple[int, bool]:
    from conftest import cli_imports

    status, mods = cli_imports(*argv)
    return status, "matplotlib" in mods


def test_check_validity_does_not_import_matplotlib(tmp_path):
    assert _cli_imports_matplotlib("check", "validity", "@rhex") == (0, False)
    assert _cli_imports_matplotlib("report", "@rhex") == (0, False)
    # the same harness does see matplotlib when a command draws, so the check can fail
    assert _cli_imports_matplotlib("plot", "@rhex/tripod.gait", "-o", tmp_path / "t.png") == (0, True)


def test_importing_plot_module_is_light():
    code = "import sys, gaitdsl.plot, gaitdsl.html; print('matplotlib' in sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.stdout.strip() == "False", r.stderr


# ----------------------------------------------------------------- HTML report

def test_html_report_is_self_contained_and_complete(tmp_path):
    out = tmp_path / "r.html"
    r = run_gaitc("report", "@rhex/tripod.gait", "@rhex/stair.gait", "--html", out)
    assert r.returncode == 0, r.stderr
    page = out.read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>")
    assert page.count("<svg") == 2  # one figure per gait
    for name in ("tripod", "stair"):
        assert f'<section id="{name}">' in page
    assert "tetrapod" in page and "valid" in page
    # stance table rows, exact intervals: tripod's [.13, .5) with legs 1 3 5
    assert "<td>0.13</td><td>0.5</td><td>3</td><td class=\"l\">1 3 5</td>" in page
    # nothing fetched from anywhere
    for bad in ("<script", "<link", "<img", "src=", "@import", 'href="http', "href='http"):
        assert bad not in page, bad
    import re
    ids = re.findall(r'\bid="([^"]+)"', page)
    assert len(ids) == len(set(ids))  # several inline SVGs, no id shared
    for ref in re.findall(r"url\(#([^)]+)\)", page):
        assert ref in ids


def test_html_report_is_deterministic_and_marks_invalid(tmp_path, write):
    src = write("hop.gait", INVALID)
    a, b = tmp_path / "a.html", tmp_path / "b.html"
    r = run_gaitc("report", src, "--html", a)
    assert r.returncode == 1
    run_gaitc("report", src, "--html", b)
    assert a.read_bytes() == b.read_bytes()
    page = a.read_text(encoding="utf-8")
    assert "INVALID on 2 intervals" in page and '<tr class="bad">' in page
    assert page.count("<svg") == 1


@needs_timeline
def test_html_report_shows_transitions(tmp_path, write):
    src = write("t.gait", TRANSITION)
    out = tmp_path / "t.html"
    r = run_gaitc("report", src, "--html", out)
    assert r.returncode == 0, r.stderr
    page = out.read_text(encoding="utf-8")
    assert '<section id="tripod_to_stair">' in page and page.count("<svg") == 1
    assert "schedule" in page and "0.3339" in page


PAUSES = """\
import "@rhex/tripod.gait"
import "@rhex/stair.gait"

transition tripod_to_stair on rhex {
    from tripod at 0.13
    to stair at 144211/210000
    target period 1113/2327 s
    leg 1 pause 0.265 s -> 19195487/46540000 s
    leg 2 pause 0 s -> 12406187/46540000 s
    leg 3 flight 0.265 s -> 7827517/23270000 s
    leg 4 flight 0 s -> 3486817/23270000 s
    leg 5 pause 0.265 s -> 12406187/46540000 s
    leg 6 flight 0 s -> 7827517/23270000 s
    end 19195487/46540000 s
}
"""


@needs_timeline
def test_transition_pauses_are_marked_and_held_still(write):
    res = gaitdsl.check([str(write("p.gait", PAUSES))])
    assert not res.errors, [d.message for d in res.errors]
    ta = res.transitions["tripod_to_stair"]
    fig = plot.transition_figure(ta)
    panels = axes_labelled(fig, "leg:")
    for sw in ta.switches:
        role, other = ("pause", "retimed") if sw.kind == "pause" else ("retimed", "pause")
        (mark,) = plot.tagged(panels[sw.leg], role)
        assert plot.tagged(panels[sw.leg], other) == []
        assert same_spans([span_of(mark)], [(float(sw.start), float(sw.end))])
        if sw.kind == "pause" and sw.end - sw.start > F(1, 100):  # the angle holds still
            (pos,) = plot.tagged(panels[sw.leg], "position")
            x, y = np.asarray(pos.get_xdata()), np.asarray(pos.get_ydata())
            inside = (x > float(sw.start) + 1e-6) & (x < float(sw.end) - 1e-6) & ~np.isnan(y)
            assert inside.sum() > 2 and np.ptp(y[inside]) < 1e-9


@needs_timeline
def test_invalid_transition_marks_its_violations(tmp_path, write):
    src = write("bad.gait", TRANSITION.replace("    end 1.32 s", "    end 1.32 s\n    valid when stance >= 4"))
    out = tmp_path / "bad.svg"
    r = run_gaitc("plot", src, "-o", out)
    assert r.returncode == 1 and "G407" in r.stderr and out.exists()
    ta = gaitdsl.check([str(src)]).transitions["tripod_to_stair"]
    fig = plot.transition_figure(ta)
    red = [span_of(p) for p in plot.tagged(fig, "invalid")]
    assert len(red) == 4 and same_spans(red, [(float(v.start), float(v.end)) for v in ta.stance.violations])
    (thr,) = plot.tagged(fig, "threshold")
    assert thr.get_ydata()[0] == 4.0


@pytest.mark.parametrize("path", ["@rhex/transitions/walk_to_stair_left.gait",
                                  "@rise/transitions/tripod_up_to_pentapod_high_duty.gait"])
def test_library_transition_figures_fig7_and_fig9(tmp_path, path):
    """The README's Fig. 7 and Fig. 9 images come from these commands: one panel per leg and
    joint over one source cycle, the transition and one target cycle, the stance count below."""
    out = tmp_path / "t.png"
    r = run_gaitc("plot", path, "-o", out)
    assert r.returncode == 0, r.stderr
    w, h = png_size(out.read_bytes())
    assert 600 <= w <= 4000 and 600 <= h <= 6000
    res = gaitdsl.check([path])
    (ta,) = res.transitions.values()
    fig = plot.transition_figure(ta)
    robot = ta.transition.robot
    axes = fig.get_axes()
    assert len(axes) == len(robot.legs) * len(robot.joints) + 1  # + the stance count
    again = tmp_path / "u.png"
    assert run_gaitc("plot", path, "-o", again).returncode == 0
    assert again.read_bytes() == out.read_bytes()
