"""Steering a one-parameter family live (`gaitc simulate FAMILY.gait --steer "0:0, 2:1, 4:-1"`).

The commands are (time s, parameter value) pairs, each held until the next. The played
parameter moves toward the current command at a bounded rate and never leaves the family's
exact valid set (`FamilyAnalysis.valid_set`); the joint set points at every instant are those
of the member at the played value, built with `Family.member` and checked as a gait.

The parameter moves on a grid: `quanta` equal steps over the declared range (400 by
default, so 0.005 for [-1, 1]), one step at a time, at most the whole range in `range_s`
seconds (1 s by default). Every played value is a grid value, an exact rational, so
"inside the valid set" is decided exactly, and a member is built once per grid value visited
(cached). A command off the grid is played at the nearest grid value. A command outside the
valid set is clamped into it: to the nearest grid value of the valid interval the run is in
(the parameter moves continuously, so it cannot cross an invalid gap); the first command,
which places the run, to the nearest valid grid value anywhere. `Plan.clamps` says which
commands were clamped, for the caller to tell the user.

The phase is continuous: it advances by dt / (the played member's period) at every step, so a
member of another period takes over at the phase reached, not at its own phase 0.

No printing here: errors are exceptions (`SteerError` for a malformed --steer text,
`ValueError` for a family that cannot be steered), the rest is data.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, NamedTuple

import numpy as np

from .. import runtime as rt
from ..analysis import FamilyAnalysis, Range, analyse
from ..compile import DEFAULT_SAMPLES
from .trace import Trace

DEG = 180 / math.pi

STEER_RANGE_S = 1.0  # the played parameter crosses its whole declared range in at least this long
STEER_QUANTA = 400  # grid steps over the declared range


class SteerError(ValueError):
    """A malformed --steer text (the message says what to write instead)."""


class Command(NamedTuple):
    """From `at_s` seconds into the run (after settling), steer toward `value`."""

    at_s: float
    value: Fraction


EXAMPLE = '"0:0, 2:1, 4:-1"'


def parse_steer(text: str) -> list[Command]:
    """`"0:0, 2:1, 4:-1"` as commands: TIME:VALUE pairs separated by commas, times in seconds
    from 0, strictly increasing, the first at 0; values decimal or p/q. `SteerError` otherwise."""
    parts = [p.strip() for p in text.split(",")]
    if not text.strip():
        raise SteerError(f"--steer is empty: give TIME:VALUE pairs, e.g. --steer {EXAMPLE}")
    out: list[Command] = []
    for part in parts:
        if not part:
            raise SteerError(f"--steer {text!r}: an empty pair (two commas, or one at an end); "
                             f"write TIME:VALUE pairs separated by commas, e.g. {EXAMPLE}")
        t_text, colon, v_text = part.partition(":")
        if not colon or ":" in v_text:
            raise SteerError(f"--steer {text!r}: {part!r} is not TIME:VALUE (seconds, colon, parameter value), "
                             f"e.g. {EXAMPLE}")
        try:
            t = float(t_text)
        except ValueError:
            t = math.nan
        if not math.isfinite(t) or t < 0:
            raise SteerError(f"--steer {text!r}: the time {t_text.strip()!r} in {part!r} is not a number of "
                             "seconds (0 or more)")
        try:
            v = Fraction(v_text.strip())
        except (ValueError, ZeroDivisionError):
            raise SteerError(f"--steer {text!r}: the value {v_text.strip()!r} in {part!r} is not a number "
                             "(write 0.5, -1 or 1/2)") from None
        if out and t <= out[-1].at_s:
            raise SteerError(f"--steer {text!r}: times must increase: {part!r} comes after "
                             f"{out[-1].at_s:g} s")
        out.append(Command(t, v))
    if out[0].at_s != 0:
        raise SteerError(f"--steer {text!r}: the first pair must be at time 0 (where the run starts), "
                         f"e.g. {EXAMPLE}")
    return out


@dataclass(frozen=True)
class Clamp:
    """A command played at another value than asked, because that one is not valid."""

    at_s: float
    requested: Fraction
    played: Fraction
    valid: Range  # the valid interval it was clamped into


@dataclass
class Plan:
    """The commands as they will be played: grid, rate, and each command's played value."""

    family: str
    parameter: str
    lo: Fraction
    hi: Fraction
    quanta: int
    range_s: float
    valid_set: list[Range]
    commands: list[Command]
    played: list[int]  # each command's grid index
    clamps: list[Clamp] = field(default_factory=list)

    @property
    def quantum(self) -> Fraction:
        """One grid step, in parameter units."""
        return (self.hi - self.lo) / self.quanta

    @property
    def steps_per_s(self) -> float:
        """The most grid steps the played parameter moves in a second."""
        return self.quanta / self.range_s

    def value(self, index: int) -> Fraction:
        """The parameter value at grid `index` (exact)."""
        return self.lo + self.quantum * index

    def inside(self, value: Fraction) -> bool:
        """Whether `value` lies in the family's exact valid set."""
        return any(_contains(r, value) for r in self.valid_set)


def _contains(r: Range, x: Fraction) -> bool:
    return (r.lo < x or (r.lo_included and r.lo == x)) and (x < r.hi or (r.hi_included and r.hi == x))


def _grid_span(r: Range, lo: Fraction, q: Fraction, quanta: int) -> tuple[int, int] | None:
    """The first and last grid index inside valid interval `r`, or None when none is."""
    a = math.ceil((r.lo - lo) / q)
    if not r.lo_included and lo + q * a == r.lo:
        a += 1
    b = math.floor((r.hi - lo) / q)
    if not r.hi_included and lo + q * b == r.hi:
        b -= 1
    a, b = max(a, 0), min(b, quanta)
    return (a, b) if a <= b else None


def plan(fa: FamilyAnalysis, commands: list[Command], *, range_s: float = STEER_RANGE_S,
         quanta: int = STEER_QUANTA) -> Plan:
    """How `commands` are played on one-parameter family `fa`: each on the grid, inside the
    valid interval the run starts in. `ValueError` for a family of other than one parameter, or
    with no valid grid value."""
    f = fa.family
    if len(f.params) != 1:
        raise ValueError(f"family {f.name} has {len(f.params)} parameters; steering takes one")
    if not commands:
        raise ValueError("no steering commands")
    if not range_s > 0 or quanta < 1:
        raise ValueError("the steering rate and grid must be positive")
    p = f.params[0]
    lo, hi = p.lo, p.hi
    q = (hi - lo) / quanta if hi > lo else Fraction(1)
    n = quanta if hi > lo else 0
    spans = [(r, s) for r in fa.valid_set if (s := _grid_span(r, lo, q, n)) is not None]
    if not spans:
        raise ValueError(f"family {f.name} has no valid member on the steering grid ({quanta} steps of "
                         f"{p.name}): nothing to steer")
    out = Plan(f.name, p.name, lo, hi, max(n, 1), range_s, list(fa.valid_set), list(commands), [])

    def nearest(x: Fraction, span: tuple[int, int]) -> int:
        i = round((x - lo) / q) if n else 0
        return min(max(i, span[0]), span[1])

    # the first command places the run: the nearest valid grid value anywhere
    first = commands[0].value
    r0, span = min(spans, key=lambda rs: abs(lo + q * nearest(first, rs[1]) - first))
    for c in commands:
        i = nearest(c.value, span)
        if not _contains(r0, c.value):
            out.clamps.append(Clamp(c.at_s, c.value, lo + q * i, r0))
        out.played.append(i)
    return out


class SteeredPlayer:
    """Plays the members of a family along a `Plan`, as `gaitdsl.runtime.Player` plays a gait:
    `step(dt)` returns the `Frame` for the new instant (positions continuous and unwrapped,
    velocities those of the member played, the member's contacts).

    `parameter` logs the played grid index after every step; `members` holds the member table
    of every grid index visited (each member checked valid as a gait when built)."""

    in_transition = False

    def __init__(self, fa: FamilyAnalysis, steering: Plan, samples: int = DEFAULT_SAMPLES) -> None:
        self.fa, self.plan, self.samples = fa, steering, samples
        self.members: dict[int, rt.Table] = {}
        self.index = steering.played[0]
        self._next = 1  # the next command to take
        self._target = self.index
        self._credit = 1.0  # grid steps the rate allows now (at most one banked while at rest)
        t = self.member(self.index)
        self.legs, self.joints = t.legs, t.joints
        n_l, n_j = len(t.legs), len(t.joints)
        self._buf = np.zeros(2 * n_l * n_j)
        self.frame = rt.Frame(self._buf, n_l, n_j)
        self._acc = np.zeros((n_l, n_j))  # whole turns added to the table's positions
        self._phase = 0.0
        self.time_s = 0.0
        self.parameter: list[int] = []
        self.history: list[tuple[float, str, str]] = [(0.0, "gait", t.name)]
        self._table = t
        self._evaluate()

    @property
    def gait(self) -> str:
        """The member played now."""
        return self._table.name

    @property
    def period_s(self) -> float:
        return self._table.period_s

    @property
    def phase(self) -> float:
        return self._phase

    @property
    def value(self) -> Fraction:
        """The parameter value played now (exact)."""
        return self.plan.value(self.index)

    def member(self, index: int) -> rt.Table:
        """The runtime table of the member at grid `index` (built once, checked valid)."""
        t = self.members.get(index)
        if t is not None:
            return t
        f = self.fa.family
        x = self.plan.value(index)
        if not self.plan.inside(x):  # (the plan keeps to the valid set: a bug if not)
            raise AssertionError(f"steering left the valid set: {self.plan.parameter} = {x}")
        assert f.member is not None  # (every checked family can build its members)
        name = f"{f.name}[{self.plan.parameter}={float(x):g}]"
        g, errors = f.member(name, (x,))
        if g is None:
            raise ValueError(f"the member of {f.name} at {self.plan.parameter} = {x} is not a gait: "
                             + "; ".join(e.message for e in errors))
        a = analyse(g)
        if not a.ok:  # an independent check of the member the valid set says is valid
            raise AssertionError(f"the member of {f.name} at {self.plan.parameter} = {x} does not check valid")
        s = a.table(self.samples)
        t = rt.make_table("gait", {"name": name, "period_s": float(g.period)}, s.grid, s.position, s.velocity,
                          s.contact, s.legs, s.joints)
        if self.members and (t.legs, t.joints) != (self.legs, self.joints):
            raise ValueError(f"the members of {f.name} do not all have the same legs and joints")
        self.members[index] = t
        return t

    def request(self, gait: str) -> list[rt.Hop]:
        """Steered members take parameter commands (the plan), not gait requests."""
        raise ValueError(f"a steered family takes parameter commands, not a request for {gait!r}")

    def step(self, dt: float) -> rt.Frame:
        """Advance by `dt` s: take the command now due, move the parameter at most as the rate
        allows, advance the phase at the played member's period, and evaluate."""
        if not dt >= 0.0:
            raise ValueError("dt must be a non-negative number")
        # the phase moves at the member played during this step
        ph = self._phase + dt / self._table.period_s
        if ph >= 1.0:
            turns = self._table.turns
            assert turns is not None  # (a gait table has its turns)
            whole = math.floor(ph)
            self._acc += turns * whole
            ph -= whole
        self._phase = ph
        self.time_s += dt
        cmds = self.plan.commands
        while self._next < len(cmds) and cmds[self._next].at_s <= self.time_s + 1e-12:
            self._target = self.plan.played[self._next]
            self._next += 1
        self._credit += self.plan.steps_per_s * dt
        while self._target != self.index and self._credit >= 1.0 - 1e-9:
            self._credit -= 1.0
            before = self.frame.position.copy()
            self.index += 1 if self._target > self.index else -1
            self._table = self.member(self.index)
            self._evaluate()
            # the new member continues the output: the same whole turns, nearest to where it was
            self._acc += np.round((before - self.frame.position) / rt.TWO_PI) * rt.TWO_PI
        if self._target == self.index:
            self._credit = min(self._credit, 1.0)  # at rest: one step banked, no more
        self._evaluate()
        self.parameter.append(self.index)
        return self.frame

    def _evaluate(self) -> None:
        t = self._table
        s = t.samples
        x = self._phase * s
        i = min(int(x), s - 1)
        f = x - i
        row = t.pv[i] * (1.0 - f) + t.pv[i + 1] * f
        m = self._acc.size
        self._buf[:m] = row[:m] + self._acc.reshape(-1)
        self._buf[m:] = row[m:]
        np.copyto(self.frame.contact, t.contact[i])


HEADING_WINDOW_S = 0.5  # the heading rate over time: one value per window this long


def _slope(t: np.ndarray, y: np.ndarray) -> float | None:
    """The least-squares slope of y over t (None with fewer than two samples)."""
    if len(t) < 2:
        return None
    return float(np.polyfit(t, y, 1)[0])


def report(steering: Plan, player: SteeredPlayer, tr: Trace, fall: int | None, duration: float) -> dict[str, Any]:
    """The `steering` part of the report: the grid and rate, each command as played, the heading
    rate per command segment (once settled, and over the whole segment) and per window, before
    any fall (sample `fall`)."""
    from ..check.family import exact_text

    t = tr.time
    idx = np.asarray(player.parameter, dtype=np.int64)
    q = steering.quantum
    values = float(steering.lo) + float(q) * idx
    yaw = np.unwrap(tr.yaw) * DEG
    up = np.arange(len(t)) < (len(t) if fall is None else fall)
    cmds = steering.commands
    segments = []
    for k, c in enumerate(cmds):
        end = cmds[k + 1].at_s if k + 1 < len(cmds) else duration
        sel = (t > c.at_s) & (t <= end + 1e-9)
        target = steering.played[k]
        at = np.nonzero(sel & (idx == target))[0]
        reached = float(t[at[0]]) if len(at) else None
        period = player.members[target].period_s if target in player.members else None
        settled_from = reached + period if reached is not None and period is not None else None
        rate = None
        if settled_from is not None and period is not None and end - settled_from >= period:  # a settled cycle
            s = sel & up & (t >= settled_from)
            rate = _slope(t[s], yaw[s])
        whole = sel & up
        segments.append({
            "from_s": c.at_s, "to_s": end, "command": exact_text(c.value), "played": exact_text(steering.value(target)),
            "reached_at_s": reached, "settled_from_s": settled_from,
            "heading_rate_deg_s": rate,  # once settled: from a period after the command was reached
            "segment_heading_rate_deg_s": _slope(t[whole], yaw[whole]),
            "heading_change_deg": float(yaw[whole][-1] - yaw[whole][0]) if whole.sum() > 1 else None,
        })
    windows = []
    w0 = 0.0
    while w0 < duration - 1e-9:
        w1 = min(w0 + HEADING_WINDOW_S, duration)
        s = (t > w0) & (t <= w1 + 1e-9)
        windows.append({"from_s": w0, "to_s": w1,
                        "parameter_mean": float(values[s].mean()) if s.any() else None,
                        "heading_rate_deg_s": _slope(t[s & up], yaw[s & up])})
        w0 = w1
    visited = sorted(set(player.parameter))
    return {
        "family": steering.family,
        "parameter": steering.parameter,
        "range": [exact_text(steering.lo), exact_text(steering.hi)],
        "valid_set": [{"min": exact_text(r.lo), "max": exact_text(r.hi), "min_included": r.lo_included,
                       "max_included": r.hi_included} for r in steering.valid_set],
        # the bound: one grid step at a time, the whole range in at least range_s
        "rate": {"range_s": steering.range_s, "max_per_s": float(steering.hi - steering.lo) / steering.range_s,
                 "grid_step": exact_text(q), "grid_steps": steering.quanta},
        "commands": [{"at_s": c.at_s, "requested": exact_text(c.value), "played": exact_text(steering.value(i)),
                      "clamped": any(cl.at_s == c.at_s for cl in steering.clamps)}
                     for c, i in zip(cmds, steering.played, strict=True)],
        "parameter_min": exact_text(steering.value(visited[0])),
        "parameter_max": exact_text(steering.value(visited[-1])),
        "always_in_valid_set": all(steering.inside(steering.value(i)) for i in visited),
        "members_built": len(player.members),
        "segments": segments,
        "heading_rate_over_time": windows,
    }
