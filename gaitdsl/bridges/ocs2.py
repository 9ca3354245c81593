"""OCS2 / legged_control gait files (`gait.info`): import to `.gait` source, export from analyses.

The format is what `ocs2_legged_robot` loads (`loadModeSequenceTemplate`, `toGait`,
`MotionPhaseDefinition.h`), and legged_control loads through the same code:

- `list { [0] NAME … }` names the gaits; each `NAME { modeSequence { [i] MODE } switchingTimes
  { [i] T } }` is one cyclic gait: n modes and n + 1 switching times; mode i holds on
  [t_i, t_{i+1}), the cycle is [t_0, t_n) and lasts t_n − t_0 (`toGait`).
- A mode names the legs in contact, in the order LF RF LH RH, joined by `_` (`LF_RH`,
  `RF_LH_RH`), or `STANCE` (all four) or `FLY` (none): 16 names, mode number
  8·LF + 4·RF + 2·LH + RH.
- A vector is read as `loadData::loadStdVector` reads it: `[0]`, `[1]`, … up to the first
  missing index; of duplicate keys boost's `get` returns the first. gaitc does the same and
  warns at each entry OCS2 never reads (G611 duplicates, G612 after a gap).

Import gives every gait's per-leg stance windows as exact fractions of its cycle (the
decimal text read as a `Fraction`, never a float), and writes `.gait` source. Export goes the
other way from a `Result`'s exact stance intervals. The bridge imports nothing of `api`: the
command layer checks the `--robot` file and passes its robot in.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING

from .. import codes
from ..errors import Diagnostic, Span, diag
from .info import InfoFile, Node

if TYPE_CHECKING:
    from ..analysis import Analysis, GaitAnalysis
    from ..model import Robot
    from ..timeline import TransitionAnalysis

OCS2_LEGS = ("LF", "RF", "LH", "RH")  # OCS2's contact-flag order; bit i of a mode mask is OCS2_LEGS[i]
ALL_LEGS = (1 << len(OCS2_LEGS)) - 1


def mode_name(mask: int) -> str:
    """OCS2's name of a contact set (bit i = OCS2_LEGS[i] in contact)."""
    if mask == ALL_LEGS:
        return "STANCE"
    if mask == 0:
        return "FLY"
    return "_".join(leg for i, leg in enumerate(OCS2_LEGS) if mask >> i & 1)


def mode_number(mask: int) -> int:
    """OCS2's `ModeNumber` of a contact set: 8·LF + 4·RF + 2·LH + RH."""
    return sum(8 >> i for i in range(len(OCS2_LEGS)) if mask >> i & 1)


MODES: dict[str, int] = {mode_name(m): m for m in range(ALL_LEGS + 1)}  # the 16 names -> contact mask

_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE]([+-]?\d+))?")  # what a C++ stream reads as a double, whole
_MAX_EXPONENT = 400  # beyond a double's range either way
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
ROUND_DECIMALS = 9  # export: times that are not terminating decimals are rounded to nanoseconds


# ----------------------------------------------------------------- import

@dataclass(frozen=True)
class Mode:
    start: Fraction  # phase in [0, 1)
    end: Fraction
    mask: int  # OCS2 legs in contact
    name: str


@dataclass(frozen=True)
class ImportedGait:
    """One OCS2 gait: its exact modes over the cycle and each leg's stance windows."""

    name: str  # the .gait name (the OCS2 name unless that is not a valid .gait name)
    ocs2_name: str
    span: Span  # the gait's block key
    period: Fraction  # seconds: t_n − t_0
    start: Fraction  # t_0, seconds
    modes: tuple[Mode, ...]
    times: tuple[str, ...]  # the switching times as written
    windows: tuple[tuple[tuple[Fraction, Fraction], ...], ...]  # per OCS2 leg: (start, end) phases, end < start wraps
    origin: tuple[str, ...] = ()  # comment lines saying where the gait came from

    def where(self) -> tuple[str, ...]:
        if self.origin:
            return self.origin
        return (f"{self.span.file}:{self.span.line}: OCS2 gait `{self.ocs2_name}`",
                f"  modeSequence   {' '.join(m.name for m in self.modes)}",
                f"  switchingTimes {' '.join(self.times)}")

    def contact_schedule(self) -> list[tuple[Fraction, Fraction, int]]:
        """The modes with equal neighbours joined: (start, end, mask) over [0, 1)."""
        return merge_schedule([(m.start, m.end, m.mask) for m in self.modes])


@dataclass
class Imported:
    gaits: list[ImportedGait] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == "error"]


def merge_schedule(pieces: list[tuple[Fraction, Fraction, int]]) -> list[tuple[Fraction, Fraction, int]]:
    out: list[tuple[Fraction, Fraction, int]] = []
    for a, b, m in pieces:
        if out and out[-1][2] == m and out[-1][1] == a:
            out[-1] = (out[-1][0], b, m)
        else:
            out.append((a, b, m))
    return out


def read_gaits(info: InfoFile, keywords: frozenset[str] = frozenset(), taken: frozenset[str] = frozenset()) -> Imported:
    """Every gait of an OCS2 gait file, read as OCS2's gait command node reads it (`list`,
    then `loadModeSequenceTemplate` per name). `keywords`: words a .gait name cannot be;
    `taken`: names already used in the written file (the robot's)."""
    out = Imported()
    root = info.root
    file = root.key_span.file
    lst = _first(root, "list", "the file", out.diagnostics)
    names = _vector(lst, "list", out.diagnostics) if lst is not None else []
    if not names:
        at = lst.key_span if lst is not None else Span(file, 1, 1, 1, 2)
        bom = lst is None and bool(root.children) and root.children[0].key.startswith("\ufeff")
        out.diagnostics.append(diag(codes.OCS2_NO_LIST, "no gaits: the file has no `list` naming them" if lst is None
                                    else "`list` names no gaits (its first entry must be `[0]`)", at,
                                    "save the file without a byte-order mark: boost reads it as part of the first "
                                    "key" if bom else "add a top-level `list { [0] NAME … }` naming each gait block"))
        return out
    seen: dict[str, Node] = {}
    used: set[str] = set(taken)
    for entry in names:
        ocs2_name = entry.value
        if ocs2_name in seen:
            first = seen[ocs2_name]
            out.diagnostics.append(diag(codes.OCS2_DUPLICATE_INDEX,
                                        f"gait `{ocs2_name}` is listed twice; OCS2 keeps the first "
                                        f"(line {first.key_span.line})", entry.span, "remove this entry"))
            continue
        seen[ocs2_name] = entry
        block = _first(root, ocs2_name, "the file", out.diagnostics) if ocs2_name else None
        if block is None:
            out.diagnostics.append(diag(codes.OCS2_MISSING_GAIT,
                                        f"`list` names gait `{ocs2_name}`, but the file has no block of that name",
                                        entry.span, f"add `{ocs2_name} {{ modeSequence {{ … }} switchingTimes "
                                        "{ … } }`, or remove the entry"))
            continue
        name = _gait_name(ocs2_name, keywords, used)
        used.add(name)
        if name != ocs2_name:
            why = ("a keyword of the .gait language" if ocs2_name in keywords
                   else "the robot's name" if ocs2_name in taken else "not a valid .gait name")
            out.diagnostics.append(diag(codes.IMPORT_RENAMED, f"gait `{ocs2_name}` is written as `{name}`: {why}",
                                        entry.span, "nothing to do; the written gait's comment keeps its OCS2 name"))
        g = _gait(block, name, ocs2_name, out.diagnostics)
        if g is not None:
            out.gaits.append(g)
    return out


def _gait_name(name: str, keywords: frozenset[str], used: set[str]) -> str:
    out = re.sub(r"[^A-Za-z0-9_]", "_", name) or "gait"
    if not out[0].isalpha() and out[0] != "_":
        out = "g_" + out
    if out in keywords or out in used:
        out += "_gait"
    base, k = out, 2
    while out in used:
        out, k = f"{base}_{k}", k + 1
    return out


def _first(parent: Node, key: str, where: str, ds: list[Diagnostic]) -> Node | None:
    """boost's `get_child(key)`: the first child of that name; a warning at every later one."""
    found = parent.all(key)
    for dup in found[1:]:
        ds.append(diag(codes.OCS2_DUPLICATE_INDEX,
                       f"duplicate `{key}` in {where}: OCS2 reads the first (line {found[0].key_span.line}) "
                       "and ignores this one", dup.key_span, "remove or rename the duplicate"))
    return found[0] if found else None


def _vector(node: Node, path: str, ds: list[Diagnostic]) -> list[Node]:
    """`loadStdVector`: entries [0], [1], … up to the first missing index, the first of each."""
    entries: list[Node] = []
    read: set[int] = set()
    while True:
        key = f"[{len(entries)}]"
        found = node.all(key)
        if not found:
            break
        first = found[0]
        for dup in found[1:]:
            ds.append(diag(codes.OCS2_DUPLICATE_INDEX,
                           f"duplicate index {key} in {path}: OCS2 reads the first, `{first.value}` (line "
                           f"{first.key_span.line}), and ignores this `{dup.value}`", dup.key_span,
                           f"renumber the entries from {key} on, or remove this one"))
            read.add(id(dup))
        read.add(id(first))
        entries.append(first)
    missing = f"[{len(entries)}]"
    for c in node.children:
        if id(c) not in read:
            why = (f"OCS2's loader stops at the first missing index, {missing}" if re.fullmatch(r"\[\d+\]", c.key)
                   else "only entries [0], [1], … are read")
            ds.append(diag(codes.OCS2_IGNORED_ENTRY, f"`{c.key}` in {path} is never read: {why}", c.key_span,
                           "number the entries [0], [1], [2], … without gaps"))
    return entries


def parse_time(text: str) -> Fraction | None:
    """A decimal as a C++ stream reads a whole double, exactly; None if it is not one."""
    m = _NUMBER.fullmatch(text)
    if m is None or (m.group(3) is not None and abs(int(m.group(3))) > _MAX_EXPONENT):
        return None
    return Fraction(text[:-1] if text.endswith(".") else text.replace(".e", "e").replace(".E", "E"))


def _gait(block: Node, name: str, ocs2_name: str, ds: list[Diagnostic]) -> ImportedGait | None:
    n_before = len([d for d in ds if d.severity == "error"])
    fields = {}
    for key in ("modeSequence", "switchingTimes"):
        node = _first(block, key, f"gait `{ocs2_name}`", ds)
        entries = _vector(node, f"{ocs2_name}.{key}", ds) if node is not None else []
        if not entries:
            ds.append(diag(codes.OCS2_MISSING_FIELD,
                           f"gait `{ocs2_name}` has no {key}" + (" entries (the first must be `[0]`)" if node else ""),
                           node.key_span if node is not None else block.key_span,
                           f"give `{key} {{ [0] … }}`" + (": n modes" if key == "modeSequence"
                                                          else ": n + 1 times in seconds, from the cycle's start "
                                                          "to its end")))
        fields[key] = (node, entries)
    (_, mode_nodes), (times_node, time_nodes) = fields["modeSequence"], fields["switchingTimes"]
    masks = []
    for e in mode_nodes:
        mask = MODES.get(e.value)
        if mask is None:
            near = [m for m in MODES if set(m.split("_")) == set(e.value.upper().split("_"))]
            hint = (f"write `{near[0]}`" if near else "modes are STANCE, FLY or legs in contact joined by `_` in the "
                    "order LF RF LH RH (LF_RH, RF_LH_RH, …)")
            ds.append(diag(codes.OCS2_UNKNOWN_MODE, f"unknown mode `{e.value}` in {ocs2_name}.modeSequence", e.span,
                           hint, ("OCS2 reads an unknown mode name as FLY, without a warning",)))
        masks.append(mask)
    times: list[Fraction] = []
    for e in time_nodes:
        t = parse_time(e.value)
        if t is None:
            ds.append(diag(codes.OCS2_BAD_TIME, f"switching time `{e.value}` of {ocs2_name} is not a number", e.span,
                           "write a decimal number of seconds, as `0.35`",
                           ("OCS2's loader stops reading switchingTimes at it, without a warning",)))
            return None
        times.append(t)
    if mode_nodes and time_nodes and len(time_nodes) != len(mode_nodes) + 1:
        assert times_node is not None
        ds.append(diag(codes.OCS2_COUNT_MISMATCH,
                       f"gait `{ocs2_name}` has {len(mode_nodes)} modes and {len(time_nodes)} switching times; "
                       f"{len(mode_nodes)} modes need {len(mode_nodes) + 1}", times_node.key_span,
                       "the times are the cycle's start, each switch between modes, and the cycle's end"))
        return None
    for i in range(1, len(times)):
        if times[i] <= times[i - 1]:
            e = time_nodes[i]
            ds.append(diag(codes.OCS2_TIMES_NOT_INCREASING,
                           f"switching time [{i}] = {e.value} of {ocs2_name} is not after [{i - 1}] = "
                           f"{time_nodes[i - 1].value}", e.span, "each mode must last a positive time: make the "
                           "times increase"))
            return None
    if len([d for d in ds if d.severity == "error"]) > n_before or not times:
        return None
    t0, period = times[0], times[-1] - times[0]
    phases = [(t - t0) / period for t in times]
    modes = tuple(Mode(phases[i], phases[i + 1], m, mode_nodes[i].value)
                  for i, m in enumerate(masks) if m is not None)
    windows = tuple(leg_windows(modes, leg) for leg in range(len(OCS2_LEGS)))
    return ImportedGait(name, ocs2_name, block.key_span, period, t0, modes, tuple(e.value for e in time_nodes),
                        windows)


def leg_windows(modes: tuple[Mode, ...], leg: int) -> tuple[tuple[Fraction, Fraction], ...]:
    """A leg's maximal stance windows over the cycle; one crossing the cycle's end has end < start,
    and a leg always in contact has the one window (0, 1)."""
    out: list[list[Fraction]] = []
    for m in modes:
        if m.mask >> leg & 1:
            if out and out[-1][1] == m.start:
                out[-1][1] = m.end
            else:
                out.append([m.start, m.end])
    if len(out) >= 2 and out[0][0] == 0 and out[-1][1] == 1:  # one window across the cycle's end
        first = out.pop(0)
        out[-1][1] = first[1]
    return tuple((a, b) for a, b in out)


def decimal(x: Fraction) -> str | None:
    """x as an exact terminating decimal, or None if it has none."""
    d, k = x.denominator, 0
    while d % 10 == 0:
        d //= 10
        k += 1
    while d % 2 == 0 or d % 5 == 0:
        d //= 2 if d % 2 == 0 else 5
        k += 1
    if d != 1:
        return None
    scaled = abs(x) * 10**k
    assert scaled.denominator == 1
    digits = str(scaled.numerator).rjust(k + 1, "0")
    whole, frac = digits[: len(digits) - k], digits[len(digits) - k:].rstrip("0")
    return ("-" if x < 0 else "") + whole + ("." + frac if frac else "")


def gait_number(x: Fraction) -> str:
    """A phase in .gait syntax: an exact decimal, else `p/q`."""
    return decimal(x) or f"{x.numerator}/{x.denominator}"


OCS2_HEADER = ("OCS2 gait file: list, modeSequence, switchingTimes",
               "Each switching time t gives the exact phase (t - t0) / (tn - t0); the period is tn - t0.",
               "A leg is in stance wherever its mode names it; see docs/bridges.md.")


def gait_source(gaits: list[ImportedGait], info_name: str, robot_name: str, leg_ids: dict[str, str],
                preamble: list[str], header: tuple[str, ...] = OCS2_HEADER,
                legs: tuple[str, ...] = OCS2_LEGS) -> str:
    """`.gait` source for imported gaits on `robot_name`; `leg_ids` maps the format's legs (`legs`,
    the order of `ImportedGait.windows`) to the robot's ids, in the robot's leg order; `preamble`
    is the import line or robot declaration; `header`: what the file was (its first line) and how
    it was read."""
    out = [f"# Imported by gaitc from {info_name} ({header[0]}).", *(f"# {line}" for line in header[1:]), ""]
    out += preamble
    for g in gaits:
        out += ["", *(f"# {line}" for line in g.where()),
                f"gait {g.name} on {robot_name} {{",
                f"    period {decimal(g.period)} s"]
        order = list(leg_ids)  # OCS2 legs in the robot's order
        wins = {leg: g.windows[legs.index(leg)] for leg in order}
        if all(len(w) <= 1 for w in wins.values()):
            offsets = [gait_number(w[0][0]) if w else "0" for w in wins.values()]
            duties = [gait_number(_duty(w[0])) if w else "0" for w in wins.values()]
            out.append(f"    offset {' '.join(offsets)}")
            out.append(f"    duty {duties[0] if len(set(duties)) == 1 else ' '.join(duties)}")
        else:  # a leg with several windows: every leg on its own lines
            for leg in order:
                w, rid = wins[leg], leg_ids[leg]
                if len(w) >= 2:
                    out.append(f"    leg {rid} stance " + ", ".join(f"{gait_number(a)} -> {gait_number(b)}"
                                                                   for a, b in w))
                else:
                    out.append(f"    leg {rid} offset {gait_number(w[0][0]) if w else '0'}")
                    out.append(f"    leg {rid} duty {gait_number(_duty(w[0])) if w else '0'}")
        out.append("}")
    return "\n".join(out) + "\n"


def _duty(window: tuple[Fraction, Fraction]) -> Fraction:
    """The length of one window (end < start wraps); (0, 1) is the whole cycle."""
    a, b = window
    return (b - a) % 1 or Fraction(1)


OCS2_LABELS = {"LF": "left front", "RF": "right front", "LH": "left hind", "RH": "right hind"}


def default_robot(name: str = "quadruped", stack: str = "OCS2", labels: dict[str, str] = OCS2_LABELS) -> list[str]:
    """The robot an import writes without `--robot`: the format's legs (`labels`: id -> label,
    in order), contacts only."""
    return [f"# No --robot was given: a contact-only robot with {stack}'s leg names. Its balance comes from",
            f"# {stack}'s controller, not from a static rule gaitc could check (`valid when always`);",
            "# give your robot (its rule, positions and joints) with --robot.",
            f"robot {name} {{",
            *(f'    leg {leg} "{label}"' for leg, label in labels.items()),
            "    valid when always",
            "}"]


def robot_legs(robot: Robot, legs: tuple[str, ...] = OCS2_LEGS) -> dict[str, str] | None:
    """The format's leg -> the robot's leg id, in the robot's leg order; None unless the robot's
    legs are exactly `legs` (matched without regard to case)."""
    ids = {leg.id.upper(): leg.id for leg in robot.legs}
    if len(robot.legs) != len(legs) or set(ids) != set(legs):
        return None
    return {leg.id.upper(): leg.id for leg in robot.legs}


# ----------------------------------------------------------------- export

@dataclass(frozen=True)
class Block:
    """One exported block: a cyclic gait (switching times) or a transition (event times)."""

    name: str
    kind: str  # "gait" or "transition"
    modes: tuple[str, ...]
    times: tuple[str, ...]  # gait: n + 1 switching times; transition: n − 1 event times
    comment: str
    duration: str | None = None  # transitions


def export_info(gaits: list[GaitAnalysis], transitions: list[TransitionAnalysis],
                sources: list[str]) -> tuple[str, list[Diagnostic]]:
    """gait.info text for gaits and transitions, and the diagnostics of the export: G616 for
    robots whose legs are not OCS2's, G617/G618 for times that are not terminating decimals.
    The text is meaningful only without errors."""
    ds: list[Diagnostic] = []
    blocks: list[Block] = []
    refused: set[str] = set()
    for g in gaits:
        modes = _modes(g, refused, ds)
        if modes is None:
            continue
        period = g.gait.period
        times = _times(g, [iv.start * period for iv in g.stance.intervals] + [period], ds)
        if times is not None:
            blocks.append(Block(g.name, "gait", modes, times, f"gait {g.name} from {g.span.file}:{g.span.line}"))
    for t in transitions:
        modes = _modes(t, refused, ds)
        if modes is None or t.stance is None:
            continue
        times = _times(t, [iv.start for iv in t.stance.intervals[1:]] + [t.duration], ds)
        if times is not None:
            tr = t.transition
            comment = (f"transition {t.name} from {t.span.file}:{t.span.line}: from {tr.source_gait.name} to "
                       f"{tr.target_gait.name}, which runs on after the duration (at period "
                       f"{_shown(tr.target_period)} s)")
            blocks.append(Block(t.name, "transition", modes, times[:-1], comment, times[-1]))
    return _layout(blocks, sources), ds


def _modes(a: Analysis, refused: set[str], ds: list[Diagnostic]) -> tuple[str, ...] | None:
    """OCS2's names of `a`'s stance intervals; None (with G616 once per robot) when its robot's
    legs are not OCS2's, or when it has no stance intervals (a transition whose errors block
    the export anyway)."""
    robot = a.robot
    if robot_legs(robot) is None:
        if robot.name not in refused:
            refused.add(robot.name)
            ds.append(diag(codes.EXPORT_LEGS,
                           f"{a.kind} `{a.name}` is on robot `{robot.name}`, whose legs "
                           f"({' '.join(robot.leg_ids)}) are not OCS2's LF RF LH RH", robot.span,
                           "export quadrupeds with leg ids LF, RF, LH and RH; OCS2's modes name exactly "
                           "those four legs"))
        return None
    if a.stance is None:
        return None
    to_ocs2 = [OCS2_LEGS.index(leg.id.upper()) for leg in robot.legs]
    return tuple(mode_name(sum(1 << j for i, j in enumerate(to_ocs2) if iv.mask >> i & 1))
                 for iv in a.stance.intervals)


def _shown(x: Fraction) -> str:
    return decimal(x) or f"{float(x):.9g}"


def _times(a: Analysis, exact: list[Fraction], ds: list[Diagnostic]) -> tuple[str, ...] | None:
    """Times as decimals: exact when they terminate, else rounded to ROUND_DECIMALS (one G617
    per gait or transition); None, with G618, when rounding makes two of them equal."""
    out, rounded = [], []
    for t in exact:
        s = decimal(t)
        if s is None:
            rounded.append(t)
            s = decimal(Fraction(round(t * 10**ROUND_DECIMALS), 10**ROUND_DECIMALS))
            assert s is not None
        out.append(s if "." in s else s + ".0")
    if rounded:
        ds.append(diag(codes.EXPORT_ROUNDED,
                       f"{len(rounded)} of the {len(exact)} times of {a.kind} `{a.name}` are not terminating "
                       f"decimals (the first: {rounded[0]} s); they are rounded to {ROUND_DECIMALS} decimals", a.span,
                       "choose a period and phases whose times in seconds are terminating decimals for exact times"))
        values = [Fraction(s) for s in out]
        for i in range(1, len(values)):
            if values[i] <= values[i - 1]:
                ds.append(diag(codes.EXPORT_ROUNDING_COLLAPSE,
                               f"times {exact[i - 1]} s and {exact[i]} s of {a.kind} `{a.name}` are both {out[i]} s "
                               f"when rounded to {ROUND_DECIMALS} decimals", a.span,
                               "move the two events at least a nanosecond apart"))
                return None
    return tuple(out)


def _layout(blocks: list[Block], sources: list[str]) -> str:
    gaits = [b for b in blocks if b.kind == "gait"]
    trans = [b for b in blocks if b.kind == "transition"]
    out = ["; OCS2 gait file written by gaitc from " + " ".join(sources),
           "; Gaits: modeSequence (n modes, OCS2's names) and switchingTimes (n + 1 times in seconds, from 0",
           "; to the period), as ocs2_legged_robot's loadModeSequenceTemplate reads them; each gait is named",
           "; in `list`."]
    if trans:
        out += ["; Transitions: mode schedules as loadModeSchedule reads them (the gait receiver's",
                "; eventTimes + modeSequence form): n modes and n - 1 event times in seconds from the",
                "; transition's start; `duration` is where the target gait takes over. They are named in",
                "; `transitions`, not in `list`, which OCS2 loads as cyclic gaits."]
    out += ["", "list", "{"]
    out += [f"  [{i}] {b.name}" for i, b in enumerate(gaits)]
    out += ["}"]
    if trans:
        out += ["", "transitions", "{"]
        out += [f"  [{i}] {b.name}" for i, b in enumerate(trans)]
        out += ["}"]
    for b in (*gaits, *trans):
        out += ["", f"; {b.comment}", b.name, "{", "  modeSequence", "  {"]
        out += [f"    [{i}] {m}" for i, m in enumerate(b.modes)]
        out += ["  }", "  switchingTimes" if b.kind == "gait" else "  eventTimes", "  {"]
        out += [f"    [{i}] {t}" for i, t in enumerate(b.times)]
        out += ["  }"]
        if b.duration is not None:
            out += [f"  duration {b.duration}"]
        out += ["}"]
    return "\n".join(out) + "\n"
