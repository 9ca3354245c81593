"""The front end's own invariants: keywords come from the grammar, diagnostics keep their order."""

import pytest

from gaitdsl import parse
from gaitdsl.errors import GaitError
from gaitdsl.parse import parse_text

# The hand-written list parse.py carried before the keywords were read from the grammar.
HAND_KEYWORDS = frozenset(
    """import robot leg at joint rotary limited max speed com group valid when stance pause
    allowed forbidden or and not always margin gait on period frequency stride offset duty
    shape buehler keyframes linear cubic flight lift transition from to target end family in""".split()
)


def test_keywords_are_the_grammars_words():
    assert parse.keywords() == HAND_KEYWORDS
    assert parse.KEYWORDS == HAND_KEYWORDS
    from gaitdsl.parse import KEYWORDS

    assert KEYWORDS is parse.keywords()


def test_unknown_attribute_is_still_an_attribute_error():
    with pytest.raises(AttributeError):
        parse.NO_SUCH_NAME  # noqa: B018


MANY_ERRORS = """\
robot leg {
  leg and "x" at (1e999, 5/0)
  joint gait limited(1e999 deg, -1e999 deg) max speed 1e999 deg/s
  joint robot rotary max speed 1e999 deg/s
  group valid = 1 2
  com at (1e-200, 3)
  valid when not not stance >= 1e999 and margin > 1/0 or always
}
shape robot = buehler(sweep 1e999 deg, center 7/0 deg)
gait transition on leg { period 1e999 s  leg 1 offset 1e999 shape hip = keyframes cubic { stance 0: 1e999 deg flight 1/0: 0 deg }
  valid when stance >= 1e999 }
"""


def test_diagnostics_keep_their_order():
    """File order, except a block's own name (checked when the block ends) and a joint's
    name (checked after its limits): the order they have always been reported in."""
    with pytest.raises(GaitError) as e:
        parse_text(MANY_ERRORS, "f.gait")
    assert [(d.code, d.span.line, d.span.column) for d in e.value.diagnostics] == [
        ("G211", 2, 7), ("G105", 2, 19), ("G316", 2, 26), ("G105", 3, 22), ("G105", 3, 33), ("G211", 3, 9),
        ("G105", 3, 55), ("G211", 4, 9), ("G105", 4, 32), ("G211", 5, 9), ("G105", 6, 11), ("G105", 7, 32),
        ("G316", 7, 51), ("G211", 1, 7), ("G211", 9, 7), ("G105", 9, 29), ("G316", 9, 47), ("G105", 10, 33),
        ("G105", 10, 55), ("G105", 10, 101), ("G316", 10, 118), ("G105", 11, 24), ("G211", 10, 6),
    ]


def test_nothing_below_a_too_deep_rule_is_read():
    text = "robot r { valid when " + "not " * 70 + "stance >= 1e999 }\n"
    with pytest.raises(GaitError) as e:
        parse_text(text, "f.gait")
    assert [d.code for d in e.value.diagnostics] == ["G504"]
    assert e.value.diagnostics[0].span.column == 22 + 4 * (parse.MAX_RULE_DEPTH + 1)


def test_a_long_chain_is_one_level():
    text = "robot r { valid when " + " and ".join(f"stance >= {i}" for i in range(5000)) + " }\n"
    rule = parse_text(text, "f.gait").decls[0].items[0].rule
    depth = 0
    while hasattr(rule, "left"):
        rule, depth = rule.left, depth + 1
    assert depth == 4999


def test_transition_lines_are_named_tuples_in_the_old_order():
    text = """robot r { leg 1 joint hip rotary }
transition t on r { from a at 1/3 to b at 0 target period 1 s leg 1 flight 0 -> 1/2 end 1 s }
"""
    t = parse_text(text, "f.gait").decls[1]
    (src,), (tper,) = t.source, t.target_period
    assert src == (src.gait, src.phase, src.span) and src.gait.text == "a" and src.phase.text == "1/3"
    assert tper == (tper.value, tper.span) and tper.value.unit.name == "s"
