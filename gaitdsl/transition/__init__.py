"""Stage 6: searching for transitions between two gaits (SPEC §5, paper section IV-B).

One job per module:
- `problem`: everything about (A, B) that does not depend on the relative start phase
  (ground-speed matching, ticks, each leg's switching options, the candidate shifts);
- `enumeration`: at one shift, every combination of every leg's options checked exactly;
- `search`: the search over shifts, and the choice between it and an instant switch;
- `simple`: instant switches where both gaits share a configuration (§5.5);
- `source`: writing the result as a `.gait` transition and re-checking it.

The search, for gaits A and B on one robot:

1. Ground-speed matching (eq. 9): B runs at T_B' = T_B·γ_B/γ_A so both move the body at
   the same speed (a nominally slower gait recirculates faster).
2. Time runs with A at phase 0 at t = 0; B is shifted by a free offset `shift` (its phase
   at t is (t − shift)/T_B'). All times are integer ticks of 1/Q s, Q clearing every
   denominator. Candidate shifts are the ends of the regimes within which nothing can
   change (`problem.Problem.shifts` says why a point inside a regime is never better).
3. Per leg, options are (liftoff in A, touchdown in B) pairs over `max_cycles` cycles, and
   (where the robot allows it) stance pauses until B's stance reaches the held angle.
4. For one shift the enumeration checks every combination at once (`enumeration`).
5. A leg's retimed flight must also respect each joint's `max speed`: its peak speed over
   the blended flight is (max |dθ/ds|)/(t₂ − t₁), so each leg has a minimum flight time.
"""

from .problem import (
                      DEFAULT_MAX_CYCLES,
                      MAX_MAX_CYCLES,
                      DifferentRobots,
                      Found,
                      GaitBreaksRule,
                      LegCannotSwitch,
                      NoTransition,
                      Option,
                      fastest_period,
                      is_monotone,
                      matched_period,
)
from .search import best_transition, choose_rule, search
from .simple import simple_found, simple_switches
from .source import exact_text, generate, parse_order, recheck, transition_source

__all__ = ["DEFAULT_MAX_CYCLES", "MAX_MAX_CYCLES", "DifferentRobots", "Found", "GaitBreaksRule", "LegCannotSwitch",
           "choose_rule", "NoTransition", "Option", "best_transition",
           "exact_text", "fastest_period", "generate", "is_monotone", "matched_period", "parse_order", "recheck",
           "search", "simple_found", "simple_switches", "transition_source"]
