"""Hints that must be right for the case at hand (issue 18, items 6-9): the corpus in
tests/diagnostics/ pins codes and positions; these pin what the message and hint say."""

from __future__ import annotations

import pytest

import gaitdsl

ROBOT = "robot r {\n    leg 1\n    joint hip rotary\n    joint knee limited(-45 deg, 45 deg)\n}\n"


def only(path, code):
    ds = [d for d in gaitdsl.check([str(path)]).diagnostics if d.code == code]
    assert len(ds) == 1, [(d.code, d.message) for d in gaitdsl.check([str(path)]).diagnostics]
    return ds[0]


# ----------------------------------------------------------------- 7: unknown shape kind

@pytest.mark.parametrize("decl", [
    "gait g on r {{ period 1 s offset 0 duty 0.5 shape hip = {w}(amplitude 20 deg) }}",
    "gait g on r {{ period 1 s offset 0 duty 0.5 leg 1 shape hip = {w} {{ stance 0: 0 deg }} }}",
    "shape s = {w}(amplitude 20 deg)",
])
def test_unknown_shape_kind_is_named_at_the_word(write, decl):
    line = decl.format(w="sine")
    col = line.index("sine") + 1
    f = write("s.gait", ROBOT + line + "\n")
    d = only(f, "G102")
    assert d.message == "unknown shape kind `sine`; shapes are `buehler(…)` or `keyframes …`"
    assert (d.span.line, d.span.column, d.span.end_column) == (6, col, col + 4)
    assert "keyframes cubic" in d.hint and "gait block holds" not in d.hint


def test_unknown_shape_kind_close_to_a_kind(write):
    f = write("s.gait", ROBOT + "shape s = Buehler(sweep 40 deg, center 0 deg)\n")
    d = only(f, "G102")
    assert d.message.startswith("unknown shape kind `Buehler`") and "did you mean `buehler`?" in d.hint


def test_other_syntax_errors_after_a_shape_name_are_unchanged(write):
    # a named shape followed by something that is neither `(` nor `{`: the usual message
    f = write("s.gait", ROBOT + "shape a = buehler(sweep 40 deg, center 0 deg)\n"
              "gait g on r { period 1 s offset 0 duty 0.5 shape hip = a 3 }\n")
    d = only(f, "G102")
    assert d.message.startswith("unexpected `3`")


# ----------------------------------------------------------------- 8: G307 suggests a shape the joint takes

def _pasted(hint: str, joint: str) -> list[str]:
    """The `shape JOINT = …` lines a hint offers, as written."""
    import re

    return re.findall(rf"`(shape {joint} = [^`]*)`", hint)


@pytest.mark.parametrize("duty", ["0.5", "1", "0", "0 1", "0.5 1", "0 0.5"])
def test_missing_shape_hint_is_one_the_joint_accepts(write, duty):
    robot = ("robot r {\n    leg 1\n    leg 2\n    joint hip rotary\n    joint knee limited(-10 deg, 50 deg)\n"
             "    valid when always\n}\n")
    body = f"gait g on r {{\n    period 1 s\n    offset 0\n    duty {duty}\n"
    f = write("g.gait", robot + body + "}\n")
    hints = {d.message.split("joint ")[1].split("'")[1]: d.hint
             for d in gaitdsl.check([str(f)]).diagnostics if d.code == "G307"}
    assert set(hints) == {"hip", "knee"}
    offers = {j: _pasted(h, j) for j, h in hints.items()}
    assert offers["hip"] and offers["knee"], hints
    assert not any("buehler" in o for o in offers["knee"]), hints["knee"]  # G308 refuses it
    if duty == "0.5":
        assert "buehler" in offers["hip"][0] and "keyframes" in offers["hip"][1], hints["hip"]
    else:  # a leg with duty 0 or 1: buehler() is refused there too
        assert not any("buehler" in o for o in offers["hip"]), hints["hip"]
    for hip in offers["hip"]:  # pasted as offered, each one checks
        for knee in offers["knee"]:
            f.write_text(robot + body + f"    {hip}\n    {knee}\n}}\n", encoding="utf-8")
            got = [(x.code, x.message) for x in gaitdsl.check([str(f)]).diagnostics if x.code != "G331"]
            assert got == [], (hip, knee)  # (G331: a duty-0 gait never puts a foot down, as meant here)


# ----------------------------------------------------------------- 6: G311 names the unit, or the overshoot

LIMITED = "robot r {{\n    leg 1\n    joint knee limited({lo}, {hi})\n    valid when stance >= 0\n}}\n"


def _g311(write, lo, hi, shape, duty="0.5"):
    f = write("k.gait", LIMITED.format(lo=lo, hi=hi) + "gait g on r {\n    period 1 s\n    offset 0\n"
              f"    duty {duty}\n    shape knee = {shape}\n}}\n")
    return only(f, "G311")


@pytest.mark.parametrize("interp", ["linear", "cubic"])
def test_g311_value_meant_in_degrees(write, interp):
    d = _g311(write, "-45 deg", "45 deg", f"keyframes {interp} {{ stance 0: 0 rad stance 1: 20 rad flight 1: 0 rad }}")
    assert "`stance 1: 20 rad` is outside its range [-45°, 45°]" in d.message
    assert d.hint.startswith("did you mean `stance 1: 20 deg`?") and "overshoot" not in d.hint


def test_g311_value_meant_in_radians(write):
    d = _g311(write, "10 deg", "60 deg", "keyframes linear { stance 0: 0.5 deg flight 0: 0.5 deg }")
    assert d.hint.startswith("did you mean `stance 0: 0.5 rad`, `flight 0: 0.5 rad`?")


def test_g311_value_out_in_either_unit(write):
    d = _g311(write, "-45 deg", "45 deg", "keyframes linear { stance 0: 0 deg stance 1: 90 deg flight 1: 0 deg }")
    assert "`stance 1: 90 deg` is outside" in d.message
    assert "did you mean" not in d.hint and "overshoot" not in d.hint and "[-45°, 45°]" in d.hint


def test_g311_unused_part_is_not_checked(write):
    # duty 1: flight keyframes are never played, so an out-of-range one is no G311
    f = write("k.gait", LIMITED.format(lo="-45 deg", hi="45 deg") + "gait g on r {\n    period 1 s\n    offset 0\n"
              "    duty 1\n"
              "    shape knee = keyframes linear { stance 0: 0 deg stance 0.5: 10 deg flight 0.5: 90 deg }\n}\n")
    assert [d.code for d in gaitdsl.check([str(f)]).errors] == []


def test_g311_cubic_overshoot_keeps_its_hint(write):
    d = _g311(write, "-1 rad", "1 rad",
              "keyframes cubic { stance 0: 0 deg stance 0.2: 55 deg stance 0.4: 55 deg flight 0: 0 deg }")
    assert "moves over" in d.message and "cubic keyframes can overshoot" in d.hint


# ----------------------------------------------------------------- 9: imports

def test_g201_bundled_path_lists_the_library_and_suggests_the_file(write):
    f = write("a.gait", 'import "@rhex/rhex"\nimport "@rhex/tripd.gait"\nrobot r { leg 1 }\n')
    d1, d2 = [d for d in gaitdsl.check([str(f)]).diagnostics if d.code == "G201"]
    assert d1.hint.startswith('did you mean `import "@rhex/rhex.gait"`?')
    assert "@rhex has rhex.gait, " in d1.hint and "walks.gait" in d1.hint and "relative to the importing" not in d1.hint
    assert d2.hint.startswith('did you mean `import "@rhex/tripod.gait"`?')


def test_g201_relative_path_without_extension(write):
    write("robot.gait", "robot r { leg 1 }\n")
    f = write("a.gait", 'import "robot"\nimport "nothing.gait"\n')
    d1, d2 = [d for d in gaitdsl.check([str(f)]).diagnostics if d.code == "G201"]
    assert d1.hint.startswith('did you mean `import "robot.gait"`?')
    assert "relative to the importing file" in d2.hint


def test_g106_bundled_folder_lists_its_files(write):
    f = write("a.gait", 'import "@rhex"\nrobot r { leg 1 }\n')
    [d] = [d for d in gaitdsl.check([str(f)]).diagnostics if d.code == "G106"]
    assert d.hint.startswith('import one file of the library, e.g. `import "@rhex/rhex.gait"`')
    assert "tripod.gait" in d.hint


def test_g204_robot_of_a_bundled_library(write):
    f = write("a.gait", "gait g on rhex { period 1 s offset 0 duty 1 }\n")
    d = only(f, "G204")
    assert d.hint.endswith('add `import "@rhex/rhex.gait"`')
    # pasted as offered, the import resolves the robot
    f.write_text('import "@rhex/rhex.gait"\n' + f.read_text(encoding="utf-8"), encoding="utf-8")
    assert "G204" not in [d.code for d in gaitdsl.check([str(f)]).diagnostics]


def test_g204_robot_of_a_file_next_to_this_one(write):
    write("robots.gait", "# robot decoy { leg 1 }\nrobot quad { leg 1 }\n")
    f = write("walk.gait", "gait g on quad { period 1 s offset 0 duty 1 }\n"
                           "gait h on decoy { period 1 s offset 0 duty 1 }\n")
    res = gaitdsl.check([str(f)])
    d1, d2 = [d for d in res.diagnostics if d.code == "G204"]
    assert d1.hint.endswith('add `import "robots.gait"`')
    assert "robots.gait" not in d2.hint and "robot decoy {" in d2.hint  # a comment declares nothing


def test_g204_unknown_robot_with_nothing_to_suggest(write):
    f = write("walk.gait", "gait g on strider { period 1 s offset 0 duty 1 }\n")
    assert "declare it (`robot strider { leg 1 … }`)" in only(f, "G204").hint


def test_g204_unknown_robot_a_bundled_library_declares(write):
    f = write("walk.gait", "gait g on quad { period 1 s offset 0 duty 1 }\n")
    assert only(f, "G204").hint == 'the bundled library declares it in @quad/quad.gait: add `import "@quad/quad.gait"`'
