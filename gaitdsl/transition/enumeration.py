"""The enumeration at one shift: every combination of every leg's options, checked exactly.

For one shift, the instants of all events cut time into elementary intervals; an option
is a boolean stance vector over them, so a combination's stance masks are a bitwise OR and
its validity a table lookup. The recirculation ratio is maximised by bisection over the
options' ratios (for monotone rules a higher threshold only removes stance), then the
shortest duration wins. Options that cannot beat the best so far are dropped, forward
checking drops options no valid combination can use, and partial combinations are cut as
soon as they fail or outlast the best.
"""

from __future__ import annotations

import bisect
import math
from fractions import Fraction
from itertools import pairwise
from typing import NamedTuple

import numpy as np

from ..rules import AllOf, AnyOf, Compare, Not, Rule
from ..stance import sweep
from . import problem as _problem
from .problem import FORWARD_CHECK_MIN, Best, LegOption, _Problem


def _ratio_bound(opts: list[list[LegOption]]) -> int:
    """Upper bound on the min ratio of any combination: the worst leg's best option."""
    return min(max(o.ratio for o in leg) for leg in opts)


def _min_window(opts: list[list[LegOption]], threshold: int, first_before: int) -> int | None:
    """The shortest duration (max end − min start) of any combination of options whose
    ratios are all ≥ threshold and whose first start is before `first_before` (A's period:
    `_Problem.span`), validity aside: a lower bound on what this shift can give. None when
    some leg has no such option."""
    legs = []
    for leg in opts:
        kept = sorted((o.start, o.end) for o in leg if o.ratio >= threshold)
        if not kept:
            return None
        starts = [s for s, _ in kept]
        suffix_min_end = [e for _, e in kept]
        for k in range(len(kept) - 2, -1, -1):
            suffix_min_end[k] = min(suffix_min_end[k], suffix_min_end[k + 1])
        legs.append((starts, suffix_min_end))
    cap = min(min(starts[-1] for starts, _ in legs), first_before - 1)  # the first start can be no later
    best = None
    for s in sorted({s for starts, _ in legs for s in starts}):
        if s > cap:
            break
        w = max(ends[bisect.bisect_left(starts, s)] for starts, ends in legs) - s
        if best is None or w < best:
            best = w
    return best


def _mask_dtype(n: int) -> type:
    return np.uint8 if n <= 8 else np.uint16 if n <= 16 else np.uint32 if n <= 32 else np.uint64


class _OverBudget(Exception):
    """One shift's exact enumeration needs more work than its budget."""


ENUM_BUDGET = 40_000_000  # cells (rows × intervals) one shift's enumeration may touch before the solver takes over
ENUM_BUDGET_ALONE = 400_000_000  # the same without the solver; beyond it the shift is not proven


class _Grid(NamedTuple):
    """One shift's elementary intervals: `bits[i]` is [options of leg i, E] stance masks of
    leg i alone (bit i set where it is down) over the E intervals of `grid` (ticks)."""

    grid: list[int]
    bits: list[np.ndarray]
    b_pieces: list[list[tuple[int, int]]]
    end: int
    dtype: type


def _shift_grid(p: _Problem, shift: int, opts: list[list[LegOption]]) -> _Grid:
    n = p.n
    # at least one tick, so that a transition of instant switches at t = 0 is checked on B's stance after them
    if p.special:
        end = max(max((o.start if o.start > o.end else o.end) for leg in opts for o in leg if not o.stand), 1)
    else:  # every option is an ordinary interval
        end = max(max(o.end for leg in opts for o in leg), 1)
    events = set(p.a_events[:bisect.bisect_right(p.a_events, end)])
    events.add(0)
    events.add(end)
    b_pieces = []
    for i in range(n):
        bp = [(max(a + shift, 0), min(b + shift, end)) for a, b in p.b_pieces0[i] if b + shift > 0 and a + shift < end]
        b_pieces.append(bp)
        for a, b in bp:
            events.add(a)
            events.add(b)
    for leg in opts:
        for o in leg:
            if not o.stand:  # (LegOption.stand: no instant of its own)
                events.add(o.start)
                events.add(o.end)
    grid = sorted(events)
    E = len(grid) - 1
    index = {t: k for k, t in enumerate(grid)}
    cols = np.arange(E)
    dtype = _mask_dtype(n)

    grid_arr = np.array(grid, dtype=np.int64 if end < 2 ** 62 else object)

    def indicators(legs: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """[legs, E]: is each leg down on each interval, from its pieces' (lo, hi) ticks."""
        keep = lo < end
        legs, lo, hi = legs[keep], lo[keep], np.minimum(hi[keep], end)
        flat = legs * (E + 1)
        marks = (np.bincount(flat + np.searchsorted(grid_arr, lo), minlength=n * (E + 1))
                 - np.bincount(flat + np.searchsorted(grid_arr, hi), minlength=n * (E + 1)))
        return np.cumsum(marks.reshape(n, E + 1), axis=1)[:, :E] > 0

    def arrays(pieces_per_leg: list[list[tuple[int, int]]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        legs = np.array([i for i, pcs in enumerate(pieces_per_leg) for _ in pcs], dtype=np.int64)
        dt = np.int64 if end < 2 ** 62 and p.horizon < 2 ** 62 else object
        lo = np.array([a for pcs in pieces_per_leg for a, _ in pcs] + [0], dtype=dt)[:-1]
        hi = np.array([b for pcs in pieces_per_leg for _, b in pcs] + [0], dtype=dt)[:-1]
        return legs, lo, hi

    if p._a_arrays is None:
        p._a_arrays = arrays(p.a_pieces)
    A_all, B_all = indicators(*p._a_arrays), indicators(*arrays(b_pieces))
    flat = [o for leg in opts for o in leg]
    sizes = [len(leg) for leg in opts]
    leg_of = np.repeat(np.arange(n), sizes)
    # (a flexible instant switch, start > end, is down over [end, start] whenever it happens;
    # a leg both gaits hold down is down throughout)
    k1 = np.fromiter((index[o.end if o.start > o.end else o.start] if not o.stand else E for o in flat),
                     dtype=np.int64, count=len(flat))[:, None]
    k2 = np.fromiter((index[o.start if o.start > o.end else o.end] if not o.stand else E for o in flat),
                     dtype=np.int64, count=len(flat))[:, None]
    pause = np.fromiter((o.pause or o.stand for o in flat), dtype=bool, count=len(flat))[:, None]
    stand = np.array(p.stand, dtype=bool)[leg_of][:, None]
    down = np.where(stand, True, np.where(cols < k1, A_all[leg_of], np.where(cols < k2, pause, B_all[leg_of])))
    every = down.astype(dtype) << leg_of.astype(dtype)[:, None]
    heads = np.concatenate([[0], np.cumsum(sizes)]).tolist()
    bits = [every[heads[i]:heads[i + 1]] for i in range(n)]
    return _Grid(grid, bits, b_pieces, end, dtype)


NearMiss = tuple[Fraction | int, str]  # (ticks the rule fails for, why): the least-bad combination at a shift


class _Best(NamedTuple):
    """The best combination an enumeration has seen: its duration (ticks), pauses, choice."""

    duration: int
    pauses: int
    choice: np.ndarray  # option index per leg


class _Enumeration:
    """Every combination of the legs' options at one shift, exactly: leg by leg, partial
    combinations are cut as soon as they fail, outlast the best or spread their starts over
    `span` or more; where the rows would exceed the memory bound they are taken in chunks,
    depth first, so nothing is left unseen (`truncate` instead keeps the shortest rows: the
    fallback once the work budget is spent, which is then not proven)."""

    def __init__(self, p: _Problem, opts: list[list[LegOption]], g: _Grid, best: Best | None, explain: bool,
                 budget: int):
        self.p, self.opts, self.g = p, opts, g
        self.E = len(g.grid) - 1
        flat = [o for leg in opts for o in leg]
        sizes = [len(leg) for leg in opts]
        self.offset = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
        # every option of every leg, leg after leg: `F_*[k]` of flat option k
        self.F_leg = np.repeat(np.arange(p.n), sizes)
        self.rank = {r: k for k, r in enumerate(sorted({o.ratio for o in flat}))}
        self.F_rank = np.fromiter((self.rank[o.ratio] for o in flat), dtype=np.int64, count=len(flat))
        self.F_pause = np.fromiter((o.pause for o in flat), dtype=np.int64, count=len(flat))
        self.F_flex = np.fromiter((o.start > o.end for o in flat), dtype=bool, count=len(flat))
        # ticks fit int64 (else exact Python ints in object arrays, slower)
        self.small = g.end < 2 ** 62 and p.big < 2 ** 62
        if self.small:
            self.F_start = np.fromiter((o.start for o in flat), dtype=np.int64, count=len(flat))
            self.F_end = np.fromiter((o.end for o in flat), dtype=np.int64, count=len(flat))
        else:
            self.F_start = np.array([o.start for o in flat] + [None], dtype=object)[:-1]
            self.F_end = np.array([o.end for o in flat] + [None], dtype=object)[:-1]
        # the earliest instant each switch can take (a flexible one's is its `end`): with the
        # transition's start (min of `starts`) it spans less than `p.span`
        self.F_first = np.where(self.F_flex, self.F_end, self.F_start)
        self.F_bits = np.concatenate(g.bits) if flat else np.zeros((0, self.E), dtype=g.dtype)
        bounds = list(zip(self.offset.tolist(), (self.offset + sizes).tolist(), strict=True))

        def split(x: np.ndarray) -> list[np.ndarray]:
            return [x[a:b] for a, b in bounds]

        self.leg_ranks, self.pauses = split(self.F_rank), split(self.F_pause)
        self.starts, self.ends, self.firsts = split(self.F_start), split(self.F_end), split(self.F_first)
        self.cap = -best[1] if best is not None and not explain else None  # strictly shorter, at best's ratio
        self.cap_ratio = best[0] if best is not None and self.cap is not None else None
        self.truncate = False
        self.work = 0
        self.budget = budget if self.small else budget // 40  # (Python ints cost far more than int64)
        self.bound = max(1000, _problem.MAX_CELLS // max(self.E, 1))
        self.local: _Best | None = None
        self.memo: dict[int, _Best | None] = {}
        moving = ~np.array(p.stand, dtype=bool)[self.F_leg]
        # can some combination spread its starts over `span` at all?
        self.spread = bool(moving.any()) and max(self.F_first[moving]) - min(self.F_start[moving]) >= p.span

    def allowed(self, threshold: int, cap: int | None) -> list[np.ndarray] | None:
        """Per leg, the options that can take part at this threshold (ratio ≥ it; shorter
        than `cap`; for a monotone rule without the dominated ones, and forward checked)."""
        p, n = self.p, self.p.n
        keep = self.F_rank >= self.rank[threshold]
        if cap is not None:  # (and the transition starts in A's first cycle: nothing ends past tA + cap)
            keep &= (self.F_end - self.F_start < cap).astype(bool) & (self.F_end < p.tA + cap).astype(bool)
        if p.monotone:
            # per leg and liftoff, the earliest qualifying touchdown dominates (options come in
            # order of touchdown: more stance and shorter). Not so for pauses: a longer one
            # holds the leg down longer but lasts longer, so each is its own option, as is a
            # flexible switch
            cand = np.nonzero(keep & ~self.F_flex & (self.F_pause == 0))[0]
            if len(cand) > 1:
                leg, pz, st = self.F_leg[cand], self.F_pause[cand], self.F_start[cand]
                order = np.lexsort((cand, st, pz, leg)) if self.small else np.array(
                    sorted(range(len(cand)), key=lambda k: (leg[k], pz[k], st[k], cand[k])), dtype=np.int64)
                ls, ps, ss = leg[order], pz[order], st[order]
                dup = np.zeros(len(order), dtype=bool)
                dup[1:] = (ls[1:] == ls[:-1]) & (ps[1:] == ps[:-1]) & (ss[1:] == ss[:-1]).astype(bool)
                keep[cand[order[dup]]] = False
            if p.special and self.small and not p.order:  # (instant switches add options)
                for i in range(n):
                    idx = np.nonzero(keep[self.offset[i]:self.offset[i] + len(self.opts[i])])[0]
                    if len(idx) > 1:
                        und = _undominated(idx, self.g.bits[i], self.leg_ranks[i], self.starts[i], self.ends[i],
                                           self.pauses[i].astype(bool), self.firsts[i])
                        drop = np.setdiff1d(idx, und)
                        keep[self.offset[i] + drop] = False
        counts = np.bincount(self.F_leg[keep], minlength=n)
        if not counts.all():
            return None
        if p.monotone and math.prod(counts.tolist()) > FORWARD_CHECK_MIN:
            # forward checking: drop an option when, even with every other leg at its most
            # supportive (the union of its remaining options), some instant fails; repeat
            # until nothing changes
            while True:
                idx = np.nonzero(keep)[0]
                heads = np.concatenate([[0], np.cumsum(counts)[:-1]])
                unions = np.bitwise_or.reduceat(self.F_bits[idx], heads, axis=0)
                before = np.zeros_like(unions)
                after = np.zeros_like(unions)
                before[1:] = np.bitwise_or.accumulate(unions[:-1], axis=0)
                after[:-1] = np.bitwise_or.accumulate(unions[:0:-1], axis=0)[::-1]
                others = before | after
                ok = _valid_rows(p, self.F_bits[idx] | others[self.F_leg[idx]])
                if ok.all():
                    break
                keep[idx[~ok]] = False
                counts = np.bincount(self.F_leg[keep], minlength=n)
                if not counts.all():
                    return None
        idx = np.nonzero(keep)[0]
        return [part - self.offset[i] for i, part in enumerate(np.split(idx, np.cumsum(counts)[:-1]))]

    def best_at(self, threshold: int) -> _Best | None:
        """The best valid combination (shortest, then fewest pauses, then first in option
        order) with every ratio ≥ threshold; at the best ratio found so far, only one shorter
        than its duration."""
        if threshold in self.memo:
            return self.memo[threshold]
        self.memo[threshold] = self._best_at(threshold)
        return self.memo[threshold]

    def _best_at(self, threshold: int) -> _Best | None:
        cap = self.cap if threshold == self.cap_ratio else None
        allowed = self.allowed(threshold, cap)
        if allowed is None:
            return None
        self.local = None
        dt = np.int64 if self.small else object
        big = self.p.big

        def one(v: int) -> np.ndarray:
            return np.array([v], dtype=object).astype(dt)

        self._extend(0, allowed, np.zeros((1, self.E), dtype=self.g.dtype), np.zeros((1, 0), dtype=np.int64),
                     one(big), one(-big), one(-big), np.zeros(1, dtype=np.int64), cap)
        return self.local

    # (complex: one search step kept whole; splitting it is a change of its own, not a lint fix)
    def _extend(self, i: int, allowed: list[np.ndarray], masks: np.ndarray, choice: np.ndarray,  # noqa: C901
                s_lo: np.ndarray, e_hi: np.ndarray, a_hi: np.ndarray, pz: np.ndarray, cap: int | None) -> None:
        p = self.p
        n, E = p.n, self.E
        al = allowed[i]
        m, rows = len(al), len(masks)
        if rows * m > self.bound:
            step = max(1, self.bound // m)
            if not self.truncate:  # depth first, a chunk at a time, in order
                for k in range(0, rows, step):
                    sl = slice(k, k + step)
                    self._extend(i, allowed, masks[sl], choice[sl], s_lo[sl], e_hi[sl],
                                 a_hi[sl] if self.spread else a_hi, pz[sl], cap)
                return
            keep = np.argsort(e_hi - s_lo, kind="stable")[:step] if self.small else np.arange(step)
            masks, choice, s_lo, e_hi, pz = (x[keep] for x in (masks, choice, s_lo, e_hi, pz))
            if self.spread:
                a_hi = a_hi[keep]
            rows = len(masks)
        self.work += rows * m * max(E, 1)
        if not self.truncate and self.work > self.budget:
            raise _OverBudget
        # the cheap one-number tests first, on every (row, option) pair; the stance masks
        # only for the pairs that pass them
        s_lo = np.minimum(s_lo[:, None], self.starts[i][al][None, :]).reshape(-1)
        e_hi = np.maximum(e_hi[:, None], self.ends[i][al][None, :]).reshape(-1)
        length = e_hi - s_lo  # (a partial combination only gets longer)
        last = i == n - 1
        ok = None
        if self.spread:
            a_hi = np.maximum(a_hi[:, None], self.firsts[i][al][None, :]).reshape(-1)
            ok = (a_hi - s_lo < p.span).astype(bool)
        if cap is not None:
            c = (length < cap).astype(bool)
            ok = c if ok is None else ok & c
        if self.local is not None:
            c = (length <= self.local.duration).astype(bool)
            ok = c if ok is None else ok & c
        if last:
            # the transition starts in A's first cycle: any later start is the same
            # transition at another shift (A repeats), which the candidates hold
            c = (s_lo < p.tA).astype(bool)
            ok = c if ok is None else ok & c
        keep = np.nonzero(ok)[0] if ok is not None else np.arange(rows * m)
        if not len(keep):
            return
        parent, pick = keep // m, al[keep % m]
        masks = masks[parent] | self.g.bits[i][pick]
        if (p.monotone and not last) or last:
            rest = self.g.dtype(((1 << n) - 1) ^ ((1 << (i + 1)) - 1)) if not last else self.g.dtype(0)
            v = _valid_rows(p, masks | rest if not last else masks)
            keep, parent, pick, masks = keep[v], parent[v], pick[v], masks[v]
            if not len(keep):
                return
        choice = np.concatenate([choice[parent], pick[:, None]], axis=1)
        pz = pz[parent] + self.pauses[i][pick]
        if last and p.order:
            o = _order_ok(p, self.starts, choice)
            keep, choice, pz = keep[o], choice[o], pz[o]
            if not len(keep):
                return
        if not last:
            self._extend(i + 1, allowed, masks, choice, s_lo[keep], e_hi[keep],
                         a_hi[keep] if self.spread else a_hi, pz, cap)
            return
        length = length[keep]
        dur = np.maximum(length, 0)  # instant switches only: 0
        if self.small:
            k = int(np.lexsort((pz, dur.astype(np.int64)))[0])  # stable: ties keep row order
        else:
            k = min(range(len(length)), key=lambda r: (max(length[r], 0), pz[r], r))
        cand = _Best(max(int(length[k]), 0), int(pz[k]), choice[k])
        if self.local is None or (cand.duration, cand.pauses) < (self.local.duration, self.local.pauses):
            self.local = cand


# (complex: one search step kept whole; splitting it is a change of its own, not a lint fix)
def _evaluate_shift(p: _Problem, shift: int, best: Best | None, opts: list[list[LegOption]],  # noqa: C901
                    explain: bool = False, window: int | None = None,
                    ub: int | None = None) -> tuple[Best | None, NearMiss | None]:
    """Best (ratio, -duration, shift, options, start) at this shift, and a near miss.

    Exact: the enumeration, or where it would need more than its work budget the solver
    (`solver.py`); without the solver the shift is searched as far as the budget goes and
    `p.unproven` counts it. `window` is `_min_window(opts, _ratio_bound(opts))` when the
    caller has it."""
    if any(not o for o in opts):
        return None, None
    ub = _ratio_bound(opts) if ub is None else ub
    if not explain and best is not None:
        if ub < best[0]:
            return None, None
        if ub == best[0]:
            w = window if window is not None else _min_window(opts, ub, p.tA)
            if w is None or -w <= best[1]:
                return None, None
            # only combinations at the best ratio and shorter than the best can improve it;
            # the transition starts in A's first cycle, so nothing may end a duration after it
            cap, late = -best[1], p.tA - best[1]
            opts = [[o for o in leg if o.ratio >= ub and o.end - o.start < cap and o.end < late] for leg in opts]
            if any(not o for o in opts):
                return None, None
            w = _min_window(opts, ub, p.tA)  # (over the options left: a tighter bound)
            if w is None or w >= cap:
                return None, None
        else:
            opts = [[o for o in leg if o.ratio >= best[0]] for leg in opts]
        if any(not o for o in opts):
            return None, None
    g = _shift_grid(p, shift, opts)
    if explain:  # (only asked once nothing valid was found anywhere: the least-bad attempt)
        return None, _near_miss(p, opts, g.b_pieces, g.end)
    enum = _Enumeration(p, opts, g, best, explain, ENUM_BUDGET)
    try:
        found = _ratio_search(p, opts, enum, ub, best, explain)
    except _OverBudget:
        from . import solver  # (imported only here: OR-Tools takes a while to load)

        if solver.available(p, g):
            try:
                return solver.solve_shift(p, shift, best, opts, g), None
            except solver.SolverFailed:
                if _problem.STRICT_SOLVER:
                    raise
        enum = _Enumeration(p, opts, g, best, explain, ENUM_BUDGET_ALONE)
        try:
            found = _ratio_search(p, opts, enum, ub, best, explain)
        except _OverBudget:
            p.unproven += 1
            enum.truncate = True
            enum.memo.clear()
            found = _ratio_search(p, opts, enum, ub, best, explain)
    if found is None:
        return None, _near_miss(p, opts, g.b_pieces, g.end) if explain else None
    sel = [opts[i][int(k)] for i, k in enumerate(found.choice)]
    ratio = min(o.ratio for o in sel)
    first = min(o.start for o in sel)
    return (ratio, -max(max(o.end for o in sel) - first, 0), shift, sel, first), None


def _ratio_search(p: _Problem, opts: list[list[LegOption]], enum: _Enumeration, ub: int, best: Best | None,
                  explain: bool) -> _Best | None:
    """The best combination at the highest feasible min ratio (lexicographic: ratio, then
    duration, then pauses)."""
    ratios = sorted({o.ratio for leg in opts for o in leg if o.ratio <= ub}, reverse=True)
    if best is not None and not explain:
        ratios = [r for r in ratios if r >= best[0]]
    if not ratios:
        return None
    if not p.monotone:
        for r in ratios:
            c = enum.best_at(r)
            if c is not None:
                return c
        return None
    upper = [r for r in ratios[1:] if best is None or explain or r > best[0]]
    if best is not None and not explain and len(upper) > 1 and enum.best_at(upper[-1]) is None:
        # nothing above the best ratio so far (a higher threshold only removes options):
        # only a shorter combination at the best's own ratio can improve on it
        return enum.best_at(ratios[-1]) if len(upper) < len(ratios) - 1 else None
    # the bound first: it is the answer for most pairs
    first = enum.best_at(ratios[0])
    if first is not None:
        return first
    # then the highest feasible ratio above the best so far, by bisection; last, the best's
    # own ratio, where only shorter combinations count
    if upper and (last := enum.best_at(upper[-1])) is not None:
        lo, hi = 0, len(upper) - 1
        while lo < hi:
            mid = (lo + hi) // 2
            c = enum.best_at(upper[mid])
            if c is not None:
                hi, last = mid, c
            else:
                lo = mid + 1
        return last
    if len(upper) < len(ratios) - 1:
        return enum.best_at(ratios[-1])
    return None


def _undominated(idx: np.ndarray, bits: np.ndarray, ranks: np.ndarray, starts: np.ndarray, ends: np.ndarray,
                 pauses: np.ndarray, firsts: np.ndarray) -> np.ndarray:
    """The options of `idx` (one leg's) that no other dominates, for a monotone rule.

    Option x dominates y when the leg is down under y only where it is also down under x
    (so every combination valid with y is valid with x), x's ratio is no lower, x adds no
    more to the span (start no earlier, end no later; a flexible switch's start = hi and
    end = lo compare the same way) nor to the spread of starts (its earliest instant no
    later), and x pauses no more. Among equals the first is kept."""
    down = bits[idx] != 0
    m = len(idx)
    sub = ~np.any(down[None, :, :] & ~down[:, None, :], axis=2)  # sub[x, y]: y's stance within x's
    r, s, e, pz, f = ranks[idx], starts[idx], ends[idx], pauses[idx], firsts[idx]
    dom = sub & (r[:, None] >= r[None, :]) & (s[:, None] >= s[None, :]) & (e[:, None] <= e[None, :]) & (
        pz[:, None] <= pz[None, :]) & (f[:, None] <= f[None, :])
    np.fill_diagonal(dom, False)
    order = np.arange(m)
    strict = dom & (~dom.T | (order[:, None] < order[None, :]))
    kept: np.ndarray = idx[~strict.any(axis=0)]
    return kept


def _valid_rows(p: _Problem, masks: np.ndarray) -> np.ndarray:
    """Per row of [rows, intervals] stance masks: does the rule hold on every interval?"""
    if masks.shape[1] == 0:  # an instant switch at t = 0: nothing but the gaits' own configuration
        return np.ones(len(masks), dtype=bool)
    if p.lut is not None:
        rows: np.ndarray = p.lut[masks].all(axis=1)
        return rows
    holds = _rule_array(p.rule, masks)  # too many legs for a table: count rules vectorise
    if holds is None:  # a margin rule: evaluate each distinct stance set once
        uniq, inv = np.unique(masks, return_inverse=True)
        holds = np.array([p.valid(int(m)) for m in uniq], dtype=bool)[inv.reshape(masks.shape)]
    valid = np.asarray(holds.all(axis=1))  # (numpy's stubs allow a scalar here)
    return valid


def _popcount(masks: np.ndarray) -> np.ndarray:
    """Set bits per element of an unsigned integer array (legs down per stance mask)."""
    if hasattr(np, "bitwise_count"):  # numpy >= 2.0
        counts: np.ndarray = np.bitwise_count(masks)
        return counts
    x = masks.astype(np.uint64)  # the classic SWAR count, for older numpy
    x = x - ((x >> np.uint64(1)) & np.uint64(0x5555555555555555))
    x = (x & np.uint64(0x3333333333333333)) + ((x >> np.uint64(2)) & np.uint64(0x3333333333333333))
    x = (x + (x >> np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
    return ((x * np.uint64(0x0101010101010101)) >> np.uint64(56)).astype(np.int64)


_ARRAY_OPS = {">=": np.greater_equal, ">": np.greater, "<=": np.less_equal, "<": np.less, "==": np.equal}


def _rule_array(rule: Rule, masks: np.ndarray) -> np.ndarray | None:
    """The rule on every mask at once, exactly (integer counts against the rational
    threshold), or None when it involves a support margin."""
    if isinstance(rule, Compare):
        if rule.quantity != "stance":
            return None
        m = masks if rule.group_mask is None else masks & masks.dtype.type(rule.group_mask)
        t = rule.threshold
        if max(abs(t.numerator), t.denominator) >= 2 ** 40:
            return None  # an absurd threshold: the exact per-mask path handles it
        # exact: count op p/q  <=>  count·q op p (q > 0), in int64
        lhs = _popcount(m).astype(np.int64)
        if t.denominator != 1:
            lhs *= t.denominator
        return _ARRAY_OPS[rule.op](lhs, t.numerator)
    if isinstance(rule, Not):
        inner = _rule_array(rule.inner, masks)
        return None if inner is None else ~inner
    if isinstance(rule, (AllOf, AnyOf)):
        parts = [x for r in rule.items if (x := _rule_array(r, masks)) is not None]
        if len(parts) < len(rule.items):
            return None
        out: np.ndarray = (np.logical_and if isinstance(rule, AllOf) else np.logical_or).reduce(parts)
        return out
    return np.ones(masks.shape, dtype=bool)  # always


def _order_ok(p: _Problem, starts: list[np.ndarray], choice: np.ndarray) -> np.ndarray:
    """Per row of option choices: do the `--order` groups start their switches in order?
    (Exact: ticks as int64 or Python ints, never floats, which overflow on long ticks.)"""
    ok = np.ones(len(choice), dtype=bool)
    assert p.order is not None  # (called only with --order)
    for g1, g2 in pairwise(p.order):
        # legs both gaits hold down switch at no particular instant: they bind no group
        late = [starts[i][choice[:, i]] for i in g1 if not p.stand[i]]
        early = [starts[i][choice[:, i]] for i in g2 if not p.stand[i]]
        if late and early:
            ok &= (np.max(np.stack(late), axis=0) <= np.min(np.stack(early), axis=0)).astype(bool)
    return ok


def _near_miss(p: _Problem, opts: list[list[LegOption]], b_pieces: list[list[tuple[int, int]]],
               end: int) -> NearMiss | None:
    """The least-bad combination at this shift (each leg's shortest option), described."""
    sel = [min(leg, key=lambda o: (o.end - o.start, o.start)) for leg in opts]
    pieces = []
    for i, o in enumerate(sel):
        if o.stand:
            pieces.append([(0, end)])
            continue
        t1, t2 = min(o.start, o.end), max(o.start, o.end)
        pc = [(a, min(b, t1)) for a, b in p.a_pieces[i] if a < t1]
        if o.pause:
            pc.append((t1, t2))
        pc += [(max(a, t2), b) for a, b in b_pieces[i] if b > t2]
        pieces.append(sorted(pc))
    ivs = sweep(pieces, 0, end)  # type: ignore[arg-type]  # (ticks: sweep is as exact on ints as on Fractions)
    bad = [iv for iv in ivs if not p.valid(iv.mask)]
    if not bad:
        return None
    bad_time = sum(iv.end - iv.start for iv in bad)
    iv = bad[0]
    legs = [p.robot.legs[i].id for i in range(p.n) if iv.mask >> i & 1]
    up = [p.robot.legs[i].id for i in range(p.n) if not iv.mask >> i & 1]
    return (bad_time, f"{p.ev.explain(iv.mask)} for {(iv.end - iv.start) / p.Q:.4g} s "
            f"(legs {', '.join(legs) or 'none'} down; {', '.join(up)} recirculating)")

