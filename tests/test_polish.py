"""Issue 18's rough edges that the lead fixed (items 11, 12, 15), each reproduced first."""

from __future__ import annotations

import pytest

import gaitdsl
from gaitdsl.report import gait_summary_line, gait_text, stance_range


@pytest.mark.parametrize("order,words", [
    ("1 2,, 3 4 5 6", "empty group (group 2)"),
    ("1 2 3, 4 5 6,", "empty group (the last)"),
    (", 1 2 3 4 5 6", "empty group (the first)"),
    ("1 2, 3 1, 4 5 6", "leg '1' twice"),
    ("1 2, 3", "leaves out legs 4, 5, 6"),
    ("1 2 3, 4 5", "leaves out leg 6"),
])
def test_order_refuses_empty_groups_repeated_and_missing_legs(gaitc, tmp_path, order, words):
    """Before: `--order "LF RF,, LH"` was accepted silently, and so were a leg named twice and
    a leg left out. Each is a usage error (exit 2) that says which, and writes nothing."""
    out = tmp_path / "t.gait"
    r = gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "--order", order, "-o", out)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert words in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert not out.exists()


def test_a_full_order_is_still_accepted(gaitc, tmp_path):
    r = gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "--no-speed-match", "--order",
              "1, 4, 2 5, 3 6", "-o", tmp_path / "t.gait")
    assert r.returncode == 0, r.stderr


def test_report_of_a_pronk_says_it_is_airborne():
    """Before: "min margin 0.1455 m", silent about the 0.6 of the cycle with no foot down."""
    res = gaitdsl.check(["@rhex/pronk.gait"])
    text = gait_text(res.gaits["pronk"])
    assert "airborne 0.6 of the cycle, in 1 interval" in text
    assert "with a foot down" in text
    # a gait always on the ground says nothing of the kind
    assert "airborne" not in gait_text(gaitdsl.check(["@rhex/tripod.gait"]).gaits["tripod"])


def test_a_constant_stance_count_reads_as_one_number(tmp_path):
    """Before: `stance 3–3`."""
    p = tmp_path / "wave.gait"
    p.write_text("robot hexa {\n" + "".join(f"    leg {i}\n" for i in range(1, 7)) + "    valid when stance >= 3\n}\n"
                 "gait even on hexa { period 1 s offset 0 0.5 0 0.5 0 0.5 duty 0.5 }\n")
    res = gaitdsl.check([str(p)])
    a = res.gaits["even"]
    assert a.stance.min_count == a.stance.max_count == 3
    assert stance_range(a.stance) == "3"
    assert "(stance 3, rule" in gait_summary_line(a)
    tri = gaitdsl.check(["@rhex/tripod.gait"]).gaits["tripod"]
    assert "(stance 3–6, rule" in gait_summary_line(tri)


def test_report_tables_have_no_trailing_spaces(gaitc):
    for path in ("@rhex/pronk.gait", "@rhex/tripod.gait", "@rhex/transitions/walk_to_stair_left.gait"):
        r = gaitc("report", path)
        assert r.returncode in (0, 1), r.stderr
        bad = [line for line in r.stdout.splitlines() if line != line.rstrip()]
        assert not bad, (path, bad[:3])


def test_c_headers_of_two_robots_can_be_included_together(gaitc, tmp_path):
    """Before: a `tripod` on two robots gave two headers with the guard GAITC_TRIPOD_H and the
    same TRIPOD_* / tripod_* names, so including both silently dropped the second."""
    import shutil
    import subprocess

    other = tmp_path / "other.gait"
    other.write_text("robot hexa {\n" + "".join(f"    leg {i}\n" for i in range(1, 7))
                     + "    valid when stance >= 3\n}\n"
                     "gait tripod on hexa { period 0.5 s offset 0 0.5 0 0.5 0 0.5 duty 0.6 }\n")
    for src, out in (("@rhex/tripod.gait", "a"), (str(other), "b")):
        r = gaitc("compile", src, "-o", tmp_path / out, "-f", "c", "--samples", "8")
        assert r.returncode == 0, r.stderr
    a, b = (tmp_path / "a" / "tripod.h").read_text(), (tmp_path / "b" / "tripod.h").read_text()
    assert "#ifndef GAITC_RHEX_TRIPOD_H" in a and "#ifndef GAITC_HEXA_TRIPOD_H" in b
    if shutil.which("cc") is None:
        pytest.skip("no C compiler")
    main = tmp_path / "main.c"
    main.write_text('#include "a/tripod.h"\n#include "b/tripod.h"\n'
                    "int main(void) { return RHEX_TRIPOD_LEGS == 6 && HEXA_TRIPOD_LEGS == 6 && "
                    "RHEX_TRIPOD_JOINTS == 1 && HEXA_TRIPOD_JOINTS == 0 && rhex_tripod_contact[0] != 0 ? 0 : 1; }\n")
    cc = subprocess.run(["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-I", str(tmp_path), str(main), "-o",
                         str(tmp_path / "main")], capture_output=True, text=True)
    assert cc.returncode == 0, cc.stderr
    assert subprocess.run([str(tmp_path / "main")]).returncode == 0


def test_transition_outputs_carry_the_hand_over(gaitc, tmp_path):
    """Before: `NAME.h` had `_PERIOD_S` holding the duration, no phases or periods, and its
    comment named `..._TIME_S[k]` where the array is `..._time_s`; the YAML had no phases."""
    r = gaitc("compile", "@rhex/transitions/walk_to_stair_left.gait", "-o", tmp_path, "-f", "c", "-f", "yaml",
              "--samples", "16")
    assert r.returncode == 0, r.stderr
    h = (tmp_path / "walk_to_stair_left.h").read_text()
    P = "RHEX_WALK_TO_STAIR_LEFT"
    for name in ("DURATION_S 0.883", "SOURCE_PHASE 0.63", "SOURCE_PERIOD_S 0.53", "TARGET_PHASE 0.28625",
                 "TARGET_PERIOD_S 0.8", 'FROM "tripod"', 'TO "stair"'):
        assert f"#define {P}_{name}" in h, name
    assert f"{P}_PERIOD_S" not in h and "rhex_walk_to_stair_left_time_s[k]" in h
    y = (tmp_path / "walk_to_stair_left.yaml").read_text()
    for line in ('from: "tripod"', 'to: "stair"', "source_phase: 0.63", "target_phase: 0.28625",
                 "source_period_s: 0.53", "target_period_s: 0.8", "duration_s: 0.883"):
        assert f"      {line}\n" in y, line
    assert "period_s: 0.883" not in y.replace("duration_s: 0.883", "")


def test_a_warning_on_a_shape_from_another_file_points_at_the_gait(gaitc, tmp_path):
    """Before: G310 for gait `fast` (fast.gait) pointed at the shape in dog.gait only."""
    (tmp_path / "dog.gait").write_text("robot dog {\n    leg LF\n    leg RF\n    leg LH\n    leg RH\n"
                                       "    joint hip rotary max speed 10 rad/s\n    valid when stance >= 2\n}\n"
                                       "shape spin = buehler(sweep 60 deg, center 0 deg)\n")
    (tmp_path / "fast.gait").write_text('import "dog.gait"\ngait fast on dog {\n    period 0.1 s\n'
                                        "    offset 0 0.5 0.5 0\n    duty 0.6\n    shape hip = spin\n}\n")
    r = gaitc("check", "validity", "fast.gait", cwd=tmp_path)
    assert "fast.gait:2:6: warning[G310]" in r.stderr, r.stderr
    assert "note: the shape is declared at dog.gait:9:" in r.stderr


@pytest.mark.sim
def test_a_rendered_frame_has_no_shadow_acne_on_the_floor(gaitc, tmp_path):
    """Before: black triangles speckled the far floor (a directional light's shadow map
    stretched over the whole plane). The band of floor above the robot is now free of them."""
    pytest.importorskip("mujoco")
    import matplotlib.image as mpimg

    frame = tmp_path / "frame.png"
    r = gaitc("simulate", "@rhex/tripod.gait", "--render", frame)
    assert r.returncode == 0 and frame.exists(), r.stderr
    lum = mpimg.imread(str(frame))[..., :3].mean(axis=2)
    band = lum[60:180]  # the floor between the horizon and the robot (the camera follows it)
    assert int((band < 0.2).sum()) == 0


def test_the_value_bound_is_per_table_not_per_run(tmp_path, monkeypatch):
    """Before: `gaitc compile @rise` was refused ("the tables would hold 4,332,000 values …;
    the limit per run is 2,000,000"). The bound now protects one table; a run of many is
    written one table at a time, still all or nothing."""
    from gaitdsl import api
    from gaitdsl.loader import UsageError

    one = 200 * 6 * 1  # 200 samples of a 6-leg, 1-joint gait
    monkeypatch.setattr(api, "MAX_TABLE_VALUES", one)
    res, paths = api.compile_paths(["@rhex/tripod.gait", "@rhex/stair.gait"], tmp_path / "o", ["json", "npz"],
                                   samples=200)
    assert sorted(p.name for p in paths) == ["stair.json", "stair.npz", "tripod.json", "tripod.npz"]
    assert all(p.exists() for p in paths)
    with pytest.raises(UsageError, match="the table of 'tripod' would hold 1,206 values"):
        api.compile_paths(["@rhex/tripod.gait"], tmp_path / "p", ["json"], samples=201)
    assert not (tmp_path / "p").exists()


def test_a_table_that_fails_midway_writes_nothing(tmp_path, monkeypatch):
    """Tables are made one at a time now: a failure on the second leaves no file of the first."""
    from gaitdsl import api

    calls = []
    real = api.table_of

    def failing(res, name, samples):
        calls.append(name)
        if len(calls) == 2:
            raise RuntimeError("simulated failure")
        return real(res, name, samples)

    monkeypatch.setattr(api, "table_of", failing)
    with pytest.raises(RuntimeError):
        api.compile_paths(["@rhex/tripod.gait", "@rhex/stair.gait"], tmp_path / "o", ["json"], samples=50)
    assert not any((tmp_path / "o").glob("*")) if (tmp_path / "o").exists() else True


def test_report_html_says_what_it_wrote_and_checks_its_folder(gaitc, tmp_path):
    """Before: `--html /missing/dir/page.html` made the folders and said nothing of the page."""
    page = tmp_path / "new" / "dir" / "page.html"
    r = gaitc("report", "@rhex/tripod.gait", "--html", page)
    assert r.returncode == 0 and page.exists(), r.stderr
    assert r.stdout.rstrip().splitlines()[-1] == f"wrote {page}"
    # JSON stays one document on stdout; the line goes to stderr
    page2 = tmp_path / "p2.html"
    r = gaitc("report", "@rhex/tripod.gait", "--format", "json", "--html", page2)
    import json
    json.loads(r.stdout)
    assert f"wrote {page2}" in r.stderr
    # a file where a folder should be, or a folder given as the page: usage errors, nothing written
    (tmp_path / "afile").write_text("x")
    r = gaitc("report", "@rhex/tripod.gait", "--html", tmp_path / "afile" / "page.html")
    assert r.returncode == 2 and "is a file, not a folder" in r.stderr
    r = gaitc("report", "@rhex/tripod.gait", "--html", tmp_path / "new")
    assert r.returncode == 2 and "is a folder" in r.stderr


def test_commas_between_keyframes_are_allowed_and_a_doubled_one_gets_a_hint(tmp_path):
    """Found trying a gait of my own: `{ stance 0: 15 deg, stance 1: … }` was refused; the
    families issue writes its keyframes that way, so one comma between two is allowed. Two
    commas, or one before the first keyframe, are a syntax error whose hint says where they go."""
    from gaitdsl.errors import GaitError
    from gaitdsl.parse import parse_text

    def text(keys: str) -> str:
        return ("robot r { leg 1 joint hip rotary }\ngait g on r { period 1 s offset 0 duty 0.5\n"
                f"    shape hip = keyframes linear {{ {keys} }} }}\n")

    def keys(src: str) -> list[tuple[str, object, object]]:
        out = []
        for decl in parse_text(src, "k.gait").decls:
            for setting in getattr(decl, "settings", ()):
                value = getattr(setting, "value", None)
                if hasattr(value, "keys") and hasattr(value, "interp"):
                    out += [(k.part, k.at.value, k.angle.value) for k in value.keys]
        return out

    plain = keys(text("stance 0: 15 deg stance 1: -15 deg flight 0.5: 0 deg"))
    assert len(plain) == 3
    assert keys(text("stance 0: 15 deg, stance 1: -15 deg, flight 0.5: 0 deg,")) == plain
    assert keys(text("stance 0: 15 deg,stance 1: -15 deg flight 0.5: 0 deg")) == plain
    for bad in ("stance 0: 15 deg,, stance 1: -15 deg", ", stance 0: 15 deg"):
        with pytest.raises(GaitError) as e:
            parse_text(text(bad), "k.gait")
        (d,) = e.value.diagnostics
        assert d.code == "G102" and "one comma at most" in d.hint


def test_several_legs_on_one_gait_leg_line_get_a_hint():
    """`leg 1 2 shape …` is a family's way; in a gait it said only "unexpected `2`"."""
    from gaitdsl.errors import GaitError
    from gaitdsl.parse import parse_text

    text = ("robot r { leg 1 leg 2 joint hip rotary }\ngait g on r { period 1 s offset 0 0.5 duty 0.5\n"
            "    leg 1 2 shape hip = buehler(sweep 40 deg, center 0 deg) }\n")
    with pytest.raises(GaitError) as e:
        parse_text(text, "k.gait")
    (d,) = e.value.diagnostics
    assert d.code == "G102" and (d.span.line, d.span.column) == (3, 11)
    assert d.hint is not None and "names one leg" in d.hint
