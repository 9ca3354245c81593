"""The JSON documents gaitc writes, as pydantic models: the published format (docs/schema/).

Reports are built as plain dicts (`report.py`, `timeline.transition_report`); these models
describe them for the outside — controller authors and tests validate a document with
`Model.model_validate(doc)`, and `scripts/schema.py` writes their JSON Schema. Every model
forbids extra keys, so a field the models do not describe fails validation.

Nothing in gaitc imports this module (it would put pydantic into every command's start-up).
Exact values are rendered as the nearest double in the documents, so numbers are floats.
"""

from __future__ import annotations

import json
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field
from pydantic.json_schema import GenerateJsonSchema

__all__ = [
    "SCHEMAS",
    "CompiledGait",
    "CompiledTransition",
    "Diagnostic",
    "Document",
    "FamilyReport",
    "GaitReport",
    "GaitTable",
    "Joint",
    "LegSwitch",
    "Report",
    "Stance",
    "StanceInterval",
    "TransitionDocument",
    "TransitionReport",
    "TransitionTable",
    "Validity",
    "Violation",
    "json_schema",
    "schema_text",
]


class _Model(BaseModel):
    # (no populate_by_name: a document spells `from` and `class`, never the Python names)
    model_config = ConfigDict(extra="forbid")


def _absent(description: str) -> Any:
    """A key that some documents leave out; where present it is never null.

    The field's Python value is None when the key is absent (the default is not validated),
    while an explicit null fails validation, as gaitc never writes one; the schema has no
    default (see `_Schema`)."""
    return Field(default=None, description=description)


class _Schema(GenerateJsonSchema):
    """JSON Schema without `"default": null` on the keys that may be absent (they are not nullable)."""

    def default_schema(self, schema: Any) -> dict[str, Any]:
        if schema.get("default", ...) is None:
            return self.generate_inner(schema["schema"])
        return super().default_schema(schema)


LegId = Annotated[str, Field(description="A leg's id, as the robot declares it (e.g. `1`, `LF`).")]
Phase = Annotated[float, Field(ge=0, le=1)]
Count = Annotated[int, Field(ge=0)]


class Diagnostic(_Model):
    """An error or warning, located in a source file where it has a location."""

    code: str = Field(pattern=r"^G[0-9]{3}$", description="The stable error code (docs/errors.md).")
    severity: Literal["error", "warning"] = Field(description="The registry's severity for the code.")
    message: str = Field(description="What is wrong, in words.")
    file: str | None = Field(description="The source file (or `--rule` for a rule given on the "
                                         "command line); null when the diagnostic has no location.")
    line: int | None = Field(ge=1, description="1-based line of the start; null without a location.")
    column: int | None = Field(ge=1, description="1-based column of the start; null without a location.")
    end_line: int | None = Field(ge=1, description="1-based line of the end; null without a location.")
    end_column: int | None = Field(ge=1, description="One past the last character (1-based); null without "
                                                     "a location.")
    hint: str | None = Field(description="How to fix it, where gaitc can say; else null.")


class StanceInterval(_Model):
    """A half-open interval [start, end) over which the same legs are down."""

    start: float = Field(description="Start: a phase in [0, 1) for a gait, seconds for a transition.")
    end: float = Field(description="End (excluded), in the same unit as `start`.")
    count: Count = Field(description="How many legs are in stance.")
    legs: list[LegId] = Field(description="The legs in stance, in the robot's declaration order.")


class Stance(_Model):
    """The exact stance analysis: which legs are down, interval by interval."""

    min: Count = Field(description="The fewest legs down at any instant.")
    max: Count = Field(description="The most legs down at any instant.")
    class_: str = Field(alias="class", pattern=r"^(aerial|monopod|bipod|tripod|tetrapod|pentapod|hexapod|[0-9]+-pod)$",
                        description="The gait class named after `min` (0 aerial, 3 tripod, …, `N-pod` above 6).")
    intervals: list[StanceInterval] = Field(description="The stance intervals, in time order, covering the "
                                                        "cycle (gait) or the transition's duration.")


class Violation(_Model):
    """An interval on which the rule does not hold."""

    start: float = Field(description="Start, in the unit of the stance intervals.")
    end: float = Field(description="End (excluded).")
    count: Count = Field(description="How many legs are in stance there.")
    legs: list[LegId] = Field(description="The legs in stance there.")
    reason: str = Field(description="Which part of the rule fails, in words.")


class Validity(_Model):
    """The verdict of the rule (`valid when …`) over every instant."""

    valid: bool = Field(description="True when the rule holds at every instant.")
    rule: str = Field(description="The rule checked, as written after `valid when` (`always` for a dynamic "
                                  "gait); empty for a transition that was not checked (see its diagnostics).")
    violations: list[Violation] = Field(description="The intervals where the rule fails; empty when valid.")
    note: Literal["dynamic"] = _absent(
        "`dynamic` for a gait declared `valid when always` (not statically supported by design); "
        "absent otherwise.")
    min_margin_m: float = _absent(
        "The smallest support margin in metres over the intervals with a foot down; present only "
        "where the legs have positions (`at`).")


class Joint(_Model):
    """A joint's peak speed over the gait, against its declared limit."""

    name: str = Field(description="The joint's name, as the robot declares it.")
    kind: Literal["rotary", "limited"] = Field(description="`rotary` turns freely; `limited` has a range.")
    peak_speed_rad_s: float = Field(ge=0, description="The highest joint speed over the cycle at the "
                                                      "nominal period, rad/s, over all legs.")
    max_speed_rad_s: float = _absent("The joint's declared `max speed`, rad/s; absent when none is declared.")


class _ReportHead(_Model):
    gaitc: Literal[1] = Field(description="The format version of the report.")


class StanceWindow(_Model):
    """One stance window `start -> end` of a leg (`leg ID stance A -> B`)."""

    start: Phase = Field(description="Touchdown phase, in [0, 1).")
    end: float = Field(gt=0, le=1, description="Liftoff phase, in (0, 1]; below `start` when the window wraps "
                                              "past the end of the cycle ([start, 1) ∪ [0, end)).")


class GaitReport(_ReportHead):
    """The report of one gait (`gaitc report --format json`), without its table."""

    kind: Literal["gait"] = Field(description="`gait`.")
    name: str = Field(description="The gait's name.")
    robot: str = Field(description="The robot's name.")
    source: str = Field(description="The file that declares the gait (`@lib/…` for a bundled library).")
    legs: list[LegId] = Field(description="The robot's leg ids, in declaration order (L entries): leg i of "
                                          "every per-leg list, and bit i of a contact word.")
    leg_labels: list[str | None] = Field(description="Each leg's label (`left front`), or null where the leg "
                                                     "has none.")
    period_s: float = Field(gt=0, description="The nominal period, seconds.")
    frequency_hz: float = Field(gt=0, description="1 / period_s.")
    offset: list[Phase] = Field(description="Each leg's phase offset, in [0, 1) (L entries).")
    duty: list[Phase] = Field(description="Each leg's duty factor, in [0, 1] (L entries).")
    stance_windows: list[list[StanceWindow] | None] = _absent(
        "Each leg's stance windows (L entries), for a gait with a `leg ID stance A -> B, …` line: the leg's "
        "windows sorted by start, or null for a leg given by offset and duty (its one window is [offset, offset "
        "+ duty)). There `offset` is a windowed leg's first window start and `duty` its windows' total length. "
        "Absent when no leg has windows.")
    stride_m: list[float] = _absent("Each leg's stride, metres; absent when the gait declares none.")
    ground_speed_m_s: float = _absent("The gait's ground speed, m/s: the mean of the legs'; absent without "
                                      "strides.")
    ground_speed_per_leg_m_s: list[float] = _absent(
        "The ground speed each leg's stance pushes at, m/s (L entries; G330 when they differ); absent "
        "without strides.")
    ground_speed_per_window_m_s: list[list[float]] = _absent(
        "The ground speed of each stance window of each leg, m/s ([L][windows]; a leg without windows has "
        "one): the leg's stride shared equally by its windows, over each window's duration (docs/language.md). "
        "Absent without strides or without windows.")
    stance: Stance = Field(description="The exact stance analysis over one cycle (phase).")
    validity: Validity = Field(description="The rule's verdict.")
    joints: list[Joint] = _absent("Per joint speeds; absent on a robot without joints.")
    diagnostics: list[Diagnostic] = Field(description="Diagnostics about this gait (e.g. G320, G310).")


class LegSwitch(_Model):
    """One leg's switch from the source gait to the target gait."""

    leg: LegId = Field(description="The leg.")
    kind: Literal["flight", "pause", "lift"] = Field(
        description="`flight`: lifts off and touches down in the target gait; `pause`: stands still in "
                    "stance; `lift`: lifts off into a flight the target never lands (docs/language.md §8).")
    start_s: float = Field(description="When the switch starts, seconds from the transition's start.")
    end_s: float = Field(description="When it ends, seconds from the transition's start.")
    ratio: float = Field(le=1, description="This leg's recirculation ratio: its flight's length over "
                                                 "its nominal flight in the target gait, at most 1; 1 for "
                                                 "`pause` and `lift`.")


class TransitionReport(_ReportHead):
    """The report of one transition, without its table; `from`…`proven_optimal` are the
    player's hand-over (docs/formats.md). Times and phases are as the file gives them: the
    report of a transition with errors (G401, G406) may hold values no valid one has."""

    kind: Literal["transition"] = Field(description="`transition`.")
    name: str = Field(description="The transition's name.")
    robot: str = Field(description="The robot's name.")
    source: str = Field(description="The file that declares it (`gaitc transition`: the file written).")
    legs: list[LegId] = Field(description="The robot's leg ids, in declaration order (L entries).")
    leg_labels: list[str | None] = Field(description="Each leg's label, or null where the leg has none.")
    from_: str = Field(alias="from", description="The source gait's name.")
    to: str = Field(description="The target gait's name.")
    source_phase: float = Field(description="Start the transition when the source gait reaches this phase "
                                            "(as written: in [0, 1) in a transition that checks).")
    target_phase: float = Field(description="The target gait's phase at t = 0; after the transition continue "
                                            "at target_phase + duration_s / target_period_s (mod 1).")
    source_period_s: float = Field(gt=0, description="The period the source gait runs at, seconds.")
    target_period_s: float = Field(gt=0, description="The period the target gait runs at after ground-speed "
                                                     "matching, seconds.")
    duration_s: float = Field(description="How long the transition lasts, seconds (the `end` line).")
    legs_schedule: list[LegSwitch] = Field(description="Each leg's switch.")
    recirculation_ratio: float = Field(le=1, description="The smallest of the legs' ratios (1: no "
                                                               "flight shorter than in the target gait).")
    proven_optimal: bool | None = Field(
        description="true or false where `gaitc transition` has just searched it; null for a transition "
                    "read from a file, which carries no proof (docs/language.md §8.3).")
    stance: Stance = _absent("The exact stance analysis over the transition (seconds); absent when it "
                             "was not checked (see the diagnostics).")
    validity: Validity = Field(description="The rule's verdict; `valid` false with an empty rule when not checked.")
    diagnostics: list[Diagnostic] = Field(description="Diagnostics about this transition (e.g. G407).")


Exact = Annotated[str, Field(description="An exact rational as text: an integer, a finite decimal, or `p/q`.")]


class Parameter(_Model):
    """A family parameter's closed range, or one side of a valid box."""

    name: str = Field(description="The parameter's name.")
    min: Exact = Field(description="Its least value.")
    max: Exact = Field(description="Its greatest value.")


class ValueRange(_Model):
    """An interval of a one-parameter family's range; each end included or not, exactly."""

    min: Exact = Field(description="Its lower end.")
    max: Exact = Field(description="Its upper end.")
    min_included: bool = Field(description="Whether the lower end belongs to it.")
    max_included: bool = Field(description="Whether the upper end belongs to it.")


class ClassRange(ValueRange):
    """A maximal run of one verdict and one stance class."""

    class_: str | None = Field(alias="class", description="The members' stance class; null where no member "
                                                          "is a gait.")
    valid: bool = Field(description="Whether the members on it satisfy the rule.")


class FloatRange(_Model):
    min: float = Field(description="Lower end.")
    max: float = Field(description="Upper end.")


class JointOverRange(_Model):
    """A joint over a one-parameter family's whole range (docs/families.md, "Joints over the range")."""

    joint: str = Field(description="The joint's name.")
    max_speed_rad_s: float | None = Field(description="The supremum of its speed over the range, rad/s; null "
                                                      "where not proven or unbounded.")
    speed_proven: bool = Field(description="Whether `max_speed_rad_s` was found (buehler or linear keyframes, "
                                           "one stance window).")
    speed_unbounded: bool = Field(description="A segment's duration reaches 0 in the range.")
    max_speed_at: float | None = Field(description="The parameter value where the supremum is reached or "
                                                   "approached.")
    fastest_member_rad_s: float = Field(description="The fastest member checked (a lower bound), rad/s.")
    fastest_member_at: float = Field(description="Where that member is.")
    min_deg: float | None = Field(description="A limited joint's least keyframe angle over the range, degrees.")
    max_deg: float | None = Field(description="Its greatest, degrees.")
    angles_exact: bool = Field(description="The angles are the joint's whole motion (linear keyframes), not "
                                           "the keyframes only (cubic).")
    outside_range: list[FloatRange] = Field(description="Parameter ranges where a keyframe is outside the "
                                                        "joint's limits.")


class JointOverBox(_Model):
    """A joint over a family's box of several parameters (docs/families.md, "Joints over a box")."""

    joint: str = Field(description="The joint's name.")
    speed_bound_rad_s: float | None = Field(description="A guaranteed upper bound of its speed over the box, "
                                                        "rad/s; null where not proven or unbounded.")
    speed_proven: bool = Field(description="Whether the bound was found.")
    speed_unbounded: bool = Field(description="The bound is infinite (a segment's width or the period reaches 0).")
    fastest_member_rad_s: float = Field(description="The fastest member checked (a lower bound), rad/s.")
    fastest_member_at: dict[str, Exact] = Field(description="Where that member is: {parameter: value}.")
    min_deg: float | None = Field(description="A limited joint's least keyframe angle at the box's corners, "
                                               "degrees.")
    max_deg: float | None = Field(description="Its greatest, degrees.")
    angles_exact: bool = Field(description="Linear keyframes: the angles are the joint's whole motion.")


class Counterexample(_Model):
    point: dict[str, Exact] = Field(description="An invalid member: {parameter: value}.")
    reason: str = Field(description="Where its rule fails, as the text output says it.")


class FamilyReport(_ReportHead):
    """The report of a family (docs/families.md, "JSON"): one parameter has `valid_set`,
    `class_by_interval` and `breakpoints`; several have `counterexample`, `valid_boxes` and
    `members_checked`."""

    kind: Literal["family"] = Field(description="`family`.")
    name: str = Field(description="The family's name.")
    robot: str = Field(description="The robot's name.")
    source: str = Field(description="The file that declares the family.")
    parameters: list[Parameter] = Field(description="Each parameter and its range, in declaration order.")
    valid: bool = Field(description="Every member is valid and no joint limit is broken.")
    decided: bool = Field(description="Always true: a family too big to decide is a G368 error, not a report.")
    joints: list[JointOverRange | JointOverBox] = Field(description="Each joint over the range or box.")
    valid_set: list[ValueRange] = _absent("One parameter: the maximal intervals of valid members, in order.")
    class_by_interval: list[ClassRange] = _absent("One parameter: the range in runs of one verdict and class.")
    breakpoints: list[Exact] = _absent("One parameter: where the order of the stance events can change.")
    counterexample: Counterexample | None = Field(
        default=None, description="Several parameters: the first invalid member found; null when the box is valid.")
    valid_boxes: list[list[Parameter]] = _absent("Several parameters: valid boxes (each exactly valid), when the "
                                                 "whole box is not.")
    members_checked: Count = _absent("Several parameters: the members checked, one per face of the arrangement.")


Report = Annotated[GaitReport | TransitionReport | FamilyReport, Field(discriminator="kind")]


class Document(_Model):
    """What `gaitc check validity --format json` and `gaitc report --format json` print."""

    gaitc: Literal[1] = Field(description="The format version of the document.")
    reports: list[Report] = Field(description="One report per gait, transition or family named, in order.")
    diagnostics: list[Diagnostic] = Field(description="Every diagnostic of the run.")


class TransitionDocument(_Model):
    """What `gaitc transition A B --format json` prints: the transition written, or none and
    the diagnostics that say why."""

    gaitc: Literal[1] = Field(description="The format version of the document.")
    reports: list[TransitionReport] = Field(max_length=1, description="The transition written; empty when "
                                                                      "none was.")
    diagnostics: list[Diagnostic] = Field(description="Why no transition was written; empty when one was.")


# ----------------------------------------------------------------- compiled tables (`compile -f json`)

_CONTACT = "Contact per sample and leg (S × L, rows are samples): 1 in stance, 0 in flight."
_POSITION = "Per joint name, positions in rad (unwrapped), S × L; absent on a robot without joints."
_VELOCITY = "Per joint name, velocities in rad/s, S × L; absent on a robot without joints."


class GaitTable(_Model):
    """A gait's table, sampled at phase k/S over one cycle."""

    samples: int = Field(ge=1, description="S, the number of samples.")
    phase: list[Phase] = Field(description="The phase of each sample, k/S (S entries).")
    contact: list[list[Literal[0, 1]]] = Field(description=_CONTACT)
    position: dict[str, list[list[float]]] = _absent(_POSITION)
    velocity: dict[str, list[list[float]]] = _absent(
        _VELOCITY + " At the nominal period: scale by period_s / T at period T.")


class TransitionTable(_Model):
    """A transition's table, sampled at times from its start to its duration, both included."""

    samples: int = Field(ge=1, description="S, the number of samples.")
    time_s: list[float] = Field(description="The time of each sample, seconds from the start (S entries).")
    contact: list[list[Literal[0, 1]]] = Field(description=_CONTACT)
    position: dict[str, list[list[float]]] = _absent(_POSITION)
    velocity: dict[str, list[list[float]]] = _absent(_VELOCITY)


class CompiledGait(GaitReport):
    """`gaitc compile -f json` for a gait: `NAME.json`, the report plus its table."""

    table: GaitTable = Field(description="The lookup table.")


class CompiledTransition(TransitionReport):
    """`gaitc compile -f json` for a transition: `NAME.json`, the report plus its table."""

    table: TransitionTable = Field(description="The lookup table.")


def json_schema(model: type[BaseModel]) -> dict[str, Any]:
    """The JSON Schema of a document model, keys as the documents spell them (`from`, `class`)."""
    return {"$schema": _Schema.schema_dialect, **model.model_json_schema(by_alias=True, schema_generator=_Schema)}


def _sorted(node: Any, in_properties: bool = False) -> Any:
    # every mapping sorted by key except `properties`, which keeps the documents' field order
    if isinstance(node, dict):
        keys = list(node) if in_properties else sorted(node)
        return {k: _sorted(node[k], k == "properties" and not in_properties) for k in keys}
    if isinstance(node, list):
        return [_sorted(x) for x in node]
    return node


def schema_text(model: type[BaseModel]) -> str:
    """The schema file's text: deterministic, indent 2, a trailing newline."""
    return json.dumps(_sorted(json_schema(model)), indent=2, ensure_ascii=False) + "\n"


# file stem in docs/schema/ -> model; scripts/schema.py writes `<stem>.schema.json` for each
SCHEMAS: dict[str, type[BaseModel]] = {
    "diagnostic": Diagnostic,
    "gait_report": GaitReport,
    "family_report": FamilyReport,
    "transition_report": TransitionReport,
    "document": Document,
    "transition_document": TransitionDocument,
    "compiled_gait": CompiledGait,
    "compiled_transition": CompiledTransition,
}
