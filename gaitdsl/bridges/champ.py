"""CHAMP's gait parameters (`champ_config/config/gait/gait.yaml`) as one exact `.gait` trot.

CHAMP has one gait. libchamp's `PhaseGenerator` runs a stride of `stance_duration` plus a
fixed 0.25 s of swing; LF and RH start their stance at the stride's start, RF and LH half a
stride later, and each leg is in contact (`gait_phase(1)`) for `stance_duration` of each stride
(with a stance longer than the swing, RF and LH hold their foot still for the end of it, still
in contact). So the gait is a trot with period s + 0.25 s, duty s / (s + 0.25) and offsets
0, ½, ½, 0 for LF RF LH RH, exactly, from the decimal text of `stance_duration` = s.

The file is a flat ROS parameter file, `KEY: VALUE` per line with `#` comments; this reader
takes that subset of YAML and locates every key and value.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

from .. import codes
from ..errors import Diagnostic, Span, diag
from ..stance import leg_stance_pieces, sweep
from .ocs2 import OCS2_LEGS, ImportedGait, Mode, gait_number, mode_name, parse_time

SWING = Fraction(1, 4)  # s: libchamp PhaseGenerator's swing_phase_period (0.25 s, fixed)
OFFSETS = (Fraction(0), Fraction(1, 2), Fraction(1, 2), Fraction(0))  # LF RF LH RH, of a stride
HEADER = ("CHAMP gait parameters",
          "CHAMP's one gait: a trot of period stance_duration + 0.25 s (libchamp's PhaseGenerator).",
          "See docs/bridges.md.")
_LINE = re.compile(r"(\s*)([A-Za-z_][A-Za-z0-9_]*)\s*:\s*(.*?)\s*$")


@dataclass
class Entry:
    key: str
    value: str
    key_span: Span
    value_span: Span


@dataclass
class ChampImport:
    gaits: list[ImportedGait] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    sources: dict[str, str] = field(default_factory=dict)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == "error"]


def _strip_comment(line: str) -> str:
    quote = None
    for i, c in enumerate(line):
        if quote:
            if c == quote:
                quote = None
        elif c in "\"'":
            quote = c
        elif c == "#" and (i == 0 or line[i - 1].isspace()):
            return line[:i]
    return line


def read_entries(text: str, file: str, ds: list[Diagnostic]) -> dict[str, Entry]:
    """The file's `KEY: VALUE` entries; of a key given twice the last counts (as rosparam's
    YAML loader), with a warning at the first."""
    out: dict[str, Entry] = {}
    for lineno, raw in enumerate(text.split("\n"), 1):
        line = _strip_comment(raw.removesuffix("\r"))
        if not line.strip() or line.strip() == "---":
            continue
        m = _LINE.fullmatch(line)
        if m is None:
            col = len(line) - len(line.lstrip()) + 1
            ds.append(diag(codes.CHAMP_SYNTAX, "not a `KEY: VALUE` line", Span(file, lineno, col, lineno,
                                                                              len(line.rstrip()) + 1),
                           "CHAMP's gait parameters are flat `key: value` lines (`stance_duration: 0.25`)"))
            continue
        key, value = m.group(2), m.group(3)
        if len(value) >= 2 and value[0] == value[-1] and value[0] in "\"'":
            value = value[1:-1]
        ks, vs = m.start(2) + 1, m.start(3) + 1
        e = Entry(key, value, Span(file, lineno, ks, lineno, ks + len(key)),
                  Span(file, lineno, vs, lineno, vs + max(1, len(m.group(3)))))
        if key in out:
            first = out[key]
            ds.append(diag(codes.CHAMP_DUPLICATE_KEY, f"`{key}` is set again on line {lineno}; the last one counts",
                           first.key_span, "remove one of them"))
        out[key] = e
    return out


def read_champ(path: str | Path, name: str | None = None) -> ChampImport:
    """CHAMP's trot from its gait parameter file; errors located in it."""
    shown = name or str(path)
    out = ChampImport()
    try:
        text = Path(path).read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError) as err:
        out.diagnostics.append(diag(codes.INFO_UNREADABLE, f"cannot read {shown}: {err}", None,
                                    "give a readable UTF-8 gait.yaml"))
        return out
    out.sources[shown] = text
    entries = read_entries(text, shown, out.diagnostics)
    e = entries.get("stance_duration")
    if e is None and out.errors:  # (a malformed line may be the missing one: say only that)
        return out
    if e is None:
        out.diagnostics.append(diag(codes.CHAMP_STANCE_DURATION, "no `stance_duration`: CHAMP's gait needs it",
                                    Span(shown, 1, 1, 1, 2), "add `stance_duration: 0.25` (seconds)"))
        return out
    s = parse_time(e.value)
    if s is None or s <= 0:
        out.diagnostics.append(diag(codes.CHAMP_STANCE_DURATION,
                                    f"`stance_duration` is `{e.value}`, not a positive number of seconds",
                                    e.value_span, "write the stance time in seconds, as `0.25`"))
        return out
    if out.errors:
        return out
    period = s + SWING
    duty = s / period
    pieces = [leg_stance_pieces(o, duty) for o in OFFSETS]
    modes = tuple(Mode(iv.start, iv.end, iv.mask, mode_name(iv.mask))
                  for iv in sweep(pieces, Fraction(0), Fraction(1)))
    windows = tuple(((o, (o + duty) % 1),) for o in OFFSETS)
    origin = (f"{shown}:{e.key_span.line}: CHAMP gait parameters, stance_duration {e.value} s",
              f"  stride {gait_number(period)} s = stance + 0.25 s of swing; duty {gait_number(duty)}; "
              f"{' '.join(OCS2_LEGS)} start their stance at 0, 1/2, 1/2, 0 of the stride")
    out.gaits.append(ImportedGait("trot", "trot", e.key_span, period, Fraction(0), modes, (), windows, origin))
    return out
