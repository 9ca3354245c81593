"""The transition search at scale (issue 19): every shift solved exactly, or said not to be.

- The enumeration goes depth first in chunks past its memory bound: forcing the bound down
  changes nothing in the answer.
- Past its work budget a shift goes to CP-SAT (`gaitdsl/transition/solver.py`); forcing every
  shift there gives the same optimum as the enumeration, on random problems of every kind the
  completeness test draws (joints, pauses, duty 0/1 legs, count, group and margin rules).
- Without the solver, a shift past the budget is searched in part and the result says
  `proven_optimal = False`.
- 24 legs: a wave pair over 4 cycles and a random pair over 3 (float offsets, so ticks are
  longer than int64) come out proven optimal and re-check valid.
"""

from __future__ import annotations

import importlib
import random
import sys
from fractions import Fraction as F
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, settings

import gaitdsl
from gaitdsl.transition import NoTransition, best_transition, recheck, search, solver, transition_source
from gaitdsl.transition import problem as T

E = importlib.import_module("gaitdsl.transition.enumeration")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(Path(__file__).parent))
from run import random_pair_text, wave_pair_text  # noqa: E402  (the benchmark's own generators)
from test_transition_completeness import _finish_speed, _load, problems  # noqa: E402

needs_solver = pytest.mark.skipif(not solver.installed(), reason="needs the [solver] extra (OR-Tools)")


def _key(found):
    return found.ratio, found.duration


def _load_pair(tmp_path: Path, text: str, name: str = "pair.gait"):
    p = tmp_path / name
    p.write_text(text)
    res = gaitdsl.check([str(p)])
    assert not res.errors, [d.message for d in res.errors]
    return res.gaits["A"], res.gaits["B"]


def _rechecks(tmp_path: Path, found, source: str = "pair.gait") -> None:
    checked = recheck(transition_source(found, "A_to_B", [source]), tmp_path / "A_to_B.gait")
    assert not checked.errors and checked.transitions["A_to_B"].ok, [d.message for d in checked.errors]


def test_chunked_enumeration_gives_the_same_answer(tmp_path, monkeypatch):
    """With the memory bound forced down (a few hundred rows at a time), the enumeration goes
    through every chunk: the same transition, proven, as with the normal bound."""
    aA, aB = _load_pair(tmp_path, wave_pair_text(12))
    normal = search(aA, aB, max_cycles=2)
    calls = []
    orig = E._Enumeration._extend

    def counting(self, i, allowed, masks, *rest):
        calls.append(len(masks) * len(allowed[i]) > self.bound)
        return orig(self, i, allowed, masks, *rest)

    monkeypatch.setattr(T, "MAX_CELLS", 1)
    monkeypatch.setattr(E._Enumeration, "_extend", counting)
    monkeypatch.setattr(solver, "installed", lambda: False)
    chunked = search(aA, aB, max_cycles=2)
    assert any(calls), "the bound never split the rows: the test does not exercise chunks"
    assert _key(chunked) == _key(normal) and chunked.proven_optimal and normal.proven_optimal
    _rechecks(tmp_path, chunked)


@needs_solver
@settings(max_examples=25, deadline=None, derandomize=True, phases=[Phase.explicit, Phase.reuse, Phase.generate],
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(problems(legs=(4, 6), cycles=(1, 3)))
def test_the_solver_finds_the_enumerations_optimum(tmp_path, spec):
    """Every shift solved by CP-SAT (budget 0) against every shift enumerated: the same
    (ratio, duration), or both find nothing."""
    ab = _load(_finish_speed(spec, tmp_path), tmp_path)
    if ab is None:
        return
    aA, aB = ab
    try:
        enumerated = best_transition(aA, aB, max_cycles=spec.K)
    except NoTransition:
        enumerated = None
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(E, "ENUM_BUDGET", 0)
        calls = []
        orig = solver.solve_shift
        mp.setattr(solver, "solve_shift", lambda *a: calls.append(1) or orig(*a))
        try:
            solved = best_transition(aA, aB, max_cycles=spec.K)
        except NoTransition:
            solved = None
    assert (enumerated is None) == (solved is None), (enumerated, solved)
    if solved is not None:
        assert _key(solved) == _key(enumerated), (_key(solved), _key(enumerated), spec.K)
        assert solved.proven_optimal and enumerated.proven_optimal


def test_without_the_solver_a_spent_budget_is_not_proven(tmp_path, monkeypatch):
    """No OR-Tools and a tiny budget: the search still returns a valid transition, and says it
    is not proven optimal (in the result and in the generated file's header)."""
    aA, aB = _load_pair(tmp_path, wave_pair_text(12))
    monkeypatch.setattr(solver, "installed", lambda: False)
    monkeypatch.setattr(E, "ENUM_BUDGET", 0)
    monkeypatch.setattr(E, "ENUM_BUDGET_ALONE", 0)
    found = search(aA, aB, max_cycles=2)
    assert not found.proven_optimal
    _rechecks(tmp_path, found)


@needs_solver
@pytest.mark.slow
def test_24_leg_wave_pair_over_4_cycles_is_proven(tmp_path):
    aA, aB = _load_pair(tmp_path, wave_pair_text(24))
    found = search(aA, aB, max_cycles=4)
    assert found.proven_optimal and found.ratio == 1
    _rechecks(tmp_path, found)


@needs_solver
@pytest.mark.slow
def test_random_24_leg_pair_over_3_cycles_is_proven(tmp_path):
    """Float offsets (0.4166666666666667 …): ticks beyond int64, so the solver ranks
    durations instead of adding ticks."""
    aA, aB = _load_pair(tmp_path, random_pair_text(random.Random(1), 24))
    TB, _ = T.matched_period(aA.gait, aB.gait, aA, aB, True)
    from gaitdsl.transition.search import choose_rule
    p = T._Problem(aA, aB, TB, 3, True, None, choose_rule(aA, aB))
    assert p.big >= solver.INT_LIMIT  # (the case this test is for)
    found = search(aA, aB, max_cycles=3)
    assert found.proven_optimal and found.ratio == 1
    _rechecks(tmp_path, found)


NON_MONOTONE = [
    "stance >= 3 and stance <= 5",  # counts both ways: more legs down can break it
    "margin >= 0 m and not stance == 6",  # a margin with a non-monotone part: the table of keeping sets
    "(stance(left) >= 1 or stance(right) >= 3) and margin >= 0 m",  # groups, `or`, a margin: clauses
]


@needs_solver
@pytest.mark.parametrize("rule_text", NON_MONOTONE)
def test_the_solver_states_every_kind_of_rule_exactly(tmp_path, rule_text):
    """Non-monotone count rules, groups, `or`, `not` and support margins (the robot's exact
    stance table): on random 6-leg wave pairs that keep the rule, CP-SAT on every shift finds
    the enumeration's optimum (and actually ran)."""
    from gaitdsl.api import rule_from_text

    compared = 0
    for seed in range(40):
        rng = random.Random(seed)
        legs = "\n".join(f"    leg {i + 1} at ({x}, {y}) m" for i, (x, y) in enumerate(
            [(0.3, 0.15), (0, 0.15), (-0.3, 0.15), (0.3, -0.15), (0, -0.15), (-0.3, -0.15)]))
        text = (f"robot bot {{\n{legs}\n    group left = 1 2 3\n    group right = 4 5 6\n"
                "    valid when stance >= 2\n    stance pause allowed\n}\n")
        for name in "AB":
            order = list(range(6))
            rng.shuffle(order)
            offs = " ".join(str(F(order[k], 6) + F(rng.randint(0, 4), 100)) for k in range(6))
            duty = " ".join(str(F(rng.randint(11, 14), 20)) for _ in range(6))
            text += (f"gait {name} on bot {{ period {rng.choice(['1', '1.2'])} s offset {offs} duty {duty} "
                     "stride 0.1 m }\n")
        aA, aB = _load_pair(tmp_path, text, f"pair{seed}.gait")
        rule, diags = rule_from_text(rule_text, aA.gait.robot)
        assert rule is not None, [d.message for d in diags]
        K = 1 + seed % 2

        def best(**patch):
            with pytest.MonkeyPatch.context() as mp:
                for k, v in patch.items():
                    mp.setattr(E, k, v)
                calls = []
                orig = solver.solve_shift
                mp.setattr(solver, "solve_shift", lambda *a: calls.append(1) or orig(*a))
                try:
                    # (best() is called in this same iteration, so the loop's current values are the ones meant)
                    return best_transition(aA, aB, max_cycles=K, rule=rule), len(calls)  # noqa: B023
                except NoTransition as e:
                    return e, len(calls)

        (enumerated, _), (solved, calls) = best(), best(ENUM_BUDGET=0)
        if isinstance(enumerated, NoTransition) and type(enumerated).__name__ == "GaitBreaksRule":
            continue  # this pair breaks the rule: nothing to compare
        assert isinstance(enumerated, NoTransition) == isinstance(solved, NoTransition), (seed, enumerated, solved)
        if isinstance(solved, NoTransition):
            continue
        assert _key(solved) == _key(enumerated), (seed, _key(solved), _key(enumerated))
        assert solved.proven_optimal
        if calls and not solved.simple:
            compared += 1
            _rechecks(tmp_path, solved, f"pair{seed}.gait")
        if compared >= 6:
            break
    assert compared >= 3, f"only {compared} pairs reached the solver with a searched transition"
