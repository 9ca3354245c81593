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

import numpy as np

from ..rules import AllOf, AnyOf, Compare, Not, Rule
from ..stance import sweep
from . import problem as _problem
from .problem import FORWARD_CHECK_MIN, LegOption, _Problem


def _ratio_bound(opts: list[list[LegOption]]) -> int:
    """Upper bound on the min ratio of any combination: the worst leg's best option."""
    return min(max(o.ratio for o in leg) for leg in opts)


def _min_window(opts: list[list[LegOption]], threshold: int) -> int | None:
    """The shortest duration (max end − min start) of any combination of options whose
    ratios are all ≥ threshold, validity aside: a lower bound on what this shift can give.
    None when some leg has no such option."""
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
    cap = min(starts[-1] for starts, _ in legs)  # the first start can be no later than this
    best = None
    for s in sorted({s for starts, _ in legs for s in starts}):
        if s > cap:
            break
        w = max(ends[bisect.bisect_left(starts, s)] for starts, ends in legs) - s
        if best is None or w < best:
            best = w
    return best


def _mask_dtype(n: int):
    return np.uint8 if n <= 8 else np.uint16 if n <= 16 else np.uint32 if n <= 32 else np.uint64


def _evaluate_shift(p: _Problem, shift: int, best: tuple | None, opts: list[list[LegOption]],
                    explain: bool = False, window: int | None = None):
    """Best (ratio, -duration, shift, options, start) at this shift, and a near miss.

    `window` is `_min_window(opts, _ratio_bound(opts))` when the caller has it."""
    if any(not o for o in opts):
        return None, None
    ub = _ratio_bound(opts)
    if not explain and best is not None:
        if ub < best[0]:
            return None, None
        if ub == best[0]:
            w = window if window is not None else _min_window(opts, ub)
            if w is None or -w <= best[1]:
                return None, None
            # only combinations at the best ratio and shorter than the best can improve it
            opts = [[o for o in leg if o.ratio >= ub and o.end - o.start < -best[1]] for leg in opts]
        else:
            opts = [[o for o in leg if o.ratio >= best[0]] for leg in opts]
        if any(not o for o in opts):
            return None, None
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

    def indicator(pieces):
        v = np.zeros(E, dtype=bool)
        for a, b in pieces:
            if a < end:
                v[index[a]:index[min(b, end)]] = True
        return v

    # bits[i]: [options of leg i, E] stance masks of leg i alone (bit i set where it is down)
    bits = []
    for i in range(n):
        if p.stand[i]:  # held down by both gaits: down throughout
            down = np.ones((len(opts[i]), E), dtype=bool)
            bits.append(down.astype(dtype) << dtype(i) if i else down.astype(dtype))
            continue
        A_ind, B_ind = indicator(p.a_pieces[i]), indicator(b_pieces[i])
        # (a flexible instant switch, start > end, is down over [end, start] whenever it happens)
        k1 = np.array([index[o.start if o.start <= o.end else o.end] for o in opts[i]])[:, None]
        k2 = np.array([index[o.end if o.start <= o.end else o.start] for o in opts[i]])[:, None]
        pause = np.array([o.pause for o in opts[i]])[:, None]
        down = np.where(cols < k1, A_ind, np.where(cols < k2, pause, B_ind))
        bits.append(down.astype(dtype) << dtype(i) if i else down.astype(dtype))
    full = (1 << n) - 1

    rank = {r: k for k, r in enumerate(sorted({o.ratio for leg in opts for o in leg}))}
    leg_ranks = [np.array([rank[o.ratio] for o in leg]) for leg in opts]

    pauses = [np.array([o.pause for o in leg], dtype=bool) for leg in opts] if p.special else None
    starts = [np.array([o.start for o in leg], dtype=object) for leg in opts]
    ends = [np.array([o.end for o in leg], dtype=object) for leg in opts]
    small = end < 2 ** 62 and p.big < 2 ** 62  # ticks fit int64, so durations can prune the enumeration
    if small:
        starts = [s.astype(np.int64) for s in starts]
        ends = [e.astype(np.int64) for e in ends]

    def feasible(threshold: int):
        """Every valid combination with all ratios ≥ threshold, as [rows, legs] option
        indices; at the best ratio found so far, only those shorter than its duration."""
        t = rank[threshold]
        cap = -best[1] if best is not None and not explain and threshold == best[0] and small else None
        allowed = []
        for i in range(n):
            keep_leg = leg_ranks[i] >= t
            if cap is not None:
                keep_leg &= ends[i] - starts[i] < cap
            idx = np.nonzero(keep_leg)[0]
            if p.monotone and len(idx) > 1:
                seen, keep = set(), []
                for k in idx.tolist():  # per liftoff, the earliest qualifying touchdown dominates
                    o = opts[i][k]
                    key = (o.pause, o.start)
                    if o.start > o.end or key not in seen:  # (a flexible switch is its own option)
                        seen.add(key)
                        keep.append(k)
                idx = np.array(keep)
                if p.special and small and not p.order and len(idx) > 1:  # (instant switches add options)
                    idx = _undominated(idx, bits[i], leg_ranks[i], starts[i], ends[i], pauses[i])
            if not len(idx):
                return None
            allowed.append(idx)
        if p.monotone and math.prod(len(a) for a in allowed) > FORWARD_CHECK_MIN:
            # forward checking: drop an option when, even with every other leg at its most
            # supportive (the union of its remaining options), some instant fails; repeat
            # until nothing changes
            while True:
                unions = np.stack([np.bitwise_or.reduce(bits[i][allowed[i]], axis=0) for i in range(n)])
                before = np.zeros_like(unions)
                after = np.zeros_like(unions)
                before[1:] = np.bitwise_or.accumulate(unions[:-1], axis=0)
                after[:-1] = np.bitwise_or.accumulate(unions[:0:-1], axis=0)[::-1]
                others = before | after
                rows = np.concatenate([bits[i][allowed[i]] | others[i] for i in range(n)])
                ok = _valid_rows(p, rows)
                if ok.all():
                    break
                cut = np.cumsum([len(a) for a in allowed])[:-1]
                allowed = [a[k] for a, k in zip(allowed, np.split(ok, cut))]
                if not all(len(a) for a in allowed):
                    return None
        # one row per partial combination: its stance masks, its choice (option index per leg
        # so far) and, when durations prune, its span
        masks = np.zeros((1, E), dtype=dtype)
        choice = np.zeros((1, 0), dtype=np.int64)
        bound = max(1000, _problem.MAX_CELLS // max(E, 1))
        span = (np.full(1, np.iinfo(np.int64).max), np.full(1, np.iinfo(np.int64).min)) if cap is not None else None
        for i in range(n):
            m = len(allowed[i])
            if len(masks) * m > bound:  # never build more than the bound holds (the rest is not seen)
                cut = max(1, bound // m)
                masks, choice = masks[:cut], choice[:cut]
                if span is not None:
                    span = (span[0][:cut], span[1][:cut])
            masks = (masks[:, None, :] | bits[i][allowed[i]][None, :, :]).reshape(-1, E)
            choice = np.concatenate([np.repeat(choice, m, axis=0), np.tile(allowed[i], len(choice))[:, None]], axis=1)
            ok = None
            if span is not None:  # a partial combination only gets longer
                span = (np.minimum(span[0][:, None], starts[i][allowed[i]][None, :]).reshape(-1),
                        np.maximum(span[1][:, None], ends[i][allowed[i]][None, :]).reshape(-1))
                ok = span[1] - span[0] < cap
            if p.monotone and i < n - 1:
                rest = dtype(full ^ ((1 << (i + 1)) - 1))
                v = _valid_rows(p, masks | rest)
                ok = v if ok is None else ok & v
            # keep the rows that can still succeed, at most `bound` of them (memory: the rest
            # of this enumeration is then not seen)
            keep = (np.nonzero(ok)[0] if ok is not None else np.arange(len(masks)))[:bound]
            if not len(keep):
                return None
            masks, choice = masks[keep], choice[keep]
            if span is not None:
                span = (span[0][keep], span[1][keep])
        choice = choice[_valid_rows(p, masks)]
        if not len(choice):
            return None
        if p.order:
            choice = choice[_order_ok(p, opts, choice)]
            if not len(choice):
                return None
        return choice

    ratios = sorted({o.ratio for leg in opts for o in leg if o.ratio <= ub}, reverse=True)
    if best is not None and not explain:
        ratios = [r for r in ratios if r >= best[0]]
    if not ratios:
        return None, None
    found = None
    if p.monotone:
        # the bound first: it is the answer for most pairs
        first = feasible(ratios[0])
        if first is not None:
            found = (ratios[0], first)
        else:
            # then the highest feasible ratio above the best so far, by bisection (a higher
            # threshold only removes options); last, the best's own ratio, where only
            # shorter combinations count
            upper = [r for r in ratios[1:] if best is None or explain or r > best[0]]
            if upper and (last := feasible(upper[-1])) is not None:
                lo, hi = 0, len(upper) - 1
                while lo < hi:
                    mid = (lo + hi) // 2
                    c = feasible(upper[mid])
                    if c is not None:
                        hi, last = mid, c
                    else:
                        lo = mid + 1
                found = (upper[lo], last)
            elif len(upper) < len(ratios) - 1 and (c := feasible(ratios[-1])) is not None:
                found = (ratios[-1], c)
            else:
                return None, _near_miss(p, opts, b_pieces, end) if explain else None
    else:
        for r in ratios:
            c = feasible(r)
            if c is not None:
                found = (r, c)
                break
        if found is None:
            return None, _near_miss(p, opts, b_pieces, end) if explain else None
    _, choices = found
    # lexicographic best: highest min ratio, then shortest duration, then fewest pauses
    cols_rank, cols_start, cols_end, cols_pause = [], [], [], []
    for i in range(n):
        col = choices[:, i]
        cols_rank.append(leg_ranks[i][col])
        cols_start.append(starts[i][col])
        cols_end.append(ends[i][col])
        cols_pause.append(np.array([o.pause for o in opts[i]])[col])
    min_rank = np.min(np.stack(cols_rank), axis=0)
    start = np.min(np.stack(cols_start), axis=0)
    duration = np.maximum(np.max(np.stack(cols_end), axis=0) - start, 0)  # instant switches only: 0
    pauses = np.sum(np.stack(cols_pause), axis=0)
    top = min_rank == min_rank.max()
    cand = np.nonzero(top)[0]
    dur = duration[cand]
    if max(abs(int(x)) for x in (dur.max(), dur.min())) < 2 ** 62:
        row = cand[np.lexsort((pauses[cand], dur.astype(np.int64)))[0]]  # stable: ties keep row order
    else:
        row = min(cand, key=lambda r: (duration[r], pauses[r], r))
    sel = [opts[i][int(k)] for i, k in enumerate(choices[row])]
    ratio = min(o.ratio for o in sel)
    first = min(o.start for o in sel)
    return (ratio, -max(max(o.end for o in sel) - first, 0), shift, sel, first), None


def _undominated(idx: np.ndarray, bits: np.ndarray, ranks: np.ndarray, starts: np.ndarray, ends: np.ndarray,
                 pauses: np.ndarray) -> np.ndarray:
    """The options of `idx` (one leg's) that no other dominates, for a monotone rule.

    Option x dominates y when the leg is down under y only where it is also down under x
    (so every combination valid with y is valid with x), x's ratio is no lower, x adds no
    more to the span (start no earlier, end no later; a flexible switch's start = hi and
    end = lo compare the same way), and x pauses no more. Among equals the first is kept."""
    down = bits[idx] != 0
    m = len(idx)
    sub = ~np.any(down[None, :, :] & ~down[:, None, :], axis=2)  # sub[x, y]: y's stance within x's
    r, s, e, pz = ranks[idx], starts[idx], ends[idx], pauses[idx]
    dom = sub & (r[:, None] >= r[None, :]) & (s[:, None] >= s[None, :]) & (e[:, None] <= e[None, :]) & (
        pz[:, None] <= pz[None, :])
    np.fill_diagonal(dom, False)
    order = np.arange(m)
    strict = dom & (~dom.T | (order[:, None] < order[None, :]))
    return idx[~strict.any(axis=0)]


def _valid_rows(p: _Problem, masks: np.ndarray) -> np.ndarray:
    """Per row of [rows, intervals] stance masks: does the rule hold on every interval?"""
    if masks.shape[1] == 0:  # an instant switch at t = 0: nothing but the gaits' own configuration
        return np.ones(len(masks), dtype=bool)
    if p.lut is not None:
        return p.lut[masks].all(axis=1)
    holds = _rule_array(p.rule, masks)  # too many legs for a table: count rules vectorise
    if holds is None:  # a margin rule: evaluate each distinct stance set once
        uniq, inv = np.unique(masks, return_inverse=True)
        holds = np.array([p.valid(int(m)) for m in uniq], dtype=bool)[inv.reshape(masks.shape)]
    return holds.all(axis=1)


def _popcount(masks: np.ndarray) -> np.ndarray:
    """Set bits per element of an unsigned integer array (legs down per stance mask)."""
    if hasattr(np, "bitwise_count"):  # numpy >= 2.0
        return np.bitwise_count(masks)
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
        parts = [_rule_array(r, masks) for r in rule.items]
        if any(x is None for x in parts):
            return None
        return (np.logical_and if isinstance(rule, AllOf) else np.logical_or).reduce(parts)
    return np.ones(masks.shape, dtype=bool)  # always


def _order_ok(p: _Problem, opts, choice: np.ndarray) -> np.ndarray:
    starts = np.stack([np.array([float(o.start) for o in opts[i]])[choice[:, i]] for i in range(p.n)], axis=1)
    stand = np.array(p.stand)[None, :]  # legs both gaits hold down switch at no particular instant
    late, early = np.where(stand, -np.inf, starts), np.where(stand, np.inf, starts)
    ok = np.ones(len(choice), dtype=bool)
    for g1, g2 in zip(p.order, p.order[1:]):
        ok &= late[:, g1].max(axis=1) <= early[:, g2].min(axis=1)
    return ok


def _near_miss(p: _Problem, opts, b_pieces, end):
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
    ivs = sweep(pieces, 0, end)
    bad = [iv for iv in ivs if not p.valid(iv.mask)]
    if not bad:
        return None
    bad_time = sum(iv.end - iv.start for iv in bad)
    iv = bad[0]
    legs = [p.robot.legs[i].id for i in range(p.n) if iv.mask >> i & 1]
    up = [p.robot.legs[i].id for i in range(p.n) if not iv.mask >> i & 1]
    return (bad_time, f"{p.ev.explain(iv.mask)} for {(iv.end - iv.start) / p.Q:.4g} s "
            f"(legs {', '.join(legs) or 'none'} down; {', '.join(up)} recirculating)")

