"""Rules: a `valid when` tree → `gaitdsl.rules` objects, with groups resolved (G206),
stance counts (G304, G315) and margin thresholds (G312) checked."""

from __future__ import annotations

from dataclasses import dataclass

from .. import ast, codes
from .. import rules as R
from ..errors import Collector
from ..model import Robot
from ..parse import MAX_RULE_DEPTH
from .names import did_you_mean
from .units import convert


@dataclass(frozen=True)
class RuleScope:
    """What a rule is read against: the robot's groups (name -> leg mask), and the legs with
    no foot position (a `margin` needs them all)."""

    groups: dict[str, int]
    missing_at: list[str]

    @classmethod
    def of(cls, robot: Robot) -> RuleScope:
        return cls(dict(robot.groups), [leg.id for leg in robot.legs if leg.position is None])


def rule(col: Collector, node: ast.RuleNode, scope: RuleScope, depth: int = 0) -> R.Rule | None:
    """The rule `node` means; None after an error."""
    if depth > MAX_RULE_DEPTH:
        # (the parser cuts deeper rules first; this guards trees built without it)
        col.add(codes.NESTING_TOO_DEEP, f"rule nested deeper than {MAX_RULE_DEPTH} levels", node.span)
        return None
    match node:
        case ast.Always():
            return R.Always()
        case ast.Not(inner=inner):
            r = rule(col, inner, scope, depth + 1)
            return R.Not(r) if r is not None else None
        case ast.And() | ast.Or():
            return _chain(col, node, scope, depth)
        case ast.Compare(quantity="stance"):
            return _stance(col, node, scope)
        case ast.Compare():
            return _margin(col, node, scope)
    raise AssertionError(f"not a rule node: {node!r}")


def _chain(col: Collector, node: ast.And | ast.Or, scope: RuleScope, depth: int) -> R.Rule | None:
    cls = R.AllOf if isinstance(node, ast.And) else R.AnyOf
    # `a and b and c …` is one level however long (as in the parser): flatten the
    # chain iteratively so neither the depth limit nor the stack is spent on it.
    parts: list[ast.RuleNode] = []
    stack: list[ast.RuleNode] = [node]
    while stack:
        x = stack.pop()
        if isinstance(x, (ast.And, ast.Or)) and type(x) is type(node):
            stack.extend((x.right, x.left))
        else:
            parts.append(x)
    items: list[R.Rule] = []
    ok = True
    for part in parts:
        r = rule(col, part, scope, depth + 1)
        if r is None:
            ok = False
        elif isinstance(r, cls):
            items.extend(r.items)
        else:
            items.append(r)
    return cls(tuple(items)) if ok else None


def _stance(col: Collector, node: ast.Compare, scope: RuleScope) -> R.Rule | None:
    if node.unit is not None:
        col.add(codes.UNEXPECTED_UNIT, "a stance count takes no unit", node.unit.span,
                f"write `stance {node.op} {node.value.text}`")
        return None
    v = node.value.value
    if v.denominator != 1 or v < 0:
        col.add(codes.BAD_RULE, f"a stance count is a whole number of legs, not {node.value.text}",
                node.value.span, "compare with a whole number ≥ 0, e.g. `stance >= 3`")
        return None
    if node.group is None:
        return R.Compare("stance", node.op, v, None, None)
    if node.group.text not in scope.groups:
        col.add(codes.UNKNOWN_GROUP, f"unknown group {node.group.text!r}", node.group.span,
                did_you_mean(node.group.text, list(scope.groups), "groups: ")
                or "declare it with `group NAME = LEG …`")
        return None
    return R.Compare("stance", node.op, v, node.group.text, scope.groups[node.group.text])


def _margin(col: Collector, node: ast.Compare, scope: RuleScope) -> R.Rule | None:
    if scope.missing_at:
        col.add(codes.MARGIN_NEEDS_POSITIONS, "a `margin` rule needs every leg's foot position", node.span,
                f"add `at (x, y) m` to leg(s) {', '.join(scope.missing_at)}")
        return None
    t = convert(col, ast.Values((node.value,), node.unit, node.span), "length", "margin threshold")
    if t is None:
        return None
    return R.Compare("margin", node.op, t[0])


def override(col: Collector, rules: tuple[ast.ValidDecl, ...], robot: Robot):
    """The rule and its span for a gait or transition: its own first `valid when`, else the
    robot's (also when its own does not check)."""
    if not rules:
        return robot.rule, robot.rule_span
    return rule(col, rules[0].rule, RuleScope.of(robot)) or robot.rule, rules[0].span
