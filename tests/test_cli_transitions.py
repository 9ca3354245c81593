"""`gaitc transition` (and `compile -o`) as a user meets them: every mistake is a located
diagnostic or a usage error, never a traceback, and the hints fit the case."""

from __future__ import annotations

import json
import re

import pytest
from conftest import ROOT

import gaitdsl
from gaitdsl.api import rule_from_text
from gaitdsl.transition import MAX_MAX_CYCLES, GaitBreaksRule, LegCannotSwitch, NoTransition

TRACEBACK = re.compile(r"Traceback \(most recent call last\)|^\s+File \".*\", line \d+", re.M)

QUAD = """robot quad {
    leg 1
    leg 2
    leg 3
    leg 4
    valid when stance >= 2
}
"""
# four gaits of a 4-leg robot without joints: quick to search
QUAD_GAITS = QUAD + """gait walk on quad { period 1 s offset 0 0.25 0.5 0.75 duty 0.75 stride 0.1 m }
gait crawl on quad { period 1.2 s offset 0 0.5 0.25 0.75 duty 0.8 stride 0.1 m }
gait slow on quad { period 2 s offset 0.75 0.5 0.25 0 duty 0.85 stride 0.1 m }
"""
BAD_GAIT = "gait hop on quad { period 1 s offset 0 0 0 0 duty 0.3 }\n"  # all legs up together: G320


def clean(r) -> None:
    """No traceback, no internal error (exit 3), whatever else happened."""
    assert not TRACEBACK.search(r.stderr + r.stdout), r.stderr
    assert "internal error" not in r.stderr and r.returncode != 3, r.stderr


def usage_error(r, *needles: str) -> None:
    clean(r)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert r.stderr.startswith("gaitc: error: "), r.stderr
    for n in needles:
        assert n in r.stderr, r.stderr


def line_of(path, text: str) -> int:
    lines = path.read_text().splitlines() if hasattr(path, "read_text") else path.splitlines()
    return next(i for i, line in enumerate(lines, 1) if text in line)


def hint_of(stderr: str) -> str:
    hints = [line for line in stderr.splitlines() if line.startswith("  hint: ")]
    assert len(hints) == 1, stderr
    return hints[0]


def files_in(folder) -> list[str]:
    return sorted(p.name for p in folder.iterdir()) if folder.exists() else []


# ----------------------------------------------------------------- 1. gaits of two robots: G408

def test_gaits_on_different_robots_are_a_located_G408_at_the_target(write, gaitc):
    quad = write("quad.gait", QUAD_GAITS.replace("walk on", "trot on"))
    out = quad.parent / "x.gait"
    r = gaitc("transition", quad, "@rhex/tripod.gait", "--from", "trot", "-o", out)
    clean(r)
    assert r.returncode == 1
    tripod = ROOT / "gaits" / "rhex" / "tripod.gait"
    line = line_of(tripod, "gait tripod on rhex")
    first = r.stderr.splitlines()[0]
    assert first.startswith(f"@rhex/tripod.gait:{line}:6: error[G408]: "), r.stderr
    assert "'tripod' is on robot 'rhex'" in first and "'quad'" in first
    assert "   | " + " " * 5 + "^^^^^^" in r.stderr  # the caret under `tripod`
    assert "no gait on robot 'quad'" in hint_of(r.stderr)
    assert "G412" not in r.stderr and not out.exists()

    r = gaitc("transition", quad, "@rhex/tripod.gait", "--from", "trot", "-o", out, "--format", "json")
    clean(r)
    assert r.returncode == 1
    (d,) = json.loads(r.stdout)["diagnostics"]
    assert (d["code"], d["file"], d["line"], d["column"]) == ("G408", "@rhex/tripod.gait", line, 6)


def test_G408_hint_names_the_target_files_gaits_on_the_source_robot(write, gaitc):
    quad = write("quad.gait", QUAD_GAITS)
    both = write("both.gait", 'import "quad.gait"\nimport "@rhex/rhex.gait"\n'
                 "gait amble on quad { period 1 s offset 0 0.5 0.25 0.75 duty 0.8 }\n"
                 "gait hexwalk on rhex { period 1 s offset 0 0.5 0 0.5 0 0.5 duty 0.7 "
                 "shape hip = buehler(sweep 40 deg, center 0 deg) }\n")
    r = gaitc("transition", quad, both, "--from", "walk", "--to", "hexwalk", "-o", quad.parent / "x.gait")
    clean(r)
    assert r.returncode == 1
    assert r.stderr.startswith(f"{both}:4:6: error[G408]: "), r.stderr
    hint = hint_of(r.stderr)
    assert "amble" in hint and "--to" in hint and "hexwalk" not in hint


# ----------------------------------------------------------------- 2. output paths

def test_compile_to_an_existing_file_is_a_usage_error_and_writes_nothing(write, gaitc, tmp_path):
    src = write("w.gait", QUAD_GAITS)
    taken = write("taken", "mine\n")
    r = gaitc("compile", src, "-o", taken)
    usage_error(r, str(taken), "is a file, not a folder")
    assert taken.read_text() == "mine\n"
    r = gaitc("compile", src, "-o", taken / "sub")
    usage_error(r, str(taken))
    assert files_in(tmp_path) == ["taken", "w.gait"]
    # a folder where an output file goes: refused before anything is renamed into place
    (tmp_path / "out" / "crawl.json").mkdir(parents=True)
    r = gaitc("compile", src, "-o", tmp_path / "out")
    usage_error(r, "crawl.json", "folder")
    assert files_in(tmp_path / "out") == ["crawl.json"]


def test_transition_output_paths_are_usage_errors(write, gaitc, tmp_path):
    src = write("w.gait", QUAD_GAITS)
    taken = write("taken", "mine\n")
    args = ("transition", src, src, "--from", "walk", "--to", "crawl")
    usage_error(gaitc(*args, "-o", taken / "x.gait"), str(taken), "is a file, not a folder")
    usage_error(gaitc(*args, "-o", tmp_path), "is a folder")
    usage_error(gaitc("transition", "--all", tmp_path, "-o", taken), str(taken), "is a file, not a folder")
    assert taken.read_text() == "mine\n" and files_in(tmp_path) == ["taken", "w.gait"]


@pytest.mark.parametrize("name, why", [("bad name", "is not a name"), ("gait", "keyword"),
                                       ("crawl", "already declares 'crawl'")])
def test_a_name_that_would_not_check_is_a_usage_error(write, gaitc, name, why):
    src = write("w.gait", QUAD_GAITS)
    out = src.parent / "x.gait"
    usage_error(gaitc("transition", src, src, "--from", "walk", "--to", "crawl", "--name", name, "-o", out), why)
    assert not out.exists()


def test_the_default_name_clashes_only_within_the_gaits_scope(write, gaitc, tmp_path):
    src = write("w.gait", QUAD_GAITS)
    first = tmp_path / "t" / "walk_to_crawl.gait"
    assert gaitc("transition", src, src, "--from", "walk", "--to", "crawl", "-o", first).returncode == 0
    # the gaits' file declares a walk_to_crawl (a gait): the new file would not check
    taken = write("taken.gait", QUAD_GAITS + "gait walk_to_crawl on quad { period 1 s offset 0 duty 1 }\n")
    r = gaitc("transition", taken, taken, "--from", "walk", "--to", "crawl", "-o", tmp_path / "z.gait")
    usage_error(r, "the default name walk_to_crawl", "taken.gait already declares", "--name")
    # loaded, but not in the scope of the gaits the new file imports: no clash
    other = write("other.gait", f'import "{first.as_posix()}"\n')
    r = gaitc("transition", other, src, "--from", "walk", "--to", "crawl", "-o", tmp_path / "z.gait")
    assert r.returncode == 0, r.stderr


# ----------------------------------------------------------------- 3. --all

def test_all_skips_an_invalid_gait_does_the_rest_and_exits_1(write, gaitc, tmp_path):
    lib = write("lib/q.gait", QUAD_GAITS + BAD_GAIT).parent
    out = tmp_path / "out"
    r = gaitc("transition", "--all", lib, "-o", out, "--jobs", "1")
    clean(r)
    assert r.returncode == 1
    line = line_of(lib / "q.gait", "gait hop")
    # the invalid gait's diagnostic, located, once (not again from each chunk's re-check)
    assert r.stderr.count("error[G320]") == 1 and f"q.gait:{line}:6: error[G320]: gait 'hop'" in r.stderr
    assert "skipped" in r.stderr and "hop" in r.stderr
    names = ["walk", "crawl", "slow"]
    pairs = sorted(f"{a}_to_{b}.gait" for a in names for b in names if a != b)
    assert files_in(out) == sorted(pairs + ["SUMMARY.md"])
    summary = (out / "SUMMARY.md").read_text()
    assert "6 of 6 ordered pairs" in summary
    assert re.search(r"^\| hop \| .*q\.gait:\d+:6 \| error\[G320\]", summary, re.M), summary
    assert "6 ordered pairs not searched" in summary  # hop with each of the 3 others, both ways
    rows = [line for line in summary.splitlines() if line.startswith("| ") and " | " in line]
    assert not [row for row in rows if row.startswith("| hop | ") and "G320" not in row]
    # the written transitions check valid; checking them analyses their imports too, so
    # hop's G320 (in the file they import) is the only error
    r = gaitc("check", "validity", "--format", "json", *[out / p for p in pairs])
    doc = json.loads(r.stdout)
    assert len(doc["reports"]) == 6 and all(rep["validity"]["valid"] for rep in doc["reports"])
    assert {(d["code"], d["message"].split(":")[0]) for d in doc["diagnostics"] if d["severity"] == "error"} \
        == {("G320", "gait 'hop' is invalid")}


def test_all_stops_when_the_folder_does_not_load(write, gaitc, tmp_path):
    lib = write("lib/q.gait", QUAD_GAITS).parent
    write("lib/typo.gait", 'import "q.gait"\ngait g on qaud { period 1 s offset 0 duty 0.9 }\n')
    out = tmp_path / "out"
    r = gaitc("transition", "--all", lib, "-o", out)
    clean(r)
    assert r.returncode == 1 and "typo.gait:2:11: error[G204]" in r.stderr, r.stderr
    assert not out.exists()


def test_all_of_only_dynamic_gaits_says_to_include_them_and_exits_1(write, gaitc, tmp_path):
    lib = write("lib/d.gait", QUAD + "gait trot on quad { period 1 s offset 0 0.5 0.5 0 duty 0.5 valid when always }\n"
                "gait pace on quad { period 1 s offset 0 0 0.5 0.5 duty 0.5 valid when always }\n").parent
    out = tmp_path / "out"
    r = gaitc("transition", "--all", lib, "-o", out)
    clean(r)
    assert r.returncode == 1
    assert "2 dynamic gaits" in r.stderr and "--include-dynamic" in r.stderr, r.stderr
    assert "0 of 0" not in r.stdout + r.stderr and not out.exists()
    r = gaitc("transition", "--all", lib, "-o", out, "--include-dynamic")
    assert r.returncode == 0, r.stderr
    assert files_in(out) == ["SUMMARY.md", "pace_to_trot.gait", "trot_to_pace.gait"]


def test_all_says_which_dynamic_gaits_it_left_out(write, gaitc, tmp_path):
    lib = write("lib/q.gait", QUAD_GAITS + "gait trot on quad { period 1 s offset 0 0.5 0.5 0 duty 0.5 "
                "valid when always }\n").parent
    r = gaitc("transition", "--all", lib, "-o", tmp_path / "out", "--jobs", "1")
    assert r.returncode == 0, r.stderr  # the others are done as usual
    assert "1 dynamic gait" in r.stderr and "trot" in r.stderr and "--include-dynamic" in r.stderr
    assert "--include-dynamic" in (tmp_path / "out" / "SUMMARY.md").read_text()


@pytest.mark.parametrize("extra, needle", [
    (("--from", "walk"), "takes no --from"), (("--format", "json"), "--format json"), (("--jobs", "-1"), "--jobs"),
    (("--order", "1 9"), "leg '9'")])
def test_all_usage_errors(write, gaitc, tmp_path, extra, needle):
    lib = write("lib/q.gait", QUAD_GAITS).parent
    usage_error(gaitc("transition", "--all", lib, *extra, "-o", tmp_path / "out"), needle)
    assert not (tmp_path / "out").exists()


# ----------------------------------------------------------------- 4. --max-cycles

@pytest.mark.parametrize("k", [0, -1, MAX_MAX_CYCLES + 1, 100])
def test_max_cycles_out_of_range_is_a_usage_error(write, gaitc, tmp_path, k):
    src = write("w.gait", QUAD_GAITS)
    want = f"--max-cycles must be between 1 and {MAX_MAX_CYCLES}, not {k}"
    r = gaitc("transition", src, src, "--from", "walk", "--to", "crawl", "--max-cycles", k, "-o", tmp_path / "x.gait")
    usage_error(r, want)
    assert "G412" not in r.stderr and not (tmp_path / "x.gait").exists()
    usage_error(gaitc("transition", "--all", src.parent, "--max-cycles", k, "-o", tmp_path / "out"), want)
    assert not (tmp_path / "out").exists()


def test_max_cycles_at_the_ends_of_the_range_works(write, gaitc, tmp_path):
    src = write("w.gait", QUAD_GAITS)
    for k in (1, MAX_MAX_CYCLES):
        r = gaitc("transition", src, src, "--from", "walk", "--to", "crawl", "--max-cycles", k,
                  "-o", tmp_path / "x.gait")
        assert r.returncode == 0, r.stderr


def test_help_describes_the_options(gaitc):
    r = gaitc("transition", "--help")
    assert r.returncode == 0
    text = " ".join(r.stdout.replace("│", " ").split())
    assert f"1 to {MAX_MAX_CYCLES}" in text  # the help's range is the library's
    assert "--rule" in text and "valid when" in text and "--include-dynamic" in text


# ----------------------------------------------------------------- 5. --rule

def test_rule_is_written_as_the_files_valid_when_and_rechecks(gaitc, tmp_path):
    out = tmp_path / "t.gait"
    r = gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "--rule", "stance >= 2", "-o", out)
    assert r.returncode == 0, r.stderr
    assert "    valid when stance >= 2\n" in out.read_text()
    r = gaitc("check", "validity", "--format", "json", out)
    assert r.returncode == 0, r.stderr
    (report,) = json.loads(r.stdout)["reports"]
    assert report["validity"]["valid"] and report["validity"]["rule"] == "stance >= 2"
    # without --rule the default is the gaits' own rule (the robot's here), not stance >= 2
    r = gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "-o", out)
    assert r.returncode == 0 and "valid when stance >= 3 and stance(left) >= 1" in out.read_text()


def test_rule_with_groups_and_margin_of_the_source_robot(gaitc, tmp_path):
    out = tmp_path / "t.gait"
    rule = "stance(left) >= 1 and stance(right) >= 1 and margin >= 1 cm"
    r = gaitc("transition", "@rhex/tripod.gait", "@rhex/walks.gait", "--to", "walk", "--rule", rule, "-o", out)
    assert r.returncode == 0, r.stderr
    assert "    valid when stance(left) >= 1 and stance(right) >= 1 and margin >= 0.01 m\n" in out.read_text()
    assert gaitc("check", "validity", out).returncode == 0


def test_a_bad_rule_is_located_in_the_rule_text(gaitc, tmp_path):
    out = tmp_path / "t.gait"
    r = gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "--rule", "stance >= 3 and stance(lft) >= 1",
              "-o", out)
    clean(r)
    assert r.returncode == 1 and not out.exists()
    lines = r.stderr.splitlines()
    assert lines[0] == "--rule:1:24: error[G206]: unknown group 'lft'", r.stderr
    assert lines[1] == "   1 | stance >= 3 and stance(lft) >= 1"
    assert lines[2] == "     | " + " " * 23 + "^^^"
    assert "did you mean 'left'?" in hint_of(r.stderr)
    assert "robot 'rhex'" in r.stderr  # what the rule was read against

    r = gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "--rule", "stance >=", "-o", out,
              "--format", "json")
    clean(r)
    assert r.returncode == 1 and not out.exists()
    (d,) = json.loads(r.stdout)["diagnostics"]
    assert (d["code"], d["file"], d["line"], d["column"]) == ("G102", "--rule", 1, 10)
    assert "ends too early" in d["message"] and "number" in d["message"]


def test_a_margin_rule_needs_positions_and_all_reads_it_per_robot(write, gaitc, tmp_path):
    lib = write("lib/q.gait", QUAD_GAITS).parent
    r = gaitc("transition", "--all", lib, "--rule", "margin >= 1 cm", "-o", tmp_path / "out")
    clean(r)
    assert r.returncode == 1 and r.stderr.startswith("--rule:1:1: error[G312]"), r.stderr
    assert "robot 'quad'" in r.stderr and not (tmp_path / "out").exists()
    r = gaitc("transition", "--all", lib, "--rule", "stance >= 1", "-o", tmp_path / "out", "--jobs", "1")
    assert r.returncode == 0, r.stderr
    written = sorted((tmp_path / "out").glob("*.gait"))
    assert len(written) == 6 and all("    valid when stance >= 1\n" in p.read_text() for p in written)
    assert "rule `stance >= 1`" in (tmp_path / "out" / "SUMMARY.md").read_text()


def test_rule_from_text_is_the_languages_own_rule():
    res = gaitdsl.check(["@rhex/tripod.gait"])
    robot = res.gaits["tripod"].gait.robot
    rule, ds = rule_from_text("stance >= 3 and stance(left) >= 1 and stance(right) >= 1", robot)
    assert ds == [] and rule == robot.rule  # the same model as the robot's own `valid when`
    rule, ds = rule_from_text("not (stance < 2) or margin >= 2 cm", robot)
    assert ds == [] and rule is not None
    for text, code, column in [("stance >= 2.5", "G315", 11), ("stance(lft) >= 1", "G206", 8),
                               ("stancee >= 3", "G102", 1), ("stance >= 3 leg 7", "G102", 13),
                               ("stance >= 3 }", "G101", 13), ("(stance >= 3", "G102", 13), ("", "G102", 1)]:
        rule, ds = rule_from_text(text, robot)
        assert rule is None and ds[0].code == code, (text, ds)
        assert (ds[0].span.file, ds[0].span.line, ds[0].span.column) == ("--rule", 1, column), (text, ds[0])
    rule, ds = rule_from_text("valid when stance >= 3", robot)
    assert rule is None and "without `valid when`" in ds[0].hint
    rule, ds = rule_from_text("stance >= 3\nand stance(lft) >= 1", robot)
    assert (ds[0].span.line, ds[0].span.column) == (2, 12)


# ----------------------------------------------------------------- 6. hints when none exists

def test_no_transition_hint_on_a_robot_that_allows_pauses(gaitc, tmp_path):
    # RHex allows stance pauses; switching all left legs before any right leg within one
    # cycle keeps no `stance(left) >= 1` instant
    out = tmp_path / "t.gait"
    r = gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "--order", "1 2 3, 4 5 6", "--max-cycles", "1",
              "-o", out)
    clean(r)
    assert r.returncode == 1 and not out.exists()
    stair = ROOT / "gaits" / "rhex" / "stair.gait"
    assert r.stderr.startswith(f"@rhex/stair.gait:{line_of(stair, 'gait stair on rhex')}:6: error[G412]: "), r.stderr
    hint = hint_of(r.stderr)
    assert "--max-cycles 3" in hint and "--no-speed-match" in hint and "--order" in hint
    assert "pause" not in hint  # the robot already allows them, and --no-pause was not given
    r = gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "--order", "1 2 3, 4 5 6", "--max-cycles", "1",
              "-o", out, "--format", "json")
    assert r.returncode == 1 and not out.exists()
    (d,) = json.loads(r.stdout)["diagnostics"]
    assert d["code"] == "G412" and d["file"] == "@rhex/stair.gait" and d["hint"] == hint[len("  hint: "):]


def test_no_transition_hint_on_a_robot_that_forbids_pauses(gaitc, tmp_path):
    r = gaitc("transition", "@rise/tripod_up.gait", "@rise/tetrapod_up.gait", "--order", "1 4, 2 5, 3 6",
              "--max-cycles", "1", "-o", tmp_path / "t.gait")
    clean(r)
    assert r.returncode == 1 and "error[G412]" in r.stderr, r.stderr
    assert "a robot that allows stance pauses" in hint_of(r.stderr)
    # the near miss, when the search has one, is a note in text and in the message in JSON
    near = "  note: best near miss: " in r.stderr
    r = gaitc("transition", "@rise/tripod_up.gait", "@rise/tetrapod_up.gait", "--order", "1 4, 2 5, 3 6",
              "--max-cycles", "1", "-o", tmp_path / "t.gait", "--format", "json")
    (d,) = json.loads(r.stdout)["diagnostics"]
    assert d["code"] == "G412" and ("(best near miss: " in d["message"]) == near


def test_a_gait_that_breaks_the_rule_gets_a_rule_both_keep(gaitc, tmp_path):
    out = tmp_path / "t.gait"
    r = gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "--rule", "stance >= 4", "-o", out)
    clean(r)
    assert r.returncode == 1 and "error[G412]" in r.stderr and "breaks `stance >= 4`" in r.stderr
    hint = hint_of(r.stderr)
    assert '--rule "stance >= 3"' in hint and "by hand" in hint and "--max-cycles" not in hint
    # the suggested rule is one both keep: it gives a transition
    r = gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "--rule", "stance >= 3", "-o", out)
    assert r.returncode == 0, r.stderr


HOLD = """robot tri {
    leg 1
    leg 2
    leg 3
    leg 4
    joint knee limited(-60 deg, 60 deg)
    valid when stance >= 3
}
shape step = keyframes linear { stance 0: -10 deg stance 1: 10 deg flight 0.5: 0 deg }
gait hold on tri {
    period 1 s
    offset 0 0 1/3 2/3
    duty 1 2/3 2/3 2/3
    shape knee = step
    leg 1 shape knee = keyframes linear { stance 0: 0 deg stance 1: 0 deg }
}
gait hold2 on tri {
    period 1 s
    offset 0 0 1/3 2/3
    duty 1 2/3 2/3 2/3
    shape knee = step
    leg 1 shape knee = keyframes linear { stance 0: 10 deg stance 1: 10 deg }
}
"""


def test_a_leg_that_cannot_switch_is_told_what_it_needs(write, gaitc):
    # leg 1 stands throughout both gaits, at 0 deg in one and 10 deg in the other
    p = write("hold.gait", HOLD)
    r = gaitc("transition", p, p, "--from", "hold", "--to", "hold2", "-o", p.parent / "x.gait")
    clean(r)
    assert r.returncode == 1 and "error[G412]" in r.stderr, r.stderr
    hint = hint_of(r.stderr)
    assert "leg 1" in hint and "same stance angle" in hint and "--max-cycles" not in hint
    assert not (p.parent / "x.gait").exists()


def test_the_hint_dispatches_on_the_failure_and_the_settings(write):
    from gaitdsl.transition.run import no_transition_hint

    pauses = QUAD_GAITS.replace("valid when stance >= 2", "valid when stance >= 2\n    stance pause allowed")
    p = write("w.gait", pauses)
    res = gaitdsl.check([str(p)])
    aA, aB = res.gaits["walk"], res.gaits["crawl"]
    plain = NoTransition("no start phase keeps it")
    kw = dict(speed_match=True, max_cycles=3, allow_pause=True, order=None, rule_given=False)
    hint = no_transition_hint(plain, aA, aB, **kw)
    assert "--max-cycles 5" in hint and "--no-speed-match" in hint and "pause" not in hint
    hint = no_transition_hint(plain, aA, aB, **{**kw, "max_cycles": MAX_MAX_CYCLES, "speed_match": False})
    assert "--max-cycles" not in hint and "--no-speed-match" not in hint and "pause" not in hint
    assert "dropping --no-pause" in no_transition_hint(plain, aA, aB, **{**kw, "allow_pause": False})
    breaks = no_transition_hint(GaitBreaksRule("walk breaks it"), aA, aB, **kw)
    assert '--rule "stance >= 3"' in breaks and "by hand" in breaks and "--max-cycles" not in breaks
    # on a robot that forbids pauses the robot is suggested, and only there
    res = gaitdsl.check([str(write("f.gait", QUAD_GAITS))])
    hint = no_transition_hint(plain, res.gaits["walk"], res.gaits["crawl"], **kw)
    assert "a robot that allows stance pauses" in hint
    stuck = no_transition_hint(LegCannotSwitch("leg 1 ..."), res.gaits["walk"], res.gaits["crawl"], **kw)
    assert "--max-cycles" not in stuck
