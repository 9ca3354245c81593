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
