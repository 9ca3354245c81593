"""`gaitc fmt` (issue 17): the canonical layout is idempotent and changes no meaning, on every
file of the repository, the fuzz corpus and files with comments in odd places; the command's
--check, --diff and in-place modes; the bundled libraries are formatted."""

from __future__ import annotations

import dataclasses
import re
import shutil
from enum import Enum
from pathlib import Path

import pytest
from conftest import ROOT, run_gaitc
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gaitdsl import api, resources
from gaitdsl.errors import GaitError, Span
from gaitdsl.fmt import format_source, format_tree
from gaitdsl.parse import parse_text

CORPUS_ROOTS = ("gaits", "tests/diagnostics", "tests/data")
_POSITION = re.compile(r"line \d+(, column \d+)?|:\d+:\d+")


def _corpus() -> list[Path]:
    return sorted(p for r in CORPUS_ROOTS for p in (ROOT / r).rglob("*.gait"))


def _plain(x):
    """A value with every Span dropped, comparable with ==."""
    if isinstance(x, Span):
        return None
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return (type(x).__name__,
                tuple((f.name, _plain(getattr(x, f.name))) for f in dataclasses.fields(x)))
    if isinstance(x, dict):
        return tuple((k, _plain(v)) for k, v in x.items())
    if isinstance(x, (list, tuple)):
        return tuple(_plain(v) for v in x)
    if isinstance(x, (set, frozenset)):
        return tuple(sorted((_plain(v) for v in x), key=repr))
    if isinstance(x, (str, int, float, bool, Enum)) or x is None:
        return x
    if hasattr(x, "numerator"):  # Fraction
        return x
    if hasattr(x, "__dict__"):
        return (type(x).__name__, _plain(vars(x)))
    if hasattr(x, "__slots__"):
        return (type(x).__name__, tuple((s, _plain(getattr(x, s, None))) for s in x.__slots__))
    return repr(x)


def _ast(text: str):
    try:
        return ("ok", _plain(parse_text(text, "f.gait")))
    except GaitError as e:
        return ("error", [(d.code, _POSITION.sub("@", d.message)) for d in e.diagnostics])


def _checked(paths: list[str]):
    # transitions are resolved into the model but not analysed: what an analysis finds follows
    # from the model, which is compared whole (and analysing @rise's 343 takes a minute)
    res = api.check(paths, transitions=False)
    c = res.checked
    model = _plain((c.robots, c.shapes, c.gaits, c.transitions))
    diagnostics = sorted((d.code, _POSITION.sub("@", d.message)) for d in res.diagnostics)
    verdicts = [(n, res.analyses[n].ok) for n in res.reported]
    return model, diagnostics, verdicts


def _fmt(text: str) -> str | None:
    return format_source(text).text


# ------------------------------------------------------------------ the repository's files

@pytest.fixture(scope="module")
def formatted_copy(tmp_path_factory):
    """Every corpus file formatted, in a copy of the repository's layout."""
    copy = tmp_path_factory.mktemp("formatted")
    for r in CORPUS_ROOTS:
        shutil.copytree(ROOT / r, copy / r)
    for p in _corpus():
        data = p.read_bytes()
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            continue
        out = _fmt(text)
        if out is not None:
            (copy / p.relative_to(ROOT)).write_text(out, encoding="utf-8")
    return copy


def test_every_file_formats_idempotently():
    unparsed = 0
    for p in _corpus():
        try:
            text = p.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        once = _fmt(text)
        if once is None:
            unparsed += 1
            assert format_source(text).diagnostics, p
            continue
        assert _fmt(once) == once, p
        assert _ast(once) == _ast(text), p
        # every comment is kept, word for word
        assert sorted(_comments(once)) == sorted(_comments(text)), p
    assert unparsed < len(_corpus()) // 10  # the syntax-error corpus files, not more


def _comments(text: str) -> list[str]:
    return [m.group(0).rstrip() for m in re.finditer(r'"(?:[^"\\\n]|\\.)*"|#[^\n]*', text) if m.group(0)[0] == "#"]


@pytest.mark.parametrize("root", ["tests/diagnostics", "tests/data"])
def test_checked_result_is_unchanged_per_file(root, formatted_copy, monkeypatch):
    for p in sorted((ROOT / root).rglob("*.gait")):
        rel = p.relative_to(ROOT).as_posix()
        monkeypatch.chdir(ROOT)
        before = _checked([rel])
        monkeypatch.chdir(formatted_copy)
        after = _checked([rel])
        assert after == before, rel


@pytest.mark.parametrize("lib", ["@rhex", "@rise"])
def test_checked_result_of_the_bundled_libraries_is_unchanged(lib, formatted_copy, monkeypatch):
    before = _checked([lib])
    monkeypatch.setattr(resources, "library_root", lambda: formatted_copy / "gaits")
    after = _checked([lib])
    assert after == before
    assert before[0]  # something was compared


def test_bundled_libraries_are_formatted():
    r = run_gaitc("fmt", "--check", "gaits")
    assert (r.returncode, r.stdout) == (0, ""), r.stdout + r.stderr


# ------------------------------------------------------------------ generated and mutated text

_SETTINGS = settings(max_examples=120, database=None, deadline=None, suppress_health_check=list(HealthCheck))


def _grammar_strategy():
    import importlib.util
    import sys

    if "gaitc_fuzz" not in sys.modules:
        spec = importlib.util.spec_from_file_location("gaitc_fuzz", ROOT / "scripts" / "fuzz.py")
        assert spec is not None and spec.loader is not None
        mod = importlib.util.module_from_spec(spec)
        sys.modules["gaitc_fuzz"] = mod
        spec.loader.exec_module(mod)
    return sys.modules["gaitc_fuzz"].grammar_strategy()


def test_fuzz_corpus_formats_idempotently_and_keeps_meaning(tmp_path):
    seen = {"formatted": 0}

    @_SETTINGS
    @given(_grammar_strategy())
    def run(text):
        once = _fmt(text)
        if once is None:
            return
        seen["formatted"] += 1
        assert _fmt(once) == once
        assert _ast(once) == _ast(text)
        a, b = tmp_path / "a" / "f.gait", tmp_path / "b" / "f.gait"
        for p, t in ((a, text), (b, once)):
            p.parent.mkdir(exist_ok=True)
            p.write_text(t, encoding="utf-8")
        import os

        cwd = os.getcwd()
        try:
            os.chdir(a.parent)
            before = _checked(["f.gait"])
            os.chdir(b.parent)
            after = _checked(["f.gait"])
        finally:
            os.chdir(cwd)
        assert after == before

    run()
    assert seen["formatted"] > 50


def _gaps(text: str) -> list[int]:
    """Offsets just before each token (where a comment and a newline may go)."""
    from gaitdsl.fmt import _parser

    tree = _parser().parse(text)
    from lark import Token

    return sorted({t.start_pos for t in tree.scan_values(lambda v: isinstance(v, Token))})


ODD_SEEDS = ["gaits/rhex/rhex.gait", "gaits/rise/rise.gait", "gaits/rhex/stair.gait",
             "gaits/rise/transitions/tripod_up_to_tetrapod_right.gait", "tests/data/long_numbers/long_ticks.gait"]


@pytest.mark.parametrize("seed", ODD_SEEDS)
def test_comments_in_odd_places(seed):
    text = (ROOT / seed).read_text(encoding="utf-8")
    gaps = _gaps(text)

    @settings(max_examples=40, database=None, deadline=None, suppress_health_check=list(HealthCheck))
    @given(st.sets(st.sampled_from(gaps), max_size=8), st.booleans())
    def run(where, trailing_only):
        out, last = [], 0
        for n, pos in enumerate(sorted(where)):
            # a comment before a token: on its own line, or at the end of the previous line
            out.append(text[last:pos] + (f"# odd {n}\n" if not trailing_only else f"  # odd {n}\n"))
            last = pos
        odd = "".join(out) + text[last:]
        once = _fmt(odd)
        assert once is not None
        assert _fmt(once) == once
        assert _ast(once) == _ast(odd)
        assert sorted(_comments(once)) == sorted(_comments(odd))

    run()


def test_comment_layout():
    src = ("# head\n\n\n\nrobot r {   # after brace\n\n  leg 1   # one\n  # own line\n  leg 2 \"x\"\n"
           "  valid when stance >= 1 # a\n       and stance >= 1   # b\n\n\n  # before close\n}  # after close\n"
           "# tail\n")
    assert _fmt(src) == (
        "# head\n\nrobot r {  # after brace\n    leg 1  # one\n    # own line\n    leg 2 \"x\"\n"
        "    # a\n    valid when stance >= 1 and stance >= 1  # b\n\n    # before close\n}  # after close\n"
        "# tail\n")


def test_layout_of_settings_and_tables():
    src = ("robot r{leg 1 at(0.2,-0.1)m leg 22 at (-0.25 , 0.1) m group a=1 22 group bb=22 1 "
           "joint j limited ( -10 deg , 40 deg ) valid when not(stance(a)>=1 or margin>0.01 m)}\n"
           "gait g on r{period 0.80 s offset 0 1/2 duty 0.63 0.7 leg 1 shape j = keyframes cubic { "
           "stance 0: -30 deg stance 1: 30 deg } shape j=buehler(sweep 40 deg,center 0 deg)}\n")
    assert _fmt(src) == (
        "robot r {\n"
        "    leg 1  at ( 0.2,  -0.1) m\n"
        "    leg 22 at (-0.25,  0.1) m\n"
        "    group a  = 1  22\n"
        "    group bb = 22 1\n"
        "    joint j limited(-10 deg, 40 deg)\n"
        "    valid when not (stance(a) >= 1 or margin > 0.01 m)\n"
        "}\n"
        "gait g on r {\n"
        "    period 0.80 s\n"
        "    offset 0    1/2\n"
        "    duty   0.63 0.7\n"
        "    leg 1 shape j = keyframes cubic { stance 0: -30 deg   stance 1: 30 deg }\n"
        "    shape j = buehler(sweep 40 deg, center 0 deg)\n"
        "}\n")


def test_numbers_are_kept_as_written():
    src = "gait g on r { period 8.0e-1 s offset +0.50 2/4 .5 duty 0.630 }\n"
    out = _fmt(src)
    assert out is not None
    for lit in ("8.0e-1", "+0.50", "2/4", ".5", "0.630"):
        assert lit in out


def test_a_long_rule_chain_does_not_exhaust_the_stack():
    chain = " and ".join(["stance >= 1"] * 3000)
    out = _fmt(f"robot r {{ leg 1 valid when {chain} }}\n")
    assert out is not None and out.count("stance >= 1") == 3000


def test_syntax_error_gives_diagnostics_and_no_text():
    r = format_source("robot r {\n    leg 1\n", source="x.gait")
    assert r.text is None
    assert [d.code for d in r.diagnostics] == ["G103"] and r.diagnostics[0].span.file == "x.gait"


# ------------------------------------------------------------------ rules the formatter does not know

def _grown_parser():
    """The grammar with two rules it does not have: a list of ranges on a leg line (shaped
    like the stance windows the language now has, under another keyword), and an affine value."""
    from lark import Lark

    grammar = resources.grammar_file().read_text(encoding="utf-8")
    grammar = grammar.replace("_leg_setting: ", "_leg_setting: ranges_item | ", 1)
    grammar = grammar.replace("period_item: \"period\" quantity", "period_item: \"period\" (quantity | affine)")
    grammar += ('\nranges_item: "ranges" a_range ("," a_range)*\na_range: number "->" number\n'
                'affine: number "+" number NAME\n')
    return Lark(grammar, parser="lalr", lexer="contextual", keep_all_tokens=True, maybe_placeholders=False)


def test_unknown_rules_format_as_spaced_tokens():
    text = "gait g on r {\n  period 0.62  +   0.05   turn\n  leg 1 ranges 0->0.2 ,0.5 -> 0.7 # two ranges\n}\n"
    tree = _grown_parser().parse(text)
    assert {t.data for t in tree.iter_subtrees()} >= {"ranges_item", "a_range", "affine"}
    out = format_tree(tree, text)
    assert out == ("gait g on r {\n    period 0.62 + 0.05 turn\n"
                   "    leg 1 ranges 0 -> 0.2, 0.5 -> 0.7  # two ranges\n}\n")
    assert format_tree(_grown_parser().parse(out), out) == out


# ------------------------------------------------------------------ the command

def _tree(folder: Path) -> dict[str, tuple[bytes, int]]:
    return {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in sorted(folder.iterdir())}


@pytest.fixture
def files(tmp_path):
    (tmp_path / "ugly.gait").write_text("robot r { leg 1\nvalid when always }", encoding="utf-8")
    (tmp_path / "fine.gait").write_text("robot s {\n    leg 1\n    valid when always\n}\n", encoding="utf-8")
    return tmp_path


def test_check_names_what_would_change_and_writes_nothing(files):
    before = _tree(files)
    r = run_gaitc("fmt", "--check", files)
    assert r.returncode == 1 and r.stdout == f"would reformat: {files / 'ugly.gait'}\n", r.stderr
    assert _tree(files) == before
    r = run_gaitc("fmt", "--check", files / "fine.gait")
    assert (r.returncode, r.stdout, r.stderr) == (0, "", "")


def test_diff_prints_a_unified_diff(files):
    before = _tree(files)
    r = run_gaitc("fmt", "--diff", files)
    assert r.returncode == 1
    assert r.stdout.startswith(f"--- {files / 'ugly.gait'}\n+++ {files / 'ugly.gait'}\n")
    assert "-robot r { leg 1\n" in r.stdout and "+    valid when always\n" in r.stdout
    assert "\\ No newline at end of file\n" in r.stdout
    assert _tree(files) == before


def test_in_place_rewrites_only_what_changes(files):
    before = _tree(files)
    r = run_gaitc("fmt", files)
    assert r.returncode == 0 and r.stdout == f"reformatted: {files / 'ugly.gait'}\n", r.stderr
    after = _tree(files)
    assert after["fine.gait"] == before["fine.gait"]  # not even rewritten
    assert after["ugly.gait"][0] == b"robot r {\n    leg 1\n    valid when always\n}\n"
    assert sorted(p.name for p in files.iterdir()) == ["fine.gait", "ugly.gait"]  # no temp file left
    assert run_gaitc("fmt", "--check", files).returncode == 0


def test_a_file_that_does_not_parse_is_left_alone(files):
    bad = files / "bad.gait"
    bad.write_text("robot r {\n    leg 1\n\ngait g on r {\n}\n", encoding="utf-8")
    before = bad.read_bytes()
    r = run_gaitc("fmt", files)
    assert r.returncode == 1
    assert f"{bad}:4:1: error[G102]" in r.stderr and "  hint:" in r.stderr
    assert "Traceback" not in r.stderr
    assert bad.read_bytes() == before
    assert (files / "ugly.gait").read_text(encoding="utf-8").startswith("robot r {\n")  # the others are formatted
    check = run_gaitc("check", "validity", bad)
    assert check.stderr.splitlines()[:3] == r.stderr.splitlines()[:3]  # as `gaitc check` says it


@pytest.mark.parametrize("args", [["@rhex"], ["@rise/tripod_up.gait"], ["no/such/folder"]])
def test_usage_errors(args):
    r = run_gaitc("fmt", *args)
    assert r.returncode == 2 and r.stderr.startswith("gaitc: error: ") and "Traceback" not in r.stderr
    if args[0].startswith("@"):
        assert "give its path" in r.stderr


def test_a_generated_transition_is_already_formatted(tmp_path):
    out = tmp_path / "t.gait"
    r = run_gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "-o", out)
    assert r.returncode == 0, r.stderr
    assert run_gaitc("fmt", "--check", out).returncode == 0
    text = out.read_text(encoding="utf-8")
    assert _fmt(text) == text


def test_the_documented_example_is_in_the_canonical_layout():
    text = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
    section = text[text.index("## 9. Formatting"):]
    section = section[:section.find("\n## ", 1)]  # up to the next section
    (example,) = re.findall(r"```gait\n(.*?)```", section, re.S)
    assert _fmt(example) == example
