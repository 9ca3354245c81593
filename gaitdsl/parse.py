"""Stage 1: text → syntax tree (`gaitdsl.ast`), with friendly syntax errors.

The Lark LALR parser keeps positions (`propagate_positions=True`) and is cached on disk
(`cache=True`) so start-up stays light. A syntax error becomes one located diagnostic with
a stable code, the expected tokens in words, and a hint for the common cases. A parsed
tree becomes `ast` nodes through `_ToAst`, a lark Transformer with one callback per rule.
"""

from __future__ import annotations

import re
from fractions import Fraction
from functools import lru_cache
from typing import Literal, NamedTuple

from lark import Lark, Token, Transformer_NonRecursive, Tree, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken
from lark.lark import PostLex
from lark.tree import Meta

from . import ast, codes
from .errors import Diagnostic, GaitError, Span, diag
from .resources import grammar_file

KEYWORDS: frozenset[str]  # the grammar's words, computed on first use: see `keywords()`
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
        words = keywords()
        prev = None
        for tok in stream:
            if (prev is not None and prev.type not in _NOT_KEYWORD_TYPES and str(prev) in words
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


# an alternation of plain strings, which lark compiles to one pattern: `"linear" | "cubic"`
_ALTERNATION = re.compile(r"\(\?:([^()\\]*)\)")


@lru_cache(maxsize=1)
def keywords() -> frozenset[str]:
    """The reserved words: every word the grammar spells out, whether anonymous (`"leg"`)
    or a named terminal of alternatives (`INTERP: "linear" | "cubic"`). Read from the
    parser's terminals, so it costs no parse of its own."""
    words: set[str] = set()
    for t in parser().terminals:
        if t.pattern.type == "str":
            alternatives = [t.pattern.value]
        else:
            m = _ALTERNATION.fullmatch(t.pattern.value)
            alternatives = m.group(1).split("|") if m else []
        words.update(w for w in alternatives if w.isidentifier())
    return frozenset(words)


def __getattr__(name: str) -> frozenset[str]:
    if name == "KEYWORDS":
        return keywords()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _at(x: int | None) -> int:
    """A position lark leaves optional in its types but always sets on what gaitc parses."""
    assert x is not None
    return x


def _span(file: str, at: Token | Meta) -> Span:
    """Where a token, or the tree whose `meta` this is, was written."""
    if isinstance(at, Token):
        return Span(file, _at(at.line), _at(at.column), _at(at.end_line), _at(at.end_column))
    if getattr(at, "empty", True):
        return Span(file, 1, 1, 1, 1)
    return Span(file, at.line, at.column, at.end_line, at.end_column)


def _join(a: Span, b: Span) -> Span:
    return Span(a.file, a.line, a.column, b.end_line, b.end_column)


def _start(span: Span) -> tuple[int, int]:
    return span.line, span.column


def _end(span: Span) -> tuple[int, int]:
    return span.end_line, span.end_column


# ----------------------------------------------------------------- tree → ast
# The values passed between the callbacks below are NamedTuples, read by name: cheaper to
# create at import than dataclasses, which matters because `gaitc check` imports this.

class _Literal(NamedTuple):
    """`p` or `p/q` as written. Its reader turns it into an `ast.Num`, because only the
    reader knows whether it is a transition's phase or time (see `_ToAst._num`)."""

    top: Token
    bottom: Token | None
    span: Span


class _Quantity(NamedTuple):
    """`number [unit]`, read like a `_Literal`."""

    number: _Literal
    unit: ast.Unit | None
    span: Span


class _QuantityRef(NamedTuple):
    quantity: ast.RuleQuantity
    group: ast.Name | None


class _JointKind(NamedTuple):
    kind: ast.JointKind
    lo: ast.Values | None
    hi: ast.Values | None


class _TransitionLine(NamedTuple):
    """A `from`, `to`, `target period` or `end` line, with the `TransitionDecl` field it fills."""

    field: Literal["source", "target", "target_period", "end"]
    value: ast.GaitAt | ast.ValuesAt


class _Term(NamedTuple):
    """One term of an affine sequence as written: `b [unit] [p [unit]]`, `p [unit]`, or
    `( … ) [unit]`; `op` is the `+`/`-` written before it."""

    op: str | None
    coef: _Literal | None
    param: Token | None
    group: _Seq | None
    units: tuple[ast.Unit, ...]
    span: Span


class _Seq(NamedTuple):
    """The terms of a value in a family body, before they are read as one value or a list."""

    terms: tuple[_Term, ...]
    span: Span


class _Settings(NamedTuple):
    """`leg 1 2 3 …` in a family: the same setting for each leg named."""

    settings: tuple[ast.GaitSetting, ...]


class _Read(NamedTuple):
    """An affine value read from terms: its `Num` and its one unit (None without)."""

    num: ast.Num
    unit: ast.Unit | None


class _Found(NamedTuple):
    """A diagnostic and where in the file its check stands (see `_ToAst.diagnostics`)."""

    at: tuple[int, int]
    diagnostic: Diagnostic


@v_args(inline=True, meta=True)
class _ToAst(Transformer_NonRecursive):
    """Turns the Lark tree of one file into `ast` nodes, collecting number and name errors.

    Non-recursive, so that a long `and` chain cannot overflow the stack; rules nested
    deeper than MAX_RULE_DEPTH were cut beforehand by `_limit_rule_depth`."""

    def __init__(self, file: str):
        super().__init__(visit_tokens=False)
        self.file = file
        self._found: list[_Found] = []

    def diagnostics(self) -> list[Diagnostic]:
        """The errors in file order, except that a robot, gait or transition's own name is
        checked when its block ends and a joint's name after its limits (the order the
        diagnostics have always come in)."""
        return [f.diagnostic for f in sorted(self._found, key=lambda f: f.at)]

    def _error(self, at: tuple[int, int], code: str, message: str, span: Span, hint: str) -> None:
        self._found.append(_Found(at, diag(code, message, span, hint)))

    def _sp(self, at: Token | Meta) -> Span:
        return _span(self.file, at)

    # ---------------------------------------------------------- leaves
    def _name(self, tok: Token) -> ast.Name:
        return ast.Name(str(tok), self._sp(tok))

    def _declared(self, name: ast.Name, at: tuple[int, int] | None = None) -> ast.Name:
        """A name being declared: keywords are refused here (SPEC §2)."""
        if name.text in keywords():
            self._error(at or _start(name.span), codes.KEYWORD_AS_NAME,
                        f"`{name.text}` is a keyword and cannot be used as a name",
                        name.span, f"choose another name, e.g. `{name.text}_1`")
        return name

    def _range_error(self, at: tuple[int, int], text: str, span: Span) -> None:
        shown = text if len(text) <= 40 else f"{text[:20]}…{text[-10:]}"
        self._error(at, codes.NUMBER_OUT_OF_RANGE, f"number {shown} is out of range", span,
                    "numbers are 0 or between 1e-100 and 1e15 in magnitude")

    def _decimal(self, at: tuple[int, int], tok: Token, fraction_part: bool = False) -> Fraction | None:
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
            where = Span(self.file, _at(tok.line), _at(tok.column) + i, _at(tok.line), _at(tok.column) + i + 1)
            self._error(at, codes.UNEXPECTED_CHARACTER, f"unexpected character {text[i]!r} in number {text}", where,
                        "write numbers with the digits 0-9")
            return None
        mantissa, _, exponent = text.lower().partition("e")
        digits = sum(ch.isdigit() for ch in mantissa)
        whole = not exponent and "." not in mantissa
        if digits > (MAX_WHOLE_DIGITS if whole else MAX_DIGITS):
            hint = (f"write whole numbers with at most {MAX_WHOLE_DIGITS} digits (a fraction `p/q` takes "
                    "that many in each part)" if whole else
                    f"write a decimal with at most {MAX_DIGITS} digits (use an exponent: 1.5e-9), or an exact "
                    f"fraction of whole numbers `p/q` (up to {MAX_WHOLE_DIGITS} digits each)")
            self._error(at, codes.NUMBER_OUT_OF_RANGE, f"number {text[:20]}… has {digits} digits", self._sp(tok), hint)
            return None
        if exponent and (len(exponent.lstrip("+-").lstrip("0")) > 6 or abs(int(exponent)) > MAX_EXPONENT):
            self._range_error(at, text, self._sp(tok))
            return None
        value = Fraction(text)
        if value and not fraction_part and not MIN_MAGNITUDE <= abs(value) <= MAX_MAGNITUDE:
            self._range_error(at, text, self._sp(tok))
            return None
        return value

    def _num(self, lit: _Literal, tick: bool = False) -> ast.Num:
        """`tick`: a transition's phase or time, where a fraction of whole numbers may be
        below 1e-100 (its digits bound it, and gaitc writes exact ticks of long fractions)."""
        top, bottom, at = lit.top, lit.bottom, _start(lit.span)
        value = self._decimal(at, top, fraction_part=bottom is not None)
        text = str(top)
        if bottom is not None:
            d = self._decimal(at, bottom, fraction_part=True)
            text = f"{top}/{bottom}"
            if d == 0:
                self._error(at, codes.DIVISION_BY_ZERO, f"{text} divides by zero", lit.span,
                            "a fraction's denominator must not be 0")
            elif value is not None and d is not None:
                value = value / d
                lowest = 0 if tick and _whole(top) and _whole(bottom) else MIN_MAGNITUDE
                if value and not lowest <= abs(value) <= MAX_MAGNITUDE:
                    self._range_error(at, text, lit.span)
                    value = None
            else:
                value = None
        return ast.Num(value if value is not None else Fraction(0), text, lit.span)

    def _quantity_values(self, q: _Quantity, tick: bool = False) -> ast.Values:
        return ast.Values((self._num(q.number, tick),), q.unit, q.span)

    def number(self, meta: Meta, top: Token, bottom: Token | None) -> _Literal:
        return _Literal(top, bottom, self._sp(meta))

    def quantity(self, meta: Meta, number: _Literal, unit: ast.Unit | None) -> _Quantity:
        return _Quantity(number, unit, self._sp(meta))

    def unit(self, meta: Meta, tok: Token) -> ast.Unit:
        return ast.Unit(str(tok), self._sp(tok))

    def values(self, meta: Meta, *children: _Literal | ast.Unit | None) -> ast.Values:
        *nums, unit = children
        return ast.Values(tuple(self._num(n) for n in nums), unit, self._sp(meta))  # type: ignore[arg-type]

    def leg_id(self, meta: Meta, tok: Token) -> ast.Name:
        return self._name(tok)

    def point(self, meta: Meta, x: _Literal, y: _Literal, unit: ast.Unit | None) -> ast.Point:
        return ast.Point(self._num(x), self._num(y), unit, self._sp(meta))

    # ---------------------------------------------------------- rules
    def always(self, meta: Meta) -> ast.Always:
        return ast.Always(self._sp(meta))

    def too_deep(self, meta: Meta) -> ast.Always:
        s = self._sp(meta)
        self._error(_start(s), codes.NESTING_TOO_DEEP, f"rule nested deeper than {MAX_RULE_DEPTH} levels", s,
                    "simplify the rule: `not not R` is R, and parentheses around a comparison are not needed")
        return ast.Always(s)

    def and_(self, meta: Meta, left: ast.RuleNode, right: ast.RuleNode) -> ast.And:
        return ast.And(left, right, _join(left.span, right.span))

    def or_(self, meta: Meta, left: ast.RuleNode, right: ast.RuleNode) -> ast.Or:
        return ast.Or(left, right, _join(left.span, right.span))

    def not_(self, meta: Meta, inner: ast.RuleNode) -> ast.Not:
        return ast.Not(inner, self._sp(meta))

    def stance_ref(self, meta: Meta, group: Token | None) -> _QuantityRef:
        return _QuantityRef("stance", self._name(group) if group is not None else None)

    def margin_ref(self, meta: Meta) -> _QuantityRef:
        return _QuantityRef("margin", None)

    def comparison(self, meta: Meta, ref: _QuantityRef, op: Token, n: _Literal, unit: ast.Unit | None) -> ast.Compare:
        return ast.Compare(ref.quantity, ref.group, str(op), self._num(n), unit, self._sp(meta))

    def valid_decl(self, meta: Meta, rule: ast.RuleNode) -> ast.ValidDecl:
        return ast.ValidDecl(rule, self._sp(meta))

    # ---------------------------------------------------------- shapes
    def shape_ref(self, meta: Meta, name: Token) -> ast.ShapeRef:
        return ast.ShapeRef(self._name(name), self._sp(meta))

    def shape_arg(self, meta: Meta, name: Token, n: _Literal, unit: ast.Unit | None) -> ast.ShapeArg:
        return ast.ShapeArg(self._name(name), self._num(n), unit, self._sp(meta))

    def buehler(self, meta: Meta, *args: ast.ShapeArg | None) -> ast.Buehler:
        return ast.Buehler(tuple(a for a in args if a is not None), self._sp(meta))

    def stance_key(self, meta: Meta, at: _Literal, angle: _Literal, unit: ast.Unit | None) -> ast.Keyframe:
        return ast.Keyframe("stance", self._num(at), self._num(angle), unit, self._sp(meta))

    def flight_key(self, meta: Meta, at: _Literal, angle: _Literal, unit: ast.Unit | None) -> ast.Keyframe:
        return ast.Keyframe("flight", self._num(at), self._num(angle), unit, self._sp(meta))

    def keyframes(self, meta: Meta, interp: Token, *keys: ast.Keyframe) -> ast.Keyframes:
        return ast.Keyframes(str(interp), keys, self._sp(meta))  # type: ignore[arg-type]

    # ---------------------------------------------------------- robot
    def leg_decl(self, meta: Meta, leg: ast.Name, label: Token | None, at: ast.Point | None) -> ast.LegDecl:
        return ast.LegDecl(self._declared(leg), _unquote(label) if label is not None else None, at, self._sp(meta))

    def rotary(self, meta: Meta) -> _JointKind:
        return _JointKind("rotary", None, None)

    def limited(self, meta: Meta, lo: _Literal, lo_unit: ast.Unit | None, hi: _Literal, hi_unit: ast.Unit | None,
                both_unit: ast.Unit | None) -> _JointKind:
        return _JointKind("limited", ast.Values((self._num(lo),), lo_unit or both_unit, lo.span),
                          ast.Values((self._num(hi),), hi_unit or both_unit, hi.span))

    def joint_decl(self, meta: Meta, name: Token, kind: _JointKind, speed: _Quantity | None) -> ast.JointDecl:
        n = self._name(name)
        return ast.JointDecl(self._declared(n, _end(kind.hi.span) if kind.hi is not None else None), kind.kind,
                             kind.lo, kind.hi, self._quantity_values(speed) if speed is not None else None,
                             self._sp(meta))

    def com_decl(self, meta: Meta, at: ast.Point) -> ast.ComDecl:
        return ast.ComDecl(at, self._sp(meta))

    def group_decl(self, meta: Meta, name: Token, *legs: ast.Name) -> ast.GroupDecl:
        return ast.GroupDecl(self._declared(self._name(name)), legs, self._sp(meta))

    def pause_decl(self, meta: Meta, mode: Token) -> ast.PauseDecl:
        return ast.PauseDecl(str(mode) == "allowed", self._sp(meta))

    def sim_unit(self, meta: Meta, tok: Token) -> ast.Unit:
        return ast.Unit(str(tok), self._sp(tok))

    def sim_setting(self, meta: Meta, prop: Token, n: _Literal | None,
                    unit: ast.Unit | None) -> tuple[ast.Name, ast.Values | None, Span]:
        value = ast.Values((self._num(n),), unit, _join(n.span, unit.span) if unit else n.span) if n else None
        return self._name(prop), value, self._sp(meta)

    def sim_part(self, meta: Meta, part: Token,
                 *settings: tuple[ast.Name, ast.Values | None, Span]) -> tuple[ast.SimEntry, ...]:
        p = self._name(part)
        return tuple(ast.SimEntry(p, prop, value, span) for prop, value, span in settings)

    def sim_word(self, meta: Meta, part: Token, word: Token) -> tuple[ast.SimEntry, ...]:
        return (ast.SimEntry(self._name(part), self._name(word), None, self._sp(meta)),)

    def sim_decl(self, meta: Meta, word: Token, *parts: tuple[ast.SimEntry, ...]) -> ast.SimDecl:
        return ast.SimDecl(tuple(e for p in parts for e in p), self._sp(meta))

    def robot_decl(self, meta: Meta, name: Token, *items: ast.RobotItem) -> ast.RobotDecl:
        s = self._sp(meta)
        return ast.RobotDecl(self._declared(self._name(name), _end(s)), items, s, self.file)

    # ---------------------------------------------------------- gait
    def _setting(self, meta: Meta, key: ast.SettingKey, value: ast.Values) -> ast.GaitSetting:
        return ast.GaitSetting(key, value, None, None, self._sp(meta))

    def period_item(self, meta: Meta, q: _Quantity) -> ast.GaitSetting:
        return self._setting(meta, "period", self._quantity_values(q))

    def frequency_item(self, meta: Meta, q: _Quantity) -> ast.GaitSetting:
        return self._setting(meta, "frequency", self._quantity_values(q))

    def stride_item(self, meta: Meta, v: ast.Values) -> ast.GaitSetting:
        return self._setting(meta, "stride", v)

    def offset_item(self, meta: Meta, v: ast.Values) -> ast.GaitSetting:
        return self._setting(meta, "offset", v)

    def duty_item(self, meta: Meta, v: ast.Values) -> ast.GaitSetting:
        return self._setting(meta, "duty", v)

    def shape_item(self, meta: Meta, joint: Token, shape: ast.ShapeExpr) -> ast.GaitSetting:
        return ast.GaitSetting("shape", shape, None, self._name(joint), self._sp(meta))

    def window(self, meta: Meta, start: _Literal, end: _Literal) -> ast.Window:
        return ast.Window(self._num(start), self._num(end), self._sp(meta))

    def windows_item(self, meta: Meta, *windows: ast.Window) -> ast.GaitSetting:
        s = self._sp(meta)
        return ast.GaitSetting("stance", ast.Windows(windows, s), None, None, s)

    def leg_item(self, meta: Meta, leg: ast.Name, setting: ast.GaitSetting) -> ast.GaitSetting:
        """`leg ID …`: the setting, for that leg, spanning the whole line."""
        return setting._replace(leg=leg, span=self._sp(meta))

    def gait_decl(self, meta: Meta, name: Token, robot: Token,
                  *items: ast.GaitSetting | ast.ValidDecl) -> ast.GaitDecl:
        s = self._sp(meta)
        settings = tuple(i for i in items if isinstance(i, ast.GaitSetting))
        rules = tuple(i for i in items if isinstance(i, ast.ValidDecl))
        return ast.GaitDecl(self._declared(self._name(name), _end(s)), self._name(robot), settings, rules, s, self.file)

    def shape_decl(self, meta: Meta, name: Token, shape: ast.ShapeExpr) -> ast.ShapeDecl:
        return ast.ShapeDecl(self._declared(self._name(name)), shape, self._sp(meta), self.file)

    # ---------------------------------------------------------- transition
    def from_item(self, meta: Meta, gait: Token, phase: _Literal) -> _TransitionLine:
        return _TransitionLine("source", ast.GaitAt(self._name(gait), self._num(phase, tick=True), self._sp(meta)))

    def to_item(self, meta: Meta, gait: Token, phase: _Literal) -> _TransitionLine:
        return _TransitionLine("target", ast.GaitAt(self._name(gait), self._num(phase, tick=True), self._sp(meta)))

    def target_period_item(self, meta: Meta, q: _Quantity) -> _TransitionLine:
        return _TransitionLine("target_period", ast.ValuesAt(self._quantity_values(q), self._sp(meta)))

    def end_item(self, meta: Meta, q: _Quantity) -> _TransitionLine:
        return _TransitionLine("end", ast.ValuesAt(self._quantity_values(q, tick=True), self._sp(meta)))

    def flight_kind(self, meta: Meta) -> ast.SwitchKind:
        return "flight"

    def pause_kind(self, meta: Meta) -> ast.SwitchKind:
        return "pause"

    def lift_kind(self, meta: Meta) -> ast.SwitchKind:
        return "lift"

    def switch_item(self, meta: Meta, leg: ast.Name, kind: ast.SwitchKind, start: _Literal,
                    start_unit: ast.Unit | None, end: _Literal, end_unit: ast.Unit | None) -> ast.Switch:
        return ast.Switch(leg, kind, self._num(start, tick=True), start_unit, self._num(end, tick=True), end_unit,
                          self._sp(meta))

    def transition_decl(self, meta: Meta, name: Token, robot: Token,
                        *items: _TransitionLine | ast.Switch | ast.ValidDecl) -> ast.TransitionDecl:
        s = self._sp(meta)
        lines: dict[str, list] = {"source": [], "target": [], "target_period": [], "end": []}
        for i in items:
            if isinstance(i, _TransitionLine):
                lines[i.field].append(i.value)
        return ast.TransitionDecl(
            self._declared(self._name(name), _end(s)), self._name(robot),
            tuple(lines["source"]), tuple(lines["target"]), tuple(lines["target_period"]),
            tuple(i for i in items if isinstance(i, ast.Switch)), tuple(lines["end"]),
            tuple(i for i in items if isinstance(i, ast.ValidDecl)), s, self.file)

    # ---------------------------------------------------------- families
    def aseq(self, meta: Meta, *children: _Term | Token) -> _Seq:
        terms, op = [], None
        for c in children:
            if isinstance(c, Token):
                op = str(c)
            else:
                terms.append(c._replace(op=op))
                op = None
        return _Seq(tuple(terms), self._sp(meta))

    def aterm_num(self, meta: Meta, coef: _Literal, unit: ast.Unit | None, param: Token | None,
                  unit2: ast.Unit | None) -> _Term:
        return _Term(None, coef, param, None, tuple(u for u in (unit, unit2) if u is not None), self._sp(meta))

    def aterm_param(self, meta: Meta, param: Token, unit: ast.Unit | None) -> _Term:
        return _Term(None, None, param, None, (unit,) if unit is not None else (), self._sp(meta))

    def aterm_group(self, meta: Meta, seq: _Seq, unit: ast.Unit | None) -> _Term:
        return _Term(None, None, None, seq, (unit,) if unit is not None else (), self._sp(meta))

    def _affine_error(self, code: str, message: str, span: Span, hint: str) -> None:
        self._error(_start(span), code, message, span, hint)

    def _one_unit(self, units: list[ast.Unit | None], span: Span) -> ast.Unit | None:
        """The unit of a sum: after each term alike, or once after the last (G365 else)."""
        given = [u for u in units if u is not None]
        if not given:
            return None
        if len(given) == len(units) or units[-1] is not None and len(given) == 1:
            if len({u.name for u in given}) == 1:
                return given[-1]
        shown = ", ".join(u.name if u else "none" for u in units)
        self._affine_error(codes.AFFINE_UNITS, f"the terms of this value have different units ({shown})", span,
                           "write the unit after every term (`40 deg + 10 deg turn`) or once at the end "
                           "(`40 + 10 turn deg`)")
        return given[-1]

    def _term_unit(self, t: _Term) -> ast.Unit | None:
        if len(t.units) > 1:
            self._affine_error(codes.AFFINE_UNITS, "a term has two units", t.span,
                               "write the unit once, after the coefficient (`10 deg turn`) or after the value")
        return t.units[0] if t.units else None

    def _sum(self, seq: _Seq) -> _Read:
        """`seq` read as one affine value: its terms added, each sign applied."""
        const, units = Fraction(0), []
        coefs: dict[str, Fraction] = {}
        names: dict[str, ast.Name] = {}
        for k, t in enumerate(seq.terms):
            signed = t.coef is not None and str(t.coef.top)[:1] in "+-"
            if k and t.op is None and not signed:
                if t.coef is None:  # a parameter or a parenthesised sum, juxtaposed: a product
                    self._affine_error(codes.NOT_AFFINE, f"`{_seq_text(seq)}` multiplies by a parameter term, "
                                       "which is not affine", t.span,
                                       "a family value is `a + b p + c q`: each term is a number, a parameter, "
                                       "or a number times one parameter")
                else:
                    self._affine_error(codes.AFFINE_IN_LIST, f"`{_seq_text(seq)}` mixes a sum and a list of values",
                                       t.span, "in a value list, write each affine item in parentheses: "
                                       "`offset 0 (0.5 + 0.1 k) 0.5`; in a sum, join the terms with + or -")
                break  # (one error per value)
            if t.group is not None and t.param is None:
                inner = self._sum(t.group)
                value, unit = inner.num, t.units[0] if t.units else inner.unit
                if t.units and inner.unit is not None and inner.unit.name != t.units[0].name:
                    self._one_unit([inner.unit, t.units[0]], t.span)
                part_const = value.value
                part = [(a.text, a, c) for a, c in (value.affine.coefs if value.affine else ())]
            else:
                unit = self._term_unit(t)
                c = self._num(t.coef).value if t.coef is not None else Fraction(1)
                if t.param is None:
                    part_const, part = c, []
                else:
                    n = self._name(t.param)
                    part_const, part = Fraction(0), [(n.text, n, c)]
            sign = -1 if t.op == "-" else 1
            const += sign * part_const
            for text, n, c in part:
                coefs[text] = coefs.get(text, Fraction(0)) + sign * c
                names.setdefault(text, n)
            units.append(unit)
        unit = self._one_unit(units, seq.span)
        aff = tuple((names[k], v) for k, v in coefs.items()) if coefs else ()
        return _Read(ast.Num(const, _seq_text(seq), seq.span, ast.Affine(const, aff) if aff else None), unit)

    def _is_sum(self, seq: _Seq) -> bool:
        return any(t.op is not None or (t.group is None and t.param is not None) for t in seq.terms)

    def _seq_values(self, seq: _Seq) -> ast.Values:
        """A value list of a family body: one affine sum, or items (affine ones in parentheses)."""
        if len(seq.terms) == 1 or self._is_sum(seq):
            r = self._sum(seq)
            return ast.Values((r.num,), r.unit, seq.span)
        items = [self._sum(_Seq((t._replace(units=()),), t.span)) for t in seq.terms]
        units = [t.units[0] if t.units else r.unit for t, r in zip(seq.terms, items, strict=True)]
        for t, u in zip(seq.terms[:-1], units[:-1], strict=True):
            if u is not None and (units[-1] is None or u.name != units[-1].name):
                self._affine_error(codes.AFFINE_UNITS, "a value list takes one unit, at its end", t.span,
                                   f"remove `{u.name}` here and write it once after the last value")
        return ast.Values(tuple(r.num for r in items), units[-1], seq.span)

    def _seq_one(self, seq: _Seq) -> _Read:
        """A single value (a shape argument, a keyframe, a window end)."""
        if len(seq.terms) > 1 and not self._is_sum(seq):
            self._affine_error(codes.AFFINE_IN_LIST, f"`{_seq_text(seq)}` is several values where one goes",
                               seq.span, "give one value; join the terms of an affine value with + or -")
            return self._sum(_Seq(seq.terms[:1], seq.terms[0].span))
        return self._sum(seq)

    def family_param(self, meta: Meta, name: Token, lo: _Literal, hi: _Literal) -> ast.FamilyParam:
        return ast.FamilyParam(self._declared(self._name(name)), self._num(lo), self._num(hi), self._sp(meta))

    def f_period_item(self, meta: Meta, seq: _Seq) -> ast.GaitSetting:
        return self._setting(meta, "period", self._seq_values(seq))

    def f_frequency_item(self, meta: Meta, seq: _Seq) -> ast.GaitSetting:
        return self._setting(meta, "frequency", self._seq_values(seq))

    def f_stride_item(self, meta: Meta, seq: _Seq) -> ast.GaitSetting:
        return self._setting(meta, "stride", self._seq_values(seq))

    def f_offset_item(self, meta: Meta, seq: _Seq) -> ast.GaitSetting:
        return self._setting(meta, "offset", self._seq_values(seq))

    def f_duty_item(self, meta: Meta, seq: _Seq) -> ast.GaitSetting:
        return self._setting(meta, "duty", self._seq_values(seq))

    def f_shape_item(self, meta: Meta, joint: Token, shape: ast.ShapeExpr) -> ast.GaitSetting:
        return self.shape_item(meta, joint, shape)

    def f_window(self, meta: Meta, start: _Seq, end: _Seq) -> ast.Window:
        return ast.Window(self._seq_one(start).num, self._seq_one(end).num, self._sp(meta))

    def f_windows_item(self, meta: Meta, *windows: ast.Window) -> ast.GaitSetting:
        return self.windows_item(meta, *windows)

    def f_leg_item(self, meta: Meta, *children: ast.Name | ast.GaitSetting) -> _Settings:
        *legs, setting = children
        assert isinstance(setting, ast.GaitSetting)
        return _Settings(tuple(setting._replace(leg=leg, span=self._sp(meta)) for leg in legs
                               if isinstance(leg, ast.Name)))

    def f_shape_arg(self, meta: Meta, name: Token, seq: _Seq) -> ast.ShapeArg:
        r = self._seq_one(seq)
        return ast.ShapeArg(self._name(name), r.num, r.unit, self._sp(meta))

    def f_buehler(self, meta: Meta, *args: ast.ShapeArg | None) -> ast.Buehler:
        return self.buehler(meta, *args)

    def _f_key(self, meta: Meta, part: Literal["stance", "flight"], at: _Seq, angle: _Seq) -> ast.Keyframe:
        u = self._seq_one(at)
        if u.unit is not None:
            self._affine_error(codes.AFFINE_UNITS, "a keyframe's phase takes no unit", u.unit.span,
                               "write the phase as a plain number")
        a = self._seq_one(angle)
        return ast.Keyframe(part, u.num, a.num, a.unit, self._sp(meta))

    def f_stance_key(self, meta: Meta, at: _Seq, angle: _Seq) -> ast.Keyframe:
        return self._f_key(meta, "stance", at, angle)

    def f_flight_key(self, meta: Meta, at: _Seq, angle: _Seq) -> ast.Keyframe:
        return self._f_key(meta, "flight", at, angle)

    def f_keyframes(self, meta: Meta, interp: Token, *keys: ast.Keyframe) -> ast.Keyframes:
        return self.keyframes(meta, interp, *keys)

    def family_decl(self, meta: Meta, name: Token, *rest) -> ast.FamilyDecl:
        s = self._sp(meta)
        params = tuple(x for x in rest if isinstance(x, ast.FamilyParam))
        robot = next(x for x in rest if isinstance(x, Token))
        settings: list[ast.GaitSetting] = []
        for x in rest:
            if isinstance(x, _Settings):
                settings.extend(x.settings)
            elif isinstance(x, ast.GaitSetting):
                settings.append(x)
        rules = tuple(x for x in rest if isinstance(x, ast.ValidDecl))
        return ast.FamilyDecl(self._declared(self._name(name), _end(s)), params, self._name(robot), tuple(settings),
                              rules, s, self.file)

    def member_arg(self, meta: Meta, name: Token, value: _Literal) -> ast.MemberArg:
        return ast.MemberArg(self._name(name), self._num(value), self._sp(meta))

    def member_decl(self, meta: Meta, name: Token, family: Token, *args: ast.MemberArg | None) -> ast.MemberDecl:
        s = self._sp(meta)
        return ast.MemberDecl(self._declared(self._name(name), _end(s)), self._name(family),
                              tuple(a for a in args if a is not None), s, self.file)

    # ---------------------------------------------------------- file
    def import_decl(self, meta: Meta, path: Token) -> ast.Import:
        return ast.Import(_unquote(path), self._sp(path))

    def start(self, meta: Meta, *items: ast.Import | ast.Decl) -> ast.Module:
        return ast.Module(self.file, tuple(i for i in items if isinstance(i, ast.Import)),
                          tuple(i for i in items if not isinstance(i, ast.Import)))


def _limit_rule_depth(tree: Tree) -> None:
    """Replace each rule node nested deeper than MAX_RULE_DEPTH by a `too_deep` leaf (G504),
    so that nothing below it is read. A chain `a and b and c …` is one level however long:
    LALR builds it left-nested, and its left spine is walked here without counting."""
    todo: list[tuple[Tree, int, int]] = []  # (parent, index of the child, depth of the child)
    for decl in tree.children:
        for item in decl.children:
            if isinstance(item, Tree) and item.data == "valid_decl":
                todo.append((item, 0, 0))
    while todo:
        parent, i, depth = todo.pop()
        node = parent.children[i]
        if depth > MAX_RULE_DEPTH:
            parent.children[i] = Tree("too_deep", [], node.meta)
        elif node.data == "not_":
            todo.append((node, 0, depth + 1))
        elif node.data in ("and_", "or_"):
            link = node
            while True:
                todo.append((link, 1, depth + 1))
                left = link.children[0]
                if not (isinstance(left, Tree) and left.data == node.data):
                    todo.append((link, 0, depth + 1))
                    break
                link = left


def _seq_text(seq: _Seq) -> str:
    """An affine sequence as written, spaced canonically (for messages and `Num.text`)."""
    out = []
    for t in seq.terms:
        parts = [t.op] if t.op else []
        if t.group is not None:
            parts.append(f"({_seq_text(t.group)})")
        if t.coef is not None:
            parts.append(str(t.coef.top) + (f"/{t.coef.bottom}" if t.coef.bottom is not None else ""))
        if t.units and (t.param is None or len(t.units) == 2 or t.coef is not None and t.units[0].span.column
                        < _at(t.param.column)):
            parts.append(t.units[0].name)
        if t.param is not None:
            parts.append(str(t.param))
            if t.units and t.units[-1].span.column > _at(t.param.column):
                parts.append(t.units[-1].name)
        out.append(" ".join(parts))
    return " ".join(out)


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
        raise GaitError([_glued_diagnostic(_at(e.keyword.start_pos), str(e.keyword), text, file)]) from None
    _limit_rule_depth(tree)
    to_ast = _ToAst(file)
    module = to_ast.transform(tree)
    errors = to_ast.diagnostics()
    if errors:
        raise GaitError(errors)
    return module


# ----------------------------------------------------------------- syntax errors

def _position(text: str, pos: int) -> tuple[int, int]:
    """1-based (line, column) of offset `pos`; columns count characters."""
    line = text.count("\n", 0, pos) + 1
    return line, pos - (text.rfind("\n", 0, pos) + 1) + 1


def _glued_diagnostic(pos: int, keyword: str, text: str, file: str) -> Diagnostic:
    """`legs`, `leg1`, `validwhen`: a keyword with letters or digits stuck to it."""
    m = _WORD.match(text, pos)
    assert m is not None  # (the keyword itself matches)
    word = m.group(0)
    line, col = _position(text, pos)
    span = Span(file, line, col, line, col + len(word))
    rest = word[len(keyword):]
    import difflib

    close = difflib.get_close_matches(word, sorted(keywords()), n=1)
    if rest[:1].isdigit() or rest in keywords():
        hint = f"write a space between `{keyword}` and `{rest}`"
    elif close:
        hint = f"did you mean `{close[0]}`?"
    else:
        hint = f"`{keyword}` is a keyword; keywords are separate words"
    return diag(codes.UNEXPECTED_TOKEN, f"unexpected word `{word}`", span, hint)


def _glued_before(pos: int, text: str, file: str) -> Diagnostic | None:
    """When the word at `pos` continues a keyword (`perioddd`, `linearx`), say so."""
    start = pos
    while start > 0 and text[start - 1].isascii() and (text[start - 1].isalnum() or text[start - 1] == "_"):
        start -= 1
    if start == pos or text[start].isdigit() or not _WORD.match(text, pos):
        return None
    for k in range(pos, start, -1):
        if text[start:k] in keywords():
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
    if got is not None and got in keywords() and ("NAME" in expected or "LEG_INT" in expected):
        return f"`{got}` is a keyword and cannot be used as a name"
    if expected and expected <= {"NUM", "SLASH", "MINUS"} and "NUM" in expected:
        return "a number goes here: 0.63, -0.15, 1e-3 or a fraction 2/3"
    if "PERIOD" in expected and "DUTY" in expected:
        return ("a gait block holds: period, frequency, stride, offset, duty, shape J = …, "
                "leg ID …, valid when …")
    if "JOINT" in expected and "GROUP" in expected:
        return "a robot block holds: leg, joint, com at, group, valid when, stance pause"
    if {"SHAPE", "DUTY", "OFFSET"} <= expected and got is not None and re.fullmatch(r"[A-Za-z0-9_]+", got):
        return ("a gait's `leg` setting names one leg: `leg 1 shape crank = …`, then `leg 2 …` "
                "(a family's may name several: `leg 1 2 3 shape …`)")
    if got == "," and {"STANCE", "FLIGHT"} <= expected:
        return ("one comma at most between two keyframes, and none before the first: "
                "`keyframes linear { stance 0: 15 deg, stance 1: -15 deg, flight 0.5: 0 deg }`")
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
    return diag(codes.UNEXPECTED_TOKEN,
                f"unknown shape kind `{word}`; shapes are `buehler(…)` or `keyframes …`", span, hint)


def _syntax_diagnostic(e: UnexpectedInput, text: str, file: str) -> Diagnostic:  # noqa: C901  (one case per kind of mistake, in the order they are told apart)
    line, col = max(1, e.line or 1), max(1, e.column or 1)
    if isinstance(e, UnexpectedCharacters):
        pos = _at(e.pos_in_stream)
        ch = text[pos] if pos < len(text) else ""
        span = Span(file, line, col, line, col + 1)
        allowed = set(e.allowed or ())
        if ch == '"':
            return diag(codes.UNEXPECTED_TOKEN, "unterminated or misplaced string", span,
                        "strings are written in double quotes on one line")
        glued = _glued_before(pos, text, file)
        if glued is not None:
            return glued
        word = re.match(r"[A-Za-z_][A-Za-z0-9_]*", text[pos:])
        if word:
            w = word.group(0)
            span = Span(file, line, col, line, col + len(w))
            if w.lower() in ("nan", "inf", "infinity"):
                return diag(codes.NUMBER_OUT_OF_RANGE, f"`{w}` is not a number gaitc accepts", span, _hint(allowed, w))
            return diag(codes.UNEXPECTED_TOKEN, f"unexpected word `{w}`", span, _hint(allowed, w))
        # the lexer's `allowed` is every terminal of the language: too long to be useful
        return diag(codes.UNEXPECTED_CHARACTER, f"unexpected character {ch!r}", span,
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
        hint: str | None = (f"the `{{` at line {opened[0]}, column {opened[1]} is never closed: add `}}`"
                            if opened else "the file ends in the middle of a declaration")
        return diag(codes.UNEXPECTED_EOF, "unexpected end of file" + (f"; expected {', '.join(exp)}" if exp else ""),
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
        return diag(codes.NUMBER_OUT_OF_RANGE, f"`{got}` is not a number gaitc accepts", span, _hint(expected, got))
    if got in keywords() and ("NAME" in expected or "LEG_INT" in expected):
        return diag(codes.KEYWORD_AS_NAME, f"`{got}` is a keyword and cannot be used as a name", span,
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
        split = [w for w in words if got.startswith(w) and got[len(w):] in keywords()]
        suggestion = None
        if split:
            suggestion = f"write a space: `{split[0]} {got[len(split[0]):]}`"
        elif close:
            suggestion = f"did you mean `{close[0]}`?"
        if suggestion:
            hint = suggestion + (f" ({hint})" if hint else "")
    return diag(codes.UNEXPECTED_TOKEN, msg, span, hint)
