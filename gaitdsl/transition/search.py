"""The front of the search: a transition from A to B, searched or an instant switch."""

from __future__ import annotations

from fractions import Fraction

from ..analysis import GaitAnalysis
from ..rules import Evaluator, Rule
from ..stance import Interval
from .enumeration import _evaluate_shift, _min_window, _ratio_bound
from .problem import (
    DEFAULT_MAX_CYCLES,
    MAX_MAX_CYCLES,
    DifferentRobots,
    Found,
    GaitBreaksRule,
    LegCannotSwitch,
    LegOption,
    NoTransition,
    Option,
    _min_flight_times,
    _options,
    _Problem,
    matched_period,
)
from .simple import simple_found, simple_switches


def _breaks(a: GaitAnalysis, rule: Rule) -> list[Interval]:
    """The intervals of gait a's cycle on which `rule` fails (exact)."""
    if rule == a.gait.rule and a.stance.valid:  # its own analysis already says so
        return []
    robot = a.gait.robot
    ev = Evaluator(rule, robot.positions, robot.com)
    return [iv for iv in a.stance.intervals if not ev.holds(iv.mask)]


def choose_rule(aA: GaitAnalysis, aB: GaitAnalysis, rule: Rule | None = None) -> Rule:
    """The rule a transition from A to B is checked against (docs/language.md §8.2): the
    given one; else the robot's when both gaits keep it; else the gaits' common rule; else
    B's own when A keeps it, else A's own when B keeps it. Raises GaitBreaksRule when a
    gait breaks the rule it would get."""
    A, B = aA.gait, aB.gait
    if rule is None:
        robot_rule = A.robot.rule
        if not _breaks(aA, robot_rule) and not _breaks(aB, robot_rule):
            rule = robot_rule
        elif A.rule == B.rule:
            rule = A.rule
        elif not _breaks(aA, B.rule):
            rule = B.rule
        elif not _breaks(aB, A.rule):
            rule = A.rule
        else:
            bad_a, bad_b = _breaks(aA, B.rule)[0], _breaks(aB, A.rule)[0]
            ev_a = Evaluator(B.rule, A.robot.positions, A.robot.com)
            ev_b = Evaluator(A.rule, A.robot.positions, A.robot.com)
            raise GaitBreaksRule(
                f"neither gait satisfies the other's rule: {A.name!r} breaks {B.name!r}'s `{rule_text_of(B.rule)}` "
                f"on [{float(bad_a.start):.4g}, {float(bad_a.end):.4g}) ({ev_a.explain(bad_a.mask)}), and "
                f"{B.name!r} breaks {A.name!r}'s `{rule_text_of(A.rule)}` on [{float(bad_b.start):.4g}, "
                f"{float(bad_b.end):.4g}) ({ev_b.explain(bad_b.mask)})")
    for g, a in ((A, aA), (B, aB)):
        bad = _breaks(a, rule)
        if bad:
            ev = Evaluator(rule, A.robot.positions, A.robot.com)
            raise GaitBreaksRule(f"gait {g.name!r} itself breaks `{rule_text_of(rule)}` on "
                                 f"[{float(bad[0].start):.4g}, {float(bad[0].end):.4g}) of its cycle "
                                 f"({ev.explain(bad[0].mask)}), so no transition {'out of' if g is A else 'into'} "
                                 "it keeps that rule")
    return rule


# (complex: one search step kept whole; splitting it is a change of its own, not a lint fix)
def search(aA: GaitAnalysis, aB: GaitAnalysis, *, speed_match: bool = True, max_cycles: int = DEFAULT_MAX_CYCLES,  # noqa: C901
           allow_pause: bool = True, order: list[list[int]] | None = None, rule: Rule | None = None) -> Found:
    """Find the best flight-retimed (and paused) transition from A to B; raise NoTransition.

    `rule` defaults to `choose_rule(aA, aB)`; `max_cycles` must be in 1..MAX_MAX_CYCLES
    (ValueError otherwise: the caller's mistake, not a property of the gaits)."""
    A, B = aA.gait, aB.gait
    if A.robot.name != B.robot.name:
        raise DifferentRobots(f"{A.name!r} is on robot {A.robot.name!r} and {B.name!r} on {B.robot.name!r}")
    if not 1 <= max_cycles <= MAX_MAX_CYCLES:
        raise ValueError(f"max_cycles must be between 1 and {MAX_MAX_CYCLES}, not {max_cycles}")
    rule = choose_rule(aA, aB, rule)
    TB, matched = matched_period(A, B, aA, aB, speed_match)
    p = _Problem(aA, aB, TB, max_cycles, allow_pause, order, rule)
    for i in range(p.n):
        blocked = p.blocked[i]
        if blocked:
            raise LegCannotSwitch(blocked)
        if not (p.stand[i] or p.liftoffs[i] or p.lift_mode[i] == "join" or p.pause_starts[i] or p.stay_ticks[i]
                or p.contact_switch[i]):
            raise LegCannotSwitch(f"leg {A.robot.legs[i].id} never lifts off in {A.name!r} (duty 1) at an angle "
                                  f"{B.name!r} can take over from, and cannot pause into it")
    if all(p.stand):  # nothing moves: an instant switch at t = 0
        pauses = [Option("pause", Fraction(0), Fraction(0), Fraction(1)) for _ in range(p.n)]
        return Found(A, B, TB, matched, Fraction(0), Fraction(0), pauses, Fraction(0), Fraction(1), 0, rule=rule)
    best = None
    near = None
    # most promising shifts first (highest ratio bound, then shortest duration bound), so
    # the bounds prune the rest
    tags = p.shift_tags()

    def relevant(shift: int) -> bool:
        # once the best has ratio 1 (nothing beats that ratio), a shift can only improve it
        # with a shorter transition, which ends before T_A + its duration (`shift_tags`)
        return best is None or best[0] < p.L or tags[shift] < p.tA - best[1]

    # shifts marking what happens in A's first two cycles first: they usually hold the best,
    # whose duration then rules out most of the rest before their options are even made
    ordered = sorted(tags)
    stages = ([s for s in ordered if tags[s] < 2 * p.tA], [s for s in ordered if tags[s] >= 2 * p.tA])
    ranked = []
    for stage in stages:
        by_bound: dict[int, list[tuple[int, list[list[LegOption]]]]] = {}
        for shift in stage:
            if not relevant(shift):
                continue
            opts = _options(p, shift)
            if all(opts):
                by_bound.setdefault(_ratio_bound(opts), []).append((shift, opts))
        for ub in sorted(by_bound, reverse=True):
            if best is not None and ub < best[0]:  # (and the duration bound is only needed where it can prune)
                ranked.extend((None, shift, opts) for shift, opts in by_bound[ub])
                continue
            group = sorted(((_min_window(opts, ub, p.tA), shift, opts) for shift, opts in by_bound[ub]),
                           key=lambda x: (x[0] is None, x[0] or 0, x[1]))
            ranked.extend(group)
            for window, shift, opts in group:
                if window is None:  # no combination starts in A's first cycle (`enumeration._min_window`)
                    break
                if not relevant(shift):
                    continue
                res, _ = _evaluate_shift(p, shift, best, opts, window=window, ub=ub)
                if res is not None and (best is None or (res[0], res[1]) > (best[0], best[1])):
                    best = res
    tried = len(ranked)
    if best is None:
        # nothing valid: go again, only to find the least-bad attempt for the explanation
        for _, shift, opts in ranked:
            _, miss = _evaluate_shift(p, shift, None, opts, explain=True)
            if miss is not None and (near is None or miss[0] < near[0]):
                near = miss
        why = f"no start phase keeps `{rule_text_of(rule)}` with every leg switching once within {max_cycles} cycles"
        if p.unproven:
            why += f" (not proven: {p.unproven} start phases were searched only in part)"
        failure = NoTransition(why, near[1] if near else None)
        failure.proven = p.unproven == 0
        raise failure
    ratio, neg_duration, shift, sel, start = best
    Q, L = p.Q, p.L
    # rebase: the transition starts at the first switch; legs both gaits hold down switch there
    switches: list[Option] = []
    for o in sel:
        if o.stand:
            switches.append(Option("pause", Fraction(0), Fraction(0), Fraction(1)))
        elif o.flexible:  # an instant switch anywhere in [end, start]: as early as the span allows
            t = Fraction(max(o.end, start) - start, Q)
            switches.append(Option("pause", t, t, Fraction(1)))
        else:
            switches.append(Option("pause" if o.pause else "lift" if o.lift else "flight", Fraction(o.start - start, Q),
                               Fraction(o.end - start, Q), Fraction(o.ratio, L)))
    source_phase = (Fraction(start, Q) / p.TA) % 1
    target_phase = (Fraction(start - shift, Q) / TB) % 1
    return Found(A, B, TB, matched, source_phase, target_phase, switches, Fraction(-neg_duration, Q),
                 Fraction(ratio, L), tried, rule=rule, proven_optimal=p.unproven == 0)


def best_transition(aA: GaitAnalysis, aB: GaitAnalysis, *, speed_match: bool = True,
                    max_cycles: int = DEFAULT_MAX_CYCLES, allow_pause: bool = True,
                    order: list[list[int]] | None = None, rule: Rule | None = None) -> Found:
    """The searched transition or an instant switch at a shared configuration (§5.5),
    whichever is better by (ratio, shortest duration); an instant switch wins ties."""
    candidates: list[Found] = []
    failure: NoTransition | None = None
    try:
        candidates.append(search(aA, aB, speed_match=speed_match, max_cycles=max_cycles,
                                 allow_pause=allow_pause, order=order, rule=rule))
    except NoTransition as e:
        failure = e
    if order is None and failure is None or (
            failure is not None and not isinstance(failure, (GaitBreaksRule, DifferentRobots))):
        TB, matched = matched_period(aA.gait, aB.gait, aA, aB, speed_match)
        need = _min_flight_times(aA, aB, TB)
        for phase in simple_switches(aA, aB):
            f = simple_found(aA, aB, phase, TB, matched)
            f.rule = choose_rule(aA, aB, rule)
            if all(o.kind == "pause" or o.end - o.start >= need[i] for i, o in enumerate(f.options)):
                candidates.append(f)
    if not candidates:
        assert failure is not None  # (without a failure the search is a candidate)
        raise failure
    won = max(candidates, key=lambda f: (f.ratio, -f.duration, f.simple))
    # (the search's proof, or its proof that nothing exists, covers the instant switch too)
    won.proven_optimal = all(f.proven_optimal for f in candidates) and getattr(failure, "proven", True)
    return won


def rule_text_of(rule: Rule) -> str:
    from ..rules import rule_text

    return rule_text(rule)

