"""docs/errors.md is generated from the registry; docs/language.md's examples really check."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import gaitdsl
from gaitdsl.errors import CODES, errors_markdown

DOCS = Path(__file__).resolve().parent.parent / "docs"


def test_errors_md_is_generated_from_the_registry():
    assert (DOCS / "errors.md").read_text(encoding="utf-8") == errors_markdown(), \
        "regenerate it: python -m gaitdsl.errors > docs/errors.md"


def test_every_code_has_a_fix_and_an_example():
    for code, c in CODES.items():
        assert re.fullmatch(r"G[1-6]\d\d", code)
        assert c.title and c.example and c.fix.strip() and c == code
        assert f"### {code}" in errors_markdown()


def _examples() -> list[tuple[int, str]]:
    text = (DOCS / "language.md").read_text(encoding="utf-8")
    return [(text[: m.start()].count("\n") + 1, m.group(1))
            for m in re.finditer(r"```gait\n(.*?)```", text, re.S)]


def test_language_md_has_examples():
    assert len(_examples()) >= 8


@pytest.mark.parametrize("line,source", _examples(), ids=lambda x: str(x) if isinstance(x, int) else "")
def test_language_md_example_checks_cleanly(line, source, tmp_path):
    f = tmp_path / "example.gait"
    f.write_text(source, encoding="utf-8")
    res = gaitdsl.check([f.as_posix()])
    assert [(d.code, d.span.line if d.span else None, d.message) for d in res.diagnostics] == [], \
        f"docs/language.md example at line {line}"


# ------------------------------------------------------------------ docs/families.md: the pasted outputs are real

def _families_blocks() -> list[tuple[str, str]]:
    text = (DOCS / "families.md").read_text(encoding="utf-8")
    return [(m.group(1), m.group(2)) for m in re.finditer(r"^ *```(\w*)\n(.*?)^ *```", text, re.S | re.M)]


def _families_files() -> dict[str, str]:
    """The files the examples are run on: each whole-file ```gait block of families.md, named by
    the `$ gaitc check validity NAME.gait` block that follows it."""
    blocks, out, last = _families_blocks(), {}, None
    for lang, body in blocks:
        if lang == "gait" and "\nfamily " in body and "import" in body:
            last = body
        m = re.match(r"\$ gaitc check validity (\w+\.gait)\n", body)
        if m and last is not None:
            out[m.group(1)] = last
    return out


def _families_runs() -> list[tuple[str, str]]:
    return [(b.splitlines()[0][2:], b.split("\n", 1)[1]) for lang, b in _families_blocks()
            if lang == "" and b.startswith("$ gaitc check validity")]


def test_families_md_examples():
    files = _families_files()
    assert {"climb.gait", "lag.gait"} <= set(files)
    for name in ("climb.gait", "lag.gait"):  # (the figures are drawn from these files)
        assert files[name] == (Path(__file__).parent / "data" / "families" / name).read_text(encoding="utf-8")
    assert len(_families_runs()) >= 3


@pytest.mark.parametrize("command,expected", _families_runs(), ids=lambda x: x if x.startswith("gaitc") else "")
def test_families_md_check_output_is_what_gaitc_prints(command, expected, tmp_path):
    from conftest import run_gaitc

    for name, source in _families_files().items():
        (tmp_path / name).write_text(source, encoding="utf-8")
    r = run_gaitc(*command.split()[1:], cwd=tmp_path)
    assert r.stdout + r.stderr == expected, command


def test_families_md_player_snippet_prints_what_it_shows(tmp_path):
    import os
    import subprocess
    import sys

    from conftest import run_gaitc

    blocks = _families_blocks()
    k = next(i for i, (lang, b) in enumerate(blocks) if lang == "python" and "FamilyPlayer" in b)
    compile_cmd, code, shown = blocks[k - 1][1], blocks[k][1], blocks[k + 1][1]
    assert compile_cmd.startswith("$ gaitc compile climb.gait -f npz --grid")
    (tmp_path / "climb.gait").write_text(_families_files()["climb.gait"], encoding="utf-8")
    assert run_gaitc(*compile_cmd.split()[2:], cwd=tmp_path).returncode == 0
    env = dict(os.environ, PYTHONPATH=str(DOCS.parent))
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, env=env,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout == shown
