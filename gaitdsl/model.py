"""The semantic model: immutable robots, shapes, gaits and transitions.

Units are resolved here: phases and duty factors are exact fractions of a cycle, times are
exact seconds, lengths exact metres (`Fraction`); angles are radians and speeds rad/s
(floats, since degrees involve π). Per-leg vectors are tuples in leg order.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Literal

from .errors import Span
from .rules import Rule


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


@dataclass(frozen=True, kw_only=True)
class Gait:
    name: str
    source: str
    span: Span
    robot: Robot
    period: Fraction  # seconds
    offsets: tuple[Fraction, ...]  # ρᵢ in [0, 1)
    duties: tuple[Fraction, ...]  # δᵢ in [0, 1]
    strides: tuple[Fraction, ...] | None = None  # τᵢ metres
    shapes: tuple[tuple[Shape, ...], ...] = ()  # [leg][joint]
    rule: Rule
    rule_span: Span | None = None
    dynamic: bool = False  # `valid when always`

    @property
    def frequency(self) -> Fraction:
        return 1 / self.period

    def ground_speeds(self) -> tuple[Fraction, ...] | None:
        """γᵢ = τᵢ f / δᵢ (eq. 9) in m/s; None without strides or with a zero duty."""
        if self.strides is None or any(d == 0 for d in self.duties):
            return None
        f = self.frequency
        return tuple(t * f / d for t, d in zip(self.strides, self.duties, strict=True))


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
