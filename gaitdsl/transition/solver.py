"""The exact per-shift solver for problems too large to enumerate: CP-SAT (OR-Tools).

The same problem as `enumeration._Enumeration`, as a constraint model: one Boolean per
(leg, option), exactly one per leg; per elementary interval the rule on the legs' stance
(a count or group rule is a linear constraint on the options that hold the leg down there;
a rule with a support margin is a clause per maximal failing stance set, or for a
non-monotone one the table of the stance sets that keep it, from the robot's exact table of
up to `LUT_LEGS` legs); the spread of switch starts below `_Problem.span`; `--order`. The
objective is lexicographic, solved in two steps: the highest min ratio, then the shortest
duration and fewest pauses, with the best of the other shifts as a cutoff. Both steps run to
a proof (OPTIMAL or INFEASIBLE) within a deterministic work limit; past it the shift counts
as not proven (`_Problem.unproven`).

OR-Tools is the `[solver]` extra: without it the enumeration goes on alone (`available`).
Ticks beyond int64 (long denominators) are handled exactly too: the duration is then
the rank of each (transition start, option end) pair instead of a number of ticks.
"""

from __future__ import annotations

import functools
from itertools import pairwise
from typing import TYPE_CHECKING, Any

import numpy as np

from ..rules import AllOf, AnyOf, Compare, Not, Rule

if TYPE_CHECKING:
    from .enumeration import _Grid
    from .problem import Best, LegOption, _Problem

# (OR-Tools ships no types: its model, literals and solver are Any here)
Column = list[tuple[int, ...]]  # per leg, the indices of the options holding it down on one interval

INT_LIMIT = 2 ** 61  # ticks the model may hold (CP-SAT works in int64; sums of two must not overflow)
DETERMINISTIC_LIMIT = 60.0  # CP-SAT's deterministic time per step (reproducible, unlike wall time)
MEMORY_LIMIT_MB = 2048


class SolverFailed(Exception):
    """CP-SAT refused the model (never expected): the enumeration takes the shift instead."""


@functools.lru_cache(maxsize=1)
def _cp_model() -> Any:
    try:
        from ortools.sat.python import cp_model
    except ImportError:
        return None
    return cp_model


def installed() -> bool:
    """Is OR-Tools importable (the `[solver]` extra)?"""
    return _cp_model() is not None


def _counts_only(rule: Rule) -> bool:
    if isinstance(rule, Compare):
        return rule.quantity == "stance"
    if isinstance(rule, Not):
        return _counts_only(rule.inner)
    if isinstance(rule, (AllOf, AnyOf)):
        return all(_counts_only(r) for r in rule.items)
    return True


def available(p: _Problem, g: _Grid) -> bool:
    """Can the solver take this shift: installed, and a rule it can state exactly (counts
    and groups on any robot; margins with the robot's stance table, up to `LUT_LEGS` legs)?"""
    if not installed():
        return False
    return _counts_only(p.rule) or p.lut is not None


def _maximal_failing(p: _Problem) -> list[int]:
    """The maximal stance sets on which a monotone rule fails (from the exact table)."""
    cached = getattr(p, "_maximal_failing", None)
    if cached is None:
        lut = p.lut
        assert lut is not None  # (a monotone margin rule comes with its stance table)
        n = p.n
        failing = np.nonzero(~lut)[0].tolist()
        fail = set(failing)
        cached = [m for m in failing if not any((m | 1 << i) in fail for i in range(n) if not m >> i & 1)]
        p._maximal_failing = cached  # type: ignore[attr-defined]
    return cached


class _Model:
    pairs: list[tuple[Any, Any, int]]  # (z, x, the duration in ticks the two imply)

    def __init__(self, p: _Problem, opts: list[list[LegOption]], g: _Grid):
        cp = _cp_model()
        self.cp, self.p, self.opts, self.g = cp, p, opts, g
        self.m = m = cp.CpModel()
        n = p.n
        self.x = [[m.NewBoolVar(f"x{i}_{k}") for k in range(len(opts[i]))] for i in range(n)]
        for row in self.x:
            m.AddExactlyOne(row)
        self.down_lit: dict[tuple[int, tuple[int, ...]], Any] = {}
        self._rule_constraints()
        self._span_constraints()

    # -- stance ---------------------------------------------------------------------------
    def _columns(self) -> list[Column]:
        """Per distinct interval: per leg, the indices of the options holding it down there."""
        down = [(b != 0) for b in self.g.bits]  # [options, E] per leg
        stacked = np.concatenate(down, axis=0)
        if stacked.shape[1] == 0:
            return []
        cols = np.unique(stacked.T, axis=0)
        cuts = np.cumsum([len(d) for d in down])[:-1]
        out = []
        for col in cols:
            out.append([tuple(np.nonzero(part)[0].tolist()) for part in np.split(col, cuts)])
        return out

    def _leg_down(self, i: int, ks: tuple[int, ...]) -> Any:
        """True, False or a literal: leg i is down (its option is one of ks)."""
        if not ks:
            return False
        if len(ks) == len(self.opts[i]):
            return True
        key = (i, ks)
        lit = self.down_lit.get(key)
        if lit is None:
            if len(ks) == 1:
                lit = self.x[i][ks[0]]
            else:
                lit = self.m.NewBoolVar(f"d{i}")
                self.m.Add(sum(self.x[i][k] for k in ks) == 1).OnlyEnforceIf(lit)
                self.m.Add(sum(self.x[i][k] for k in ks) == 0).OnlyEnforceIf(lit.Not())
            self.down_lit[key] = lit
        return lit

    def _rule_constraints(self) -> None:
        p = self.p
        columns = self._columns()
        if _counts_only(p.rule):
            for col in columns:
                self._require(p.rule, col)
            return
        n = p.n
        if p.monotone:  # a clause per maximal failing stance set: some leg outside it is down
            failing = _maximal_failing(p)
            for col in columns:
                state = [self._leg_down(i, col[i]) for i in range(n)]
                for f in failing:
                    outside = [state[i] for i in range(n) if not f >> i & 1]
                    if any(s is True for s in outside):
                        continue
                    lits = [s for s in outside if s is not False]
                    if not lits:
                        self.m.AddBoolOr([self.m.NewConstant(0)])  # (this column fails whatever is chosen)
                        return
                    self.m.AddBoolOr(lits)
            return
        for col in columns:  # the table of the stance sets that keep the rule
            state = [self._leg_down(i, col[i]) for i in range(n)]
            fixed = sum(1 << i for i in range(n) if state[i] is True)
            free = [i for i in range(n) if state[i] is not True and state[i] is not False]
            allowed = []
            assert p.lut is not None  # (a margin rule on this robot has its stance table: `available`)
            for bits in range(1 << len(free)):
                mask = fixed | sum(1 << free[k] for k in range(len(free)) if bits >> k & 1)
                if p.lut[mask]:
                    allowed.append([bits >> k & 1 for k in range(len(free))])
            if not free:
                if not allowed:
                    self.m.AddBoolOr([self.m.NewConstant(0)])
                continue
            self.m.AddAllowedAssignments([state[i] for i in free], allowed)

    def _count(self, rule: Compare, col: Column) -> tuple[int, list[Any]]:
        const, lits = 0, []  # (lits: CP-SAT literals)
        for i in range(self.p.n):
            if rule.group_mask is not None and not rule.group_mask >> i & 1:
                continue
            s = self._leg_down(i, col[i])
            if s is True:
                const += 1
            elif s is not False:
                lits.append(s)
        return const, lits

    _NEG = {">=": "<", ">": "<=", "<=": ">", "<": ">=", "==": "!="}

    def _linear(self, op: str, expr: Any, rhs: int) -> Any:
        m = self.m
        return {">=": lambda: m.Add(expr >= rhs), ">": lambda: m.Add(expr > rhs),
                "<=": lambda: m.Add(expr <= rhs), "<": lambda: m.Add(expr < rhs),
                "==": lambda: m.Add(expr == rhs), "!=": lambda: m.Add(expr != rhs)}[op]()

    @staticmethod
    def _exact(op: str, a: int, b: int) -> bool:
        return {">=": a >= b, ">": a > b, "<=": a <= b, "<": a < b, "==": a == b, "!=": a != b}[op]

    def _require(self, rule: Rule, col: Column) -> None:
        if isinstance(rule, AllOf):
            for r in rule.items:
                self._require(r, col)
            return
        if isinstance(rule, Compare):
            const, lits = self._count(rule, col)
            q, t = rule.threshold.denominator, rule.threshold.numerator
            if not lits:
                if not self._exact(rule.op, const * q, t):
                    self.m.AddBoolOr([self.m.NewConstant(0)])
                return
            self._linear(rule.op, q * (const + sum(lits)), t)
            return
        lit = self._holds(rule, col)
        if lit is False:
            self.m.AddBoolOr([self.m.NewConstant(0)])
        elif lit is not True:
            self.m.AddBoolOr([lit])

    def _holds(self, rule: Rule, col: Column) -> Any:
        """True, False or a literal equivalent to the rule on this interval."""
        m = self.m
        if isinstance(rule, Compare):
            const, lits = self._count(rule, col)
            q, t = rule.threshold.denominator, rule.threshold.numerator
            outcomes = {self._exact(rule.op, v * q, t) for v in range(const, const + len(lits) + 1)}
            if len(outcomes) == 1:  # the same whichever options are chosen
                return outcomes.pop()
            b = m.NewBoolVar("")
            self._linear(rule.op, q * (const + sum(lits)), t).OnlyEnforceIf(b)
            self._linear(self._NEG[rule.op], q * (const + sum(lits)), t).OnlyEnforceIf(b.Not())
            return b
        if isinstance(rule, Not):
            inner = self._holds(rule.inner, col)
            return (not inner) if isinstance(inner, bool) else inner.Not()
        if isinstance(rule, (AllOf, AnyOf)):
            parts = [self._holds(r, col) for r in rule.items]
            conj = isinstance(rule, AllOf)
            if any(x is (not conj) for x in parts if isinstance(x, bool)):
                return not conj
            lits = [x for x in parts if not isinstance(x, bool)]
            if not lits:
                return conj
            b = m.NewBoolVar("")
            if conj:
                m.AddBoolAnd(lits).OnlyEnforceIf(b)
                m.AddBoolOr([x.Not() for x in lits]).OnlyEnforceIf(b.Not())
            else:
                m.AddBoolOr(lits).OnlyEnforceIf(b)
                m.AddBoolAnd([x.Not() for x in lits]).OnlyEnforceIf(b.Not())
            return b
        return True  # always

    # -- starts, ends, spread, order -------------------------------------------------------
    # (complex: one search step kept whole; splitting it is a change of its own, not a lint fix)
    def _span_constraints(self) -> None:  # noqa: C901
        """The transition's start S (at most every chosen start, in A's first cycle), the
        spread of starts below `span`, `--order`, and the duration to minimise: M − S in
        ticks (relative to the earliest instant) where CP-SAT's int64 holds them, else
        exactly as the rank of each (transition start, option end) pair.

        S need not equal the earliest start: the objective raises it there, and a
        combination whose starts all lie past A's first cycle is the same transition at
        another shift, found there with its true duration."""
        p, m, opts = self.p, self.m, self.opts
        moving = [i for i in range(p.n) if not p.stand[i]]
        if p.order:  # groups start in order: compare the ranks of the starts (exact at any size)
            st_rank = {v: k for k, v in enumerate(sorted({o.start for i in moving for o in opts[i]}))}
            st = {}
            for i in moving:
                st[i] = m.NewIntVar(0, len(st_rank), f"start{i}")
                for k, o in enumerate(opts[i]):
                    m.Add(st[i] == st_rank[o.start]).OnlyEnforceIf(self.x[i][k])
            for g1, g2 in pairwise(p.order):
                for a in g1:
                    for b in g2:
                        if a in st and b in st:
                            m.Add(st[a] <= st[b])
        self.pauses = sum(self.x[i][k] for i in range(p.n) for k, o in enumerate(opts[i]) if o.pause)
        base = min(min(o.start, o.end) for i in moving for o in opts[i])
        s_hi = min(p.tA - 1, max(o.start for i in moving for o in opts[i])) - base
        e_lo = min(o.end for i in moving for o in opts[i]) - base
        e_hi = max(o.end for i in moving for o in opts[i]) - base
        self.direct = s_hi >= 0 and (abs(s_hi) + abs(e_lo) + abs(e_hi)) * 4 < INT_LIMIT
        if s_hi < 0:  # no option starts in A's first cycle
            m.AddBoolOr([m.NewConstant(0)])
            self.direct = True
            self.duration = 0
            self.D_max = 0
            return
        if self.direct:
            S = m.NewIntVar(0, s_hi, "first_start")
            M = m.NewIntVar(min(e_lo, 0), e_hi, "last_end")
            for i in moving:
                for k, o in enumerate(opts[i]):
                    x = self.x[i][k]
                    m.Add(S <= o.start - base).OnlyEnforceIf(x)
                    m.Add(M >= o.end - base).OnlyEnforceIf(x)
                    lowest = min(o.start, o.end) - p.span + 1 - base  # the spread of starts
                    if lowest > 0:
                        m.Add(S >= lowest).OnlyEnforceIf(x)
            self.duration = M - S
            self.D_max = e_hi - min(e_lo, 0)
            return
        # exact at any size: the transition's start is one of the options' starts in A's
        # first cycle (z[s]); given it, each leg's allowed options (spread) and the rank of
        # each option's end after it
        firsts = sorted({o.start for i in moving for o in opts[i] if o.start < p.tA})
        self.z = {}
        for s0 in firsts:
            allowed = [[k for k, o in enumerate(opts[i]) if o.start >= s0 and min(o.start, o.end) - s0 < p.span]
                       for i in moving]
            if all(allowed):
                self.z[s0] = (m.NewBoolVar(""), allowed)
        if not self.z:
            m.AddBoolOr([m.NewConstant(0)])
            self.duration, self.D_max, self.pairs = 0, 0, []
            return
        m.AddExactlyOne([z for z, _ in self.z.values()])
        durations = sorted({max(opts[i][k].end - s0, 0) for s0, (_, allowed) in self.z.items()
                            for i, ks in zip(moving, allowed, strict=True) for k in ks})
        d_rank = {d: r for r, d in enumerate(durations)}
        self.D_max = len(durations)
        D = m.NewIntVar(0, len(durations), "duration_rank")
        self.duration = D
        self.pairs = []
        for s0, (z, allowed) in self.z.items():
            for i, ks in zip(moving, allowed, strict=True):
                m.AddBoolOr([z.Not()] + [self.x[i][k] for k in ks])
                # the longest ends first: an option at least as long as the one before needs
                # no constraint of its own beyond the rank
                for k in ks:
                    d = max(opts[i][k].end - s0, 0)
                    self.pairs.append((z, self.x[i][k], d))
                    if d_rank[d] > 0:
                        m.Add(D >= d_rank[d]).OnlyEnforceIf([z, self.x[i][k]])

    def shorter_than(self, cap: int) -> None:
        """Only transitions strictly shorter than `cap` ticks."""
        if self.direct:
            self.m.Add(self.duration <= cap - 1)
            return
        for z, x, d in self.pairs:
            if d >= cap:
                self.m.AddBoolOr([z.Not(), x.Not()])

    def solve(self) -> tuple[Any, Any]:
        cp = self.cp
        solver = cp.CpSolver()
        solver.parameters.num_workers = 1  # deterministic
        solver.parameters.max_deterministic_time = DETERMINISTIC_LIMIT
        solver.parameters.max_memory_in_mb = MEMORY_LIMIT_MB  # (past it: not proven, never a swamped machine)
        status = solver.Solve(self.m)
        return solver, status

    def hint(self, solver: Any) -> None:
        self.m.ClearHints()
        for row in self.x:
            for v in row:
                self.m.AddHint(v, solver.Value(v))


def solve_shift(p: _Problem, shift: int, best: Best | None, opts: list[list[LegOption]], g: _Grid) -> Best | None:
    """Best (ratio, -duration, shift, options, start) at this shift, or None, exactly
    (`p.unproven` counts a step that ran out of its work limit)."""
    md = _Model(p, opts, g)
    cp, m = md.cp, md.m
    ratios = sorted({o.ratio for leg in opts for o in leg})
    rank = {r: k for k, r in enumerate(ratios)}
    R = m.NewIntVar(0, len(ratios) - 1, "min_ratio_rank")
    for i in range(p.n):
        for k, o in enumerate(opts[i]):
            m.Add(R <= rank[o.ratio]).OnlyEnforceIf(md.x[i][k])
    m.Maximize(R)
    solver, status = md.solve()
    if status == cp.MODEL_INVALID:  # a bug of ours, not a property of the problem
        raise SolverFailed(md.m.Validate())
    if status == cp.INFEASIBLE:
        return None
    if status not in (cp.OPTIMAL, cp.FEASIBLE):  # nothing found within the limit
        p.unproven += 1
        return None
    proven = status == cp.OPTIMAL
    r_star = int(solver.Value(R))
    md.hint(solver)
    m.Add(R >= r_star)
    if best is not None and ratios[r_star] == best[0]:
        md.shorter_than(-best[1])  # only a strictly shorter one improves on the other shifts
    weight = p.n + 1
    if (md.D_max + 1) * weight < INT_LIMIT:
        m.Minimize(md.duration * weight + md.pauses)
    else:
        m.Minimize(md.duration)
    solver2, status2 = md.solve()
    if status2 == cp.MODEL_INVALID:
        raise SolverFailed(md.m.Validate())
    if status2 == cp.INFEASIBLE:
        if not proven:
            p.unproven += 1
        return None
    if status2 not in (cp.OPTIMAL, cp.FEASIBLE):
        p.unproven += 1
        return None
    if status2 != cp.OPTIMAL or not proven:
        p.unproven += 1
    sel = []
    for i in range(p.n):
        k = next(k for k, v in enumerate(md.x[i]) if solver2.Value(v))
        sel.append(opts[i][k])
    ratio = min(o.ratio for o in sel)
    first = min(o.start for o in sel)
    return ratio, -max(max(o.end for o in sel) - first, 0), shift, sel, first


__all__ = ["SolverFailed", "available", "installed", "solve_shift"]
