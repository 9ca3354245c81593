"""Error codes, diagnostics and their formatting.

One registry (`CODES`) holds every code gaitc can emit; `docs/errors.md` is generated from
it (`python -m gaitdsl.errors`), and a test keeps the two in step. Codes are stable once
published: add new ones, never renumber.

Groups: G1xx syntax and files, G2xx names and imports, G3xx gait semantics, G4xx
transitions, G5xx resource limits.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Iterable, Literal

Severity = Literal["error", "warning"]


@dataclass(frozen=True)
class ErrorCode:
    code: str
    title: str
    severity: Severity
    example: str  # a short bad snippet, shown in docs/errors.md


def _registry(*codes: ErrorCode) -> dict[str, ErrorCode]:
    out: dict[str, ErrorCode] = {}
    for c in codes:
        assert c.code not in out, c.code
        out[c.code] = c
    return out


CODES: dict[str, ErrorCode] = _registry(
    # ---- G1xx: syntax and files
    ErrorCode("G101", "unexpected character", "error", 'gait g on r { period 0.5 s $ }'),
    ErrorCode("G102", "unexpected token", "error", "gait g on r { period 0.5 s offset }"),
    ErrorCode("G103", "unexpected end of file (an unclosed `{`?)", "error", "robot r { leg 1"),
    ErrorCode("G104", "file is not valid UTF-8", "error", "(bytes 0xff 0xfe …)"),
    ErrorCode("G105", "number is not finite or out of range", "error", "duty 1e999999"),
    ErrorCode("G106", "file cannot be read", "error", 'import "a_folder"'),
    # ---- G2xx: names and imports
    ErrorCode("G201", "imported file not found", "error", 'import "missing.gait"'),
    ErrorCode("G202", "import cycle", "error", 'import "a.gait"  # inside a.gait\'s own import chain'),
    ErrorCode("G203", "duplicate name", "error", "gait walk on r {…}\ngait walk on r {…}"),
    ErrorCode("G204", "unknown robot", "error", "gait walk on rhx {…}"),
    ErrorCode("G205", "unknown leg", "error", "leg 7 duty 0.5   # robot has legs 1–6"),
    ErrorCode("G206", "unknown group", "error", "valid when stance(lft) >= 1"),
    ErrorCode("G207", "unknown shape", "error", "shape hip = walk_clok"),
    ErrorCode("G208", "unknown gait", "error", "from tripd at 0"),
    ErrorCode("G209", "unknown joint", "error", "shape knee = buehler(…)   # robot has only `hip`"),
    ErrorCode("G210", "duplicate leg, joint or group in a robot", "error", "leg 1\nleg 1"),
    ErrorCode("G211", "a keyword cannot be a name", "error", "gait stance on r {…}"),
    ErrorCode("G212", "unknown bundled library", "error", 'import "@rhx/rhex.gait"'),
    # ---- G3xx: gait semantics
    ErrorCode("G301", "wrong number of values", "error", "offset 0 0.5 0   # robot has 6 legs"),
    ErrorCode("G302", "missing unit", "error", "period 0.5"),
    ErrorCode("G303", "unit of the wrong kind", "error", "period 0.5 m"),
    ErrorCode("G304", "unit on a unitless value", "error", "duty 0.5 s"),
    ErrorCode("G305", "duty factor outside [0, 1]", "error", "duty 1.2"),
    ErrorCode("G306", "set twice", "error", "duty 0.5\nduty 0.6"),
    ErrorCode("G307", "missing setting", "error", "gait g on r { offset 0 }   # no duty, no period"),
    ErrorCode("G308", "shape not usable here", "error", "shape wing = buehler(…)   # on a limited joint"),
    ErrorCode("G309", "bad keyframes", "error", "keyframes linear { stance 1.5: 0 deg }"),
    ErrorCode("G310", "joint exceeds its max speed", "warning", "period 0.05 s   # hip needs 120 rad/s"),
    ErrorCode("G311", "limited joint leaves its range", "error",
              "keyframes linear { stance 0: 90 deg }   # limited(-45 deg, 45 deg)"),
    ErrorCode("G312", "margin rule needs foot positions", "error", "valid when margin >= 0.02 m   # legs lack `at`"),
    ErrorCode("G313", "non-positive period or frequency", "error", "period 0 s"),
    ErrorCode("G314", "bad shape parameter", "error", "buehler(sweep 40 deg, centre 0 deg)"),
    ErrorCode("G315", "bad rule", "error", "valid when stance >= 2.5"),
    ErrorCode("G316", "division by zero", "error", "offset 1/0"),
    ErrorCode("G320", "gait is invalid", "error", "valid when stance >= 4   # tripod has 3 legs down"),
    ErrorCode("G330", "legs push at different ground speeds", "warning", "stride 0.2 m\nduty 0.5 0.6 0.5 0.6 0.5 0.6"),
    ErrorCode("G331", "gait never touches the ground", "warning", "duty 0"),
    # ---- G4xx: transitions
    ErrorCode("G401", "not a liftoff instant of the source gait", "error", "leg 1 flight 0.2 s -> 0.5 s"),
    ErrorCode("G402", "not a touchdown instant of the target gait", "error", "leg 1 flight 0.33 s -> 0.5 s"),
    ErrorCode("G403", "a leg must switch exactly once", "error", "(leg 3 has no `flight` or `pause` line)"),
    ErrorCode("G404", "stance pauses are forbidden on this robot", "error",
              "leg 1 pause 0.1 s -> 0.3 s   # robot: stance pause forbidden"),
    ErrorCode("G405", "pause does not join the two gaits", "error",
              "leg 1 pause 0.1 s -> 0.3 s   # leg in flight at 0.1 s"),
    ErrorCode("G406", "end is before the last switch", "error", "end 0.5 s   # leg 4 touches down at 1.32 s"),
    ErrorCode("G407", "transition is invalid", "error", "(stance count drops to 2 at 0.40 s)"),
    ErrorCode("G408", "gaits are on different robots", "error", "transition t on rhex { from rise_tripod at 0 … }"),
    ErrorCode("G409", "retimed flight exceeds a joint's max speed", "error", "leg 1 flight 0.33 s -> 0.34 s"),
    ErrorCode("G410", "touchdown before liftoff", "error", "leg 1 flight 0.5 s -> 0.3 s"),
    ErrorCode("G411", "missing transition setting", "error", "(no `from`, `to` or `end` line)"),
    ErrorCode("G412", "no valid transition exists", "error", "gaitc transition walk.gait impossible.gait"),
    ErrorCode("G413", "target gait too fast for a joint at its target period", "warning",
              "target period 0.3 s   # the stair gait's flights then need 102 rad/s"),
    # ---- G5xx: resource limits
    ErrorCode("G414", "flight too short for the leg, or a joint jump", "error",
              "leg LF flight 0.5 s -> 0.52 s   # LF stands in the source gait; the target swings it for 0.3 s"),
    ErrorCode("G501", "file too large", "error", "(a file over the size limit)"),
    ErrorCode("G502", "too many legs", "error", "(a robot with more legs than the limit)"),
    ErrorCode("G503", "imports nested too deeply", "error", "(an import chain deeper than the limit)"),
    ErrorCode("G504", "nesting too deep", "error", "valid when not not not … stance >= 3"),
    ErrorCode("G505", "transition spans too many gait cycles", "error", "end 1e12 s"),
)


# What to do about each code, shown in docs/errors.md (a test keeps every code covered).
FIXES: dict[str, str] = {
    "G101": "Delete the character, or put it in a `#` comment or a quoted label.",
    "G102": "Read the expected words in the message. A keyword glued to letters or digits "
            "(`legs`, `leg1`) is one unknown word: separate or correct it. A shape is `buehler(…)`, "
            "`keyframes linear|cubic { … }` or the name of a `shape NAME = …`.",
    "G103": "Close every `{` with `}`; the hint says where the unclosed block opened.",
    "G104": "Save the file as UTF-8 (most editors: *Save with encoding*).",
    "G105": "Write finite numbers between 1e-100 and 1e15 in magnitude (or 0): a decimal has at most 60 "
            "digits, a whole number (each part of a fraction `p/q`) at most 4000; there is no NaN or infinity.",
    "G106": "Import a `.gait` file, not a folder; check the file's permissions.",
    "G201": "Fix the path: it is relative to the importing file, or `@lib/…` for a bundled library "
            "(the hint lists the library's files, e.g. `@rhex/rhex.gait`).",
    "G202": "Remove one import of the cycle; move what both files need into a third file.",
    "G203": "Rename one of the two declarations; names are unique across everything loaded in a run.",
    "G204": "Declare the robot, fix its spelling, or import the file that declares it (the hint gives the "
            "import line when a loaded file, a file next to this one or a bundled library declares it).",
    "G205": "Use a leg id the robot declares, written exactly as declared (`01` is not `1`).",
    "G206": "Declare the group in the robot: `group NAME = LEG …`.",
    "G207": "Declare the shape (`shape NAME = …`) or import its file; a shape cannot refer to itself.",
    "G208": "Declare the gait, fix its spelling, or import its file.",
    "G209": "Shape only the joints the robot declares, or add `joint NAME rotary|limited(…)`.",
    "G210": "Give each leg, joint and group one declaration, and list a leg once per group.",
    "G211": "Choose a name that is not a keyword, e.g. `stance_1`.",
    "G212": "Use a bundled library that exists (the hint lists them), or a relative path.",
    "G301": "Give one value for all legs, or exactly one per leg in leg order.",
    "G302": "Add a unit: times `s ms`, frequencies `Hz`, lengths `m cm mm`, angles `deg rad`, speeds `rad/s deg/s`.",
    "G303": "Use a unit of the kind the setting needs (the hint lists them).",
    "G304": "Drop the unit: phases, duty factors and stance counts are plain numbers.",
    "G305": "Keep every duty factor in [0, 1].",
    "G306": "Remove one of the two settings (a `leg ID …` override may change one leg once).",
    "G307": "Add the missing setting: every gait needs a period (or frequency), offsets, duties, "
            "and a shape for every joint (the hint gives one the joint accepts: keyframes on a limited joint); "
            "a robot needs a leg.",
    "G308": "Use `buehler` only on a rotary joint with 0 < duty < 1; otherwise use keyframes.",
    "G309": "Keep keyframe positions in [0, 1], increasing, and make stance and flight meet.",
    "G310": "Slow the gait down (the hint gives the shortest period that fits) or reduce the sweep.",
    "G311": "Keep every keyframe angle inside the joint's `limited(LO, HI)` (when a number is in range in "
            "the other unit, the hint says so: `20 rad` for `20 deg`); cubic keyframes can also overshoot "
            "between keyframes that are in range: add keyframes or use linear.",
    "G312": "Give every leg a position `at (x, y) m`, or do not use `margin`.",
    "G313": "Make the period or frequency positive.",
    "G314": "Use `buehler(sweep S, center C)` with 0 < S < 360 deg; limits must increase; speeds be positive.",
    "G315": "Compare stance counts with whole numbers ≥ 0.",
    "G316": "Do not divide by zero in a fraction.",
    "G320": "Change offsets or duty factors (the message names the interval and legs), or the rule; "
            "`compile --allow-invalid` writes the tables anyway.",
    "G330": "Make each leg's stride proportional to its duty factor (γ = τ f / δ).",
    "G331": "Give some leg a positive duty factor, unless the gait is meant to be airborne.",
    "G401": "Lift each leg off at one of its liftoff instants in the source gait (t ≥ 0).",
    "G402": "Touch each leg down at one of its touchdown instants in the target gait.",
    "G403": "Write exactly one `flight` or `pause` line for every leg.",
    "G404": "Use `flight`, or declare `stance pause allowed` in the robot.",
    "G405": "A pause must start in the source gait's stance and end in the target's, at the same angle.",
    "G406": "Set `end` at or after the last switch.",
    "G407": "Change the switch times so the rule holds at every instant (the message gives the first failure).",
    "G408": "Transition between two gaits of the same robot.",
    "G409": "Give the retimed flight more time, or raise the joint's `max speed`.",
    "G410": "Write the liftoff time before the touchdown time.",
    "G411": "Add the missing `from`, `to`, `target period` or `end` line.",
    "G412": "Relax the rule, allow stance pauses, or choose other gaits; the message names the blocking constraint.",
    "G413": "Give a longer `target period` "
            "(gaitc transition caps ground-speed matching at the fastest period the joints allow).",
    "G414": "Give the flight at least its floor (docs/language.md §8.1): the leg's nominal flight in the gait "
            "that has one, and the joints' speed minimum; start and end it where the joint angles meet.",
    "G501": "Split the file; gait files are small.",
    "G502": "Use at most 64 legs per robot.",
    "G503": "Import what you need directly rather than through a chain of more than 64 files.",
    "G504": "Flatten the rule: `not not R` is R; long `and`/`or` chains are fine, deep nesting is not.",
    "G505": "A transition lasts a few cycles of its gaits; check the units and magnitude of its times.",
}


@dataclass(frozen=True)
class Span:
    """A 1-based source range; `end_column` is one past the last character (as Lark)."""

    file: str
    line: int
    column: int
    end_line: int
    end_column: int


@dataclass(frozen=True)
class Diagnostic:
    code: str
    message: str
    span: Span | None
    hint: str | None = None
    severity: Severity = "error"
    notes: tuple[str, ...] = field(default=())

    def to_json(self) -> dict[str, Any]:
        s = self.span
        return {
            "code": self.code,
            "severity": self.severity,
            "message": self.message,
            "file": s.file if s else None,
            "line": s.line if s else None,
            "column": s.column if s else None,
            "end_line": s.end_line if s else None,
            "end_column": s.end_column if s else None,
            "hint": self.hint,
        }


def diag(code: str, message: str, span: Span | None, hint: str | None = None,
         notes: Iterable[str] = ()) -> Diagnostic:
    """Make a diagnostic with the registry's severity for `code`."""
    return Diagnostic(code, message, span, hint, CODES[code].severity, tuple(notes))


class GaitError(Exception):
    """Raised once with every diagnostic collected for a run (sqlglot-style)."""

    def __init__(self, diagnostics: Iterable[Diagnostic]):
        self.diagnostics = list(diagnostics)
        first = self.diagnostics[0].message if self.diagnostics else "error"
        super().__init__(first)


class Collector:
    """Collects diagnostics; `raise_if_errors` raises them all at once."""

    def __init__(self) -> None:
        self.items: list[Diagnostic] = []

    def add(self, code: str, message: str, span: Span | None, hint: str | None = None,
            notes: Iterable[str] = ()) -> None:
        self.items.append(diag(code, message, span, hint, notes))

    def extend(self, ds: Iterable[Diagnostic]) -> None:
        self.items.extend(ds)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == "error"]

    def raise_if_errors(self) -> None:
        if self.errors:
            raise GaitError(self.items)


# ----------------------------------------------------------------- formatting

def format_text(d: Diagnostic, sources: dict[str, str] | None = None) -> str:
    """`path:line:col: error[CODE]: message`, the source line, a caret under the span, a hint."""
    sources = sources or {}
    where = f"{d.span.file}:{d.span.line}:{d.span.column}: " if d.span else "gaitc: "
    out = [f"{where}{d.severity}[{d.code}]: {d.message}"]
    if d.span is not None:
        text = sources.get(d.span.file)
        if text is not None:
            lines = text.splitlines()
            if 1 <= d.span.line <= len(lines):
                src = lines[d.span.line - 1]
                start = d.span.column
                end = d.span.end_column if d.span.end_line == d.span.line else len(src) + 1
                width = max(1, end - start)
                gutter = f"{d.span.line:>4} | "
                out.append(gutter + src)
                pad = "".join(c if c == "\t" else " " for c in src[: start - 1])
                out.append(" " * (len(gutter) - 2) + "| " + pad + "^" * width)
    for n in d.notes:
        out.append(f"  note: {n}")
    if d.hint:
        out.append(f"  hint: {d.hint}")
    return "\n".join(out)


def format_json(ds: Iterable[Diagnostic]) -> str:
    return json.dumps([d.to_json() for d in ds], indent=2)


def errors_markdown() -> str:
    """The error-code reference, generated from `CODES` and `FIXES`."""
    groups = {"1": "Syntax and files", "2": "Names and imports", "3": "Gait semantics",
              "4": "Transitions", "5": "Resource limits"}
    out = ["# gaitc error codes", "",
           "Generated from `gaitdsl/errors.py` by `python -m gaitdsl.errors > docs/errors.md`;",
           "a test fails when this file and the registry disagree. Codes are stable: new codes",
           "are added, published ones are never renumbered or reused.", "",
           "Every diagnostic is printed as `path:line:col: severity[CODE]: message`, followed by",
           "the source line, a caret under the offending span and, mostly, a `hint:` line. With",
           "`--format json` it is an object `{code, severity, message, file, line, column,",
           "end_line, end_column, hint}`. An *error* makes gaitc exit with status 1; a *warning*",
           "does not.", ""]
    current = None
    for c in CODES.values():
        g = c.code[1]
        if g != current:
            current = g
            out += [f"## G{g}xx — {groups[g]}", "", "| code | title | severity |", "|---|---|---|"]
            out += [f"| [{x.code}](#{x.code.lower()}) | {x.title.replace('|', '/')} | {x.severity} |"
                    for x in CODES.values() if x.code[1] == g]
            out += [""]
        out += [f"### {c.code}", "", f"**{c.title}** ({c.severity})", "", "Example:", "", "```", c.example, "```",
                "", f"What to do: {FIXES[c.code]}", ""]
    return "\n".join(out)


if __name__ == "__main__":  # pragma: no cover
    print(errors_markdown(), end="")
