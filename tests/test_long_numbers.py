"""Issue 19: exact numbers of any length in the files gaitc writes, `--order` with ticks beyond
a float, and whether each searched transition is the proven optimum (`Found.proven_optimal`)."""

from __future__ import annotations

import json
import math
import re
from fractions import Fraction as F
from pathlib import Path

import pytest
from conftest import ROOT

import gaitdsl
from gaitdsl.errors import GaitError
from gaitdsl.parse import MAX_DIGITS, MAX_WHOLE_DIGITS, parse_text
from gaitdsl.transition import exact_text, matched_period
from gaitdsl.transition import source as source_module
from gaitdsl.transition.source import UnwritableNumber

DATA = Path(__file__).parent / "data" / "long_numbers"
TRACEBACK = re.compile(r"Traceback \(most recent call last\)|^\s+File \".*\", line \d+", re.MULTILINE)
LOCATED = re.compile(r"^\S+\.gait:\d+:\d+: error\[G\d{3}\]", re.MULTILINE)

QUAD = """robot quad {
    leg 1
    leg 2
    leg 3
    leg 4
    valid when stance >= 2
}
gait walk on quad { period 1 s offset 0 0.25 0.5 0.75 duty 0.75 stride 0.1 m }
gait crawl on quad { period 1.2 s offset 0 0.5 0.25 0.75 duty 0.8 stride 0.1 m }
"""


def clean(r) -> None:
    """No traceback, no internal error (exit 3)."""
    assert not TRACEBACK.search(r.stderr + r.stdout), r.stderr
    assert "internal error" not in r.stderr and r.returncode != 3, r.stderr[-3000:]


def longest_digits(text: str) -> int:
    return max(len(m) for m in re.findall(r"\d+", text))


def numbers_of(path: Path) -> list[str]:
    """Every number literal in a generated transition's body (comments dropped)."""
    body = "\n".join(line.split("#")[0] for line in path.read_text().splitlines())
    return re.findall(r"[+-]?\d[\d./]*", body.split("{", 1)[1])


# ----------------------------------------------------------------- the writer and the parser

def _roundtrip(x: F, tick: bool) -> F:
    """Write x with exact_text where gaitc writes it, and read it back with the parser."""
    text = exact_text(x, tick=tick)
    where = f"end {text} s" if tick else f"target period {text} s"
    src = f"transition t on r {{\n    from a at 0\n    to b at 0\n    {where}\n}}\n"
    decl = parse_text(src).decls[0]
    values = (decl.end if tick else decl.target_period)[0][0]
    return values.nums[0].value


@pytest.mark.parametrize("x", [
    F(1, 8), F(7), F(0), F(1, 3), F(-3, 2),
    F(3) ** 150 / F(10) ** 70,  # a finite decimal of 72 digits: written as a fraction
    F(15, 10 ** 81),  # 1.5e-80, a decimal of 81 digits: a fraction
    F(10 ** 3999 + 1, 4 * 10 ** 3999),  # a fraction of two 4000-digit whole numbers
    F(12345678901234567890123456789, 10 ** 28),  # a 29-digit decimal stays a decimal
])
def test_exact_text_parses_back_exactly(x):
    for tick in (False, True):
        assert _roundtrip(x, tick) == x
    text = exact_text(x)
    if "." in text:
        assert sum(ch.isdigit() for ch in text) <= MAX_DIGITS


def test_exact_text_keeps_short_decimals_and_writes_long_ones_as_fractions():
    assert exact_text(F(1, 8)) == "0.125"
    assert exact_text(F(12345678901234567890123456789, 10 ** 28)) == "1.2345678901234567890123456789"
    assert exact_text(F(15, 10 ** 81)) == f"3/2{'0' * 80}"


def test_exact_text_writes_ticks_below_1e_100_only_where_the_parser_reads_them():
    tiny = F(1, 7 * 10 ** 300)  # one tick of 1/Q s with Q of 300 digits
    assert _roundtrip(tiny, tick=True) == tiny
    with pytest.raises(UnwritableNumber, match="out of the range"):
        exact_text(tiny)
    with pytest.raises(UnwritableNumber, match="out of the range"):
        exact_text(F(10) ** 16)


def test_exact_text_refuses_what_no_file_could_hold():
    with pytest.raises(UnwritableNumber, match=f"more than {MAX_WHOLE_DIGITS} digits"):
        exact_text(F(1, 3 ** 9000))  # (str() of the denominator itself is refused beyond 4300 digits)
    with pytest.raises(UnwritableNumber, match=f"more than {MAX_WHOLE_DIGITS} digits"):
        exact_text(F(10 ** MAX_WHOLE_DIGITS + 1, 10 ** MAX_WHOLE_DIGITS), tick=True)


def _g105(src: str) -> list:
    with pytest.raises(GaitError) as e:
        parse_text(src)
    ds = [d for d in e.value.diagnostics if d.code == "G105"]
    assert ds, e.value.diagnostics
    return ds


def test_whole_numbers_and_fractions_may_be_long_decimals_not():
    big = 10 ** (MAX_WHOLE_DIGITS - 1)  # MAX_WHOLE_DIGITS digits
    m = parse_text(f"robot r {{ leg 1 }}\ngait g on r {{ period 1 s offset {big + 1}/{4 * big} duty 0.5 }}\n")
    assert m.decls[1].settings[1].value.nums[0].value == F(big + 1, 4 * big)
    # one digit more: G105, and the hint gives the limit for whole numbers
    d, = _g105(f"robot r {{ leg 1 }}\ngait g on r {{ period 1 s offset 1/{10 * big} duty 0.5 }}\n")
    assert f"has {MAX_WHOLE_DIGITS + 1} digits" in d.message and f"at most {MAX_WHOLE_DIGITS} digits" in d.hint
    # a decimal keeps its 60 digits; the hint points to exact fractions
    d, = _g105("robot r { leg 1 }\ngait g on r { period 1 s offset 0." + "3" * 61 + " duty 0.5 }\n")
    assert f"at most {MAX_DIGITS} digits" in d.hint and "p/q" in d.hint
    # the range still holds for long whole numbers, and the message does not repeat them
    d, = _g105(f"robot r {{ leg 1 }}\ngait g on r {{ period {big} s offset 0 duty 0.5 }}\n")
    assert "out of range" in d.message and len(d.message) < 100


def test_fractions_below_1e_100_only_in_a_transitions_phases_and_times():
    tiny = f"1/{10 ** 300}"
    decl = parse_text(f"transition t on r {{\n    from a at {tiny}\n    to b at {tiny}\n    target period 1 s\n"
                      f"    leg 1 flight {tiny} s -> {tiny} s\n    end {tiny} s\n}}\n").decls[0]
    assert decl.source[0][1].value == F(1, 10 ** 300) == decl.switches[0].end.value
    _g105(f"transition t on r {{\n    from a at 0\n    to b at 0\n    target period {tiny} s\n    end 1 s\n}}\n")
    _g105(f"robot r {{ leg 1 }}\ngait g on r {{ period 1 s offset {tiny} duty 0.5 }}\n")
    _g105("transition t on r {\n    from a at 0\n    to b at 0\n    target period 1 s\n    end 1e-300 s\n}\n")


def test_a_flight_too_short_for_a_float_is_refused_not_a_crash(tmp_path, gaitc):
    """Long fractions can differ by less than a float resolves (1e-400 s): the speed check
    divided by float(0.0). A flight that short is G409, as fast as it gets."""
    d = 10 ** 400
    (tmp_path / "tiny.gait").write_text(f"""robot one {{
    leg 1
    joint hip rotary max speed 30 rad/s
    valid when stance >= 0
}}
gait A on one {{ period 1 s offset 0 duty 0.5 shape hip = buehler(sweep 1 rad, center 0 rad) }}
gait B on one {{ period 1 s offset {d // 2 + 1}/{d} duty 0.5 shape hip = buehler(sweep 1 rad, center 0 rad) }}
transition t on one {{
    from A at 0
    to B at 0
    target period 1 s
    leg 1 flight 1/2 s -> {d // 2 + 1}/{d} s
    end {d // 2 + 1}/{d} s
}}
""")
    r = gaitc("check", "validity", tmp_path / "tiny.gait")
    clean(r)
    assert r.returncode == 1 and "error[G409]" in r.stderr, r.stderr[-2000:]


# ----------------------------------------------------------------- long numbers end to end

@pytest.mark.slow  # about 10 s: a 12-leg search
def test_twelve_legs_with_long_denominators_write_a_transition_that_rechecks(tmp_path, gaitc):
    """The issue's exit 3: a 94-digit matched target period, 98-digit times."""
    src = DATA / "twelve_legs.gait"
    res = gaitdsl.check([str(src)])
    aA, aB = res.gaits["a"], res.gaits["b"]
    TB, matched = matched_period(aA.gait, aB.gait, aA, aB, True)
    assert matched and len(str(TB.denominator)) > 60  # the case the parser used to refuse
    out = tmp_path / "a_to_b.gait"
    r = gaitc("transition", src, src, "--from", "a", "--to", "b", "-o", out, "--format", "json")
    clean(r)
    assert r.returncode == 0, r.stderr[-3000:]
    assert longest_digits(out.read_text().split("{", 1)[1]) > 60
    assert all(F(x) >= 0 for x in numbers_of(out))
    assert f"target period {exact_text(TB)} s" in out.read_text()
    rep = json.loads(r.stdout)["reports"][0]
    assert rep["validity"]["valid"] and rep["proven_optimal"] in (True, False)
    r = gaitc("check", "validity", out)
    assert r.returncode == 0, r.stderr[-3000:]


def _lcm(a: int, b: int) -> int:
    return a // math.gcd(a, b) * b


def test_order_with_ticks_beyond_a_float(tmp_path, gaitc):
    """`--order` compared switch starts as float(ticks): OverflowError beyond 1e308, exit 3.
    Now exit 0 (a transition, written and re-checked) or 1 with a located message."""
    src = DATA / "long_ticks.gait"
    res = gaitdsl.check([str(src)])
    aA, aB = res.gaits["a"], res.gaits["b"]
    A, B = aA.gait, aB.gait
    TB, _ = matched_period(A, B, aA, aB, True)
    # the search's ticks are of 1/Q s with Q clearing at least these denominators, so one
    # period of A is more than 1e308 ticks
    q = 1
    for x in [A.period, TB, *(o * A.period for o in A.offsets), *(o * TB for o in B.offsets)]:
        q = _lcm(q, x.denominator)
    assert A.period * q > F(10) ** 308
    out = tmp_path / "a_to_b.gait"
    r = gaitc("transition", src, src, "--from", "a", "--to", "b", "-o", out, "--max-cycles", "1",
              "--order", "1 2 3, 4 5 6")
    clean(r)
    assert r.returncode in (0, 1), r.stderr[-3000:]
    if r.returncode == 1:
        assert LOCATED.search(r.stderr), r.stderr[-3000:]
    else:
        assert longest_digits(out.read_text().split("{", 1)[1]) > 200
        r = gaitc("check", "validity", out)
        assert r.returncode == 0, r.stderr[-3000:]


def test_a_transition_that_cannot_be_written_is_a_located_error(tmp_path, monkeypatch, capsys):
    """Past MAX_WHOLE_DIGITS the writer refuses (here a limit of one digit stands in for
    4000): G105 at the target gait, exit 1, nothing written; `--all` says why for the pair."""
    from gaitdsl.cli.transition import run_transition_cli

    monkeypatch.setattr(source_module, "_ten_to", lambda k: 10)
    (tmp_path / "q.gait").write_text(QUAD)
    out = tmp_path / "t.gait"
    code = run_transition_cli(a=str(tmp_path / "q.gait"), b=str(tmp_path / "q.gait"), from_="walk", to="crawl",
                              out=str(out), fmt="text", all_dir=None, speed_match=True, max_cycles=2, order=None,
                              include_dynamic=False, jobs=1)
    err = capsys.readouterr().err
    assert code == 1 and not out.exists()
    assert re.search(r"q\.gait:\d+:\d+: error\[G105\]: the transition from 'walk' to 'crawl' cannot be written "
                     r"exactly", err), err
    _all(tmp_path, "out")
    summary = (tmp_path / "out" / "SUMMARY.md").read_text()
    assert "| walk | crawl | — | — | — | found, but cannot be written exactly" in summary


# ----------------------------------------------------------------- proven optimal

def _found(tmp_path):
    (tmp_path / "q.gait").write_text(QUAD)
    res = gaitdsl.check([str(tmp_path / "q.gait")])
    return source_module.generate(res, "walk", "crawl", tmp_path / "t.gait", speed_match=True, max_cycles=2,
                                  order=None)


def test_the_header_says_whether_the_result_is_proven(tmp_path):
    text, found = _found(tmp_path)
    assert found.proven_optimal
    proof = [line for line in text.splitlines() if "proven optimal" in line.lower()]
    assert proof == ["# Proven optimal: every relative start phase was searched to the end."]
    found.proven_optimal = False
    imports = re.findall(r'^import "(.*)"$', text, re.MULTILINE)
    text2 = source_module.transition_source(found, "walk_to_crawl", imports)
    assert text2 == source_module.transition_source(found, "walk_to_crawl", imports)  # deterministic
    proof = [line for line in text2.splitlines() if "proven optimal" in line.lower() or line.startswith("# the tr")]
    assert 1 <= len(proof) <= 2 and proof[0].startswith("# Not proven optimal: ")
    assert "a better one may exist" in proof[-1]
    # only the header differs, and the file still checks
    assert [x for x in text2.splitlines() if not x.startswith("#")] == \
        [x for x in text.splitlines() if not x.startswith("#")]


def _unproven(monkeypatch):
    """The search as it is, but its result marked not proven."""
    real = source_module.best_transition

    def fake(*args, **kwargs):
        found = real(*args, **kwargs)
        found.proven_optimal = False
        return found

    monkeypatch.setattr(source_module, "best_transition", fake)


def _all(tmp_path, out_name: str) -> int:
    from gaitdsl.cli.transition import run_transition_cli

    lib = tmp_path / "lib"
    lib.mkdir(exist_ok=True)
    (lib / "q.gait").write_text(QUAD)
    return run_transition_cli(a=None, b=None, from_=None, to=None, out=str(tmp_path / out_name), fmt="text",
                              all_dir=str(lib), speed_match=True, max_cycles=2, order=None,
                              include_dynamic=False, jobs=1)


def test_json_and_summary_say_when_a_result_is_not_proven(tmp_path, monkeypatch, capsys):
    from gaitdsl.cli.transition import run_transition_cli

    (tmp_path / "q.gait").write_text(QUAD)
    kw = {"b": str(tmp_path / "q.gait"), "from_": "walk", "to": "crawl", "all_dir": None, "speed_match": True,
          "max_cycles": 2, "order": None, "include_dynamic": False, "jobs": 1}
    assert run_transition_cli(a=str(tmp_path / "q.gait"), out=str(tmp_path / "p.gait"), fmt="json", **kw) == 0
    assert json.loads(capsys.readouterr().out)["reports"][0]["proven_optimal"] is True
    assert _all(tmp_path, "proven") == 0
    summary = (tmp_path / "proven" / "SUMMARY.md").read_text()
    assert "| from | to | recirculation ratio | duration s | proven optimal | why none |" in summary
    assert "| walk | crawl | " in summary and "**no**" not in summary
    capsys.readouterr()

    _unproven(monkeypatch)
    assert run_transition_cli(a=str(tmp_path / "q.gait"), out=str(tmp_path / "u.gait"), fmt="json", **kw) == 0
    rep = json.loads(capsys.readouterr().out)["reports"][0]
    assert rep["proven_optimal"] is False and rep["validity"]["valid"]
    assert "# Not proven optimal: " in (tmp_path / "u.gait").read_text()
    assert run_transition_cli(a=str(tmp_path / "q.gait"), out=str(tmp_path / "v.gait"), fmt="text", **kw) == 0
    assert "(not proven optimal" in capsys.readouterr().out.splitlines()[0]
    assert _all(tmp_path, "unproven") == 0
    summary = (tmp_path / "unproven" / "SUMMARY.md").read_text()
    rows = [line for line in summary.splitlines() if line.startswith("| walk | crawl |")]
    assert len(rows) == 1 and rows[0].split(" | ")[4] == "**no**", rows
    assert "2 transitions marked **no** under *proven optimal* are valid, but a better one may exist" in summary


def test_a_transition_read_from_a_file_has_no_proof(gaitc):
    path = ROOT / "gaits" / "rhex" / "transitions" / "walk_to_stair_left.gait"
    res = gaitdsl.check([str(path)])
    rep, = [r for r in res.reports() if r["kind"] == "transition"]
    assert "proven_optimal" in rep and rep["proven_optimal"] is None
    r = gaitc("check", "validity", path, "--format", "json")
    assert r.returncode == 0
    rep, = [x for x in json.loads(r.stdout)["reports"] if x["kind"] == "transition"]
    assert rep["proven_optimal"] is None


@pytest.mark.parametrize("lib,a,b,order", [
    ("rhex", "tripod", "stair", "1, 4, 2 5, 3 6"),  # walk_to_stair_left, as gaits/README.md generates it
    ("rise", "tripod_up", "pentapod_high_duty", None),  # the paper's Fig. 9
    ("rise", "tetrapod_right", "tripod_up_slow", None),
])
def test_the_bundled_libraries_transitions_are_proven_optimal(tmp_path, lib, a, b, order):
    res = gaitdsl.check([f"@{lib}"], transitions=False)
    text, found = source_module.generate(res, a, b, tmp_path / "t.gait", speed_match=lib == "rise",
                                         max_cycles=3, order=order)
    assert found.proven_optimal
    assert "\n# Proven optimal: every relative start phase was searched to the end.\n" in text


def test_the_committed_transitions_say_they_are_proven_optimal():
    files = sorted((ROOT / "gaits").glob("*/transitions/*.gait"))
    assert len(files) >= 300
    unproven = [f.name for f in files if "\n# Proven optimal: " not in f.read_text()]
    assert not unproven, unproven[:5]
    summary = (ROOT / "gaits" / "rise" / "transitions" / "SUMMARY.md").read_text()
    rows = [line.split(" | ") for line in summary.splitlines() if line.startswith("| ") and "---" not in line][1:]
    assert len(rows) >= 300 and all(r[4] == "yes" for r in rows if r[2] != "—"), rows[:3]
