"""The diagnostics corpus (mypy-style): every case in tests/diagnostics/ is a small bad
`.gait` file, or a folder of them, whose comments say exactly which diagnostics gaitc must
give. Annotation format, in a comment on any line of a case file:

    leg 7 duty 0.5          # E: G205 col 9
    # E: G103 line 5 col 1

`E:` is an error and `W:` a warning; `CODE col N` is at column N of the annotated line,
`CODE line L col N` at line L, column N of the same file (for positions a comment cannot
stand on, like the end of the file). Several annotations may share a line. A case passes
when the diagnostics of `gaitdsl.check([case])` are exactly the annotated ones: none
missing, none extra, none twice. Files and folders whose names start with `ok_` must give
no diagnostics at all.

Cases that need generated input (a file over the size limit, a 65-file import chain) are
built in tmp_path by the tests at the bottom.
"""

from __future__ import annotations

import json
import re
from collections import Counter
from pathlib import Path

import pytest
from conftest import run_gaitc

import gaitdsl
from gaitdsl.errors import CODES
from gaitdsl.loader import MAX_FILE_BYTES, MAX_IMPORT_DEPTH

CORPUS = Path(__file__).resolve().parent / "diagnostics"
ANNOTATION = re.compile(r"\b([EW]): (G\d{3})(?: line (\d+))? col (\d+)\b")
SEVERITY = {"E": "error", "W": "warning"}

# Codes no corpus file can trigger yet, each with the reason. Remove a code from here when
# its checker lands (the coverage test then demands a corpus file for it).
NOT_REACHABLE_YET = {
    "G412": "raised by `gaitc transition` when its search finds nothing, not by a source file",
    "G345": "no longer emitted: transitions take gaits with several stance windows per leg (issue 14)",
}
# Codes covered by the generated-input tests below rather than by a corpus file.
GENERATED = {"G501": "test_g501_file_too_large", "G503": "test_g503_imports_nested_too_deeply"}
# Bridge codes (G6xx) are about other formats' files (OCS2's gait.info), not .gait sources:
# tests/test_bridges.py covers each of them.
BRIDGES = {c for c in CODES if c.startswith("G6")}


def cases() -> list[Path]:
    return sorted(p for p in CORPUS.iterdir() if p.suffix == ".gait" or p.is_dir())


def case_files(case: Path) -> list[Path]:
    return sorted(case.rglob("*.gait")) if case.is_dir() else [case]


def expected(case: Path) -> Counter:
    out: Counter = Counter()
    for f in case_files(case):
        text = f.read_bytes().decode("utf-8", "replace")
        for lineno, line in enumerate(text.splitlines(), 1):
            if "#" not in line:
                continue
            for m in ANNOTATION.finditer(line[line.index("#"):]):
                sev, code, at_line, col = m.groups()
                out[(f.resolve().as_posix(), code, SEVERITY[sev], int(at_line or lineno), int(col))] += 1
    return out


def actual(diagnostics) -> Counter:
    out: Counter = Counter()
    for d in diagnostics:
        assert d.span is not None, f"{d.code} has no location: {d.message}"
        f = d.span.file if d.span.file.startswith("@") else Path(d.span.file).resolve().as_posix()
        out[(f, d.code, d.severity, d.span.line, d.span.column)] += 1
    return out


def describe(c: Counter) -> str:
    return "\n".join(f"    {Path(k[0]).name}:{k[3]}:{k[4]} {k[2]}[{k[1]}]" + (f" x{n}" if n > 1 else "")
                     for k, n in sorted(c.items())) or "    (none)"


def test_corpus_is_not_empty():
    assert len(cases()) > 40


@pytest.mark.parametrize("case", cases(), ids=lambda p: p.name)
def test_case(case: Path):
    want = expected(case)
    if case.name.startswith("ok_"):
        assert not want, "an ok_ case must not carry annotations"
    else:
        assert want, f"{case.name} has no `# E:` or `# W:` annotation"
    res = gaitdsl.check([case.as_posix()])
    got = actual(res.diagnostics)
    missing, extra = want - got, got - want
    messages = "\n".join(f"    {d.code} {d.span.line}:{d.span.column} {d.message}" for d in res.diagnostics)
    assert not missing and not extra, (f"\n  missing:\n{describe(missing)}\n  unexpected:\n{describe(extra)}"
                                       f"\n  all diagnostics:\n{messages}")


@pytest.mark.parametrize("case", cases(), ids=lambda p: p.name)
def test_case_diagnostics_are_complete(case: Path):
    """Every diagnostic has a registered code with the registry's severity, a span that lies
    inside its file, a message; and errors with a fix in words carry a hint."""
    res = gaitdsl.check([case.as_posix()])
    for d in res.diagnostics:
        assert d.code in CODES and d.severity == CODES[d.code].severity
        assert d.message and not d.message.endswith(".")
        s = d.span
        assert s.line >= 1 and s.column >= 1 and (s.end_line, s.end_column) >= (s.line, s.column)
        src = res.sources.get(s.file)
        if src is not None:  # a file that could not be decoded has no source text
            lines = src.splitlines() or [""]
            assert s.line <= len(lines) + 1
            if s.line <= len(lines):
                assert s.column <= len(lines[s.line - 1]) + 2
        assert d.hint is None or d.hint.strip()
        if d.severity == "error":  # an error always says what to do about it
            assert d.hint, f"{d.code} has no hint: {d.message}"


def test_every_user_facing_code_has_a_case():
    covered = set()
    for case in cases():
        covered |= {k[1] for k in expected(case)}
    for code, why in NOT_REACHABLE_YET.items():
        assert code in CODES and why
        assert code not in covered, f"{code} is reachable now: remove it from NOT_REACHABLE_YET"
    assert set(GENERATED) <= set(CODES)
    missing = set(CODES) - covered - set(NOT_REACHABLE_YET) - set(GENERATED) - BRIDGES
    assert not missing, f"codes with no corpus file: {sorted(missing)}"
    for test in GENERATED.values():
        assert test in globals()


def test_cli_json_agrees_with_the_api(tmp_path):
    """The CLI's JSON diagnostics are the library's, field for field, for a few cases."""
    for name in ("G205_unknown_leg.gait", "G302_missing_unit.gait", "G202_import_cycle"):
        case = CORPUS / name
        p = run_gaitc("check", "validity", "--format", "json", case.as_posix())
        assert p.returncode == 1, p.stderr
        doc = json.loads(p.stdout)
        assert doc["diagnostics"] == [d.to_json() for d in gaitdsl.check([case.as_posix()]).diagnostics]
        assert Counter((d["code"], d["line"], d["column"]) for d in doc["diagnostics"]) == \
            Counter((k[1], k[3], k[4]) for k in expected(case))


# ----------------------------------------------------------------- generated cases

ROBOT = "robot r { leg 1 }\n"


def test_g501_file_too_large(tmp_path):
    big = tmp_path / "big.gait"
    filler = "# " + "x" * 98 + "\n"
    big.write_text(ROBOT + filler * (MAX_FILE_BYTES // len(filler) + 1), encoding="utf-8")
    assert big.stat().st_size > MAX_FILE_BYTES
    main = tmp_path / "main.gait"
    main.write_text('import "big.gait"\n', encoding="utf-8")
    res = gaitdsl.check([main.as_posix()])
    assert [(d.code, d.span.line, d.span.column) for d in res.diagnostics] == [("G501", 1, 8)]
    assert res.diagnostics[0].hint
    # named on the command line it has no import to point at, but still a located error
    res = gaitdsl.check([big.as_posix()])
    assert [d.code for d in res.diagnostics] == ["G501"]
    assert res.diagnostics[0].span is not None and res.diagnostics[0].span.line == 1


def test_g501_boundary_file_is_read(tmp_path):
    f = tmp_path / "edge.gait"
    f.write_text(ROBOT + "#" * (MAX_FILE_BYTES - len(ROBOT) - 1) + "\n", encoding="utf-8")
    assert f.stat().st_size == MAX_FILE_BYTES
    assert gaitdsl.check([f.as_posix()]).diagnostics == []


def test_g503_imports_nested_too_deeply(tmp_path):
    n = MAX_IMPORT_DEPTH + 5
    for i in range(n):
        body = f'import "f{i + 1}.gait"\n' if i + 1 < n else ROBOT
        (tmp_path / f"f{i}.gait").write_text(body, encoding="utf-8")
    res = gaitdsl.check([(tmp_path / "f0.gait").as_posix()])
    got = [(Path(d.span.file).name, d.code, d.span.line, d.span.column) for d in res.diagnostics]
    assert got == [(f"f{MAX_IMPORT_DEPTH - 1}.gait", "G503", 1, 8)]
    assert res.diagnostics[0].hint


def test_import_chain_at_the_limit_is_fine(tmp_path):
    n = MAX_IMPORT_DEPTH
    for i in range(n):
        body = f'import "f{i + 1}.gait"\n' if i + 1 < n else ROBOT
        (tmp_path / f"f{i}.gait").write_text(body, encoding="utf-8")
    assert gaitdsl.check([(tmp_path / "f0.gait").as_posix()]).diagnostics == []


def test_g504_long_flat_chains_are_not_deep(tmp_path):
    chain = " and ".join(["stance >= 1"] * 3000)
    f = tmp_path / "chain.gait"
    f.write_text(f"robot r {{ leg 1 valid when {chain} }}\n", encoding="utf-8")
    assert gaitdsl.check([f.as_posix()]).diagnostics == []


def test_g504_very_deep_rule_is_an_error_not_a_crash(tmp_path):
    f = tmp_path / "deep.gait"
    f.write_text("robot r { leg 1 valid when " + "not " * 5000 + "stance >= 1 }\n", encoding="utf-8")
    res = gaitdsl.check([f.as_posix()])
    assert [d.code for d in res.diagnostics] == ["G504"]
    f.write_text("robot r { leg 1 valid when " + "(" * 5000 + "stance >= 1" + ")" * 5000 + " }\n",
                 encoding="utf-8")
    assert [d.code for d in gaitdsl.check([f.as_posix()]).diagnostics] == []


def test_hints_say_exactly_what_to_write(write):
    write("robots/r1.gait", "robot r1 {\n    leg 1\n    valid when stance >= 1\n}\n")
    g = write("gaits/g.gait", "gait g on r1 {\n    period 1 s\n    offset 0\n    duty 0.5\n}\n")
    res = gaitdsl.check([str(g.parent.parent / "robots" / "r1.gait"), str(g)])
    [d] = res.errors
    assert d.code == "G204" and d.hint.endswith('add `import "../robots/r1.gait"`')  # pasteable, relative to g.gait
    both = write("both.gait", 'import "robots/r1.gait"\ngait g on r1 {\n    period 1 s\n    frequency 1 Hz\n'
                              "    offset 0\n    duty 0.5\n}\n")
    [d] = gaitdsl.check([str(both)]).errors
    assert (d.code, d.span.line) == ("G306", 4)
    assert "`frequency` and `period` set the same thing" in d.message and "not both" in d.hint
