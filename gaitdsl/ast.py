"""Syntax tree of a `.gait` file: what was written, with a span on every node.

Nothing here is checked beyond the grammar; `gaitdsl.check` turns it into the model.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Literal, NamedTuple, Union

from .errors import Span


@dataclass(frozen=True)
class Name:
    text: str
    span: Span


@dataclass(frozen=True)
class Num:
    value: Fraction
    text: str
    span: Span


@dataclass(frozen=True)
class Unit:
    name: str
    span: Span


@dataclass(frozen=True)
class Values:
    """One or more numbers followed by at most one unit (`stride 0.1 0.12 m`)."""

    nums: tuple[Num, ...]
    unit: Unit | None
    span: Span


@dataclass(frozen=True)
class Point:
    x: Num
    y: Num
    unit: Unit | None
    span: Span


@dataclass(frozen=True)
class Import:
    path: str
    span: Span


# ------------------------------------------------------------------ rules

@dataclass(frozen=True)
class Always:
    span: Span


@dataclass(frozen=True)
class And:
    left: "RuleNode"
    right: "RuleNode"
    span: Span


@dataclass(frozen=True)
class Or:
    left: "RuleNode"
    right: "RuleNode"
    span: Span


@dataclass(frozen=True)
class Not:
    inner: "RuleNode"
    span: Span


RuleQuantity = Literal["stance", "margin"]


@dataclass(frozen=True)
class Compare:
    quantity: RuleQuantity
    group: Name | None
    op: str
    value: Num
    unit: Unit | None
    span: Span


RuleNode = Union[Always, And, Or, Not, Compare]


# ------------------------------------------------------------------ shapes

@dataclass(frozen=True)
class ShapeRef:
    name: Name
    span: Span


@dataclass(frozen=True)
class ShapeArg:
    name: Name
    value: Num
    unit: Unit | None
    span: Span


@dataclass(frozen=True)
class Buehler:
    args: tuple[ShapeArg, ...]
    span: Span


@dataclass(frozen=True)
class Keyframe:
    part: Literal["stance", "flight"]
    at: Num
    angle: Num
    unit: Unit | None
    span: Span


@dataclass(frozen=True)
class Keyframes:
    interp: Literal["linear", "cubic"]
    keys: tuple[Keyframe, ...]
    span: Span


ShapeExpr = Union[ShapeRef, Buehler, Keyframes]


# ------------------------------------------------------------------ declarations

@dataclass(frozen=True)
class LegDecl:
    id: Name
    label: str | None
    at: Point | None
    span: Span


JointKind = Literal["rotary", "limited"]


@dataclass(frozen=True)
class JointDecl:
    name: Name
    kind: JointKind
    lo: Values | None
    hi: Values | None
    max_speed: Values | None
    span: Span


@dataclass(frozen=True)
class GroupDecl:
    name: Name
    legs: tuple[Name, ...]
    span: Span


@dataclass(frozen=True)
class ValidDecl:
    rule: RuleNode
    span: Span


@dataclass(frozen=True)
class ComDecl:
    at: Point
    span: Span


@dataclass(frozen=True)
class PauseDecl:
    allowed: bool
    span: Span


RobotItem = Union[LegDecl, JointDecl, ComDecl, GroupDecl, ValidDecl, PauseDecl]


@dataclass(frozen=True)
class RobotDecl:
    name: Name
    items: tuple[RobotItem, ...]
    span: Span
    file: str


@dataclass(frozen=True)
class ShapeDecl:
    name: Name
    shape: ShapeExpr
    span: Span
    file: str


SettingKey = Literal["period", "frequency", "stride", "offset", "duty", "shape"]


@dataclass(frozen=True)
class GaitSetting:
    """One line of a gait block; `leg` is set for `leg ID …` overrides."""

    key: SettingKey
    value: Values | ShapeExpr
    leg: Name | None
    joint: Name | None
    span: Span


@dataclass(frozen=True)
class GaitDecl:
    name: Name
    robot: Name
    settings: tuple[GaitSetting, ...]
    rules: tuple[ValidDecl, ...]
    span: Span
    file: str


SwitchKind = Literal["flight", "pause", "lift"]


@dataclass(frozen=True)
class Switch:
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


@dataclass(frozen=True)
class TransitionDecl:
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


Decl = Union[RobotDecl, ShapeDecl, GaitDecl, TransitionDecl]


@dataclass(frozen=True)
class Module:
    """One parsed file."""

    path: str  # as it will be shown in diagnostics
    imports: tuple[Import, ...]
    decls: tuple[Decl, ...]
