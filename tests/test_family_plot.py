"""`gaitc plot FAMILY.gait`: the valid set of a family, drawn.

The figure's data are checked against what is known independently: each member written out
as `gait m = f(k = v)` and checked by gaitc as any gait is, and (for the two-parameter family)
the valid region worked out by hand. The drawn artists are read back and compared with the
exact runs of the analysis."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest
from conftest import ROOT, run_gaitc

import gaitdsl
from gaitdsl import plot

ROBOT = "robot r { leg 1 leg 2 leg 3 leg 4 joint hip rotary valid when stance >= 2 }\n"
# legs 1,3 stand on [0, 0.6 - 0.2 k), legs 2,4 on [0.5, 1.1 - 0.2 k): valid exactly for k <= 1/2
TRIPOD = "period 1 s\noffset 0 0.5 0 0.5\nduty 0.6 - 0.2 k\nshape hip = buehler(sweep 40 deg, center 0 deg)"
# valid exactly for k in (0, 1]: at k = 0 the period is 0 s, so that member is no gait
OPEN = "period 0 s + 1 s k\noffset 0 0.5 0 0.5\nduty 0.6\nshape hip = buehler(sweep 40 deg, center 0 deg)"
MARGIN_ROBOT = """robot q {
    leg 1 at ( 0.2,  0.1) m
    leg 2 at ( 0.2, -0.1) m
    leg 3 at (-0.2,  0.1) m
    leg 4 at (-0.2, -0.1) m
    joint hip rotary
    valid when stance >= 2 and margin >= 0 m
}
"""
WALK = ("period 1 s\noffset 0 (0.5 + 0.25 k) 0.5 (0.25 k)\nduty 0.75 - 0.2 k\n"
        "shape hip = buehler(sweep 40 deg, center 0 deg)")
TWO = ("period 1 s\noffset 0 (0.5 + 0.2 q) 0 (0.5 + 0.2 q)\nduty 0.6 - 0.2 k\n"
       "shape hip = buehler(sweep 40 deg, center 0 deg)")  # valid exactly where k + q <= 1/2


def _write(tmp_path: Path, body: str, params: str = "k in [0, 1]", robot: str = ROBOT, members: str = "",
           name: str = "fam.gait") -> Path:
    robot_name = robot.split()[1]
    f = tmp_path / name
    f.write_text(robot + f"family f({params}) on {robot_name} {{\n{body}\n}}\n{members}", encoding="utf-8")
    return f


def _family(path: Path):
    res = gaitdsl.check([path.as_posix()])
    return res.families["f"]


def _member(tmp_path: Path, body: str, point: dict[str, Fraction], params="k in [0, 1]", robot=ROBOT):
    """The member written out as a gait of its own file and checked as any gait is."""
    args = ", ".join(f"{n} = {x.numerator}/{x.denominator}" for n, x in point.items())
    f = _write(tmp_path, body, params, robot, f"gait m = f({args})\n", name="member.gait")
    m = gaitdsl.check([f.as_posix()]).gaits.get("m")
    return m.stance if m is not None else None


def _own(stance) -> tuple[bool, int | None]:
    return (False, None) if stance is None else (stance.valid, stance.min_count)


def _inside(r, x: Fraction) -> bool:
    return (r.lo < x or r.lo == x and r.lo_included) and (x < r.hi or x == r.hi and r.hi_included)


def _run_at(data, x: Fraction):
    (r,) = [r for r in data.runs if _inside(r, x)]  # exactly one: the runs partition the range
    return r


# ------------------------------------------------------------------ one parameter: the data

@pytest.mark.parametrize("body", [TRIPOD, OPEN], ids=["closed", "open-end"])
def test_runs_are_the_exact_valid_set_and_partition_the_range(tmp_path, body):
    fa = _family(_write(tmp_path, body))
    data = plot.family_line_data(fa, samples=11)
    valid = [(r.lo, r.hi, r.lo_included, r.hi_included) for r in data.runs if r.valid]
    assert valid == [(r.lo, r.hi, r.lo_included, r.hi_included) for r in fa.valid_set]
    assert data.runs[0].lo == data.lo and data.runs[0].lo_included
    assert data.runs[-1].hi == data.hi and data.runs[-1].hi_included
    for a, b in zip(data.runs, data.runs[1:], strict=False):
        assert a.hi == b.lo and a.hi_included != b.lo_included and a.valid != b.valid
    assert set(fa.family.breakpoints) <= {m.point[0] for m in data.members}


def test_tripod_runs_by_hand(tmp_path):
    data = plot.family_line_data(_family(_write(tmp_path, TRIPOD)), samples=5)
    assert [(r.lo, r.hi, r.lo_included, r.hi_included, r.valid) for r in data.runs] == [
        (0, Fraction(1, 2), True, True, True), (Fraction(1, 2), 1, False, True, False)]


def test_open_end_by_hand(tmp_path):
    data = plot.family_line_data(_family(_write(tmp_path, OPEN)), samples=5)
    assert [(r.lo, r.hi, r.lo_included, r.hi_included, r.valid) for r in data.runs] == [
        (0, 0, True, True, False), (0, 1, False, True, True)]


@pytest.mark.parametrize("body", [TRIPOD, OPEN], ids=["closed", "open-end"])
def test_members_curves_agree_with_each_members_own_check(tmp_path, body):
    data = plot.family_line_data(_family(_write(tmp_path, body)), samples=9)
    assert data.members == tuple(sorted(data.members, key=lambda m: m.point))
    assert not data.show_margin
    for m in data.members:
        assert (m.valid, m.min_count) == _own(_member(tmp_path, body, {"k": m.point[0]})), m.point
        assert m.valid == _run_at(data, m.point[0]).valid, m.point  # the exact runs agree with the member


def test_margin_curve_when_the_rule_has_a_margin(tmp_path):
    fa = _family(_write(tmp_path, WALK, robot=MARGIN_ROBOT))
    data = plot.family_line_data(fa, samples=7)
    assert data.show_margin and data.margin_thresholds == ((">=", Fraction(0)),)
    assert data.thresholds == ((">=", Fraction(2)),)
    assert any(not r.valid for r in data.runs) and any(r.valid for r in data.runs)
    for m in data.members:
        own = _member(tmp_path, WALK, {"k": m.point[0]}, robot=MARGIN_ROBOT)
        assert m.min_margin == own.min_margin and m.valid == own.valid == _run_at(data, m.point[0]).valid
    fig = plot.family_figure(fa, samples=7)
    assert [ax.get_label() for ax in fig.axes] == ["family-range", "family-stance", "family-margin"]


# ------------------------------------------------------------------ one parameter: what is drawn

def test_drawn_pieces_and_their_ends(tmp_path):
    fa = _family(_write(tmp_path, OPEN))
    data = plot.family_line_data(fa, samples=5)
    fig = plot.family_line_figure(data, "t")
    assert [ax.get_label() for ax in fig.axes] == ["family-range", "family-stance"]  # no margin in the rule
    top = fig.axes[0]
    valid = [tuple(a.get_xdata()) for a in plot.tagged(top, "valid-piece")]
    assert valid == [(0.0, 1.0)]
    assert plot.tagged(top, "invalid-piece") == []  # the invalid run is the point k = 0
    excluded = [a.get_xdata()[0] for a in plot.tagged(top, "end-excluded")]
    included = [a.get_xdata()[0] for a in plot.tagged(top, "end-included")]
    assert excluded == [0.0] and included == [1.0]
    for a in plot.tagged(top, "end-excluded"):
        assert a.get_markerfacecolor() == "white"
    reds = plot.tagged(fig.axes[1], "invalid")
    assert [tuple(a.get_xdata()) for a in reds] == [(0.0, 0.0)]  # the invalid point, as a line


def test_stance_curve_points_are_the_members(tmp_path):
    data = plot.family_line_data(_family(_write(tmp_path, TRIPOD)), samples=9)
    fig = plot.family_line_figure(data, "t")
    drawn = sorted((float(x), float(y)) for a in plot.tagged(fig.axes[1], "min-stance")
                   for x, y in zip(a.get_xdata(), a.get_ydata(), strict=True))
    assert drawn == sorted((float(m.point[0]), float(m.min_count)) for m in data.members)
    spans = [plot.tagged(fig.axes[1], "invalid")[0].get_x()]
    assert spans == [0.5]


# ------------------------------------------------------------------ two parameters

def test_two_parameter_map_data(tmp_path):
    params = "k in [0, 1], q in [0, 1]"
    fa = _family(_write(tmp_path, TWO, params))
    data = plot.family_map_data(fa, samples=5)
    assert data.params == ("k", "q") and not data.valid
    assert data.counterexample == fa.counterexample and data.boxes == fa.family.boxes and data.boxes
    assert len(data.members) == 25
    for m in data.members:
        k, q = m.point
        assert m.valid == (k + q <= Fraction(1, 2)), m.point
    for m in data.members[::6]:
        assert m.valid == _member(tmp_path, TWO, {"k": m.point[0], "q": m.point[1]}, params).valid
    fig = plot.family_map_figure(data, "t")
    ax = fig.axes[0]
    assert ax.get_label() == "family-map"
    (cx, cy), _ = data.counterexample
    (mark,) = plot.tagged(ax, "counterexample")
    assert (mark.get_xdata()[0], mark.get_ydata()[0]) == (float(cx), float(cy))
    boxes = [(p.get_x(), p.get_x() + p.get_width(), p.get_y(), p.get_y() + p.get_height())
             for p in plot.tagged(ax, "valid-box")]
    assert boxes == [(float(a), float(b), float(c), float(d)) for (a, b), (c, d) in data.boxes]
    n_valid = sum(len(a.get_xdata()) for a in plot.tagged(ax, "member-valid"))
    n_invalid = sum(len(a.get_xdata()) for a in plot.tagged(ax, "member-invalid"))
    assert (n_valid, n_invalid) == (sum(m.valid for m in data.members), sum(not m.valid for m in data.members))


def test_a_wholly_valid_box_is_shaded_whole(tmp_path):
    fa = _family(_write(tmp_path, TWO, "k in [0, 1/4], q in [0, 1/4]"))
    data = plot.family_map_data(fa, samples=3)
    assert data.valid and data.counterexample is None and all(m.valid for m in data.members)
    fig = plot.family_map_figure(data, "t")
    (box,) = plot.tagged(fig.axes[0], "valid-box")
    assert (box.get_x(), box.get_width(), box.get_y(), box.get_height()) == (0.0, 0.25, 0.0, 0.25)
    assert plot.tagged(fig.axes[0], "counterexample") == []


# ------------------------------------------------------------------ the command

@pytest.mark.parametrize("ext,magic", [("png", b"\x89PNG\r\n\x1a\n"), ("svg", b"<?xml")])
def test_cli_writes_a_family_figure(tmp_path, ext, magic):
    src = _write(tmp_path, TRIPOD)
    out = tmp_path / f"out.{ext}"
    r = run_gaitc("plot", src, "-o", out)
    assert r.returncode == 1, r.stderr  # the family is invalid for k > 1/2: drawn, and said so
    assert f"wrote {out}" in r.stdout and "error[G366]" in r.stderr and "Traceback" not in r.stderr
    data = out.read_bytes()
    assert data.startswith(magic) and len(data) > 10_000
    assert data == plot.render_family(_family(src), ext)  # deterministic, as the library draws it


def test_cli_default_name_and_a_valid_family_exits_0(tmp_path):
    src = _write(tmp_path, TWO, "k in [0, 1/4], q in [0, 1/4]", members="gait a = f(k = 0, q = 0)\n")
    r = run_gaitc("plot", src, "--samples", "4", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "f.png").exists() and not (tmp_path / "a.png").exists()
    r = run_gaitc("plot", src, "--name", "a", cwd=tmp_path)  # a member is a gait, drawn as one
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "a.png").exists()


def test_the_bundled_family_example_plots(tmp_path):
    out = tmp_path / "climb.svg"
    r = run_gaitc("plot", ROOT / "tests" / "data" / "families" / "climb.gait", "--family", "-o", out)
    assert r.returncode == 1 and out.read_bytes().startswith(b"<?xml"), r.stderr


@pytest.mark.parametrize("args,needs", [
    (["@rhex/tripod.gait", "--family"], "declares no family"),
    (["@rhex/tripod.gait", "--samples", "5"], "is no family"),
    (["FAM", "--samples", "1"], "--samples 1"),
    (["FAM", "--name", "nope"], "no gait, transition or family of that name"),
    (["FAM", "--family", "--name", "a"], "no family of that name"),
    (["FAM", "-o", "x.pdf"], ".png or .svg"),
    (["THREE"], "one or two parameters"),
])
def test_bad_usage_exits_2_writes_nothing(tmp_path, args, needs):
    work = tmp_path / "work"
    work.mkdir()
    fam = _write(tmp_path, TRIPOD, members="gait a = f(k = 0)\n")
    three = _write(tmp_path, TWO, "k in [0, 1], q in [0, 1], z in [0, 1]", name="three.gait")
    args = [str(fam) if a == "FAM" else str(three) if a == "THREE" else a for a in args]
    r = run_gaitc("plot", *args, cwd=work, env={"PYTHONPATH": str(ROOT)})
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert needs in r.stderr and "Traceback" not in r.stderr
    assert list(work.iterdir()) == []


def test_a_source_error_in_a_family_is_located_and_writes_nothing(tmp_path):
    src = _write(tmp_path, "period 1 s\noffset 0 0.5 0 0.5\nduty 0.6 - 0.2 k k\n"
                 "shape hip = buehler(sweep 40 deg, center 0 deg)")
    r = run_gaitc("plot", src, cwd=tmp_path)
    assert r.returncode == 1
    assert f"{src}:5:" in r.stderr and "error[G360]" in r.stderr and "^" in r.stderr
    assert "Traceback" not in r.stderr and "nothing written" in r.stderr
    assert not list(tmp_path.glob("*.png"))
