"""The checker's driver: every declaration of a run, robots first, then shapes, gaits and
transitions (each in file order), so that a reference finds what it names already checked."""

from __future__ import annotations

from typing import TypeVar

from .. import ast
from .. import rules as R
from ..loader import Program
from .context import Checked, Context
from .family import family, member
from .gait import gait
from .names import declare_all
from .robot import robot
from .rules import RuleScope, rule
from .shapes import shape
from .transition import transition

T = TypeVar("T")

# a family before the gaits, its members among them, in file order
KIND_ORDER = {"robot": 0, "shape": 1, "family": 2, "gait": 3, "transition": 4}


class Builder:
    """One run of the checker over `program`; its diagnostics go to the program's collector."""

    def __init__(self, program: Program):
        self.ctx = Context(program)
        self.col = self.ctx.col

    def rule(self, node: ast.RuleNode, groups: dict[str, int], missing_at: list[str], n_legs: int) -> R.Rule | None:
        """A rule read against a robot's `groups` and the legs with no position (`n_legs`
        is the number of legs), as after `valid when`; None after an error."""
        return rule(self.col, node, RuleScope(groups, missing_at))

    def run(self) -> Checked:
        """Check every declaration; the model of what checked."""
        ctx = self.ctx
        declare_all(ctx)
        file_rank = {k: i for i, k in enumerate(ctx.program.order())}
        names = sorted(ctx.decl_nodes, key=lambda nm: (KIND_ORDER[ctx.declared[nm].kind],
                                                       file_rank[ctx.declared[nm].file]))
        for name in names:
            self._check(name, ctx.decl_nodes[name])
        return ctx.out

    def _check(self, name: str, d: ast.Decl) -> None:
        ctx, out = self.ctx, self.ctx.out
        match d:
            case ast.RobotDecl():
                _keep(out, name, robot(ctx, d), out.robots)
            case ast.ShapeDecl():
                _keep(out, name, shape(ctx, d.shape, ctx.declared[name].file, (name,)), out.shapes)
            case ast.GaitDecl():
                _keep(out, name, gait(ctx, d), out.gaits)
            case ast.FamilyDecl():
                _keep(out, name, family(ctx, d), out.families)
            case ast.MemberDecl():
                _keep(out, name, member(ctx, d), out.gaits)
            case ast.TransitionDecl():
                _keep(out, name, transition(ctx, d), out.transitions)


def _keep(out: Checked, name: str, m: T | None, target: dict[str, T]) -> None:
    """Record the model of declaration `name`, or that it failed."""
    if m is None:
        out.failed.add(name)
    else:
        target[name] = m


def build(program: Program) -> Checked:
    """Resolve names, units and vectors of every loaded file into model objects."""
    return Builder(program).run()
