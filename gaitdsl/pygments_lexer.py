"""A Pygments lexer for `.gait` files, so Sphinx, MkDocs and anything else built on Pygments
highlight ```` ```gait ```` blocks.

It is registered as the `gait` lexer through the `pygments.lexers` entry point in
pyproject.toml. Pygments is not a dependency of gaitc (install the `[docs]` extra, or any
Pygments ≥ 2.12): nothing else in gaitdsl imports this module.

The keyword and unit lists are the language's own: `tests/test_pygments.py` compares them with
`gaitdsl.parse.KEYWORDS` and `UNITS`, and checks every bundled file and every ```` ```gait ````
block of the docs lexes without an error token. The states follow the grammar's blocks
(`grammar/gait.lark`) so a name is told apart by where it stands: `shape NAME =` declares a
shape at the top level but sets a joint's shape inside a gait, and `leg ID` declares a leg in
a robot but refers to one in a gait or transition.

Token types: keywords `Keyword.*`; a unit after a number or a point `Keyword.Type`; numbers
(`1/3` is one) `Number`; robots `Name.Class`; gaits, transitions and shapes `Name.Function`;
joints and groups `Name.Variable`; leg ids `Name.Constant`; shape parameters and a `sim { … }`
block's parts and properties `Name.Attribute`.
"""

from __future__ import annotations

from pygments.lexer import RegexLexer, bygroups, default, include, words  # type: ignore[import-untyped]
from pygments.token import (  # type: ignore[import-untyped]
    Comment,
    Keyword,
    Name,
    Number,
    Operator,
    Punctuation,
    String,
    Whitespace,
)

__all__ = ["GaitLexer"]

# The grammar's words by role (together: gaitdsl.parse.KEYWORDS).
DECLARATIONS = ("robot", "gait", "shape", "transition", "family")
NAMESPACE = ("import",)
LOGICAL = ("and", "or", "not")
CONSTANTS = ("always", "allowed", "forbidden", "rotary", "limited", "linear", "cubic")
SETTINGS = ("leg", "at", "joint", "max", "speed", "com", "group", "valid", "when", "stance", "pause", "margin",
            "on", "period", "frequency", "stride", "offset", "duty", "buehler", "keyframes", "flight", "lift",
            "from", "to", "target", "end", "in")
KEYWORDS = DECLARATIONS + NAMESPACE + LOGICAL + CONSTANTS + SETTINGS
UNITS = ("rad/s", "deg/s", "deg", "rad", "ms", "s", "Hz", "cm", "mm", "m")  # gaitdsl.parse.UNITS

_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
_NUM = r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
# longest first, and not the start of a longer word: `s` is a unit, `stance` is not
_UNIT = "(?:" + "|".join(sorted(UNITS, key=len, reverse=True)) + ")(?![A-Za-z0-9_/])"
_ANY_KEYWORD = r"\b(?:" + "|".join(KEYWORDS) + r")\b"
_SHAPE_REF = rf"(?:(\s*)(?!(?:buehler|keyframes)\b)({_NAME}))?"
# a family's parameter in a value, with the unit that may follow it (`10 turn deg`)
_PARAM = (rf"(?!{_ANY_KEYWORD})({_NAME})(?:([ \t]+)({_UNIT}))?", bygroups(Name.Variable, Whitespace, Keyword.Type))


class GaitLexer(RegexLexer):
    """The .gait language of gaitc: robots, gaits, shapes, transitions and families."""

    name = "gait"
    aliases = ["gait"]
    filenames = ["*.gait"]
    mimetypes = ["text/x-gait"]

    tokens = {
        "root": [
            include("space"),
            (rf"\b(robot)\b(\s*)({_NAME})?", bygroups(Keyword.Declaration, Whitespace, Name.Class), "robot"),
            (rf"\b(family)\b(\s*)({_NAME})?", bygroups(Keyword.Declaration, Whitespace, Name.Function), "family"),
            (rf"\b(gait)\b(\s+)({_NAME})(\s*)(=)(\s*)({_NAME})(\s*)(\()",
             bygroups(Keyword.Declaration, Whitespace, Name.Function, Whitespace, Operator, Whitespace, Name.Function,
                      Whitespace, Punctuation), "arguments"),
            (rf"\b(gait)\b(\s+)({_NAME})?(?:(\s+)(on)\b(\s+)({_NAME})?)?",
             bygroups(Keyword.Declaration, Whitespace, Name.Function, Whitespace, Keyword, Whitespace, Name.Class),
             "block"),
            (rf"\b(transition)\b(\s+)({_NAME})?(?:(\s+)(on)\b(\s+)({_NAME})?)?",
             bygroups(Keyword.Declaration, Whitespace, Name.Function, Whitespace, Keyword, Whitespace, Name.Class),
             "transition"),
            (rf"\b(shape)(\s+)({_NAME})(\s*)(=){_SHAPE_REF}",
             bygroups(Keyword.Declaration, Whitespace, Name.Function, Whitespace, Operator, Whitespace,
                      Name.Function)),
            include("common"),
        ],
        "space": [
            (r"\s+", Whitespace),
            (r"#.*?$", Comment.Single),
        ],
        "robot": [
            include("space"),
            (r"\}", Punctuation, "#pop"),
            (r"\b(leg)(\s+)([A-Za-z0-9_]+)", bygroups(Keyword, Whitespace, Name.Constant)),
            (rf"\b(joint)(\s+)({_NAME})", bygroups(Keyword, Whitespace, Name.Variable)),
            (rf"\b(group)(\s+)({_NAME})(\s*)(=)", bygroups(Keyword, Whitespace, Name.Variable, Whitespace, Operator),
             "group"),
            (r"\b(sim)(\s*)(\{)", bygroups(Keyword, Whitespace, Punctuation), "sim"),
            include("common"),
        ],
        "sim": [  # a robot's sim { … } block: parts and properties, numbers with units (kg too)
            include("space"),
            (r"\}", Punctuation, "#pop"),
            (rf"(?<![A-Za-z0-9_.])({_NUM})([ \t]*)(kg)(?![A-Za-z0-9_/])", bygroups(Number, Whitespace, Keyword.Type)),
            include("number"),
            (_NAME, Name.Attribute),
            (r"[(),]", Punctuation),
        ],
        "group": [
            (r"[ \t\f\r]+", Whitespace),
            (rf"(?!{_ANY_KEYWORD})[A-Za-z0-9_]+\b", Name.Constant),
            default("#pop"),
        ],
        "block": [  # a gait's body
            include("space"),
            (r"\}", Punctuation, "#pop"),
            (r"\b(leg)(\s+)([A-Za-z0-9_]+)", bygroups(Keyword, Whitespace, Name.Constant)),
            (rf"\b(shape)(\s+)({_NAME})(\s*)(=){_SHAPE_REF}",
             bygroups(Keyword.Declaration, Whitespace, Name.Variable, Whitespace, Operator, Whitespace,
                      Name.Function)),
            include("common"),
        ],
        "family": [  # a family's head: `(p in [lo, hi], …) on ROBOT`, then its body
            include("space"),
            (rf"\b(on)\b(\s*)({_NAME})?", bygroups(Keyword, Whitespace, Name.Class)),
            (r"\{", Punctuation, ("#pop", "family_block")),
            include("number"),
            (r"\bin\b", Keyword),
            (_NAME, Name.Variable),
            (r"[\[\](),]", Punctuation),
        ],
        "family_block": [  # a gait's body whose values may name parameters; `leg 1 2 3 …`
            include("space"),
            (r"\}", Punctuation, "#pop"),
            (r"\b(leg)\b", Keyword, "legs"),
            (rf"\b(shape)(\s+)({_NAME})(\s*)(=){_SHAPE_REF}",
             bygroups(Keyword.Declaration, Whitespace, Name.Variable, Whitespace, Operator, Whitespace,
                      Name.Function)),
            (r"\b(buehler)(\s*)(\()", bygroups(Keyword, Whitespace, Punctuation), "buehler"),
            (r"\bkeyframes\b", Keyword, "keyframes"),
            include("number"),
            (rf"(?={_ANY_KEYWORD})", Keyword, "keyword"),
            _PARAM,
            include("common"),
        ],
        "keyword": [
            (rf"\b(stance)(\s*)(\()(\s*)({_NAME})(\s*)(\))",
             bygroups(Keyword, Whitespace, Punctuation, Whitespace, Name.Variable, Whitespace, Punctuation), "#pop"),
            (words(CONSTANTS, prefix=r"\b", suffix=r"\b"), Keyword.Constant, "#pop"),
            (words(DECLARATIONS + LOGICAL + SETTINGS, prefix=r"\b", suffix=r"\b"), Keyword, "#pop"),
        ],
        "legs": [  # the leg ids after `leg` in a family, up to the setting's keyword
            (r"[ \t\f\r\n]+", Whitespace),
            (rf"(?!{_ANY_KEYWORD})[A-Za-z0-9_]+\b", Name.Constant),
            default("#pop"),
        ],
        "arguments": [  # a member's `(p = v, …)`
            include("space"),
            (r"\)", Punctuation, "#pop"),
            include("number"),
            (_NAME, Name.Variable),
            (r"[=,]", Punctuation),
        ],
        "transition": [
            (rf"\b(from|to)(\s+)({_NAME})", bygroups(Keyword, Whitespace, Name.Function)),
            include("block"),
        ],
        "buehler": [
            include("space"),
            (r"\)", Punctuation, "#pop"),
            include("number"),
            (rf"({_NAME})([ \t]+)({_UNIT})", bygroups(Name.Attribute, Whitespace, Keyword.Type)),
            (_NAME, Name.Attribute),
            include("common"),
        ],
        "keyframes": [
            include("space"),
            (r"\}", Punctuation, "#pop"),
            include("number"),
            (rf"(?={_ANY_KEYWORD})", Keyword, "keyword"),
            _PARAM,
            include("common"),
        ],
        "string": [
            (r'"', String.Double, "#pop"),
            (r"\\.", String.Escape),
            (r'[^"\\\n]+', String.Double),
            (r"\n", String.Double, "#pop"),  # an unclosed string ends with its line, as the grammar's STRING does
        ],
        "number": [
            (rf"(?<![A-Za-z0-9_.])({_NUM}(?:\s*/\s*{_NUM})?)(?:([ \t]*)({_UNIT}))?",
             bygroups(Number, Whitespace, Keyword.Type)),
        ],
        "common": [
            include("space"),
            (r'"', String.Double, "string"),
            (r"\b(buehler)(\s*)(\()", bygroups(Keyword, Whitespace, Punctuation), "buehler"),
            (r"\bkeyframes\b", Keyword, "keyframes"),
            (rf"\b(stance)(\s*)(\()(\s*)({_NAME})(\s*)(\))",
             bygroups(Keyword, Whitespace, Punctuation, Whitespace, Name.Variable, Whitespace, Punctuation)),
            (words(DECLARATIONS, prefix=r"\b", suffix=r"\b"), Keyword.Declaration),
            (words(NAMESPACE, prefix=r"\b", suffix=r"\b"), Keyword.Namespace),
            (words(CONSTANTS, prefix=r"\b", suffix=r"\b"), Keyword.Constant),
            (words(LOGICAL + SETTINGS, prefix=r"\b", suffix=r"\b"), Keyword),
            include("number"),
            (rf"(\))(\s*)({_UNIT})", bygroups(Punctuation, Whitespace, Keyword.Type)),
            (r"->|>=|<=|==|[=<>+\-*/]", Operator),
            (r"[{}(),:]", Punctuation),
            (_NAME, Name),
        ],
    }
