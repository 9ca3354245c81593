"""The semantic model: immutable robots, shapes, gaits and transitions.

Units are resolved here: phases and duty factors are exact fractions of a cycle, times are
exact seconds, lengths exact metres (`Fraction`); angles are radians and speeds rad/s
(floats, since degrees involve π). Per-leg vectors are tuples in leg order.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Literal

from .errors import Diagnostic, Span
from .rules import Rule
from .stance import leg_stance_pieces


@dataclass(frozen=True, kw_only=True)
class Leg:
    id: str
    label: str | None = None
    position: tuple[Fraction, Fraction] | None = None  # metres, body frame (x fwd, y left)


@dataclass(frozen=True, kw_only=True)
class Joint:
    name: str
    kind: Literal["rotary", "limited"]
    lower: float | None = None  # rad, limited joints only
    upper: float | None = None
    max_speed: float | None = None  # rad/s


KneeLayout = Literal["inward", "outward", "backward", "forward"]


@dataclass(frozen=True, kw_only=True)
class SimGeometry:
    """A robot's `sim { … }` block: links and masses for `gaitc simulate` (SI units).

    The defaults are a generic 20 kg quadruped's, used for what the block does not set;
    `declared` names the entries it set ("thigh length", …)."""

    body_mass_kg: float = 10.0
    hip_mass_kg: float = 0.5  # lumped at the hip, on the body
    thigh_length_m: float = 0.2  # hip pitch axis to knee axis
    thigh_mass_kg: float = 0.5
    shank_length_m: float = 0.2  # knee axis to the foot sphere's centre
    shank_mass_kg: float = 0.2
    foot_radius_m: float = 0.02
    foot_friction: float = 1.0
    thigh_pitch_rad: float = 0.0  # the thigh's tilt from vertical at hip angle 0, toward the knee's side
    knees: KneeLayout = "inward"  # which way the knees point: inward = front back, hind forward
    declared: frozenset[str] = frozenset()


@dataclass(frozen=True, kw_only=True)
class Robot:
    name: str
    source: str
    span: Span
    legs: tuple[Leg, ...]
    joints: tuple[Joint, ...] = ()
    com: tuple[Fraction, Fraction] = (Fraction(0), Fraction(0))
    groups: tuple[tuple[str, int], ...] = ()  # (name, leg bitmask)
    rule: Rule
    rule_span: Span | None = None
    stance_pause_allowed: bool = False
    sim: SimGeometry | None = None  # the `sim { … }` block, if any

    @property
    def leg_ids(self) -> list[str]:
        return [leg.id for leg in self.legs]

    @property
    def positions(self) -> tuple[tuple[Fraction, Fraction] | None, ...]:
        return tuple(leg.position for leg in self.legs)


@dataclass(frozen=True, kw_only=True)
class Shape:
    """A joint trajectory over local phase u ∈ [0, 1) (u = 0 touchdown, u = δ liftoff)."""

    kind: Literal["buehler", "linear", "cubic"]
    sweep: float | None = None  # buehler, rad
    center: float | None = None  # buehler, rad
    keys: tuple[tuple[Literal["stance", "flight"], Fraction, float], ...] = ()  # (part, U, rad)
    span: Span | None = None


@dataclass(frozen=True)
class Window:
    """One stance window of a leg: [start, start + length) mod 1, in phases of the cycle."""

    start: Fraction  # in [0, 1)
    length: Fraction  # in (0, 1]

    @property
    def end(self) -> Fraction:
        """The liftoff phase B as `A -> B` writes it: in (0, 1], below `start` when the
        window wraps past the end of the cycle."""
        e = self.start + self.length
        return e if e <= 1 else e - 1


@dataclass(frozen=True)
class Step:
    """One stance window and the flight after it, up to the leg's next touchdown: the span
    over which a leg's shape plays once (`start` is the touchdown, `length` its whole span)."""

    start: Fraction  # touchdown phase in [0, 1)
    stance: Fraction  # stance length (a fraction of the cycle)
    length: Fraction  # stance + the flight to the next touchdown

    @property
    def duty(self) -> Fraction:
        """The stance share of this step: the duty the shape is stretched with."""
        return self.stance / self.length


@dataclass(frozen=True, kw_only=True)
class Gait:
    name: str
    source: str
    span: Span
    robot: Robot
    period: Fraction  # seconds
    offsets: tuple[Fraction, ...]  # ρᵢ in [0, 1); a windowed leg: its first window's start
    duties: tuple[Fraction, ...]  # δᵢ in [0, 1]; a windowed leg: its windows' total length
    strides: tuple[Fraction, ...] | None = None  # τᵢ metres
    shapes: tuple[tuple[Shape, ...], ...] = ()  # [leg][joint]
    rule: Rule
    rule_span: Span | None = None
    dynamic: bool = False  # `valid when always`
    # [leg]: the leg's stance windows sorted by start (`leg ID stance A -> B, …`), or None for
    # a leg given by offset and duty; () when no leg has windows
    windows: tuple[tuple[Window, ...] | None, ...] = ()

    @property
    def frequency(self) -> Fraction:
        return 1 / self.period

    @property
    def windowed(self) -> bool:
        """Whether some leg has its stance given as windows (`leg ID stance …`)."""
        return any(w is not None for w in self.windows)

    @property
    def several_windows(self) -> bool:
        """Whether some leg has more than one stance window (one window is an offset and a duty)."""
        return any(w is not None and len(w) > 1 for w in self.windows)

    def leg_windows(self, leg: int) -> tuple[Window, ...]:
        """Leg `leg`'s stance windows; one (offset, duty) window for an offset/duty leg
        (its length may be 0 or 1 there)."""
        w = self.windows[leg] if self.windows else None
        return w if w is not None else (Window(self.offsets[leg], self.duties[leg]),)

    def steps(self, leg: int) -> tuple[Step, ...]:
        """The leg's steps over one cycle: each window with the flight up to the next window."""
        ws = self.leg_windows(leg)
        if len(ws) == 1:
            return (Step(ws[0].start, ws[0].length, Fraction(1)),)
        return tuple(Step(w.start, w.length, (nxt.start - w.start) % 1)
                     for w, nxt in zip(ws, ws[1:] + ws[:1], strict=True))

    def stance_pieces(self, leg: int) -> list[tuple[Fraction, Fraction]]:
        """Leg `leg`'s stance as sorted disjoint half-open pieces inside [0, 1)."""
        return sorted(p for w in self.leg_windows(leg) for p in leg_stance_pieces(w.start, w.length))

    def ground_speeds(self) -> tuple[Fraction, ...] | None:
        """γᵢ = τᵢ f / δᵢ (eq. 9) in m/s; None without strides or with a zero duty. A windowed
        leg's δᵢ is its windows' total length: γᵢ is its stance-time mean over its windows."""
        if self.strides is None or any(d == 0 for d in self.duties):
            return None
        f = self.frequency
        return tuple(t * f / d for t, d in zip(self.strides, self.duties, strict=True))

    def window_speeds(self) -> tuple[tuple[Fraction, ...], ...] | None:
        """[leg][window] ground speed in m/s: a leg's stride τᵢ (per cycle) is shared equally by
        its kᵢ windows (each plays the shape's stance part once, so each sweeps the same
        distance), and window w of length l_w pushes at (τᵢ / kᵢ) f / l_w. None as
        `ground_speeds`."""
        if self.strides is None or any(d == 0 for d in self.duties):
            return None
        f = self.frequency
        out = []
        for i, t in enumerate(self.strides):
            ws = self.leg_windows(i)
            out.append(tuple(t / len(ws) * f / w.length for w in ws))
        return tuple(out)


@dataclass(frozen=True, kw_only=True)
class LegSwitch:
    leg: int  # index in leg order
    kind: Literal["flight", "pause", "lift"]  # lift: into a flight B never lands
    start: Fraction  # seconds since the transition began
    end: Fraction
    span: Span | None = None


@dataclass(frozen=True, kw_only=True)
class Transition:
    name: str
    source: str
    span: Span
    robot: Robot
    source_gait: Gait
    target_gait: Gait
    source_phase: Fraction
    target_phase: Fraction
    target_period: Fraction
    switches: tuple[LegSwitch, ...]  # one per leg, in leg order
    end: Fraction
    rule: Rule
    rule_span: Span | None = None


@dataclass(frozen=True)
class Affine:
    """`const + Σ coefs[k] · p_k`, exactly: a family's value as a function of its parameters."""

    const: Fraction
    coefs: tuple[Fraction, ...]  # one per parameter, in the family's order

    def at(self, point: tuple[Fraction, ...]) -> Fraction:
        """The value at parameter values `point`."""
        return self.const + sum((c * x for c, x in zip(self.coefs, point, strict=True)), Fraction(0))

    def __sub__(self, other: Affine) -> Affine:
        return Affine(self.const - other.const, tuple(a - b for a, b in zip(self.coefs, other.coefs, strict=True)))

    def __add__(self, other: Affine) -> Affine:
        return Affine(self.const + other.const, tuple(a + b for a, b in zip(self.coefs, other.coefs, strict=True)))


@dataclass(frozen=True)
class Param:
    """A family parameter and its closed range."""

    name: str
    lo: Fraction
    hi: Fraction
    span: Span


@dataclass(frozen=True)
class Probe:
    """A family's member at one parameter point, built exactly by substitution: its gait, or
    (when the member is not a well-formed gait there) the first error that says why."""

    point: tuple[Fraction, ...]
    gait: Gait | None
    problem: str | None = None


@dataclass(frozen=True, kw_only=True)
class Family:
    """A `family` block: parameters with ranges, each leg's stance events as exact affine
    functions of them, and its members at the finitely many points that decide validity.

    With one parameter, `breakpoints` are the sorted values in [lo, hi] where an event order,
    or a value's side of 0 or 1, can change, `lo` and `hi` among them; `probes` hold the
    member at each breakpoint and at the midpoint between each two, in order. With two,
    `probes` hold a member on every face of the arrangement of lines where that happens
    (docs/families.md), and `boxes` valid boxes when the whole box is not valid."""

    name: str
    source: str
    span: Span
    robot: Robot
    params: tuple[Param, ...]
    events: tuple[tuple[Affine, ...], ...]  # [leg]: touchdown and liftoff phases (mod 1)
    breakpoints: tuple[Fraction, ...]
    probes: tuple[Probe, ...]
    rule: Rule
    # several parameters: valid boxes ((lo, hi) per parameter), when the whole box is not valid
    boxes: tuple[tuple[tuple[Fraction, Fraction], ...], ...] = ()
    # the member at a point, named NAME, as `gait NAME = F(…)` gives it: (gait, errors)
    member: Callable[[str, tuple[Fraction, ...]], tuple[Gait | None, list[Diagnostic]]] | None = field(
        default=None, compare=False, repr=False)
