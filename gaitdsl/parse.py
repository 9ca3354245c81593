"""Stage 1: text → syntax tree (`gaitdsl.ast`), with friendly syntax errors.

The Lark LALR parser keeps positions (`propagate_positions=True`) and is cached on disk
(`cache=True`) so start-up stays light. A syntax error becomes one located diagnostic with
a stable code, the expected tokens in words, and a hint for the common cases.
"""

from __future__ import annotations

import re
from fractions import Fraction
from functools import lru_cache

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken
from lark.lark import PostLex

from . import ast
from .errors import Diagnostic, GaitError, Span, diag
from .resources import grammar_file

KEYWORDS = frozenset(
    """import robot leg at joint rotary limited max speed com group valid when stance pause
    allowed forbidden or and not always margin gait on period frequency stride offset duty
    shape buehler keyframes linear cubic flight lift transition from to target end""".split()
)
UNITS = ("deg", "rad", "s", "ms", "Hz", "m", "cm", "mm", "rad/s", "deg/s")
MAX_EXPONENT = 1000  # |exponent| of a decimal literal; refused before building a huge Fraction
MAX_DIGITS = 60  # digits in a decimal literal (one with a point or an exponent)
# digits in a whole-number literal, e.g. each part of a fraction `p/q`: exact times that
# gaitc writes with long coprime denominators run to hundreds of digits; bounded below
# Python's int(str) limit of 4300 digits, and against absurd inputs
MAX_WHOLE_DIGITS = 4000
MAX_MAGNITUDE = Fraction(10) ** 15  # every literal and fraction is 0 or within [1e-15, 1e15],
MIN_MAGNITUDE = Fraction(1, 10**100)  # tiny exact values (a generated 1e-16 phase) are fine
MAX_RULE_DEPTH = 64  # nesting of `not`, parentheses and alternating and/or (G504)
_WORD = re.compile(r"[A-Za-z0-9_]+")

_TERMINAL_WORDS = {
    "NUM": "a number",
    "NAME": "a name",
    "LEG_INT": "a leg id",
    "UNIT": "a unit",
    "STRING": "a quoted string",
    "CMP": "a comparison (>=, >, <=, <, ==)",
    "PAUSE_MODE": "`allowed` or `forbidden`",
    "INTERP": "`linear` or `cubic`",
    "$END": "end of file",
}


class _GluedKeyword(Exception):
    """A keyword immediately followed by a letter or digit (`legs`, `leg1`, `validwhen`)."""

    def __init__(self, keyword: Token):
        super().__init__(str(keyword))
        self.keyword = keyword


_NOT_KEYWORD_TYPES = frozenset({"NAME", "NUM", "LEG_INT", "STRING", "UNIT", "CMP"})


class _KeywordBoundary(PostLex):
    """Keywords are whole words. The contextual lexer would otherwise read `legs 1` as
    `leg s 1` and `leg1` as `leg 1`, because in a robot block `leg` is a keyword and a
    name cannot start there."""

    always_accept = ()

    def process(self, stream):
        prev = None
        for tok in stream:
            if (prev is not None and prev.type not in _NOT_KEYWORD_TYPES and str(prev) in KEYWORDS
                    and tok.start_pos == prev.end_pos and _WORD.match(str(tok))):
                raise _GluedKeyword(prev)
            prev = tok
            yield tok


@lru_cache(maxsize=1)
def parser() -> Lark:
    return Lark(
        grammar_file().read_text(encoding="utf-8"),
        parser="lalr",
        lexer="contextual",
        propagate_positions=True,
        maybe_placeholders=True,
        postlex=_KeywordBoundary(),
        cache=True,
    )


def _span(file: str, obj) -> Span:
    if isinstance(obj, Token):
        return Span(file, obj.line, obj.column, obj.end_line, obj.end_column)
    m = obj.meta
    if getattr(m, "empty", True):
        return Span(file, 1, 1, 1, 1)
    return Span(file, m.line, m.column, m.end_line, m.end_column)


def _join(a: Span, b: Span) -> Span:
    return Span(a.file, a.line, a.column, b.end_line, b.end_column)


class _Builder:
    """Turns the Lark tree of one file into `ast` nodes, collecting number errors."""

    def __init__(self, file: str):
        self.file = file
        self.errors: list[Diagnostic] = []

    def sp(self, obj) -> Span:
        return _span(self.file, obj)

    # ---------------------------------------------------------- leaves
    def name(self, tok: Token) -> ast.Name:
        return ast.Name(str(tok), self.sp(tok))

    def decl_name(self, tok: Token) -> ast.Name:
        """A name being declared: keywords are refused here (SPEC §2)."""
        n = self.name(tok)
        if n.text in KEYWORDS:
            self.errors.append(diag("G211", f"`{n.text}` is a keyword and cannot be used as a name",
                                    n.span, f"choose another name, e.g. `{n.text}_1`"))
        return n

    def _range_error(self, text: str, span: Span) -> None:
        shown = text if len(text) <= 40 else f"{text[:20]}…{text[-10:]}"
        self.errors.append(diag("G105", f"number {shown} is out of range", span,
                                "numbers are 0 or between 1e-100 and 1e15 in magnitude"))

    def decimal(self, tok: Token, fraction_part: bool = False) -> Fraction | None:
        """The exact value of a literal; None (after a G105) when it is out of range.

        The two literals of a fraction are not range-checked on their own (an exact
        `45999999999999997/100000000000000000` is fine); the fraction's value is. A whole
        number (digits only) may have up to MAX_WHOLE_DIGITS digits, a decimal (with a
        point or an exponent) up to MAX_DIGITS."""
        text = str(tok)
        if not text.isascii():
            # The NUM pattern's `\d` also matches other scripts' digits (`၅`, `٠.٦٣`), which
            # Fraction would read as 5 and 0.63: refuse them rather than guess.
            i = next(i for i, ch in enumerate(text) if not ch.isascii())
            at = Span(self.file, tok.line, tok.column + i, tok.line, tok.column + i + 1)
            self.errors.append(diag("G101", f"unexpected character {text[i]!r} in number {text}", at,
                                    "write numbers with the digits 0-9"))
            return None
        mantissa, _, exponent = text.lower().partition("e")
        digits = sum(ch.isdigit() for ch in mantissa)
        whole = not exponent and "." not in mantissa
        if digits > (MAX_WHOLE_DIGITS if whole else MAX_DIGITS):
            hint = (f"write whole numbers with at most {MAX_WHOLE_DIGITS} digits (a fraction `p/q` takes "
                    "that many in each part)" if whole else
                    f"write a decimal with at most {MAX_DIGITS} digits (use an exponent: 1.5e-9), or an exact "
                    f"fraction of whole numbers `p/q` (up to {MAX_WHOLE_DIGITS} digits each)")
            self.errors.append(diag("G105", f"number {text[:20]}… has {digits} digits", self.sp(tok), hint))
            return None
        if exponent and (len(exponent.lstrip("+-").lstrip("0")) > 6 or abs(int(exponent)) > MAX_EXPONENT):
            self._range_error(text, self.sp(tok))
            return None
        value = Fraction(text)
        if value and not fraction_part and not MIN_MAGNITUDE <= abs(value) <= MAX_MAGNITUDE:
            self._range_error(text, self.sp(tok))
            return None
        return value

    def num(self, tree: Tree, tick: bool = False) -> ast.Num:
        """`tick`: a transition's phase or time, where a fraction of whole numbers may be
        below 1e-100 (its digits bound it, and gaitc writes exact ticks of long fractions)."""
        top, bottom = tree.children
        value = self.decimal(top, fraction_part=bottom is not None)
        text = str(top)
        if bottom is not None:
            d = self.decimal(bottom, fraction_part=True)
            text = f"{top}/{bottom}"
            if d == 0:
                self.errors.append(diag("G316", f"{text} divides by zero", self.sp(tree),
                                        "a fraction's denominator must not be 0"))
            elif value is not None and d is not None:
                value = value / d
                lowest = 0 if tick and _whole(top) and _whole(bottom) else MIN_MAGNITUDE
                if value and not lowest <= abs(value) <= MAX_MAGNITUDE:
                    self._range_error(text, self.sp(tree))
                    value = None
            else:
                value = None
        return ast.Num(value if value is not None else Fraction(0), text, self.sp(tree))

    def unit(self, tree: Tree | None) -> ast.Unit | None:
        if tree is None:
            return None
        tok = tree.children[0]
        return ast.Unit(str(tok), self.sp(tok))

    def values(self, tree: Tree) -> ast.Values:
        *nums, unit = tree.children
        return ast.Values(tuple(self.num(n) for n in nums), self.unit(unit), self.sp(tree))

    def quantity(self, tree: Tree, tick: bool = False) -> ast.Values:
        n, unit = tree.children
        return ast.Values((self.num(n, tick),), self.unit(unit), self.sp(tree))

    def leg_id(self, tree: Tree) -> ast.Name:
        return self.name(tree.children[0])

    def point(self, tree: Tree) -> ast.Point:
        x, y, unit = tree.children
        return ast.Point(self.num(x), self.num(y), self.unit(unit), self.sp(tree))

    # ---------------------------------------------------------- rules
    def rule(self, t: Tree, depth: int = 0) -> ast.RuleNode:
        s = self.sp(t)
        if depth > MAX_RULE_DEPTH:
            self.errors.append(diag("G504", f"rule nested deeper than {MAX_RULE_DEPTH} levels", s,
                                    "simplify the rule: `not not R` is R, and parentheses around a "
                                    "comparison are not needed"))
            return ast.Always(s)
        if t.data == "always":
            return ast.Always(s)
        if t.data in ("and_", "or_"):
            # A chain `a and b and c …` is one level, however long: walk the left spine
            # iteratively (LALR builds it left-nested) so a long chain cannot overflow.
            operands = []
            node = t
            while isinstance(node, Tree) and node.data == t.data:
                operands.append(node.children[1])
                node = node.children[0]
            operands.append(node)
            operands.reverse()
            cls = ast.And if t.data == "and_" else ast.Or
            acc = self.rule(operands[0], depth + 1)
            for o in operands[1:]:
                right = self.rule(o, depth + 1)
                acc = cls(acc, right, _join(acc.span, right.span))
            return acc
        if t.data == "not_":
            return ast.Not(self.rule(t.children[0], depth + 1), s)
        if t.data == "comparison":
            ref, op, n, unit = t.children
            group = None
            if ref.data == "stance_ref" and ref.children[0] is not None:
                group = self.name(ref.children[0])
            qty = "stance" if ref.data == "stance_ref" else "margin"
            return ast.Compare(qty, group, str(op), self.num(n), self.unit(unit), s)
        raise AssertionError(t.data)  # pragma: no cover - grammar and builder disagree

    def valid(self, t: Tree) -> ast.ValidDecl:
        return ast.ValidDecl(self.rule(t.children[0]), self.sp(t))

    # ---------------------------------------------------------- shapes
    def shape(self, t: Tree) -> ast.ShapeExpr:
        s = self.sp(t)
        if t.data == "shape_ref":
            return ast.ShapeRef(self.name(t.children[0]), s)
        if t.data == "buehler":
            args = []
            for a in t.children:
                if a is None:
                    continue
                nm, n, unit = a.children
                args.append(ast.ShapeArg(self.name(nm), self.num(n), self.unit(unit), self.sp(a)))
            return ast.Buehler(tuple(args), s)
        if t.data == "keyframes":
            interp, *keys = t.children
            out = []
            for k in keys:
                at, angle, unit = k.children
                part = "stance" if k.data == "stance_key" else "flight"
                out.append(ast.Keyframe(part, self.num(at), self.num(angle), self.unit(unit), self.sp(k)))
            return ast.Keyframes(str(interp), tuple(out), s)
        raise AssertionError(t.data)  # pragma: no cover

    # ---------------------------------------------------------- declarations
    def robot(self, t: Tree) -> ast.RobotDecl:
        name, *items = t.children
        out = []
        for it in items:
            s = self.sp(it)
            k = it.data
            if k == "leg_decl":
                lid, label, at = it.children
                out.append(ast.LegDecl(self.decl_name(lid.children[0]), _unquote(label) if label is not None else None,
                                       self.point(at) if at is not None else None, s))
            elif k == "joint_decl":
                jname, kind, speed = it.children
                lo = hi = None
                if kind.data == "limited":
                    lo_n, lo_u, hi_n, hi_u, both_u = kind.children
                    lo_unit = self.unit(lo_u) or self.unit(both_u)
                    hi_unit = self.unit(hi_u) or self.unit(both_u)
                    lo = ast.Values((self.num(lo_n),), lo_unit, self.sp(lo_n))
                    hi = ast.Values((self.num(hi_n),), hi_unit, self.sp(hi_n))
                out.append(ast.JointDecl(self.decl_name(jname), kind.data, lo, hi,
                                         self.quantity(speed) if speed is not None else None, s))
            elif k == "com_decl":
                out.append(ast.ComDecl(self.point(it.children[0]), s))
            elif k == "group_decl":
                gname, *legs = it.children
                out.append(ast.GroupDecl(self.decl_name(gname), tuple(self.leg_id(x) for x in legs), s))
            elif k == "valid_decl":
                out.append(self.valid(it))
            elif k == "pause_decl":
                out.append(ast.PauseDecl(str(it.children[0]) == "allowed", s))
        return ast.RobotDecl(self.decl_name(name), tuple(out), self.sp(t), self.file)

    def gait_setting(self, it: Tree, leg: ast.Name | None, span: Span) -> ast.GaitSetting:
        key = it.data.removesuffix("_item")
        if key == "shape":
            joint, expr = it.children
            return ast.GaitSetting("shape", self.shape(expr), leg, self.name(joint), span)
        child = it.children[0]
        val = self.values(child) if child.data == "values" else self.quantity(child)
        return ast.GaitSetting(key, val, leg, None, span)

    def gait(self, t: Tree) -> ast.GaitDecl:
        name, robot, *items = t.children
        settings, rules = [], []
        for it in items:
            if it.data == "valid_decl":
                rules.append(self.valid(it))
            elif it.data == "leg_item":
                lid, setting = it.children
                settings.append(self.gait_setting(setting, self.leg_id(lid), self.sp(it)))
            else:
                settings.append(self.gait_setting(it, None, self.sp(it)))
        return ast.GaitDecl(self.decl_name(name), self.name(robot), tuple(settings), tuple(rules),
                            self.sp(t), self.file)

    def transition(self, t: Tree) -> ast.TransitionDecl:
        name, robot, *items = t.children
        src, dst, tper, switches, end, rules = [], [], [], [], [], []
        for it in items:
            s = self.sp(it)
            k = it.data
            if k == "from_item":
                src.append((self.name(it.children[0]), self.num(it.children[1], tick=True), s))
            elif k == "to_item":
                dst.append((self.name(it.children[0]), self.num(it.children[1], tick=True), s))
            elif k == "target_period_item":
                tper.append((self.quantity(it.children[0]), s))
            elif k == "end_item":
                end.append((self.quantity(it.children[0], tick=True), s))
            elif k == "valid_decl":
                rules.append(self.valid(it))
            elif k == "switch_item":
                lid, kind, a, au, b, bu = it.children
                switches.append(ast.Switch(self.leg_id(lid), kind.data[:-len("_kind")],
                                           self.num(a, tick=True), self.unit(au), self.num(b, tick=True),
                                           self.unit(bu), s))
        return ast.TransitionDecl(self.decl_name(name), self.name(robot), tuple(src), tuple(dst), tuple(tper),
                                  tuple(switches), tuple(end), tuple(rules), self.sp(t), self.file)

    def module(self, tree: Tree) -> ast.Module:
        imports, decls = [], []
        for it in tree.children:
            k = it.data
            if k == "import_decl":
                imports.append(ast.Import(_unquote(it.children[0]), self.sp(it.children[0])))
            elif k == "robot_decl":
                decls.append(self.robot(it))
            elif k == "gait_decl":
                decls.append(self.gait(it))
            elif k == "shape_decl":
                nm, expr = it.children
                decls.append(ast.ShapeDecl(self.decl_name(nm), self.shape(expr), self.sp(it), self.file))
            elif k == "transition_decl":
                decls.append(self.transition(it))
        return ast.Module(self.file, tuple(imports), tuple(decls))


def _whole(tok) -> bool:
    """A literal of digits only (a sign allowed): no point, no exponent."""
    return str(tok).lstrip("+-").isdigit()


def _unquote(tok) -> str:
    s = str(tok)[1:-1]
    return re.sub(r"\\(.)", r"\1", s)


def parse_text(text: str, file: str = "<string>") -> ast.Module:
    """Parse one file's text; raises `GaitError` with located diagnostics."""
    try:
        tree = parser().parse(text)
    except UnexpectedInput as e:
        raise GaitError([_syntax_diagnostic(e, text, file)]) from None
    except _GluedKeyword as e:
        raise GaitError([_glued_diagnostic(e.keyword.start_pos, str(e.keyword), text, file)]) from None
    b = _Builder(file)
    module = b.module(tree)
    if b.errors:
        raise GaitError(b.errors)
    return module


# ----------------------------------------------------------------- syntax errors

def _position(text: str, pos: int) -> tuple[int, int]:
    """1-based (line, column) of offset `pos`; columns count characters."""
    line = text.count("\n", 0, pos) + 1
    return line, pos - (text.rfind("\n", 0, pos) + 1) + 1


def _glued_diagnostic(pos: int, keyword: str, text: str, file: str) -> Diagnostic:
    """`legs`, `leg1`, `validwhen`: a keyword with letters or digits stuck to it."""
    word = _WORD.match(text, pos).group(0)
    line, col = _position(text, pos)
    span = Span(file, line, col, line, col + len(word))
    rest = word[len(keyword):]
    import difflib

    close = difflib.get_close_matches(word, sorted(KEYWORDS), n=1)
    if rest[:1].isdigit() or rest in KEYWORDS:
        hint = f"write a space between `{keyword}` and `{rest}`"
    elif close:
        hint = f"did you mean `{close[0]}`?"
    else:
        hint = f"`{keyword}` is a keyword; keywords are separate words"
    return diag("G102", f"unexpected word `{word}`", span, hint)


def _glued_before(pos: int, text: str, file: str) -> Diagnostic | None:
    """When the word at `pos` continues a keyword (`perioddd`, `linearx`), say so."""
    start = pos
    while start > 0 and text[start - 1].isascii() and (text[start - 1].isalnum() or text[start - 1] == "_"):
        start -= 1
    if start == pos or text[start].isdigit() or not _WORD.match(text, pos):
        return None
    for k in range(pos, start, -1):
        if text[start:k] in KEYWORDS:
            return _glued_diagnostic(start, text[start:k], text, file)
    return None


def _unclosed_brace(text: str) -> tuple[int, int] | None:
    """Where the innermost `{` that is never closed was opened (strings and comments skipped)."""
    stack = []
    for m in re.finditer(r'"([^"\\\n]|\\.)*"|#[^\n]*|[{}]', text):
        if m.group(0) == "{":
            stack.append(m.start())
        elif m.group(0) == "}" and stack:
            stack.pop()
    return _position(text, stack[-1]) if stack else None


def _describe_expected(names) -> list[str]:
    p = parser()
    words = set()
    for n in names:
        if n in _TERMINAL_WORDS:
            words.add(_TERMINAL_WORDS[n])
            continue
        try:
            pat = p.get_terminal(n).pattern
        except KeyError:
            words.add(n)
            continue
        words.add(f"`{pat.value}`" if pat.type == "str" else n.lower())
    return sorted(words)


def _hint(expected: set[str], got: str | None) -> str | None:
    if got is not None and got.lower() in ("nan", "inf", "infinity"):
        return "numbers are finite decimals (0.63, -0.15, 1e-3) or fractions (2/3)"
    if "UNIT" in expected and got is not None and re.fullmatch(r"[A-Za-z/]+", got):
        return "units are: " + ", ".join(UNITS)
    if got is not None and got in KEYWORDS and ("NAME" in expected or "LEG_INT" in expected):
        return f"`{got}` is a keyword and cannot be used as a name"
    if expected and expected <= {"NUM", "SLASH", "MINUS"} and "NUM" in expected:
        return "a number goes here: 0.63, -0.15, 1e-3 or a fraction 2/3"
    if "PERIOD" in expected and "DUTY" in expected:
        return ("a gait block holds: period, frequency, stride, offset, duty, shape J = …, "
                "leg ID …, valid when …")
    if "JOINT" in expected and "GROUP" in expected:
        return "a robot block holds: leg, joint, com at, group, valid when, stance pause"
    if got == "," and {"STANCE", "FLIGHT"} <= expected:
        return ("keyframes are separated by spaces or new lines, not commas: "
                "`keyframes linear { stance 0: 15 deg stance 1: -15 deg flight 0.5: 0 deg }`")
    if "FROM" in expected and "END" in expected:
        return ("a transition block holds: from G at X, to G at X, target period, "
                "leg ID flight|pause T1 -> T2, end T, valid when")
    return None


_SHAPE_KIND_BEFORE = re.compile(r"(?:^|[\s{}])shape\s+[A-Za-z_][A-Za-z0-9_]*\s*=\s*([A-Za-z_][A-Za-z0-9_]*)\s*\Z")
_SMOOTH_WORDS = ("sin", "sine", "cos", "cosine", "sinus", "sinusoid", "sinusoidal", "smooth", "spline", "wave")


def _unknown_shape_kind(text: str, pos: int, file: str) -> Diagnostic | None:
    """`shape hip = sine(…)`: a word that is not a shape kind, then arguments or a block.
    The parser reads the word as a named shape and stumbles on the `(`; say what it is."""
    m = _SHAPE_KIND_BEFORE.search(text, 0, pos)
    if m is None:
        return None
    start = m.start(1)
    line_start = text.rfind("\n", 0, start) + 1
    if "#" in text[line_start:start] or '"' in text[line_start:start]:
        return None  # the `shape …` is in a comment or a string
    word = m.group(1)
    line, col = _position(text, start)
    span = Span(file, line, col, line, col + len(word))
    import difflib

    close = difflib.get_close_matches(word.lower(), ["buehler", "keyframes"], n=1, cutoff=0.6)
    if close:
        hint = f"did you mean `{close[0]}`? (keywords are lower case and spelt exactly)"
    elif word.lower() in _SMOOTH_WORDS:
        hint = ("for a smooth swing, list points of it as `keyframes cubic { stance 0: -20 deg stance 1: 20 deg "
                "… }` (a periodic spline through them)")
    else:
        hint = ("write `buehler(sweep 40 deg, center 0 deg)` (rotary joints) or `keyframes linear "
                "{ stance 0: ANGLE … }`; a plain name refers to a `shape NAME = …` declaration")
    return diag("G102", f"unknown shape kind `{word}`; shapes are `buehler(…)` or `keyframes …`", span, hint)


def _syntax_diagnostic(e: UnexpectedInput, text: str, file: str) -> Diagnostic:
    line, col = max(1, e.line or 1), max(1, e.column or 1)
    if isinstance(e, UnexpectedCharacters):
        ch = text[e.pos_in_stream] if e.pos_in_stream < len(text) else ""
        span = Span(file, line, col, line, col + 1)
        allowed = set(e.allowed or ())
        if ch == '"':
            return diag("G102", "unterminated or misplaced string", span,
                        "strings are written in double quotes on one line")
        pos = e.pos_in_stream
        glued = _glued_before(pos, text, file)
        if glued is not None:
            return glued
        word = re.match(r"[A-Za-z_][A-Za-z0-9_]*", text[pos:])
        if word:
            w = word.group(0)
            span = Span(file, line, col, line, col + len(w))
            if w.lower() in ("nan", "inf", "infinity"):
                return diag("G105", f"`{w}` is not a number gaitc accepts", span, _hint(allowed, w))
            return diag("G102", f"unexpected word `{w}`", span, _hint(allowed, w))
        # the lexer's `allowed` is every terminal of the language: too long to be useful
        return diag("G101", f"unexpected character {ch!r}", span,
                    _hint(allowed, ch) or "see the language reference in docs/language.md")
    if isinstance(e, UnexpectedEOF) or (isinstance(e, UnexpectedToken) and e.token.type == "$END"):
        # point just past the last token (not past trailing comments and blank lines)
        end = 0
        for m in re.finditer(r'"([^"\\\n]|\\.)*"|#[^\n]*|\S', text):
            if not m.group(0).startswith("#"):
                end = m.end()
        line, col = _position(text, end)
        span = Span(file, line, col, line, col + 1)
        exp = _describe_expected(getattr(e, "expected", None) or ())
        opened = _unclosed_brace(text)
        hint = (f"the `{{` at line {opened[0]}, column {opened[1]} is never closed: add `}}`" if opened
                else "the file ends in the middle of a declaration")
        return diag("G103", "unexpected end of file" + (f"; expected {', '.join(exp)}" if exp else ""),
                    span, hint)
    assert isinstance(e, UnexpectedToken)
    tok = e.token
    expected = set(e.accepts or e.expected or ())
    span = Span(file, tok.line, tok.column, tok.end_line or tok.line, tok.end_column or tok.column + 1)
    got = str(tok)
    exp = _describe_expected(expected)
    if tok.start_pos is not None:
        glued = _glued_before(tok.start_pos, text, file)
        if glued is not None:
            return glued
    if got.lower() in ("nan", "inf", "infinity") and "NUM" in expected:
        return diag("G105", f"`{got}` is not a number gaitc accepts", span, _hint(expected, got))
    if got in KEYWORDS and ("NAME" in expected or "LEG_INT" in expected):
        return diag("G211", f"`{got}` is a keyword and cannot be used as a name", span,
                    "choose another name, e.g. `" + got + "_1`")
    if tok.start_pos is not None and (got in ("(", "{") or tok.type == "INTERP"):
        unknown = _unknown_shape_kind(text, tok.start_pos, file)
        if unknown is not None:
            return unknown
    msg = f"unexpected `{got}`" + (f"; expected {', '.join(exp)}" if exp else "")
    hint = _hint(expected, got)
    opened = _unclosed_brace(text[: tok.start_pos]) if tok.start_pos is not None else None
    if got in ("robot", "gait", "shape", "transition", "import") and opened:
        hint = f"the `{{` at line {opened[0]}, column {opened[1]} is never closed: add `}}` before `{got}`"
    elif tok.type == "NAME":
        import difflib

        words = sorted(w.strip("`") for w in exp if w.startswith("`") and w.strip("`").isalpha())
        close = difflib.get_close_matches(got, words, n=1, cutoff=0.6)
        split = [w for w in words if got.startswith(w) and got[len(w):] in KEYWORDS]
        suggestion = None
        if split:
            suggestion = f"write a space: `{split[0]} {got[len(split[0]):]}`"
        elif close:
            suggestion = f"did you mean `{close[0]}`?"
        if suggestion:
            hint = suggestion + (f" ({hint})" if hint else "")
    return diag("G102", msg, span, hint)
