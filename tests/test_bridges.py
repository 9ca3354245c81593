"""OCS2 / legged_control gait files: the INFO reader, import, export and their round trip.

Every fixture in tests/data/ocs2/ is gaitc's own. `bad_*.info` files say in their first line
which located error they must give (`; expect: CODE line L col C`).
"""

from __future__ import annotations

import re
from fractions import Fraction
from pathlib import Path

import pytest
from conftest import run_gaitc

import gaitdsl
from gaitdsl.bridges import ocs2
from gaitdsl.bridges.info import InfoError, parse_info, read_info
from gaitdsl.codes import CODES
from gaitdsl.parse import keywords

DATA = Path(__file__).resolve().parent / "data" / "ocs2"
EXPECT = re.compile(r"; expect: (G\d{3}) line (\d+) col (\d+)")


def imported(name: str) -> ocs2.Imported:
    return ocs2.read_gaits(read_info(DATA / name), keywords())


def schedule_of_analysis(a) -> list[tuple[Fraction, Fraction, int]]:
    """A gait analysis's exact stance intervals, as (start, end, OCS2 contact mask)."""
    to_ocs2 = [ocs2.OCS2_LEGS.index(leg.id.upper()) for leg in a.robot.legs]
    return [(iv.start, iv.end, sum(1 << j for i, j in enumerate(to_ocs2) if iv.mask >> i & 1))
            for iv in a.stance.intervals]


def import_cli(info: Path, out: Path, *extra: str):
    return run_gaitc("import", "ocs2", info, "-o", out, *extra)


# ----------------------------------------------------------------- OCS2's conventions

def test_mode_names_and_numbers_follow_ocs2():
    # MotionPhaseDefinition.h: ModeNumber = 8·LF + 4·RF + 2·LH + RH, names in LF RF LH RH order
    expected = {"FLY": 0, "RH": 1, "LH": 2, "LH_RH": 3, "RF": 4, "RF_RH": 5, "RF_LH": 6, "RF_LH_RH": 7, "LF": 8,
                "LF_RH": 9, "LF_LH": 10, "LF_LH_RH": 11, "LF_RF": 12, "LF_RF_RH": 13, "LF_RF_LH": 14, "STANCE": 15}
    assert {name: ocs2.mode_number(mask) for name, mask in ocs2.MODES.items()} == expected
    for name, mask in ocs2.MODES.items():
        assert ocs2.mode_name(mask) == name
        legs = {leg for i, leg in enumerate(ocs2.OCS2_LEGS) if mask >> i & 1}
        assert legs == ({"LF", "RF", "LH", "RH"} if name == "STANCE" else set() if name == "FLY"
                        else set(name.split("_")))
    assert "LF_RF_LH_RH" not in ocs2.MODES and "RH_LF" not in ocs2.MODES


def test_times_are_read_exactly_from_their_decimal_text():
    assert ocs2.parse_time("0.35") == Fraction(35, 100)
    assert ocs2.parse_time("1.125") == Fraction(9, 8)
    assert ocs2.parse_time(".25") == Fraction(1, 4) and ocs2.parse_time("5.") == 5
    assert ocs2.parse_time("5e-1") == Fraction(1, 2) and ocs2.parse_time("+2.5E+1") == 25
    for bad in ("0.3s", "", "1,5", "nan", "inf", "0x10", "1e99999", "- 1"):
        assert ocs2.parse_time(bad) is None, bad


def test_decimal_text_is_exact_or_none():
    assert ocs2.decimal(Fraction(7, 10)) == "0.7"
    assert ocs2.decimal(Fraction(9, 8)) == "1.125"
    assert ocs2.decimal(Fraction(3)) == "3"
    assert ocs2.decimal(Fraction(1, 3)) is None
    assert ocs2.gait_number(Fraction(7, 54)) == "7/54"


# ----------------------------------------------------------------- the INFO reader

def test_info_reader_keeps_every_location():
    text = 'list\n{\n  [0] trot   ; comment\n  [1] "a b"\n}\ntrot { modeSequence { [0] LF_RH } }\n'
    f = parse_info(text, "g.info")
    lst, trot = f.root.children
    assert (lst.key, lst.key_span.line, lst.key_span.column) == ("list", 1, 1)
    a, b = lst.children
    assert (a.key, a.value, a.key_span.column) == ("[0]", "trot", 3)
    assert (a.value_span.column, a.value_span.end_column) == (7, 11)
    assert (b.value, b.value_span.column, b.value_span.end_column) == ("a b", 7, 12)
    assert trot.children[0].children[0].value == "LF_RH"
    assert (trot.children[0].children[0].value_span.line, trot.children[0].children[0].value_span.column) == (6, 27)


def test_info_reader_as_boost_reads_it():
    # a `{` after a value opens the value's key; escapes in words; a continued quoted value
    f = parse_info('a 1 {\n b x\\ty\n}\nc "one" \\\n  "two"\n')
    a, c = f.root.children
    assert (a.value, a.children[0].value) == ("1", "x\ty")
    assert c.value == "onetwo"


def test_include_reads_the_other_file_in_place(tmp_path):
    res = imported("include_main.info")
    assert [g.name for g in res.gaits] == ["trot"] and not res.diagnostics
    assert res.gaits[0].span.file.endswith("include_part.info")
    (tmp_path / "self.info").write_text('#include "self.info"\n', encoding="utf-8")
    with pytest.raises(InfoError) as e:
        read_info(tmp_path / "self.info")
    assert e.value.diagnostic.code == "G601" and "nested" in e.value.diagnostic.message


# ----------------------------------------------------------------- import

def test_import_gives_exact_phases_and_windows():
    res = imported("quad_gaits.info")
    assert not res.diagnostics
    g = {x.name: x for x in res.gaits}
    assert list(g) == ["crawl", "trot", "bound", "pronk", "gallop", "late_start"]
    assert g["trot"].period == Fraction(1, 2)
    # trot: LF_RH [0, 0.4), STANCE [0.4, 0.5), RF_LH [0.5, 0.9), STANCE [0.9, 1): LF is down on [0.9, 0.5) mod 1
    lf, rf, lh, rh = g["trot"].windows
    assert lf == ((Fraction(9, 10), Fraction(1, 2)),) and rh == lf
    assert rf == ((Fraction(2, 5), Fraction(1)),) and lh == rf
    # the cycle of late_start is [1.5, 2.1): phases from t0, period tn - t0
    assert g["late_start"].period == Fraction(3, 5) and g["late_start"].start == Fraction(3, 2)
    assert g["late_start"].windows[0] == ((Fraction(0), Fraction(1, 2)),)
    assert g["pronk"].windows == (((Fraction(0), Fraction(3, 8)),),) * 4


def test_import_then_check_gives_the_mode_sequence_exactly(tmp_path):
    out = tmp_path / "quad.gait"
    p = import_cli(DATA / "quad_gaits.info", out)
    assert p.returncode == 0, p.stderr
    assert "no --robot" in p.stderr and "quadruped" in p.stderr
    res = gaitdsl.check([str(out)])
    assert not res.diagnostics
    modes = {g.name: g for g in imported("quad_gaits.info").gaits}
    assert list(res.gaits) == list(modes)
    for name, a in res.gaits.items():
        assert schedule_of_analysis(a) == modes[name].contact_schedule(), name
        assert a.gait.period == modes[name].period
    text = out.read_text(encoding="utf-8")
    assert f"# {DATA / 'quad_gaits.info'}:" in text and "OCS2 gait `gallop`" in text


def test_import_onto_a_robot_matches_legs_by_id(tmp_path):
    robot = tmp_path / "robots" / "dog.gait"
    robot.parent.mkdir()
    robot.write_text("robot dog {\n    leg rh at (-0.3, -0.1) m\n    leg lf at (0.3, 0.1) m\n"
                     "    leg lh at (-0.3, 0.1) m\n    leg rf at (0.3, -0.1) m\n    valid when stance >= 2\n}\n",
                     encoding="utf-8")
    out = tmp_path / "out" / "crawl.gait"
    out.parent.mkdir()
    p = import_cli(DATA / "quad_gaits.info", out, "--robot", robot)
    assert p.returncode == 0, p.stderr
    assert "no --robot" not in p.stderr
    text = out.read_text(encoding="utf-8")
    assert 'import "../robots/dog.gait"' in text and "robot " not in text.replace("the robot", "")
    res = gaitdsl.check([str(out)])
    modes = {g.name: g for g in imported("quad_gaits.info").gaits}
    for name, a in res.gaits.items():
        assert a.robot.name == "dog"
        assert schedule_of_analysis(a) == modes[name].contact_schedule(), name
    # the robot's rule judges them: the crawl keeps three feet down, the bound has flights
    assert res.gaits["crawl"].stance.valid and not res.gaits["bound"].stance.valid


@pytest.mark.parametrize("robot,code", [
    ("robot r {\n    leg LF\n    leg RF\n    leg LH\n    leg RH\n    joint hip rotary\n}\n", "G615"),
    ("robot r {\n    leg fl\n    leg fr\n    leg hl\n    leg hr\n}\n", "G614"),
    ("robot r {\n    leg LF\n    leg RF\n    leg LH\n}\n", "G614"),
])
def test_a_robot_that_does_not_fit_is_a_located_error(tmp_path, robot, code):
    (tmp_path / "r.gait").write_text(robot, encoding="utf-8")
    p = import_cli(DATA / "quad_gaits.info", tmp_path / "o.gait", "--robot", tmp_path / "r.gait")
    assert p.returncode == 1
    assert re.search(rf"r\.gait:1:7: error\[{code}\]", p.stderr), p.stderr
    assert not (tmp_path / "o.gait").exists()


def test_duplicate_indices_take_the_first_with_located_warnings(tmp_path):
    res = imported("duplicates.info")
    assert not res.errors
    got = {(d.code, d.span.line, d.span.column) for d in res.diagnostics}
    assert got == {("G611", 6, 3),    # list [1] again
                   ("G611", 7, 7),    # hop listed twice (list [2])
                   ("G611", 16, 5),   # hop.modeSequence [1] again
                   ("G611", 25, 5),   # hop.switchingTimes [2] again
                   ("G611", 37, 1)}   # a second `twin` block
    assert all(d.severity == "warning" for d in res.diagnostics)
    g = {x.name: x for x in res.gaits}
    assert list(g) == ["hop", "twin"]
    assert [m.name for m in g["hop"].modes] == ["LF_RH", "FLY", "RF_LH", "FLY"]
    assert g["hop"].times == ("0.0", "0.2", "0.25", "0.45", "0.5")
    assert [m.name for m in g["twin"].modes] == ["STANCE"] and g["twin"].period == 1
    p = import_cli(DATA / "duplicates.info", tmp_path / "d.gait")
    assert p.returncode == 0 and p.stderr.count("warning[G611]") == 5
    assert "duplicates.info:16:5: warning[G611]: duplicate index [1] in hop.modeSequence" in p.stderr


def test_entries_after_a_gap_are_never_read():
    res = imported("gap.info")
    assert [(d.code, d.span.line, d.span.column) for d in res.diagnostics] == [("G612", 4, 48), ("G612", 5, 47)]
    assert [m.name for m in res.gaits[0].modes] == ["LF_RF_LH", "RF_LH_RH"]


def test_keyword_names_are_renamed_with_a_warning():
    f = parse_info("list { [0] stance [1] trot-2 [2] stance_gait }\n"
                   "stance { modeSequence { [0] STANCE } switchingTimes { [0] 0 [1] 1 } }\n"
                   "trot-2 { modeSequence { [0] STANCE } switchingTimes { [0] 0 [1] 1 } }\n"
                   "stance_gait { modeSequence { [0] FLY } switchingTimes { [0] 0 [1] 1 } }\n", "k.info")
    res = ocs2.read_gaits(f, keywords())
    assert [g.name for g in res.gaits] == ["stance_gait", "trot_2", "stance_gait_gait"]
    assert [d.code for d in res.diagnostics] == ["G613", "G613", "G613"]


MALFORMED = sorted(DATA.glob("bad_*.info"))


@pytest.mark.parametrize("path", MALFORMED, ids=lambda p: p.stem)
def test_malformed_file_is_a_located_error(path, tmp_path):
    m = EXPECT.match(path.read_text(encoding="utf-8"))
    assert m, f"{path.name}: first line must say `; expect: CODE line L col C`"
    code, line, col = m.group(1), int(m.group(2)), int(m.group(3))
    out = tmp_path / "out.gait"
    p = import_cli(path, out)
    assert p.returncode == 1, p.stderr
    assert f"{path.name}:{line}:{col}: error[{code}]" in p.stderr, p.stderr
    assert "^" in p.stderr and "hint:" in p.stderr and "Traceback" not in p.stderr
    assert not out.exists()


def test_malformed_cases_cover_the_brief():
    assert {EXPECT.match(p.read_text(encoding="utf-8")).group(1) for p in MALFORMED} >= {
        "G601", "G602", "G603", "G604", "G605", "G606", "G607", "G608", "G609", "G610"}


def test_unknown_mode_hint_suggests_ocs2s_spelling(tmp_path):
    p = import_cli(DATA / "bad_mode.info", tmp_path / "o.gait")
    assert "hint: write `RF_LH`" in p.stderr and "as FLY" in p.stderr


def test_import_usage_errors(tmp_path):
    assert import_cli(tmp_path / "missing.info", tmp_path / "o.gait").returncode == 2
    assert import_cli(DATA / "quad_gaits.info", tmp_path).returncode == 2  # -o is a folder
    p = run_gaitc("import", "ocs2", DATA / "quad_gaits.info")
    assert p.returncode == 2  # -o is required


# ----------------------------------------------------------------- several windows per leg

def test_legs_with_several_windows_are_written_as_stance_windows():
    res = imported("skip.info")
    g = {x.name: x for x in res.gaits}
    half, w = Fraction(1, 2), g["double_trot"].windows
    assert w[0] == ((0, Fraction(1, 5)), (Fraction(1, 4), Fraction(9, 20)))
    assert w[1] == ((half, Fraction(7, 10)), (Fraction(3, 4), Fraction(19, 20)))
    assert w[3] == w[0] and w[2] == w[1]
    # `wrap`: LF is down on [0.4, 1) and [0, 0.1): one window across the cycle's end
    assert g["wrap"].windows[0] == ((Fraction(2, 5), Fraction(1, 10)),)
    text = ocs2.gait_source(res.gaits, "skip.info", "quadruped", {leg: leg for leg in ocs2.OCS2_LEGS}, [])
    assert ("gait double_trot on quadruped {\n"
            "    period 1 s\n"
            "    leg LF stance 0 -> 0.2, 0.25 -> 0.45\n"
            "    leg RF stance 0.5 -> 0.7, 0.75 -> 0.95\n"
            "    leg LH stance 0.5 -> 0.7, 0.75 -> 0.95\n"
            "    leg RH stance 0 -> 0.2, 0.25 -> 0.45\n"
            "}\n") in text
    assert ("gait wrap on quadruped {\n"
            "    period 1 s\n"
            "    offset 0.4 0 0 0\n"
            "    duty 0.7 1 1 0.7\n"
            "}\n") in text


def test_mixed_legs_are_written_one_leg_at_a_time():
    f = parse_info("list { [0] m }\nm { modeSequence { [0] STANCE [1] RF_LH_RH [2] STANCE [3] RF_LH_RH }\n"
                   "switchingTimes { [0] 0 [1] 0.1 [2] 0.3 [3] 0.6 [4] 0.8 } }\n")
    res = ocs2.read_gaits(f)
    text = ocs2.gait_source(res.gaits, "m.info", "q", {"RH": "rh", "LF": "lf", "RF": "rf", "LH": "lh"}, [])
    assert ("    leg rh offset 0\n    leg rh duty 1\n"
            "    leg lf stance 0 -> 0.125, 0.375 -> 0.75\n"
            "    leg rf offset 0\n    leg rf duty 1\n"
            "    leg lh offset 0\n    leg lh duty 1\n") in text


# ----------------------------------------------------------------- export

def test_export_of_quadruped_gaits(tmp_path):
    out = tmp_path / "out"
    p = run_gaitc("compile", DATA / "dog.gait", "-f", "ocs2", "-o", out)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == f"wrote {out / 'gait.info'}"
    res = gaitdsl.check([str(DATA / "dog.gait")])
    back = ocs2.read_gaits(read_info(out / "gait.info"))
    assert not back.diagnostics
    assert [g.name for g in back.gaits] == list(res.gaits)
    for g in back.gaits:
        a = res.gaits[g.name]
        assert g.start == 0 and g.period == a.gait.period
        assert g.contact_schedule() == schedule_of_analysis(a)
    text = (out / "gait.info").read_text(encoding="utf-8")
    # dog's legs are in the order lf lh rf rh: the walk's first mode names OCS2's legs in OCS2's order
    assert "walk\n{\n  modeSequence\n  {\n    [0] LF_RF_LH\n" in text
    assert "transitions" not in text


def test_import_export_import_gives_the_same_contact_schedules(tmp_path):
    first = imported("quad_gaits.info")
    src = tmp_path / "quad.gait"
    assert import_cli(DATA / "quad_gaits.info", src).returncode == 0
    p = run_gaitc("compile", src, "-f", "ocs2", "-o", tmp_path / "exp")
    assert p.returncode == 0, p.stderr
    again = ocs2.read_gaits(read_info(tmp_path / "exp" / "gait.info"))
    assert not again.diagnostics
    assert [(g.name, g.period, g.contact_schedule()) for g in again.gaits] == \
           [(g.name, g.period, g.contact_schedule()) for g in first.gaits]


def test_export_of_a_transition_is_a_mode_schedule(tmp_path):
    out = tmp_path / "out"
    p = run_gaitc("compile", DATA / "walk_to_bound.gait", "-f", "ocs2", "-o", out)
    assert p.returncode == 0, p.stderr
    assert "warning[G617]" in p.stderr  # its times are multiples of 1/120000 s
    res = gaitdsl.check([str(DATA / "walk_to_bound.gait")])
    ta = res.transitions["walk_to_bound"]
    f = read_info(out / "gait.info")
    assert [c.value for c in f.root.first("transitions").children] == ["walk_to_bound"]
    assert f.root.first("list").children == []
    block = f.root.first("walk_to_bound")
    modes = [c.value for c in block.first("modeSequence").children]
    events = [Fraction(c.value) for c in block.first("eventTimes").children]
    to_ocs2 = [ocs2.OCS2_LEGS.index(leg.id.upper()) for leg in ta.robot.legs]
    assert modes == [ocs2.mode_name(sum(1 << j for i, j in enumerate(to_ocs2) if iv.mask >> i & 1))
                     for iv in ta.stance.intervals]
    assert len(modes) == len(events) + 1 >= 2
    ns = Fraction(1, 10**9)
    for t, iv in zip(events, ta.stance.intervals[1:], strict=True):
        assert abs(t - iv.start) <= ns / 2
    assert abs(Fraction(block.first("duration").value) - ta.duration) <= ns / 2


def test_export_refuses_legs_ocs2_cannot_name(tmp_path):
    p = run_gaitc("compile", "@rhex/tripod.gait", "-f", "ocs2", "-o", tmp_path / "o")
    assert p.returncode == 1
    assert re.search(r"rhex\.gait:\d+:7: error\[G616\]: gait `\w+` is on robot `rhex`, whose legs \(1 2 3 4 5 6\)",
                     p.stderr), p.stderr
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())


def test_export_rounds_times_that_do_not_terminate(tmp_path):
    (tmp_path / "w.gait").write_text(
        'import "' + (DATA / "dog.gait").as_posix() + '"\n'
        "gait third on dog {\n    period 1 s\n    offset 0 1/3 2/3 0\n    duty 0.5\n    valid when always\n}\n",
        encoding="utf-8")
    p = run_gaitc("compile", tmp_path / "w.gait", "-f", "ocs2", "-o", tmp_path / "o")
    assert p.returncode == 0, p.stderr
    assert re.search(r"w\.gait:2:6: warning\[G617\]: 4 of the 7 times of gait `third`", p.stderr), p.stderr
    text = (tmp_path / "o" / "gait.info").read_text(encoding="utf-8")
    assert "[1] 0.166666667\n" in text and "[2] 0.333333333\n" in text


def test_export_with_table_formats_writes_both(tmp_path):
    p = run_gaitc("compile", DATA / "dog.gait", "-f", "ocs2", "-f", "csv", "-o", tmp_path)
    assert p.returncode == 0, p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == ["bound.csv", "gait.info", "pace.csv", "trot.csv",
                                                           "walk.csv"]


# ----------------------------------------------------------------- the registry

def test_every_bridge_code_is_exercised_here():
    text = Path(__file__).read_text(encoding="utf-8") + "".join(p.read_text(encoding="utf-8") for p in MALFORMED)
    for code in (c for c in CODES if c.startswith("G6")):
        assert code in text, f"{code} has no test"


def test_export_refuses_times_that_rounding_would_reorder(tmp_path):
    (tmp_path / "w.gait").write_text(
        'import "' + (DATA / "dog.gait").as_posix() + '"\n'
        "gait close on dog {\n    period 1 s\n    offset 0\n    duty 1/3 0.3333333332 0.5 0.5\n"
        "    valid when always\n}\n", encoding="utf-8")
    p = run_gaitc("compile", tmp_path / "w.gait", "-f", "ocs2", "-o", tmp_path / "o")
    assert p.returncode == 1
    assert re.search(r"w\.gait:2:6: error\[G618\]: times 0\.3333333332 s and 1/3 s", p.stderr) or \
        re.search(r"w\.gait:2:6: error\[G618\]: times 833333333/2500000000 s and 1/3 s", p.stderr), p.stderr
    assert not (tmp_path / "o" / "gait.info").exists()


# ----------------------------------------------------------------- CHAMP

def test_champ_trot_is_exact_and_checks_as_libchamps_phase_generator(tmp_path):
    from gaitdsl.bridges import champ

    res = champ.read_champ(DATA / "champ_gait.yaml")
    assert not res.diagnostics
    (g,) = res.gaits
    # stance 0.35 s + libchamp's fixed 0.25 s swing: stride 0.6 s, LF/RH then RF/LH half a stride later
    assert g.period == Fraction(3, 5)
    d = Fraction(7, 12)
    half = ((Fraction(1, 2), d - Fraction(1, 2)),)
    assert g.windows == (((0, d),), half, half, ((0, d),))
    out = tmp_path / "champ.gait"
    p = run_gaitc("import", "champ", DATA / "champ_gait.yaml", "-o", out)
    assert p.returncode == 0, p.stderr
    a = gaitdsl.check([str(out)]).gaits["trot"]
    assert schedule_of_analysis(a) == g.contact_schedule() == [
        (0, Fraction(1, 12), 0b1111), (Fraction(1, 12), Fraction(1, 2), 0b1001),
        (Fraction(1, 2), Fraction(7, 12), 0b1111), (Fraction(7, 12), 1, 0b0110)]
    assert "champ_gait.yaml:4: CHAMP gait parameters, stance_duration 0.35 s" in out.read_text(encoding="utf-8")


@pytest.mark.parametrize("text,code,line,col", [
    ("swing_height : 0.05\nstance_duration  0.35\n", "G619", 2, 1),
    ("swing_height : 0.05\n", "G620", 1, 1),
    ("stance_duration : -0.2\n", "G620", 1, 19),
    ("stance_duration : fast\n", "G620", 1, 19),
])
def test_champ_malformed_is_located(tmp_path, text, code, line, col):
    (tmp_path / "g.yaml").write_text(text, encoding="utf-8")
    p = run_gaitc("import", "champ", tmp_path / "g.yaml", "-o", tmp_path / "o.gait")
    assert p.returncode == 1
    assert f"g.yaml:{line}:{col}: error[{code}]" in p.stderr, p.stderr
    assert p.stderr.count("error[") == 1 and not (tmp_path / "o.gait").exists()


def test_champ_duplicate_key_keeps_the_last(tmp_path):
    from gaitdsl.bridges import champ

    (tmp_path / "g.yaml").write_text("stance_duration: 0.25\nstance_duration: 0.75\n", encoding="utf-8")
    res = champ.read_champ(tmp_path / "g.yaml")
    assert [(d.code, d.span.line, d.span.column) for d in res.diagnostics] == [("G621", 1, 1)]
    assert res.gaits[0].period == 1


# ----------------------------------------------------------------- Syropod

def test_syropod_gaits_are_exact_in_control_ticks(tmp_path):
    from gaitdsl.bridges import syropod

    res = syropod.read_syropod(DATA / "syropod_gait.yaml")
    assert not res.diagnostics
    tri, ripple = res.gaits
    # tri: base 4, 1/(1 Hz · 0.02 s · 2/4) = 100 ticks -> 25 per unit, odd -> 26: 104 ticks
    assert tri.period == Fraction(104) * Fraction(1, 50)
    quarter, three = Fraction(1, 4), Fraction(3, 4)
    assert [w[0][0] for w in tri.windows] == [three, quarter, three, quarter, three, quarter]
    # ripple: stance_end = int(5 · 0.5) = 2 units, swing ends at 3 units of 6; offsets 0, 2, 4, 1, 3, 5 units
    assert ripple.period == 6
    assert [w[0][0] for w in ripple.windows] == [Fraction(1, 2), Fraction(1, 6), Fraction(5, 6), Fraction(1, 3),
                                                 Fraction(0), Fraction(2, 3)]
    assert all(w[0][1] == (w[0][0] + Fraction(5, 6)) % 1 for w in ripple.windows)
    out = tmp_path / "s.gait"
    p = run_gaitc("import", "syropod", DATA / "syropod_gait.yaml", "-o", out, "--step-frequency", "0.8")
    assert p.returncode == 0, p.stderr
    chk = gaitdsl.check([str(out)])
    assert not chk.diagnostics
    # at 0.8 Hz: 1.25 / 0.02 / 0.5 = 125 ticks, 31.25 per unit -> 31, odd -> 32: 128 ticks = 2.56 s
    assert chk.gaits["tri"].gait.period == Fraction(256, 100)
    for g in syropod.read_syropod(DATA / "syropod_gait.yaml", "0.8").gaits:
        a = chk.gaits[g.name]
        assert [(iv.start, iv.end, iv.mask) for iv in a.stance.intervals] == g.contact_schedule()


@pytest.mark.parametrize("text,code,line,col", [
    ("g:\n  stance_phase 2\n", "G622", 2, 3),
    ("g:\n  stance_phase: 2.5\n  swing_phase: 1\n  phase_offset: 1\n"
     "  offset_multiplier: {AR: 0, BR: 1, CR: 0, CL: 1, BL: 0, AL: 1}\n", "G623", 2, 17),
    ("g:\n  stance_phase: 2\n  swing_phase: 1\n  phase_offset: 1\n"
     "  offset_multiplier: {AR: 0, BR: 1, CR: 0, CL: 1, BL: 0}\n", "G623", 5, 3),
    ("g:\n  stance_phase: 2\n  swing_phase: 1\n  phase_offset: 1\n"
     "  offset_multiplier: {AR: 0, BR: 1, CR: 0, CL: 1, BL: 0, AL: 1, XX: 2}\n", "G623", 5, 65),
    ("g:\n  stance_phase: 2\n", "G623", 1, 1),
])
def test_syropod_malformed_is_located(tmp_path, text, code, line, col):
    (tmp_path / "g.yaml").write_text(text, encoding="utf-8")
    p = run_gaitc("import", "syropod", tmp_path / "g.yaml", "-o", tmp_path / "o.gait")
    assert p.returncode == 1
    assert f"g.yaml:{line}:{col}: error[{code}]" in p.stderr, p.stderr
    assert not (tmp_path / "o.gait").exists()


def test_syropod_onto_a_hexapod_robot(tmp_path):
    (tmp_path / "hex.gait").write_text("robot hex {\n" + "".join(f"    leg {leg.lower()}\n" for leg in
                                                                   ("AL", "BL", "CL", "AR", "BR", "CR"))
                                       + "    valid when stance >= 3\n}\n", encoding="utf-8")
    out = tmp_path / "s.gait"
    p = run_gaitc("import", "syropod", DATA / "syropod_gait.yaml", "-o", out, "--robot", tmp_path / "hex.gait")
    assert p.returncode == 0, p.stderr
    res = gaitdsl.check([str(out)])
    assert not res.errors and res.gaits["tri"].robot.name == "hex"
    # legs matched by id: al bl cl ar br cr take AL BL CL AR BR CR's offsets
    assert res.gaits["tri"].gait.offsets == (Fraction(1, 4), Fraction(3, 4)) * 3
    p = run_gaitc("import", "syropod", DATA / "syropod_gait.yaml", "-o", out, "--robot", DATA / "dog.gait")
    assert p.returncode == 1 and "error[G614]" in p.stderr and "AR BR CR CL BL AL" in p.stderr


def test_a_byte_order_mark_is_part_of_the_first_key_as_in_boost():
    f = parse_info("\ufefflist { [0] t }\nt { modeSequence { [0] STANCE } switchingTimes { [0] 0 [1] 1 } }\n")
    res = ocs2.read_gaits(f)
    assert [d.code for d in res.diagnostics] == ["G604"] and "byte-order mark" in res.diagnostics[0].hint


def test_several_windows_check_end_to_end_once_the_language_has_them(tmp_path):
    out = tmp_path / "skip.gait"
    p = import_cli(DATA / "skip.info", out)
    assert p.returncode == 0, p.stderr
    res = gaitdsl.check([str(out)])
    if any(d.code == "G102" and "stance" in d.message for d in res.errors):
        pytest.skip("`leg ID stance A -> B, …` is not in this branch's language yet (issue 14, part 1)")
    assert not res.errors, res.errors
    modes = {g.name: g for g in imported("skip.info").gaits}
    for name, a in res.gaits.items():
        assert schedule_of_analysis(a) == modes[name].contact_schedule(), name
    # and back: export, re-import, the same schedules
    assert run_gaitc("compile", out, "-f", "ocs2", "-o", tmp_path / "exp").returncode == 0
    again = ocs2.read_gaits(read_info(tmp_path / "exp" / "gait.info"))
    assert [(g.name, g.period, g.contact_schedule()) for g in again.gaits] == \
           [(g.name, g.period, g.contact_schedule()) for g in modes.values()]
