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
