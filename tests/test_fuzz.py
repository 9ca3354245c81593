"""Fuzzing (docs/fuzzing.md): hostile input never crashes, hangs or gives an unlocated error.

The engine is scripts/fuzz.py. Here a quick run (a few hundred inputs, well under 30 s) is
part of the normal suite; `pytest -m fuzz` and `python scripts/fuzz.py --count 100000` are
the long runs.
"""

from __future__ import annotations

import importlib.util
import json
import sys
import time
from pathlib import Path

import pytest

import gaitdsl
from gaitdsl.errors import CODES

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("gaitc_fuzz", ROOT / "scripts" / "fuzz.py")
fuzz = importlib.util.module_from_spec(_spec)
sys.modules["gaitc_fuzz"] = fuzz  # dataclasses look their module up
_spec.loader.exec_module(fuzz)


# The quick runs use a fixed set of seeds (the original RHex files and the fuzzer's extras),
# so they stay deterministic and quick while others add gaits to the library.
QUICK_SEEDS = ("rhex.gait", "tripod.gait", "stair.gait", *fuzz.EXTRA_SEEDS)


@pytest.fixture
def quick_seeds(monkeypatch):
    every = fuzz.seeds()
    monkeypatch.setattr(fuzz, "seeds", lambda: {k: every[k] for k in QUICK_SEEDS})


def _no_findings(found):
    assert not found, "\n\n".join(f"{f.kind}: {f.detail}\ninput: {data[:300]!r}" for data, f in found)


def test_quick_mutation_run(tmp_path, quick_seeds):
    stats = fuzz.Stats()
    t0 = time.monotonic()
    found = fuzz.run_mutations(250, seed=7, workdir=tmp_path, findings_dir=None, stats=stats, log=lambda s: None)
    _no_findings(found)
    assert stats.inputs == 250
    assert time.monotonic() - t0 < 60


def test_quick_grammar_run(tmp_path, quick_seeds):
    stats = fuzz.Stats()
    found = fuzz.run_grammar(100, seed=7, workdir=tmp_path, findings_dir=None, stats=stats, log=lambda s: None)
    _no_findings(found)
    assert stats.inputs >= 70  # hypothesis may skip a few draws, never most


def test_quick_cli_run(tmp_path, quick_seeds):
    """A few mutated inputs through the real command line: no traceback, exit 0/1, JSON parses."""
    stats = fuzz.Stats()
    found = fuzz.run_mutations(3, seed=11, workdir=tmp_path, findings_dir=None, stats=stats, cli_every=1,
                               log=lambda s: None, big_file=False)
    _no_findings(found)


def test_grammar_generator_works_with_installed_lark():
    """from_lark over the parser's grammar; generated files with tame leaves really parse."""
    from hypothesis import HealthCheck, given, settings
    from lark.exceptions import UnexpectedInput

    from gaitdsl.parse import parser

    drawn = []

    @settings(max_examples=40, database=None, deadline=None, suppress_health_check=list(HealthCheck))
    @given(fuzz.grammar_strategy())
    def collect(text):
        drawn.append(text)

    collect()
    assert len(drawn) >= 20
    tame = [t for t in drawn if not any(h in t for h in fuzz.HOSTILE_NUMBERS if not h[0].isdigit())]
    parsed = 0
    for text in tame:
        try:
            parser().parse(text)
            parsed += 1
        except UnexpectedInput:
            pass  # e.g. a generated NAME that is a keyword, or one glued to the next word
        except Exception as e:  # the postlexer's glued-keyword signal is also fine
            assert type(e).__name__ == "_GluedKeyword", repr(e)
    assert parsed >= len(tame) // 3, (parsed, len(tame))


def test_every_mutator_changes_something():
    import random

    text = fuzz.seeds()["tripod.gait"]
    others = list(fuzz.seeds().values())
    for m in fuzz.MUTATORS + fuzz.MUTATORS_RARE:
        r = random.Random(3)
        assert any(m(r, text) != text for _ in range(20)), m.__name__
    assert fuzz._m_crossover(random.Random(1), text, others) != text


def test_invariant_catches_what_it_should(tmp_path, monkeypatch):
    """The checker of the invariant itself: a raising check and an unlocated diagnostic are findings."""
    f = tmp_path / "x.gait"
    f.write_text("robot r { leg 1 }\n", encoding="utf-8")
    assert fuzz.check_invariant(f) is None

    def boom(paths):
        raise ZeroDivisionError("boom")

    monkeypatch.setattr(fuzz.api, "check", boom)
    assert fuzz.check_invariant(f).kind == "exception"
    monkeypatch.undo()

    real = fuzz.api.check

    def unlocated(paths):
        res = real(paths)
        res.checked.diagnostics.add("G307", "no location", None)
        return res

    monkeypatch.setattr(fuzz.api, "check", unlocated)
    assert fuzz.check_invariant(f).kind == "bad-diagnostic"


def test_hang_is_reported_not_waited_for(tmp_path, monkeypatch):
    f = tmp_path / "x.gait"
    f.write_text("robot r { leg 1 }\n", encoding="utf-8")

    def forever(paths):
        while True:
            pass

    monkeypatch.setattr(fuzz, "TIME_LIMIT_S", 0.5)
    monkeypatch.setattr(fuzz.api, "check", forever)
    t0 = time.monotonic()
    assert fuzz.check_invariant(f).kind == "hang"
    assert time.monotonic() - t0 < 5


# ----------------------------------------------------------------- regressions found by fuzzing

def _codes(path: Path) -> list[str]:
    res = gaitdsl.check([path.as_posix()])
    for d in res.diagnostics:
        assert d.code in CODES and d.span is not None and d.span.line >= 1 and d.span.column >= 1
    return [d.code for d in res.diagnostics]


def test_import_path_too_long_is_a_located_error(tmp_path):
    """OSError ENAMETOOLONG from the import's stat used to escape check() (found by fuzzing)."""
    f = tmp_path / "long.gait"
    f.write_text('import "' + "keyframes linear {" * 300 + 'x.gait"\nrobot r { leg 1 }\n', encoding="utf-8")
    res = gaitdsl.check([f.as_posix()])
    (d,) = res.diagnostics
    assert (d.code, d.span.line, d.span.column) == ("G201", 1, 8)
    assert len(d.message) < 400


def test_import_path_with_nul_byte_is_a_located_error(tmp_path):
    f = tmp_path / "nul.gait"
    f.write_text('import "a\x00b.gait"\nrobot r { leg 1 }\n', encoding="utf-8")
    assert _codes(f) in (["G201"], ["G101"], ["G102"])


@pytest.mark.parametrize("digits", ["\u1045", "\u0660.\u0666\u0663", "\U0001d7cf", "\u0967"])
def test_non_ascii_digits_are_not_numbers(tmp_path, digits):
    """`\\d` in the NUM pattern matches other scripts' digits; Fraction would read `၅` as 5."""
    f = tmp_path / "u.gait"
    f.write_text("robot r { leg 1 valid when stance >= 1 }\n"
                 f"gait g on r {{ period {digits} s offset 0 duty 0.5 }}\n", encoding="utf-8")
    res = gaitdsl.check([f.as_posix()])
    codes = [(d.code, d.span.line, d.span.column) for d in res.diagnostics]
    assert codes and codes[0][0] in ("G101", "G102") and codes[0][1:] == (2, 22), codes
    assert res.errors


def test_ten_megabyte_file_is_refused_quickly(tmp_path):
    f = tmp_path / "big.gait"
    f.write_bytes(b"robot r { leg 1 }\n" + b"#" * (10 * 1024 * 1024) + b"\n")
    t0 = time.monotonic()
    assert _codes(f) == ["G501"]
    assert time.monotonic() - t0 < 2


def test_json_reports_are_strict_json_for_hostile_numbers(tmp_path):
    f = tmp_path / "n.gait"
    f.write_text("robot r { leg 1 joint hip rotary valid when stance >= 0 }\n"
                 "gait g on r { period 1e-100 s offset 0 duty 0.5 stride 1e15 m "
                 "shape hip = buehler(sweep 1e-100 rad, center 1e15 rad) }\n", encoding="utf-8")
    res = gaitdsl.check([f.as_posix()])
    json.dumps(res.reports(), allow_nan=False)
    json.dumps([d.to_json() for d in res.diagnostics], allow_nan=False)


# ----------------------------------------------------------------- the long run

@pytest.mark.fuzz
def test_long_fuzz_run(tmp_path):
    """`pytest -m fuzz`: 20,000 inputs (the 100,000-input run is scripts/fuzz.py)."""
    stats = fuzz.Stats()
    found = fuzz.run_mutations(14_000, seed=99, workdir=tmp_path, findings_dir=tmp_path / "findings",
                               stats=stats)
    found += fuzz.run_grammar(6_000, seed=99, workdir=tmp_path, findings_dir=tmp_path / "findings", stats=stats)
    _no_findings(found)


@pytest.mark.parametrize("center", ["1e7", "1e9", "4294967296"])
def test_huge_buehler_center_compiles(tmp_path, center):
    """The table verifier's continuity tolerance was absolute, so rounding at 1e9 rad made a
    correct table fail as TableError (an internal error; found by fuzzing)."""
    from gaitdsl.api import table_of

    f = tmp_path / "c.gait"
    f.write_text("robot r { leg 1 joint hip rotary valid when stance >= 0 }\n"
                 "gait g on r { period 1 s offset 0 duty 0.63 "
                 f"shape hip = buehler(sweep 0.6981 rad, center {center} rad) }}\n", encoding="utf-8")
    res = gaitdsl.check([f.as_posix()])
    assert res.errors == []
    for n in (37, 1000):
        t = table_of(res, "g", n)
        assert t.position.shape == (n, 1, 1)


def test_transition_with_a_huge_end_answers_quickly(tmp_path):
    """A typo `end 813175 s` (for 813/175 s) made the timeline walk every cycle up to it,
    minutes per file (found by fuzzing); now a located G505."""
    lib = fuzz.library_dir(tmp_path)
    f = lib / "tripod_to_stair.gait"
    f.write_text(f.read_text(encoding="utf-8").replace("end 19195487/46540000 s", "end 813175 s"),
                 encoding="utf-8")
    old = fuzz.TIME_LIMIT_S
    fuzz.TIME_LIMIT_S = 10.0
    try:
        assert fuzz.check_invariant(f, compile_clean=False) is None
    finally:
        fuzz.TIME_LIMIT_S = old
    res = fuzz.api.check([f.as_posix()])
    assert [d.code for d in res.errors] == ["G505"]
