"""Gait families (docs/families.md): affine values, members as gaits, and the exact valid set.

The valid set of a one-parameter family is checked against an oracle that knows nothing of
breakpoints: many rational parameter values, each written as a member `gait m = F(p = v)`
and checked by gaitc as any gait is."""

from __future__ import annotations

import itertools
import json
import math
import random
from fractions import Fraction
from pathlib import Path

import pytest
from conftest import run_gaitc

import gaitdsl
import gaitdsl.analysis
from gaitdsl import ast, parse
from gaitdsl.errors import GaitError
from gaitdsl.fmt import format_source

DATA = Path(__file__).resolve().parent / "data" / "families"
ROBOT = "robot r { leg 1 leg 2 leg 3 leg 4 joint hip rotary valid when stance >= 2 }\n"


def _family(text: str) -> ast.FamilyDecl:
    d = parse.parse_text(text, "f.gait").decls[-1]
    assert isinstance(d, ast.FamilyDecl)
    return d


def _value(text: str, key: str = "duty") -> ast.Values:
    d = _family(f"family f(k in [0, 1], q in [-1, 1]) on r {{ {key} {text} }}")
    v = d.settings[0].value
    assert isinstance(v, ast.Values)
    return v


def _affine(num: ast.Num) -> tuple[Fraction, dict[str, Fraction]]:
    return num.value, {n.text: c for n, c in (num.affine.coefs if num.affine else ())}


# ------------------------------------------------------------------ language

@pytest.mark.parametrize("text,const,coefs,unit", [
    ("0.62 + 0.05 k", Fraction(62, 100), {"k": Fraction(5, 100)}, None),
    ("0.62 - 0.05 k", Fraction(62, 100), {"k": Fraction(-5, 100)}, None),
    ("0.5 -0.1 k +0.2 q", Fraction(1, 2), {"k": Fraction(-1, 10), "q": Fraction(1, 5)}, None),
    ("k", Fraction(0), {"k": Fraction(1)}, None),
    ("1/3 k - q + 1/6", Fraction(1, 6), {"k": Fraction(1, 3), "q": Fraction(-1)}, None),
    ("0.1 k + 0.2 k", Fraction(0), {"k": Fraction(3, 10)}, None),
    ("40 deg + 10 deg k", Fraction(40), {"k": Fraction(10)}, "deg"),
    ("40 + 10 k deg", Fraction(40), {"k": Fraction(10)}, "deg"),
    ("(0.5 + 0.1 k)", Fraction(1, 2), {"k": Fraction(1, 10)}, None),
    ("1 - (0.5 - k)", Fraction(1, 2), {"k": Fraction(1)}, None),
])
def test_affine_values_are_read_exactly(text, const, coefs, unit):
    v = _value(text)
    assert len(v.nums) == 1
    assert _affine(v.nums[0]) == (const, coefs)
    assert (v.unit.name if v.unit else None) == unit


def test_a_value_list_takes_affine_items_in_parentheses():
    v = _value("0 (0.5 + 0.1 k) 0 (0.5 - 0.1 k)", "offset")
    assert [_affine(n) for n in v.nums] == [(0, {}), (Fraction(1, 2), {"k": Fraction(1, 10)}), (0, {}),
                                           (Fraction(1, 2), {"k": Fraction(-1, 10)})]
    v = _value("0.1 (0.1 + 0.01 k) 0.12 0.1 m", "stride")
    assert v.unit is not None and v.unit.name == "m" and len(v.nums) == 4
    plain = _value("0 -0.5 0.25", "offset")  # signed numbers in a list stay a list, as in a gait
    assert [n.value for n in plain.nums] == [0, Fraction(-1, 2), Fraction(1, 4)]
    assert all(n.affine is None for n in plain.nums)


@pytest.mark.parametrize("text,code,at", [
    ("duty 0.5 + 0.1 k k", "G360", "k }"),  # a product of parameters
    ("duty (0.5 + k) k", "G360", "k }"),
    ("duty 0.5 + 0.1 k (1 + q)", "G360", "(1"),
    ("offset 0 0.5 + 0.1 k", "G361", "0.5"),  # a sum inside a list
    ("period 1 s + 0.1 k", "G362", "1 s"),  # a unit on some terms only
    ("period 1 s + 0.1 ms k", "G362", "1 s"),
    ("shape hip = buehler(sweep 40 deg 10 deg)", "G361", "40"),  # two values where one goes
])
def test_what_is_not_affine_is_a_located_error(text, code, at):
    head = "family f(k in [0, 1], q in [-1, 1]) on r { "
    with pytest.raises(GaitError) as e:
        _family(f"{head}{text} }}")
    column = len(head) + (text + " }").rindex(at) + 1
    assert [(d.code, d.span.column) for d in e.value.diagnostics] == [(code, column)]
    assert all(d.hint for d in e.value.diagnostics)


def _write(tmp_path: Path, body: str, members: str = "", params: str = "k in [0, 1]") -> Path:
    f = tmp_path / "fam.gait"
    f.write_text(ROBOT + f"family f({params}) on r {{\n{body}\n}}\n{members}", encoding="utf-8")
    return f


TRIPOD = "period 1 s\noffset 0 0.5 0 0.5\nduty 0.6 - 0.2 k\nshape hip = buehler(sweep 40 deg + 20 deg k, center 0 deg)"


def test_a_member_is_the_gait_written_out(tmp_path):
    f = _write(tmp_path, TRIPOD, "gait m = f(k = 1/4)\n")
    g = tmp_path / "g.gait"
    g.write_text(ROBOT + "gait m on r { period 1 s offset 0 0.5 0 0.5 duty 0.55\n"
                 "shape hip = buehler(sweep 45 deg, center 0 deg) }\n", encoding="utf-8")
    a, b = gaitdsl.check([f.as_posix()]), gaitdsl.check([g.as_posix()])
    assert [d.code for d in a.errors] == ["G366"] and not b.errors  # (the family is invalid for k > 1/2)
    ma, mb = a.gaits["m"], b.gaits["m"]
    assert (ma.gait.offsets, ma.gait.duties, ma.gait.period) == (mb.gait.offsets, mb.gait.duties, mb.gait.period)
    assert ma.gait.shapes[0][0].sweep == pytest.approx(mb.gait.shapes[0][0].sweep)
    assert ma.report()["validity"] == mb.report()["validity"]
    assert (ma.table(64).position == mb.table(64).position).all()


def test_member_errors_point_into_the_family(tmp_path):
    f = _write(tmp_path, "period 1 s\noffset 0 0.5 0 0.5\nduty 0.6 + 0.5 k\n"
               "shape hip = buehler(sweep 40 deg, center 0 deg)", "gait m = f(k = 1)\n")
    res = gaitdsl.check([f.as_posix()])
    bad = [d for d in res.errors if d.code == "G305"]
    assert bad and bad[0].span.line == 5  # the duty line of the family, where the value is written


# ------------------------------------------------------------------ the valid set

def _valid_set(res, name="f"):
    return [(Fraction(r["min"]), Fraction(r["max"]), r["min_included"], r["max_included"])
            for r in res.families[name].report()["valid_set"]]


def test_the_valid_set_is_exact_with_its_ends(tmp_path):
    # legs 1,3 stance [0, 0.6 - 0.2 k), legs 2,4 [0.5, 1.1 - 0.2 k): two feet down while
    # 0.6 - 0.2 k >= 1/2, i.e. k <= 1/2 (at k = 1/2 the tripods touch: still supported)
    res = gaitdsl.check([_write(tmp_path, TRIPOD).as_posix()])
    assert _valid_set(res) == [(Fraction(0), Fraction(1, 2), True, True)]
    rep = res.families["f"].report()
    assert rep["kind"] == "family" and rep["parameters"] == [{"name": "k", "min": "0", "max": "1"}]
    assert [(c["class"], c["valid"]) for c in rep["class_by_interval"]] == [("bipod", True), ("aerial", False)]
    d = [x for x in res.errors if x.code == "G366"]
    assert len(d) == 1 and "valid for k in [0, 0.5]" in d[0].message and "stance 0 < 2" in d[0].message


def test_a_valid_set_of_one_point(tmp_path):
    # legs 2,4 touch down at 0.5 + 1/2 k: at k = 0 exactly the two pairs hand over at 0.5
    # and at 0 (valid); for any k > 0 nobody stands on [0.5, 0.5 + 1/2 k)
    res = gaitdsl.check([_write(tmp_path, "period 1 s\noffset 0 (0.5 + 0.5 k) 0 (0.5 + 0.5 k)\nduty 0.5\n"
                                "shape hip = buehler(sweep 40 deg, center 0 deg)").as_posix()])
    assert _valid_set(res) == [(Fraction(0), Fraction(0), True, True)]
    assert "valid for k in {0}" in res.families["f"].summary_lines()[0]


def test_a_wholly_valid_family_has_no_error(tmp_path):
    res = gaitdsl.check([_write(tmp_path, "period 1 s + 1 s k\noffset 0 (0.5 + 0.1 k) 0 (0.5 + 0.1 k)\n"
                                "duty 0.7 + 0.1 k\nshape hip = buehler(sweep 40 deg, center 0 deg)").as_posix()])
    assert not res.errors
    assert _valid_set(res) == [(Fraction(0), Fraction(1), True, True)]
    assert res.families["f"].summary_lines()[0].endswith("valid for every k in [0, 1]")


def _member_valid(tmp_path: Path, body: str, value: Fraction) -> bool:
    f = _write(tmp_path, body, f"gait m = f(k = {value.numerator}/{value.denominator})\n")
    res = gaitdsl.check([f.as_posix()])
    m = res.gaits.get("m")
    return m is not None and m.stance.valid and not [d for d in res.errors if d.code not in ("G320", "G366")]


def _inside(vs, x: Fraction) -> bool:
    return any((a < x or a == x and ai) and (x < b or x == b and bi) for a, b, ai, bi in vs)


ORACLE_BODIES = [
    TRIPOD,
    "period 1 s\noffset 0 (1/4 + 1/2 k) (1/2 - 1/3 k) (3/4 + 1/5 k)\nduty (0.3 + 0.4 k) 0.55 (0.6 - 0.3 k) 0.5\n"
    "shape hip = buehler(sweep 40 deg, center 0 deg)",
    "period 1 s\noffset 0.5\nduty 0.5\nleg 3 offset 0\nleg 1 stance (0.1 k) -> (0.3 + 0.2 k), 0.5 -> 0.9\n"
    "shape hip = buehler(sweep 40 deg, center 0 deg)",
]


@pytest.mark.parametrize("body", ORACLE_BODIES, ids=["tripod", "wave", "windows"])
def test_valid_set_agrees_with_each_members_own_check(tmp_path, body):
    res = gaitdsl.check([_write(tmp_path, body).as_posix()])
    fam = res.families["f"]
    vs = _valid_set(res)
    rng = random.Random(7)
    values = {Fraction(rng.randint(0, 997), 997) for _ in range(40)} | set(fam.family.breakpoints)
    values |= {b + e for b in fam.family.breakpoints for e in (Fraction(1, 10**6), -Fraction(1, 10**6))
               if 0 <= b + e <= 1}
    for x in sorted(values):
        assert _member_valid(tmp_path, body, x) == _inside(vs, x), f"k = {x}"


def test_several_members_and_their_transitions_are_ordinary_gaits(tmp_path):
    f = _write(tmp_path, TRIPOD, "gait a = f(k = 0)\ngait b = f(k = 1/2)\n")
    res = gaitdsl.check([f.as_posix()])
    assert set(res.gaits) == {"a", "b"} and all(res.gaits[n].stance.valid for n in "ab")
    assert res.reported == ["a", "b"] and res.reported_families == ["f"]


# ------------------------------------------------------------------ commands and the formatter

def test_check_validity_json_and_text(tmp_path):
    f = _write(tmp_path, TRIPOD, "gait a = f(k = 0)\n")
    r = run_gaitc("check", "validity", "--format", "json", f.as_posix())
    assert r.returncode == 1
    doc = json.loads(r.stdout)
    fam = [x for x in doc["reports"] if x["kind"] == "family"]
    assert fam and fam[0]["valid_set"] == [{"min": "0", "max": "1/2", "min_included": True, "max_included": True}]
    r = run_gaitc("check", "validity", f.as_posix())
    assert "family f: valid for k in [0, 0.5]; at k = 0.75" in r.stdout
    assert "error[G366]" in r.stderr and "^" in r.stderr


@pytest.mark.parametrize("path", sorted(DATA.glob("*.gait")), ids=lambda p: p.name)
def test_fmt_keeps_a_family_file_idempotent_and_its_meaning(path, tmp_path):
    text = path.read_text(encoding="utf-8")
    once = format_source(text, source=path.name).text
    assert once is not None and format_source(once, source=path.name).text == once
    out = tmp_path / path.name
    out.write_text(once, encoding="utf-8")
    a, b = gaitdsl.check([path.as_posix()]), gaitdsl.check([out.as_posix()])
    assert [f.report() | {"source": ""} for f in a.families.values()] == \
        [f.report() | {"source": ""} for f in b.families.values()]
    assert {n: g.report()["validity"] for n, g in a.gaits.items()} == \
        {n: g.report()["validity"] for n, g in b.gaits.items()}


# ------------------------------------------------------------------ two parameters

TWO = ("period 1 s\noffset 0 (0.5 + 0.2 q) 0 (0.5 + 0.2 q)\nduty 0.6 - 0.2 k\n"
       "shape hip = buehler(sweep 40 deg, center 0 deg)")  # valid exactly where k + q <= 1/2


def _member2(tmp_path: Path, body: str, k: Fraction, q: Fraction, params: str) -> bool:
    f = _write(tmp_path, body, f"gait m = f(k = {k.numerator}/{k.denominator}, q = {q.numerator}/{q.denominator})\n",
               params)
    res = gaitdsl.check([f.as_posix()])
    m = res.gaits.get("m")
    return m is not None and m.stance.valid


def test_two_parameters_counterexample_and_valid_boxes_are_members_own_verdicts(tmp_path):
    params = "k in [0, 1], q in [0, 1]"
    res = gaitdsl.check([_write(tmp_path, TWO, "", params).as_posix()])
    rep = res.families["f"].report()
    assert rep["valid"] is False and rep["decided"] is True
    ce = rep["counterexample"]
    k, q = Fraction(ce["point"]["k"]), Fraction(ce["point"]["q"])
    assert k + q > Fraction(1, 2) and not _member2(tmp_path, TWO, k, q, params)
    assert "stance 0 < 2" in ce["reason"]
    assert rep["valid_boxes"]
    rng = random.Random(3)
    for box in rep["valid_boxes"]:
        (k0, k1), (q0, q1) = [(Fraction(b["min"]), Fraction(b["max"])) for b in box]
        assert k1 + q1 <= Fraction(1, 2)  # inside the true valid region, corner included
        for _ in range(5):
            kk = k0 + (k1 - k0) * Fraction(rng.randint(0, 100), 100)
            qq = q0 + (q1 - q0) * Fraction(rng.randint(0, 100), 100)
            assert _member2(tmp_path, TWO, kk, qq, params)
    assert [d.code for d in res.errors] == ["G366"]


@pytest.mark.parametrize("params,valid", [("k in [0, 1/4], q in [0, 1/4]", True),
                                          ("k in [0, 1/4], q in [0, 0.251]", False)])
def test_two_parameters_the_whole_box_exactly(tmp_path, params, valid):
    # the second box pokes past k + q = 1/2 only in a sliver of area 1/2000000 at a corner
    res = gaitdsl.check([_write(tmp_path, TWO, "", params).as_posix()])
    assert res.families["f"].ok is valid
    assert bool(res.errors) is not valid


# ------------------------------------------------------------------ three and more parameters

THREE = ("period 1 s\noffset 0 (0.5 + 0.2 q) 0 (0.5 + 0.2 q)\nduty 0.6 - 0.2 k - 0.2 z\n"
         "shape hip = buehler(sweep 40 deg, center 0 deg)")


def _three_valid(pt: dict[str, Fraction]) -> bool:
    """THREE's member is valid exactly here: the second pair lands before the first lifts
    (0.5 + 0.2 q <= duty) and lifts after the first lands again (0.5 + 0.2 q + duty >= 1)."""
    return pt["k"] + pt["q"] + pt["z"] <= Fraction(1, 2) and pt["k"] - pt["q"] + pt["z"] <= Fraction(1, 2)


def _member3(tmp_path: Path, body: str, point: dict[str, Fraction], params: str) -> bool:
    args = ", ".join(f"{n} = {v.numerator}/{v.denominator}" for n, v in point.items())
    res = gaitdsl.check([_write(tmp_path, body, f"gait m = f({args})\n", params).as_posix()])
    m = res.gaits.get("m")
    return m is not None and m.stance.valid


@pytest.mark.parametrize("params,valid", [("k in [0, 1/6], q in [0, 1/6], z in [0, 1/6]", True),
                                          ("k in [0, 1/6], q in [0, 1/6], z in [0, 0.167]", False),
                                          ("k in [0, 1/8], q in [0, 1/8], z in [0, 1/4]", True),
                                          ("k in [0, 1/8], q in [-1/8, 1/8], z in [1/4, 0.2501]", False)])
def test_three_parameters_the_whole_box_exactly(tmp_path, params, valid):
    # the invalid boxes leave the valid set only near one corner
    res = gaitdsl.check([_write(tmp_path, THREE, "", params).as_posix()])
    rep = res.families["f"].report()
    assert rep["decided"] is True and rep["valid"] is valid
    assert [d.code for d in res.errors] == ([] if valid else ["G366"])
    if not valid:
        pt = {n: Fraction(v) for n, v in rep["counterexample"]["point"].items()}
        assert not _three_valid(pt) and not _member3(tmp_path, THREE, pt, params)


def test_three_parameters_counterexample_and_valid_boxes_are_members_own_verdicts(tmp_path):
    params = "k in [0, 1], q in [0, 1], z in [0, 1]"
    res = gaitdsl.check([_write(tmp_path, THREE, "", params).as_posix()])
    rep = res.families["f"].report()
    assert rep["valid"] is False and rep["valid_boxes"]
    rng = random.Random(5)
    for box in rep["valid_boxes"]:
        bounds = {b["name"]: (Fraction(b["min"]), Fraction(b["max"])) for b in box}
        assert all(_three_valid(dict(zip(bounds, c, strict=True)))  # every corner is a valid member
                   for c in itertools.product(*bounds.values()))
        for _ in range(4):
            pt = {n: lo + (hi - lo) * Fraction(rng.randint(0, 50), 50) for n, (lo, hi) in bounds.items()}
            assert _member3(tmp_path, THREE, pt, params)
    text = res.families["f"].summary_lines()[0]
    assert "not valid for every k in [0, 1], q in [0, 1], z in [0, 1]; at " in text and "valid boxes: " in text


def test_four_parameters_are_decided(tmp_path):
    body = THREE.replace("- 0.2 z", "- 0.1 z - 0.1 w")  # valid exactly where k + q + (z + w) / 2 <= 1/2
    ok = "k in [0, 1/8], q in [0, 1/8], z in [0, 1/4], w in [0, 1/4]"
    assert gaitdsl.check([_write(tmp_path, body, "", ok).as_posix()]).families["f"].ok
    bad = "k in [0, 1/8], q in [0, 1/8], z in [0, 1/4], w in [0, 0.2501]"
    rep = gaitdsl.check([_write(tmp_path, body, "", bad).as_posix()]).families["f"].report()
    pt = {n: Fraction(v) for n, v in rep["counterexample"]["point"].items()}
    assert pt["k"] + pt["q"] + (pt["z"] + pt["w"]) / 2 > Fraction(1, 2)


@pytest.mark.parametrize("seed", range(6))
def test_random_three_parameter_families_agree_with_their_members(tmp_path, seed):
    """Random affine offsets and duties in three parameters: a box called valid has only valid
    members at random points (corners included), and a counterexample is an invalid member."""
    rng = random.Random(seed)
    sc = 0.6 if seed % 2 else 1.0  # narrower on odd seeds, so that some families are valid

    def aff(c: float, spread: float) -> str:
        terms = [f"{c:g}"] + [f"{rng.choice('+-')} {rng.randint(0, 10) * spread / 10:g} {n}" for n in "kqz"]
        return "(" + " ".join(terms) + ")"

    body = (f"period 1 s\noffset 0 {aff(0.5, 0.1 * sc)} {aff(0.25, 0.05 * sc)} {aff(0.75, 0.05 * sc)}\n"
            f"duty {aff(0.62, 0.08 * sc)} {aff(0.62, 0.08 * sc)} {aff(0.6, 0.08 * sc)} {aff(0.6, 0.08 * sc)}\n"
            "shape hip = buehler(sweep 40 deg, center 0 deg)")
    params = "k in [0, 1], q in [-1, 0], z in [0, 1/2]"
    res = gaitdsl.check([_write(tmp_path, body, "", params).as_posix()])
    rep = res.families["f"].report()
    if rep["valid"]:
        grid = [[Fraction(0), Fraction(1)], [Fraction(-1), Fraction(0)], [Fraction(0), Fraction(1, 2)]]
        for _ in range(8):
            pt = dict(zip("kqz", (rng.choice(g) if rng.random() < 0.5 else g[0] + (g[1] - g[0]) *
                                  Fraction(rng.randint(0, 97), 97) for g in grid), strict=True))
            assert _member3(tmp_path, body, pt, params)
    else:
        pt = {n: Fraction(v) for n, v in rep["counterexample"]["point"].items()}
        assert not _member3(tmp_path, body, pt, params)
        for box in rep["valid_boxes"]:
            corner = {b["name"]: Fraction(b["max"]) for b in box}
            assert _member3(tmp_path, body, corner, params)


# ------------------------------------------------------------------ joints over the range

JOINTS = ("robot j { leg 1 leg 2 joint crank rotary max speed 20 rad/s joint wing limited(-10 deg, 40 deg)\n"
          "valid when stance >= 1 }\n")


def _joint_family(tmp_path: Path, period: str, wing: str, duty: str = "0.6 - 0.05 k",
                  sweep: str = "40 deg + 20 deg k") -> Path:
    f = tmp_path / "j.gait"
    f.write_text(JOINTS + f"family f(k in [0, 1]) on j {{\n period {period}\n offset 0 0.5\n duty {duty}\n"
                 f" shape crank = buehler(sweep {sweep}, center 0 deg)\n"
                 f" shape wing = keyframes linear {{ stance 0: 0 deg stance 1: 0 deg flight 0.5: {wing} }}\n}}\n",
                 encoding="utf-8")
    return f


def _member_speeds(res, at: Fraction | tuple[Fraction, ...]) -> dict[str, float]:
    """Each joint's fastest speed in the member at `at` (a value of a one-parameter family, or a
    point), rad/s, from gaitc's own check of that gait."""
    g, errors = res.families["f"].family.member("m", at if isinstance(at, tuple) else (at,))
    assert g is not None, errors
    a = gaitdsl.analysis.analyse(g)
    f = float(g.frequency)
    return {joint.name: max(a.curves[i][j].max_rate() * f for i in range(len(g.robot.legs)))
            for j, joint in enumerate(g.robot.joints)}


@pytest.mark.parametrize("period,duty,sweep", [
    ("1 s - 0.4 s k", "0.45 + 0.1 k", "40 deg + 20 deg k"), ("0.6 s + 0.5 s k", "0.7 - 0.5 k", "40 deg + 20 deg k"),
    ("1 s", "0.3 + 0.4 k", "40 deg + 20 deg k"),
    ("0.5 s + 1 s k", "0.3 + 0.5 k", "10 deg + 100 deg k"),  # the fastest member is inside a cell, at k ≈ 0.3
])
def test_joint_speed_over_the_range_is_its_supremum(tmp_path, period, duty, sweep):
    """The speed claimed over the range bounds every member's (breakpoints, random members, a
    fine grid), and is reached: no member is faster, and one (where it says) is that fast."""
    f = _joint_family(tmp_path, period, "30 deg", duty, sweep)
    res = gaitdsl.check([f.as_posix()])
    fam = res.families["f"]
    rng = random.Random(5)
    points = [*fam.family.breakpoints, *(Fraction(rng.randint(0, 10**6), 10**6) for _ in range(20)),
              *(Fraction(i, 200) for i in range(201))]
    speeds = [_member_speeds(res, k) for k in points]
    for j in fam.joints:
        assert j.max_speed is not None and j.max_speed_at is not None
        fastest = max(s[j.joint] for s in speeds)
        assert fastest <= j.max_speed * (1 + 1e-9), (j.joint, fastest, j.max_speed)
        at = _member_speeds(res, Fraction(j.max_speed_at).limit_denominator(10**9))[j.joint]
        assert at == pytest.approx(j.max_speed, rel=1e-6)
        assert j.fastest <= j.max_speed * (1 + 1e-9)


def test_the_closed_form_supremum_on_a_cell_matches_a_dense_grid():
    """`_sup_on_cell` (sup |N / (W T)| for affine N, W, T on a cell) against 20001 points, for
    random cells, some with the maximum inside the cell (where the derivative vanishes)."""
    import numpy as np

    rng = random.Random(11)
    inside = 0
    for _ in range(1000):
        a, b = sorted(rng.uniform(-2, 2) for _ in range(2))
        xs = np.linspace(a, b, 20001)

        def positive(a: float, b: float) -> tuple[float, float]:  # an affine function > 0 on [a, b]
            lo_val, hi_val = rng.uniform(0.05, 2), rng.uniform(0.05, 2)
            slope = (hi_val - lo_val) / (b - a)
            return lo_val - slope * a, slope

        n, w, t = (rng.uniform(-3, 3), rng.uniform(-3, 3)), positive(a, b), positive(a, b)
        sup, at = gaitdsl.analysis._sup_on_cell(n, w, t, a, b)
        grid = np.abs(n[0] + n[1] * xs) / ((w[0] + w[1] * xs) * (t[0] + t[1] * xs))
        assert grid.max() <= sup * (1 + 1e-9) and grid.max() >= sup * (1 - 1e-6)
        assert a <= at <= b
        inside += a + 1e-3 * (b - a) < at < b - 1e-3 * (b - a)
    assert inside >= 5  # (the interior case is exercised)


def test_joint_speed_reports_the_fastest_member_once(tmp_path):
    res = gaitdsl.check([_joint_family(tmp_path, "1 s - 0.9 s k", "30 deg").as_posix()])
    fast = [d for d in res.diagnostics if d.code == "G310"]
    assert len(fast) == 1 and fast[0].severity == "warning" and "near k = 1;" in fast[0].message
    crank = next(j for j in res.families["f"].joints if j.joint == "crank")
    assert crank.max_speed == pytest.approx(_member_speeds(res, Fraction(1))["crank"], rel=1e-9)
    assert res.families["f"].ok  # a warning, as for a gait: every member is valid


def test_a_keyframe_leaving_the_joint_range_is_located_on_the_range(tmp_path):
    """Keyframes are affine in the parameter: the members with one outside the joint's range
    are a range, found exactly (here wing = 30° + 20° k > 40° for k > 1/2)."""
    res = gaitdsl.check([_joint_family(tmp_path, "1 s", "30 deg + 20 deg k").as_posix()])
    out = [d for d in res.errors if d.code == "G311"]
    assert len(out) == 1 and "for k in (0.5, 1]" in out[0].message, [d.message for d in res.diagnostics]
    wing = next(j for j in res.families["f"].joints if j.joint == "wing")
    assert wing.angles_exact and wing.highest == pytest.approx(math.radians(50)) and wing.lowest == 0
    assert wing.outside[0][0] == pytest.approx(0.5) and wing.outside[0][1] == 1
    assert not res.families["f"].ok
    report = res.families["f"].report()
    assert report["joints"][1]["outside_range"][0]["max"] == 1 and report["valid"] is False


def test_cubic_keyframes_are_not_proven_and_say_so(tmp_path):
    f = _joint_family(tmp_path, "1 s", "30 deg").read_text(encoding="utf-8")
    g = tmp_path / "c.gait"
    crank = "keyframes cubic { stance 0: 0 deg stance 1: 40 deg + 20 deg k flight 0.5: 200 deg flight 1: 360 deg }"
    g.write_text(f.replace("keyframes linear", "keyframes cubic")
                 .replace("buehler(sweep 40 deg + 20 deg k, center 0 deg)", crank), encoding="utf-8")
    res = gaitdsl.check([g.as_posix()])
    crank = next(j for j in res.families["f"].joints if j.joint == "crank")
    assert crank.max_speed is None and crank.fastest > 0
    assert [d.code for d in res.diagnostics if d.code == "G369"] == ["G369"]


ISSUE_EXAMPLE = """import "@rise/rise.gait"
family climb(turn in [-1, 1]) on rise {
    period 1.2 s
    offset 0 0.5 0 0.5 0 0.5
    duty 0.62 + 0.05 turn
    leg 1 2 3 shape crank = buehler(sweep 40 deg + 10 deg turn, center 0 deg)
    leg 4 5 6 shape crank = buehler(sweep 40 deg - 10 deg turn, center 0 deg)
    shape wing = keyframes linear { stance 0: 5 deg, stance 1: 5 deg, flight 0.5: 30 deg }
}
gait climb_left = climb(turn = -1)
"""


def test_the_issues_own_example_checks_as_written(tmp_path):
    """The contract's example, commas between keyframes and all: valid over its whole range
    (duty 0.57–0.67 keeps each tripod down past half a cycle), and its member is the gait
    written out by hand."""
    src = tmp_path / "climb.gait"
    src.write_text(ISSUE_EXAMPLE, encoding="utf-8")
    res = gaitdsl.check([str(src)])
    assert not res.errors, res.errors
    fa = res.families["climb"]
    assert [(r.lo, r.hi, r.lo_included, r.hi_included) for r in fa.valid_set] == [(-1, 1, True, True)]
    by_hand = tmp_path / "by_hand.gait"
    by_hand.write_text(ISSUE_EXAMPLE.split("family")[0] + """gait climb_left on rise {
    period 1.2 s
    offset 0 0.5 0 0.5 0 0.5
    duty 0.57
    leg 1 shape crank = buehler(sweep 30 deg, center 0 deg)
    leg 2 shape crank = buehler(sweep 30 deg, center 0 deg)
    leg 3 shape crank = buehler(sweep 30 deg, center 0 deg)
    leg 4 shape crank = buehler(sweep 50 deg, center 0 deg)
    leg 5 shape crank = buehler(sweep 50 deg, center 0 deg)
    leg 6 shape crank = buehler(sweep 50 deg, center 0 deg)
    shape wing = keyframes linear { stance 0: 5 deg stance 1: 5 deg flight 0.5: 30 deg }
}
""", encoding="utf-8")
    hand = gaitdsl.check([str(by_hand)])
    assert not hand.errors, hand.errors
    a, b = res.gaits["climb_left"].table(500), hand.gaits["climb_left"].table(500)
    assert (a.position == b.position).all() and (a.contact == b.contact).all()


# ------------------------------------------------------------------ joints over a box


def _joint_box(tmp_path: Path, period: str, wing: str, duty: str = "0.6 - 0.05 k",
               sweep: str = "40 deg + 20 deg k", crank: str = "") -> Path:
    f = tmp_path / "jb.gait"
    shape = crank or f"buehler(sweep {sweep}, center 0 deg)"
    f.write_text(JOINTS + f"family f(k in [0, 1], q in [-1, 1]) on j {{\n period {period}\n offset 0 0.5\n"
                 f" duty {duty}\n shape crank = {shape}\n"
                 f" shape wing = keyframes linear {{ stance 0: 0 deg stance 1: 0 deg flight 0.5: {wing} }}\n}}\n",
                 encoding="utf-8")
    return f


@pytest.mark.parametrize("period,duty,sweep", [
    ("1 s + 0.2 s q", "0.6 - 0.05 k + 0.1 q", "40 deg + 20 deg k"),
    ("0.8 s + 0.3 s k", "0.5 + 0.1 q", "30 deg + 10 deg k - 10 deg q"),
])
def test_joint_speed_over_a_box_is_a_bound_on_every_member(tmp_path, period, duty, sweep):
    res = gaitdsl.check([_joint_box(tmp_path, period, "20 deg + 5 deg q", duty, sweep).as_posix()])
    fa = res.families["f"]
    crank = next(j for j in fa.box_joints if j.joint == "crank")
    assert crank.speed_bound is not None and crank.fastest <= crank.speed_bound
    rng = random.Random(11)
    for _ in range(30):
        pt = (Fraction(rng.randint(0, 60), 60), Fraction(rng.randint(-60, 60), 60))
        assert _member_speeds(res, pt)["crank"] <= crank.speed_bound * (1 + 1e-9)
    js = {j["joint"]: j for j in fa.report()["joints"]}
    assert js["crank"]["speed_proven"] is True and js["wing"]["min_deg"] == pytest.approx(0)
    assert js["wing"]["max_deg"] == pytest.approx(25) and js["wing"]["angles_exact"] is True


def test_a_box_member_too_fast_is_an_error_at_the_member(tmp_path):
    # at k = 0, q = -1 the recirculation (360 - 40) deg in 0.45 x 0.4 s is 31 rad/s (max 20)
    res = gaitdsl.check([_joint_box(tmp_path, "0.6 s + 0.2 s q", "20 deg", "0.6 - 0.05 k + 0.05 q").as_posix()])
    assert res.families["f"].stance_ok
    d = [x for x in res.diagnostics if x.code == "G310"]
    assert len(d) == 1 and "reaches 31.03 rad/s at k = 0, q = -1" in d[0].message
    assert "G369" not in [x.code for x in res.diagnostics]


def test_a_box_speed_not_proven_is_a_warning_with_its_bound(tmp_path):
    # the bound takes the widest sweep (k = 1) with the shortest flight (q = 1) at the
    # shortest period (k = 0): above every member and above the max speed, which no member reaches
    res = gaitdsl.check([_joint_box(tmp_path, "1.2 s - 0.3 s k", "20 deg", "0.6 + 0.1 q",
                                    "40 deg + 80 deg k").as_posix()])
    fa = res.families["f"]
    crank = next(j for j in fa.box_joints if j.joint == "crank")
    assert crank.speed_bound is not None and crank.fastest <= 20 < crank.speed_bound
    d = [x for x in res.diagnostics if x.code == "G369"]
    assert len(d) == 1 and "the bound over the box is" in d[0].message and not res.errors


def test_a_keyframe_leaving_a_limited_joint_ends_the_valid_set_exactly_where_it_meets_the_limit(tmp_path):
    # 30 deg + 15 deg k meets the wing's 40 deg at k = 2/3, which no event makes a breakpoint
    res = gaitdsl.check([_joint_family(tmp_path, "1 s", "30 deg + 15 deg k").as_posix()])
    assert _valid_set(res) == [(Fraction(0), Fraction(2, 3), True, True)]
    member = res.families["f"].family.member
    assert member("m", (Fraction(2, 3),))[0] is not None
    assert member("m", (Fraction(2, 3) + Fraction(1, 10**6),))[0] is None
    res = gaitdsl.check([_joint_box(tmp_path, "1 s", "30 deg + 15 deg q").as_posix()])
    rep = res.families["f"].report()
    assert rep["valid_boxes"] == [[{"name": "k", "min": "0", "max": "1"}, {"name": "q", "min": "-1", "max": "2/3"}]]
    assert "outside its range" in rep["counterexample"]["reason"]


def test_cubic_keyframes_over_a_box_are_not_proven(tmp_path):
    crank = "keyframes cubic { stance 0: -20 deg - 10 deg k stance 1: 20 deg + 10 deg q }"
    res = gaitdsl.check([_joint_box(tmp_path, "1 s", "20 deg", crank=crank).as_posix()])
    j = next(j for j in res.families["f"].box_joints if j.joint == "crank")
    assert j.speed_bound is None and [x.code for x in res.diagnostics] == ["G369"]


def test_a_box_bound_is_tight_where_one_corner_has_the_largest_arc_and_the_least_width_times_period():
    # pentapod_climb: the shortest arc's recirculation, at turn = 1, is slowest-wide at hold = 1,
    # where the flight is narrowest (0.08) but the period longest (3.6 s): W*T is least there
    res = gaitdsl.check([(Path(__file__).resolve().parent.parent / "gaits" / "rise" / "pentapod_family.gait")
                         .as_posix()])
    crank = next(j for j in res.families["pentapod_climb"].box_joints if j.joint == "crank")
    assert crank.speed_bound == pytest.approx(crank.fastest, rel=1e-9)
    assert crank.fastest_at == (Fraction(1), Fraction(1))
    assert "G369" not in [d.code for d in res.diagnostics]


def test_an_affine_frequency_over_a_box_leaves_the_speed_not_proven(tmp_path):
    res = gaitdsl.check([_joint_box(tmp_path, "1 s", "20 deg").as_posix()])
    assert next(j for j in res.families["f"].box_joints if j.joint == "crank").speed_bound is not None
    f = tmp_path / "jb.gait"
    text = f.read_text(encoding="utf-8").replace(" period 1 s", " frequency 0.5 Hz + 0.25 Hz q")
    f.write_text(text, encoding="utf-8")
    res = gaitdsl.check([f.as_posix()])
    assert next(j for j in res.families["f"].box_joints if j.joint == "crank").speed_bound is None
    assert "G369" in [d.code for d in res.diagnostics]


def test_compile_at_writes_the_member_and_at_may_be_repeated(tmp_path):
    """`compile --at` writes the member's table, byte for byte what compiling the same member
    declared in the file writes; `--at k=… --at q=…` is `--at k=…,q=…`."""
    params = "k in [0, 1/4], q in [0, 1/4]"
    src = _write(tmp_path, TWO, "", params)
    one = run_gaitc("compile", src.as_posix(), "--at", "k=1/8,q=1/4", "-f", "csv", "-o", (tmp_path / "a").as_posix())
    two = run_gaitc("compile", src.as_posix(), "--at", "k=1/8", "--at", "q=1/4", "-f", "csv",
                    "-o", (tmp_path / "b").as_posix())
    assert one.returncode == 0 and two.returncode == 0, (one.stderr, two.stderr)
    (a,), (b,) = list((tmp_path / "a").iterdir()), list((tmp_path / "b").iterdir())
    assert a.name == b.name and a.read_bytes() == b.read_bytes()
    declared = tmp_path / "declared.gait"
    declared.write_text(src.read_text(encoding="utf-8") + "gait m = f(k = 1/8, q = 1/4)\n", encoding="utf-8")
    r = run_gaitc("compile", declared.as_posix(), "-f", "csv", "-o", (tmp_path / "c").as_posix())
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "c" / "m.csv").read_bytes() == a.read_bytes()
