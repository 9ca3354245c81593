"""Syntax tree of a `.gait` file: what was written, with a span on every node.

Nothing here is checked beyond the grammar; `gaitdsl.check` turns it into the model.

Nodes are `NamedTuple`s: immutable, typed and read by field name like frozen dataclasses,
but a class costs ~0.1 ms at import where a frozen dataclass costs ~0.7 ms (it compiles
six methods from source). With ~30 node classes that is ~20 ms of every gaitc run's
start-up. Read nodes by name; `isinstance` tells the kinds apart (two kinds holding equal
values compare equal as tuples, so never compare nodes of different kinds with `==`).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Literal, NamedTuple, Union

from .errors import Span


class Name(NamedTuple):
    text: str
    span: Span


class Affine(NamedTuple):
    """A value affine in a family's parameters, `a + b p + c q` (docs/families.md): the
    constant and each parameter's coefficient, the parameter as written."""

    const: Fraction
    coefs: tuple[tuple[Name, Fraction], ...]


class Num(NamedTuple):
    value: Fraction  # in a family body: the constant term of `affine`
    text: str
    span: Span
    affine: Affine | None = None  # in a family body, a value that depends on a parameter


class Unit(NamedTuple):
    name: str
    span: Span


class Values(NamedTuple):
    """One or more numbers followed by at most one unit (`stride 0.1 0.12 m`)."""

    nums: tuple[Num, ...]
    unit: Unit | None
    span: Span


class Point(NamedTuple):
    x: Num
    y: Num
    unit: Unit | None
    span: Span


class Import(NamedTuple):
    path: str
    span: Span


# ------------------------------------------------------------------ rules

class Always(NamedTuple):
    span: Span


class And(NamedTuple):
    left: "RuleNode"
    right: "RuleNode"
    span: Span


class Or(NamedTuple):
    left: "RuleNode"
    right: "RuleNode"
    span: Span


class Not(NamedTuple):
    inner: "RuleNode"
    span: Span


RuleQuantity = Literal["stance", "margin"]


class Compare(NamedTuple):
    quantity: RuleQuantity
    group: Name | None
    op: str
    value: Num
    unit: Unit | None
    span: Span


RuleNode = Union[Always, And, Or, Not, Compare]


# ------------------------------------------------------------------ shapes

class ShapeRef(NamedTuple):
    name: Name
    span: Span


class ShapeArg(NamedTuple):
    name: Name
    value: Num
    unit: Unit | None
    span: Span


class Buehler(NamedTuple):
    args: tuple[ShapeArg, ...]
    span: Span


class Keyframe(NamedTuple):
    part: Literal["stance", "flight"]
    at: Num
    angle: Num
    unit: Unit | None
    span: Span


class Keyframes(NamedTuple):
    interp: Literal["linear", "cubic"]
    keys: tuple[Keyframe, ...]
    span: Span


ShapeExpr = Union[ShapeRef, Buehler, Keyframes]


# ------------------------------------------------------------------ declarations

class LegDecl(NamedTuple):
    id: Name
    label: str | None
    at: Point | None
    span: Span


JointKind = Literal["rotary", "limited"]


class JointDecl(NamedTuple):
    name: Name
    kind: JointKind
    lo: Values | None
    hi: Values | None
    max_speed: Values | None
    span: Span


class GroupDecl(NamedTuple):
    name: Name
    legs: tuple[Name, ...]
    span: Span


class ValidDecl(NamedTuple):
    rule: RuleNode
    span: Span


class ComDecl(NamedTuple):
    at: Point
    span: Span


class PauseDecl(NamedTuple):
    allowed: bool
    span: Span


class SimEntry(NamedTuple):
    """One line of a robot's `sim { … }` block: `thigh length 0.285 m`, `knees inward`."""

    part: Name
    prop: Name
    value: Values | None
    span: Span


class SimDecl(NamedTuple):
    entries: tuple[SimEntry, ...]
    span: Span


RobotItem = Union[LegDecl, JointDecl, ComDecl, GroupDecl, ValidDecl, PauseDecl, SimDecl]


class RobotDecl(NamedTuple):
    name: Name
    items: tuple[RobotItem, ...]
    span: Span
    file: str


class ShapeDecl(NamedTuple):
    name: Name
    shape: ShapeExpr
    span: Span
    file: str


SettingKey = Literal["period", "frequency", "stride", "offset", "duty", "shape", "stance"]


class Window(NamedTuple):
    """One stance window `A -> B` of a `leg ID stance …` line (phases of the cycle)."""

    start: Num
    end: Num
    span: Span


class Windows(NamedTuple):
    """A `leg ID stance A -> B, …` line's windows, as written."""

    windows: tuple[Window, ...]
    span: Span


class GaitSetting(NamedTuple):
    """One line of a gait block; `leg` is set for `leg ID …` overrides."""

    key: SettingKey
    value: Values | ShapeExpr | Windows
    leg: Name | None
    joint: Name | None
    span: Span


class GaitDecl(NamedTuple):
    name: Name
    robot: Name
    settings: tuple[GaitSetting, ...]
    rules: tuple[ValidDecl, ...]
    span: Span
    file: str


SwitchKind = Literal["flight", "pause", "lift"]


class Switch(NamedTuple):
    leg: Name
    kind: SwitchKind
    start: Num
    start_unit: Unit | None
    end: Num
    end_unit: Unit | None
    span: Span


class GaitAt(NamedTuple):
    """A `from G at X` or `to G at X` line (a tuple, so it may still be read by position)."""

    gait: Name
    phase: Num
    span: Span


class ValuesAt(NamedTuple):
    """A `target period T` or `end T` line: the value and the whole line's span."""

    value: Values
    span: Span


class TransitionDecl(NamedTuple):
    name: Name
    robot: Name
    source: tuple[GaitAt, ...]
    target: tuple[GaitAt, ...]
    target_period: tuple[ValuesAt, ...]
    switches: tuple[Switch, ...]
    end: tuple[ValuesAt, ...]
    rules: tuple[ValidDecl, ...]
    span: Span
    file: str


class FamilyParam(NamedTuple):
    """`p in [lo, hi]` in a family's head."""

    name: Name
    lo: Num
    hi: Num
    span: Span


class FamilyDecl(NamedTuple):
    """`family NAME(p in [lo, hi], …) on ROBOT { … }`: a gait block whose numbers may be
    affine in the parameters (their `Num.affine`)."""

    name: Name
    params: tuple[FamilyParam, ...]
    robot: Name
    settings: tuple[GaitSetting, ...]
    rules: tuple[ValidDecl, ...]
    span: Span
    file: str


class MemberArg(NamedTuple):
    """`p = v` in a member's arguments."""

    name: Name
    value: Num
    span: Span


class MemberDecl(NamedTuple):
    """`gait NAME = FAMILY(p = v, …)`: the family's member at those parameter values, a gait."""

    name: Name
    family: Name
    args: tuple[MemberArg, ...]
    span: Span
    file: str


Decl = Union[RobotDecl, ShapeDecl, GaitDecl, TransitionDecl, FamilyDecl, MemberDecl]


class Module(NamedTuple):
    """One parsed file."""

    path: str  # as it will be shown in diagnostics
    imports: tuple[Import, ...]
    decls: tuple[Decl, ...]
