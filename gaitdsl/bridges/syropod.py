"""Syropod's gait parameters (`syropod_highlevel_controller/config/gait.yaml`) as exact `.gait` gaits.

Syropod's `WalkController` (`generateStepCycle`, `generateLimits`, `LegStepper`) works in
integer control ticks, and so does this importer:

- base = stance_phase + swing_phase; the period in ticks is
  P = roundToEvenInt(raw / base) · base with raw = ((1 / step_frequency) / time_delta) /
  (swing_phase / base), computed in doubles as the controller does (`roundToEvenInt` truncates,
  then rounds an odd value up); n = P / base;
- a leg's own phase runs from its offset (`setPhase(phase offset)` at the start, then one tick
  per control step): offset = (int(phase_offset · n) · multiplier) mod P;
- stance_end = int(stance_phase · 0.5) · n, swing on [stance_end, stance_end + swing_phase · n)
  of the leg's phase, stance on the rest.

So a leg is in stance for stance_phase / base of the cycle, starting at the exact phase
((stance_end + swing_phase · n − offset) mod P) / P, and the period is P · time_delta
seconds. `step_frequency` and `time_delta` are not in gait.yaml: they default to Syropod's
defaults (1 Hz, 0.02 s; `config/default.yaml`) and are options of `gaitc import syropod`.

The file is read as the block-style YAML subset Syropod uses (nested `key:` mappings by
indentation, `key: value`, flow mappings `{AR: 2, BR: 3}`, `#` comments); every gait is a
mapping holding `stance_phase`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from fractions import Fraction
from pathlib import Path

from .. import codes
from ..errors import Diagnostic, Span, UsageError, diag
from ..stance import leg_stance_pieces, sweep
from .champ import _strip_comment
from .ocs2 import ImportedGait, Mode, _gait_name, decimal, gait_number, parse_time

SYROPOD_LEGS = ("AR", "BR", "CR", "CL", "BL", "AL")  # A front, B middle, C rear; R right, L left
LABELS = {"AR": "front right", "BR": "middle right", "CR": "rear right", "CL": "rear left",
          "BL": "middle left", "AL": "front left"}
DEFAULT_STEP_FREQUENCY = "1.0"  # Hz, Syropod's config/default.yaml
DEFAULT_TIME_DELTA = "0.02"  # s, Syropod's config/default.yaml
HEADER = ("Syropod gait parameters",
          "Syropod counts a step in control ticks (WalkController::generateStepCycle); phases are exact",
          "fractions of those ticks. See docs/bridges.md.")
_LINE = re.compile(r"(\s*)([A-Za-z_][A-Za-z0-9_]*)\s*:\s*(.*?)\s*$")
_FLOW_ITEM = re.compile(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*:\s*([^,]*?)\s*(,|$)")


@dataclass
class YNode:
    key: str
    value: str | None  # None for a mapping
    key_span: Span
    value_span: Span | None
    children: list[YNode] = field(default_factory=list)

    def get(self, key: str) -> YNode | None:
        found = [c for c in self.children if c.key == key]
        return found[-1] if found else None


@dataclass
class SyropodImport:
    gaits: list[ImportedGait] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    sources: dict[str, str] = field(default_factory=dict)


def read_yaml(text: str, file: str, ds: list[Diagnostic]) -> YNode:
    """The block-mapping subset of YAML, with locations; bad lines are G622."""
    root = YNode("", None, Span(file, 1, 1, 1, 2), None)
    stack: list[tuple[int, YNode]] = [(-1, root)]
    for lineno, raw in enumerate(text.split("\n"), 1):
        line = _strip_comment(raw.removesuffix("\r")).rstrip()
        if not line.strip() or line.strip() == "---":
            continue
        m = _LINE.fullmatch(line)
        indent = len(line) - len(line.lstrip())
        if m is None or "\t" in m.group(1):
            ds.append(diag(codes.SYROPOD_SYNTAX, "not a `KEY: VALUE` or `KEY:` line",
                           Span(file, lineno, indent + 1, lineno, len(line) + 1),
                           "Syropod's gait parameters are nested `key:` blocks of `key: value` lines, indented "
                           "with spaces"))
            continue
        while stack[-1][0] >= indent:
            stack.pop()
        parent = stack[-1][1]
        key, value = m.group(2), m.group(3)
        ks, vs = m.start(2) + 1, m.start(3) + 1
        node = YNode(key, value or None, Span(file, lineno, ks, lineno, ks + len(key)),
                     Span(file, lineno, vs, lineno, vs + len(value)) if value else None)
        if value.startswith("{"):
            node.value = None
            if not value.endswith("}"):
                ds.append(diag(codes.SYROPOD_SYNTAX, "this flow mapping is not closed on its line", node.value_span,
                               "write `{AR: 2, BR: 3, …}` on one line"))
                continue
            inner, base = value[1:-1], vs + 1
            pos = 0
            while pos < len(inner) and inner[pos:].strip():
                im = _FLOW_ITEM.match(inner, pos)
                if im is None or im.end() == pos:
                    ds.append(diag(codes.SYROPOD_SYNTAX, "expected `KEY: VALUE` in this mapping",
                                   Span(file, lineno, base + pos, lineno, base + len(inner)),
                                   "separate the entries with commas: `{AR: 2, BR: 3}`"))
                    break
                k1, v1 = im.start(1), im.start(2)
                node.children.append(YNode(im.group(1), im.group(2), Span(file, lineno, base + k1, lineno,
                                                                          base + k1 + len(im.group(1))),
                                           Span(file, lineno, base + v1, lineno, base + v1 + max(1, len(im.group(2))))))
                pos = im.end()
        parent.children.append(node)
        if node.value is None and not value:
            stack.append((indent, node))
    return root


def _gait_blocks(node: YNode) -> list[YNode]:
    out = []
    for c in node.children:
        if c.get("stance_phase") is not None:
            out.append(c)
        elif c.value is None:
            out.extend(_gait_blocks(c))
    return out


def read_syropod(path: str | Path, step_frequency: str = DEFAULT_STEP_FREQUENCY,
                 time_delta: str = DEFAULT_TIME_DELTA, name: str | None = None,
                 keywords: frozenset[str] = frozenset(), taken: frozenset[str] = frozenset()) -> SyropodImport:
    """Every gait of a Syropod gait.yaml, exact; diagnostics located in it. `step_frequency`
    (Hz) and `time_delta` (s) are decimal texts; `keywords` and `taken` as for OCS2's names."""
    shown = name or str(path)
    out = SyropodImport()
    try:
        text = Path(path).read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError) as err:
        out.diagnostics.append(diag(codes.INFO_UNREADABLE, f"cannot read {shown}: {err}", None,
                                    "give a readable UTF-8 gait.yaml"))
        return out
    out.sources[shown] = text
    root = read_yaml(text, shown, out.diagnostics)
    if any(d.severity == "error" for d in out.diagnostics):
        return out
    blocks = _gait_blocks(root)
    if not blocks:
        out.diagnostics.append(diag(codes.SYROPOD_PARAMETER, "no gaits: no mapping holds `stance_phase`",
                                    Span(shown, 1, 1, 1, 2), "give each gait as `NAME:` with `stance_phase`, "
                                    "`swing_phase`, `phase_offset` and `offset_multiplier` below it"))
        return out
    f, dt = parse_time(step_frequency), parse_time(time_delta)
    if f is None or f <= 0 or dt is None or dt <= 0:
        raise UsageError(f"--step-frequency {step_frequency} --time-delta {time_delta}: give positive decimals")
    used = set(taken)
    for b in blocks:
        g = _gait(b, step_frequency, dt, out.diagnostics)
        if g is None:
            continue
        name = _gait_name(g.name, keywords, used)
        used.add(name)
        if name != g.name:
            out.diagnostics.append(diag(codes.IMPORT_RENAMED, f"gait `{g.name}` is written as `{name}`", g.span,
                                        "nothing to do; the written gait's comment keeps its Syropod name"))
            g = replace(g, name=name)
        out.gaits.append(g)
    return out


def _number(b: YNode, key: str, ds: list[Diagnostic], *, whole: bool) -> Fraction | None:
    n = b.get(key)
    if n is None or n.value is None:
        ds.append(diag(codes.SYROPOD_PARAMETER, f"gait `{b.key}` has no `{key}`", n.key_span if n else b.key_span,
                       f"add `{key}: N` below `{b.key}:`"))
        return None
    x = parse_time(n.value)
    if x is None or x < 0 or (whole and (x.denominator != 1 or x == 0)):
        assert n.value_span is not None
        ds.append(diag(codes.SYROPOD_PARAMETER, f"`{key}` of gait `{b.key}` is `{n.value}`, not "
                       + ("a positive whole number" if whole else "a number ≥ 0"), n.value_span,
                       f"write `{key}` as Syropod's controller reads it: "
                       + ("a whole number of phase units" if whole else "a number of phase units")))
        return None
    return x


def _gait(b: YNode, f_text: str, dt: Fraction, ds: list[Diagnostic]) -> ImportedGait | None:
    f = float(f_text)  # the controller's double
    stance = _number(b, "stance_phase", ds, whole=True)
    swing = _number(b, "swing_phase", ds, whole=True)
    offset = _number(b, "phase_offset", ds, whole=False)
    mult = b.get("offset_multiplier")
    if mult is None or mult.value is not None:
        ds.append(diag(codes.SYROPOD_PARAMETER, f"gait `{b.key}` has no `offset_multiplier` mapping",
                       mult.key_span if mult else b.key_span,
                       "add `offset_multiplier: {AR: 0, BR: 1, CR: 0, CL: 1, BL: 0, AL: 1}`"))
        return None
    multipliers: dict[str, int] = {}
    for c in mult.children:
        v = parse_time(c.value or "")
        if c.key not in SYROPOD_LEGS or v is None or v.denominator != 1 or v < 0:
            ds.append(diag(codes.SYROPOD_PARAMETER, f"`{c.key}: {c.value}` in the offset_multiplier of `{b.key}`",
                           c.key_span, f"give each of the legs {' '.join(SYROPOD_LEGS)} a whole number"))
            return None
        multipliers[c.key] = int(v)
    missing = [leg for leg in SYROPOD_LEGS if leg not in multipliers]
    if missing:
        ds.append(diag(codes.SYROPOD_PARAMETER, f"the offset_multiplier of `{b.key}` lacks {' '.join(missing)}",
                       mult.key_span, "Syropod asserts a multiplier for every leg: give one"))
        return None
    if stance is None or swing is None or offset is None:
        return None
    s, w = int(stance), int(swing)
    base = s + w
    swing_ratio = float(w) / float(base)
    raw = ((1.0 / f) / float(dt)) / swing_ratio  # in doubles, as generateStepCycle computes it
    x = raw / base
    ticks = (int(x) if int(x) % 2 == 0 else int(x) + 1) * base  # roundToEvenInt(x) * base
    if ticks <= 0:
        ds.append(diag(codes.SYROPOD_PARAMETER, f"gait `{b.key}` has a step period of 0 ticks at this step "
                       "frequency", b.key_span, "lower --step-frequency or --time-delta"))
        return None
    n = ticks // base
    stance_end = math.floor(s * 0.5) * n
    swing_end = stance_end + w * n
    step_offset = int(float(offset) * n)  # int(params_.phase_offset.data * normaliser)
    P = Fraction(ticks)
    duty = Fraction(s, base)
    offsets = []
    for leg in SYROPOD_LEGS:
        leg_offset = (step_offset * multipliers[leg]) % ticks
        offsets.append(Fraction((swing_end - leg_offset) % ticks) / P)
    pieces = [leg_stance_pieces(o, duty) for o in offsets]
    modes = tuple(Mode(iv.start, iv.end, iv.mask, "") for iv in sweep(pieces, Fraction(0), Fraction(1)))
    windows = tuple(((o, (o + duty) % 1 if duty < 1 else o),) for o in offsets)
    period = P * dt
    origin = (f"{b.key_span.file}:{b.key_span.line}: Syropod gait `{b.key}`: stance_phase {s}, swing_phase {w}, "
              f"phase_offset {decimal(offset) or offset}",
              "  offset_multiplier " + ", ".join(f"{leg}: {multipliers[leg]}" for leg in SYROPOD_LEGS),
              f"  {ticks} ticks of {gait_number(dt)} s at step frequency {f_text} Hz; duty "
              f"{gait_number(duty)}")
    return ImportedGait(b.key, b.key, b.key_span, period, Fraction(0), modes, (), windows, origin)
