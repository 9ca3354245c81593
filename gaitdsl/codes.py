"""The error registry: every code gaitc can emit, as a named constant with its title,
severity, an example of the mistake and what to do about it, in one place (as mypy's
`errorcodes.py`). `docs/errors.md` is generated from it (`python -m gaitdsl.errors`), and
a test keeps the two in step. Codes are stable once published: add new ones, never
renumber or reuse.

A code is a `str` ("G204") with the registry's fields attached, so a diagnostic's code
compares, serialises and sorts as the plain string it has always been, and call sites
name it: `diag(codes.UNKNOWN_ROBOT, ...)`.

Groups: G1xx syntax and files, G2xx names and imports, G3xx gait semantics, G4xx
transitions, G5xx resource limits, G6xx bridges (import from and export to other
controllers' gait files: `gaitc import`, `gaitc compile -f ocs2`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

Severity = Literal["error", "warning"]


class ErrorCode(str):
    """A registered code: the string itself ("G204"), and its title, severity, example and fix."""

    title: str  # type: ignore[assignment]  # (str.title, the method, is not used on codes)
    severity: Severity
    example: str  # a short bad snippet, shown in docs/errors.md
    fix: str  # what to do, in general; a diagnostic's hint says it for the case at hand

    def __new__(cls, code: str, title: str, severity: Severity, example: str, fix: str) -> ErrorCode:
        self = super().__new__(cls, code)
        self.title, self.severity, self.example, self.fix = title, severity, example, fix
        return self

    def __reduce__(self) -> tuple[Callable[[str], ErrorCode], tuple[str]]:  # pickled as the constant it is
        return (_by_code, (str(self),))

    @property
    def code(self) -> str:
        return str(self)


# ---- G1xx: syntax and files

UNEXPECTED_CHARACTER = ErrorCode(
    'G101', 'unexpected character', 'error',
    'gait g on r { period 0.5 s $ }',
    'Delete the character, or put it in a `#` comment or a quoted label.')
UNEXPECTED_TOKEN = ErrorCode(
    'G102', 'unexpected token', 'error',
    'gait g on r { period 0.5 s offset }',
    'Read the expected words in the message. A keyword glued to letters or digits (`legs`, `leg1`) is one '
    'unknown word: separate or correct it. A shape is `buehler(…)`, `keyframes linear|cubic { … }` or the name '
    'of a `shape NAME = …`.')
UNEXPECTED_EOF = ErrorCode(
    'G103', 'unexpected end of file (an unclosed `{`?)', 'error',
    'robot r { leg 1',
    'Close every `{` with `}`; the hint says where the unclosed block opened.')
NOT_UTF8 = ErrorCode(
    'G104', 'file is not valid UTF-8', 'error',
    '(bytes 0xff 0xfe …)',
    'Save the file as UTF-8 (most editors: *Save with encoding*).')
NUMBER_OUT_OF_RANGE = ErrorCode(
    'G105', 'number is not finite or out of range', 'error',
    'duty 1e999999',
    'Write finite numbers between 1e-100 and 1e15 in magnitude (or 0): a decimal has at most 60 digits, a whole '
    'number (each part of a fraction `p/q`) at most 4000; there is no NaN or infinity.')
UNREADABLE_FILE = ErrorCode(
    'G106', 'file cannot be read', 'error',
    'import "a_folder"',
    "Import a `.gait` file, not a folder; check the file's permissions.")

# ---- G2xx: names and imports

IMPORT_NOT_FOUND = ErrorCode(
    'G201', 'imported file not found', 'error',
    'import "missing.gait"',
    'Fix the path: it is relative to the importing file, or `@lib/…` for a bundled library (the hint lists the '
    "library's files, e.g. `@rhex/rhex.gait`).")
IMPORT_CYCLE = ErrorCode(
    'G202', 'import cycle', 'error',
    'import "a.gait"  # inside a.gait\'s own import chain',
    'Remove one import of the cycle; move what both files need into a third file.')
DUPLICATE_NAME = ErrorCode(
    'G203', 'duplicate name', 'error',
    'gait walk on r {…}\ngait walk on r {…}',
    'Rename one of the two declarations; names are unique across everything loaded in a run.')
UNKNOWN_ROBOT = ErrorCode(
    'G204', 'unknown robot', 'error',
    'gait walk on rhx {…}',
    'Declare the robot, fix its spelling, or import the file that declares it (the hint gives the import line '
    'when a loaded file, a file next to this one or a bundled library declares it).')
UNKNOWN_LEG = ErrorCode(
    'G205', 'unknown leg', 'error',
    'leg 7 duty 0.5   # robot has legs 1–6',
    'Use a leg id the robot declares, written exactly as declared (`01` is not `1`).')
UNKNOWN_GROUP = ErrorCode(
    'G206', 'unknown group', 'error',
    'valid when stance(lft) >= 1',
    'Declare the group in the robot: `group NAME = LEG …`.')
UNKNOWN_SHAPE = ErrorCode(
    'G207', 'unknown shape', 'error',
    'shape hip = walk_clok',
    'Declare the shape (`shape NAME = …`) or import its file; a shape cannot refer to itself.')
UNKNOWN_GAIT = ErrorCode(
    'G208', 'unknown gait', 'error',
    'from tripd at 0',
    'Declare the gait, fix its spelling, or import its file.')
UNKNOWN_JOINT = ErrorCode(
    'G209', 'unknown joint', 'error',
    'shape knee = buehler(…)   # robot has only `hip`',
    'Shape only the joints the robot declares, or add `joint NAME rotary|limited(…)`.')
DUPLICATE_ROBOT_PART = ErrorCode(
    'G210', 'duplicate leg, joint or group in a robot', 'error',
    'leg 1\nleg 1',
    'Give each leg, joint and group one declaration, and list a leg once per group.')
KEYWORD_AS_NAME = ErrorCode(
    'G211', 'a keyword cannot be a name', 'error',
    'gait stance on r {…}',
    'Choose a name that is not a keyword, e.g. `stance_1`.')
UNKNOWN_LIBRARY = ErrorCode(
    'G212', 'unknown bundled library', 'error',
    'import "@rhx/rhex.gait"',
    'Use a bundled library that exists (the hint lists them), or a relative path.')

# ---- G3xx: gait semantics

WRONG_VALUE_COUNT = ErrorCode(
    'G301', 'wrong number of values', 'error',
    'offset 0 0.5 0   # robot has 6 legs',
    'Give one value for all legs, or exactly one per leg in leg order.')
MISSING_UNIT = ErrorCode(
    'G302', 'missing unit', 'error',
    'period 0.5',
    'Add a unit: times `s ms`, frequencies `Hz`, lengths `m cm mm`, angles `deg rad`, speeds `rad/s deg/s`.')
WRONG_UNIT = ErrorCode(
    'G303', 'unit of the wrong kind', 'error',
    'period 0.5 m',
    'Use a unit of the kind the setting needs (the hint lists them).')
UNEXPECTED_UNIT = ErrorCode(
    'G304', 'unit on a unitless value', 'error',
    'duty 0.5 s',
    'Drop the unit: phases, duty factors and stance counts are plain numbers.')
DUTY_OUT_OF_RANGE = ErrorCode(
    'G305', 'duty factor outside [0, 1]', 'error',
    'duty 1.2',
    'Keep every duty factor in [0, 1].')
SET_TWICE = ErrorCode(
    'G306', 'set twice', 'error',
    'duty 0.5\nduty 0.6',
    'Remove one of the two settings (a `leg ID …` override may change one leg once).')
MISSING_SETTING = ErrorCode(
    'G307', 'missing setting', 'error',
    'gait g on r { offset 0 }   # no duty, no period',
    'Add the missing setting: every gait needs a period (or frequency), offsets, duties, and a shape for every '
    'joint (the hint gives one the joint accepts: keyframes on a limited joint); a robot needs a leg.')
SHAPE_NOT_USABLE = ErrorCode(
    'G308', 'shape not usable here', 'error',
    'shape wing = buehler(…)   # on a limited joint',
    'Use `buehler` only on a rotary joint with 0 < duty < 1; otherwise use keyframes.')
BAD_KEYFRAMES = ErrorCode(
    'G309', 'bad keyframes', 'error',
    'keyframes linear { stance 1.5: 0 deg }',
    'Keep keyframe positions in [0, 1], increasing, and make stance and flight meet.')
JOINT_TOO_FAST = ErrorCode(
    'G310', 'joint exceeds its max speed', 'warning',
    'period 0.05 s   # hip needs 120 rad/s',
    'Slow the gait down (the hint gives the shortest period that fits) or reduce the sweep.')
JOINT_OUT_OF_RANGE = ErrorCode(
    'G311', 'limited joint leaves its range', 'error',
    'keyframes linear { stance 0: 90 deg }   # limited(-45 deg, 45 deg)',
    "Keep every keyframe angle inside the joint's `limited(LO, HI)` (when a number is in range in the other "
    'unit, the hint says so: `20 rad` for `20 deg`); cubic keyframes can also overshoot between keyframes that '
    'are in range: add keyframes or use linear.')
MARGIN_NEEDS_POSITIONS = ErrorCode(
    'G312', 'margin rule needs foot positions', 'error',
    'valid when margin >= 0.02 m   # legs lack `at`',
    'Give every leg a position `at (x, y) m`, or do not use `margin`.')
NON_POSITIVE_PERIOD = ErrorCode(
    'G313', 'non-positive period or frequency', 'error',
    'period 0 s',
    'Make the period or frequency positive.')
BAD_SHAPE_PARAMETER = ErrorCode(
    'G314', 'bad shape parameter', 'error',
    'buehler(sweep 40 deg, centre 0 deg)',
    'Use `buehler(sweep S, center C)` with 0 < S < 360 deg; limits must increase; speeds be positive.')
BAD_RULE = ErrorCode(
    'G315', 'bad rule', 'error',
    'valid when stance >= 2.5',
    'Compare stance counts with whole numbers ≥ 0.')
DIVISION_BY_ZERO = ErrorCode(
    'G316', 'division by zero', 'error',
    'offset 1/0',
    'Do not divide by zero in a fraction.')
GAIT_INVALID = ErrorCode(
    'G320', 'gait is invalid', 'error',
    'valid when stance >= 4   # tripod has 3 legs down',
    'Change offsets or duty factors (the message names the interval and legs), or the rule; `compile '
    '--allow-invalid` writes the tables anyway.')
GROUND_SPEED_MISMATCH = ErrorCode(
    'G330', 'legs push at different ground speeds', 'warning',
    'stride 0.2 m\nduty 0.5 0.6 0.5 0.6 0.5 0.6',
    "Make each leg's stride proportional to its duty factor (γ = τ f / δ).")
NEVER_TOUCHES_GROUND = ErrorCode(
    'G331', 'gait never touches the ground', 'warning',
    'duty 0',
    'Give some leg a positive duty factor, unless the gait is meant to be airborne.')

WINDOW_OUT_OF_RANGE = ErrorCode(
    'G340', 'stance window outside the cycle', 'error',
    'leg LF stance 0.8 -> 1.2',
    'Write each window `A -> B` with phases 0 ≤ A < 1 and 0 ≤ B ≤ 1 (a window with B < A wraps past the end of '
    'the cycle: `0.8 -> 0.2`).')
EMPTY_WINDOW = ErrorCode(
    'G341', 'empty stance window', 'error',
    'leg LF stance 0.3 -> 0.3',
    'Give the window a positive length, or remove it; a leg that never lifts is `stance 0 -> 1`.')
WINDOWS_OVERLAP = ErrorCode(
    'G342', 'stance windows overlap', 'error',
    'leg LF stance 0 -> 0.4, 0.3 -> 0.6',
    "Make the leg's windows disjoint: the message names the two that share phases.")
WINDOWS_TOUCH = ErrorCode(
    'G343', 'stance windows touch', 'error',
    'leg LF stance 0 -> 0.2, 0.2 -> 0.5',
    'Two windows that meet are one stance: merge them into one window (`0 -> 0.5`), or leave a flight between.')
WINDOWS_WITH_OFFSET_DUTY = ErrorCode(
    'G344', 'stance windows and offset/duty for one leg', 'error',
    'leg LF stance 0 -> 0.2, 0.5 -> 0.7\nleg LF duty 0.5',
    "Give a leg either its stance windows or its offset and duty, not both; a one-value `offset`/`duty` line "
    "for all legs applies only to the legs without windows.")
WINDOWED_TRANSITION = ErrorCode(
    'G345', 'transitions of gaits with several stance windows per leg (no longer emitted: they are supported)',
    'error',
    'transition t on r { from skipping at 0 … }   # skipping has a leg with 2 windows',
    'Nothing to do: transitions take every window end as a liftoff and every window start as a touchdown '
    '(docs/language.md §8). The code stays registered because codes are never removed.')
UNKNOWN_SIM_ENTRY = ErrorCode(
    'G350', 'unknown entry in a sim block', 'error',
    'sim { thigh width 0.05 m }',
    'Write one of the entries docs/language.md lists under "The sim block": `body mass`, `hip mass`, '
    '`thigh length|mass|pitch`, `shank length|mass`, `foot radius|friction`, `knees inward|outward|backward|forward`.')
SIM_VALUE_MISSING = ErrorCode(
    'G351', 'sim entry needs a value, or takes none', 'error',
    'sim { thigh length }',
    'Give a number with its unit (`thigh length 0.285 m`, `body mass 19.2 kg`); `knees …` takes no number.')
SIM_VALUE_OUT_OF_RANGE = ErrorCode(
    'G352', 'sim value out of range', 'error',
    'sim { body mass 0 kg }',
    'Masses and lengths are positive (a hip mass may be 0), friction is in (0, 10], a thigh pitch within ±90°.')
SIM_GEOMETRY_INCONSISTENT = ErrorCode(
    'G353', 'sim geometry does not fit together', 'error',
    'sim { shank length 0.03 m  foot radius 0.05 m }',
    "Make the foot's radius smaller than half the shank's length.")

# ---- G36x: gait families (docs/families.md)

NOT_AFFINE = ErrorCode(
    'G360', 'a family value is not affine in its parameters', 'error',
    'duty 0.5 + 0.1 turn turn',
    'Write each value as `a + b p + c q`: terms that are numbers, parameters, or a number times one parameter, '
    'joined by + and -.')
AFFINE_IN_LIST = ErrorCode(
    'G361', 'an affine value in a value list without parentheses', 'error',
    'offset 0 0.5 + 0.1 k 0',
    'In a value list, write each affine item in parentheses: `offset 0 (0.5 + 0.1 k) 0`.')
AFFINE_UNITS = ErrorCode(
    'G362', 'the terms of an affine value have different units', 'error',
    'sweep 40 deg + 10 rad turn',
    'Write one unit after every term (`40 deg + 10 deg turn`) or once at the end (`40 + 10 turn deg`).')
UNKNOWN_PARAMETER = ErrorCode(
    'G363', 'unknown family parameter', 'error',
    'family f(turn in [-1, 1]) on r { duty 0.5 + 0.1 trun }',
    "Use a parameter declared in the family's head, or declare it there: `family f(turn in [-1, 1], k in [0, 1])`.")
BAD_PARAMETER = ErrorCode(
    'G364', "a family's parameter is declared wrongly", 'error',
    'family f(turn in [1, -1]) on r { … }',
    'Give each parameter once, with a range `[lo, hi]` where lo ≤ hi.')
BAD_MEMBER = ErrorCode(
    'G365', "a member's parameter values do not fit its family", 'error',
    'gait left = climb(turn = -2)   # turn in [-1, 1]',
    "Give every parameter of the family exactly once, with a value inside its range.")
FAMILY_INVALID = ErrorCode(
    'G366', 'a family is invalid over part of its parameter range', 'error',
    'family f(k in [0, 1]) on r { … }   # stance drops to 2 for k > 0.8',
    "Narrow the parameter's range to the valid set the message gives, or change the values so the rule holds "
    "for every member.")
UNKNOWN_FAMILY = ErrorCode(
    'G367', 'unknown family', 'error',
    'gait left = clim(turn = -1)',
    'Name a family declared in this file or in one it imports.')
FAMILY_TOO_BIG = ErrorCode(
    'G368', "a family's parameter range has too many cells to decide its validity", 'error',
    'family f(k in [0, 1]) on r { offset 0 (0.5 + 20000 k) … }',
    "Narrow the parameters' ranges, or fix some of the parameters: gaitc checks one member per cell of the "
    "range where the events keep their order, and stops past 10,000 breakpoints (one parameter) or 20,000 "
    "members (several).")
FAMILY_JOINT_BOUND = ErrorCode(
    'G369', "a joint's speed over a family's range is not proven within its max speed", 'warning',
    'family f(k in [0, 1]) on r { … shape crank = keyframes cubic { … stance 1: 40 deg + 20 deg k … } }',
    "gaitc finds the exact top speed over the range for buehler() clocks and linear keyframes on legs with one "
    "stance window; with cubic keyframes or several windows it checks only the members at the breakpoints. Use "
    "linear keyframes or buehler(), or check the members you use one by one.")

# ---- G4xx: transitions

NOT_A_LIFTOFF = ErrorCode(
    'G401', 'not a liftoff instant of the source gait', 'error',
    'leg 1 flight 0.2 s -> 0.5 s',
    'Lift each leg off at one of its liftoff instants in the source gait (t ≥ 0).')
NOT_A_TOUCHDOWN = ErrorCode(
    'G402', 'not a touchdown instant of the target gait', 'error',
    'leg 1 flight 0.33 s -> 0.5 s',
    'Touch each leg down at one of its touchdown instants in the target gait.')
SWITCH_COUNT = ErrorCode(
    'G403', 'a leg must switch exactly once', 'error',
    '(leg 3 has no `flight` or `pause` line)',
    'Write exactly one `flight` or `pause` line for every leg.')
PAUSE_FORBIDDEN = ErrorCode(
    'G404', 'stance pauses are forbidden on this robot', 'error',
    'leg 1 pause 0.1 s -> 0.3 s   # robot: stance pause forbidden',
    'Use `flight`, or declare `stance pause allowed` in the robot.')
PAUSE_DOES_NOT_JOIN = ErrorCode(
    'G405', 'pause does not join the two gaits', 'error',
    'leg 1 pause 0.1 s -> 0.3 s   # leg in flight at 0.1 s',
    "A pause must start in the source gait's stance and end in the target's, at the same angle.")
END_BEFORE_LAST_SWITCH = ErrorCode(
    'G406', 'end is before the last switch', 'error',
    'end 0.5 s   # leg 4 touches down at 1.32 s',
    'Set `end` at or after the last switch.')
TRANSITION_INVALID = ErrorCode(
    'G407', 'transition is invalid', 'error',
    '(stance count drops to 2 at 0.40 s)',
    'Change the switch times so the rule holds at every instant (the message gives the first failure).')
DIFFERENT_ROBOTS = ErrorCode(
    'G408', 'gaits are on different robots', 'error',
    'transition t on rhex { from rise_tripod at 0 … }',
    'Transition between two gaits of the same robot.')
FLIGHT_TOO_FAST = ErrorCode(
    'G409', "retimed flight exceeds a joint's max speed", 'error',
    'leg 1 flight 0.33 s -> 0.34 s',
    "Give the retimed flight more time, or raise the joint's `max speed`.")
TOUCHDOWN_BEFORE_LIFTOFF = ErrorCode(
    'G410', 'touchdown before liftoff', 'error',
    'leg 1 flight 0.5 s -> 0.3 s',
    'Write the liftoff time before the touchdown time.')
MISSING_TRANSITION_SETTING = ErrorCode(
    'G411', 'missing transition setting', 'error',
    '(no `from`, `to` or `end` line)',
    'Add the missing `from`, `to`, `target period` or `end` line.')
NO_TRANSITION = ErrorCode(
    'G412', 'no valid transition exists', 'error',
    'gaitc transition walk.gait impossible.gait',
    'Relax the rule, allow stance pauses, or choose other gaits; the message names the blocking constraint.')
TARGET_TOO_FAST = ErrorCode(
    'G413', 'target gait too fast for a joint at its target period', 'warning',
    "target period 0.3 s   # the stair gait's flights then need 102 rad/s",
    'Give a longer `target period` (gaitc transition caps ground-speed matching at the fastest period the '
    'joints allow).')
FLIGHT_TOO_SHORT = ErrorCode(
    'G414', 'flight too short for the leg, or a joint jump', 'error',
    'leg LF flight 0.5 s -> 0.52 s   # LF stands in the source gait; the target swings it for 0.3 s',
    "Give the flight at least its floor (docs/language.md §8.1): the leg's nominal flight in the gait that has "
    "one, and the joints' speed minimum; start and end it where the joint angles meet.")

# ---- G5xx: resource limits

FILE_TOO_LARGE = ErrorCode(
    'G501', 'file too large', 'error',
    '(a file over the size limit)',
    'Split the file; gait files are small.')
TOO_MANY_LEGS = ErrorCode(
    'G502', 'too many legs', 'error',
    '(a robot with more legs than the limit)',
    'Use at most 64 legs per robot.')
IMPORTS_TOO_DEEP = ErrorCode(
    'G503', 'imports nested too deeply', 'error',
    '(an import chain deeper than the limit)',
    'Import what you need directly rather than through a chain of more than 64 files.')
NESTING_TOO_DEEP = ErrorCode(
    'G504', 'nesting too deep', 'error',
    'valid when not not not … stance >= 3',
    'Flatten the rule: `not not R` is R; long `and`/`or` chains are fine, deep nesting is not.')
TRANSITION_TOO_LONG = ErrorCode(
    'G505', 'transition spans too many gait cycles', 'error',
    'end 1e12 s',
    'A transition lasts a few cycles of its gaits; check the units and magnitude of its times.')


# ---- G6xx: bridges (import/export)

INFO_SYNTAX = ErrorCode(
    'G601', 'malformed INFO file', 'error',
    'trot\n{\n  [0] "LF_RH\n}',
    'Fix the line as the message says: INFO files (boost property_tree) are `KEY [VALUE]` lines, `{` and `}` '
    'around children, `;` comments and quoted strings closed on their line.')
INFO_UNCLOSED = ErrorCode(
    'G602', 'unclosed `{` in an INFO file', 'error',
    'trot\n{\n  modeSequence { [0] LF_RH }',
    'Close the block with `}`. A `}` glued to a word (`LF_RH}`) is part of the word in INFO files, as in '
    'boost: put a space before it.')
INFO_UNREADABLE = ErrorCode(
    'G603', 'INFO file cannot be read', 'error',
    '#include "missing.info"',
    'Give a readable UTF-8 file; an `#include` path is relative to the including file.')
OCS2_NO_LIST = ErrorCode(
    'G604', 'no gait list in an OCS2 gait file', 'error',
    '(a gait.info without `list { [0] trot }`)',
    'Name the gaits in a top-level `list { [0] NAME … }`, as OCS2\'s gait command node reads them.')
OCS2_MISSING_GAIT = ErrorCode(
    'G605', 'a listed gait has no block', 'error',
    'list { [0] trot }   ; and no `trot { … }`',
    'Add the gait\'s block (`NAME { modeSequence { … } switchingTimes { … } }`) or remove it from `list`.')
OCS2_MISSING_FIELD = ErrorCode(
    'G606', 'a gait block lacks modeSequence or switchingTimes', 'error',
    'trot { modeSequence { [0] LF_RH [1] RF_LH } }',
    'Give both: `modeSequence { [0] MODE … }` (n modes) and `switchingTimes { [0] 0.0 … }` (n + 1 times), '
    'indices from [0].')
OCS2_COUNT_MISMATCH = ErrorCode(
    'G607', 'switchingTimes is not one longer than modeSequence', 'error',
    'modeSequence { [0] LF_RH [1] RF_LH }  switchingTimes { [0] 0.0 [1] 0.35 }',
    'n modes need n + 1 switching times: the first is the cycle\'s start, the last its end.')
OCS2_UNKNOWN_MODE = ErrorCode(
    'G608', 'unknown OCS2 mode name', 'error',
    '[0] LF_RF_LH_RH',
    'Use one of OCS2\'s 16 names: STANCE, FLY, or the legs in contact joined by `_` in the order LF RF LH RH '
    '(LF_RH, RF_LH_RH, …). OCS2 itself reads an unknown name as FLY without a word.')
OCS2_BAD_TIME = ErrorCode(
    'G609', 'a switching time is not a number', 'error',
    '[1] 0.35s',
    'Write a plain decimal number of seconds (`0.35`). OCS2\'s loader stops reading the list at a value it '
    'cannot convert, silently.')
OCS2_TIMES_NOT_INCREASING = ErrorCode(
    'G610', 'switching times do not increase', 'error',
    'switchingTimes { [0] 0.0 [1] 0.4 [2] 0.3 }',
    'Each switching time must be greater than the one before: every mode lasts a positive time.')
OCS2_DUPLICATE_INDEX = ErrorCode(
    'G611', 'duplicate key: the first one is used', 'warning',
    'modeSequence { [0] LF_RH [1] FLY [1] RF_LH }',
    'Remove or renumber the duplicate. OCS2 (boost `get`) reads the first entry of a key and never the others; '
    'gaitc does the same.')
OCS2_IGNORED_ENTRY = ErrorCode(
    'G612', 'an entry OCS2 never reads', 'warning',
    'modeSequence { [0] LF_RH [2] RF_LH }',
    'Number the entries [0], [1], [2], … without gaps: OCS2\'s loader stops at the first missing index and '
    'ignores the rest.')
IMPORT_RENAMED = ErrorCode(
    'G613', 'an imported name is not a valid .gait name: renamed', 'warning',
    'list { [0] stance }',
    'Nothing to do: the gait is written under the new name the message gives (a keyword or a character the '
    '.gait language does not allow in names); its comment keeps the original.')
IMPORT_ROBOT = ErrorCode(
    'G614', "the --robot file has no robot with the imported file's legs", 'error',
    'robot quad { leg fl leg fr leg hl leg hr }   (gaitc import ocs2 … --robot)',
    'Declare one robot whose legs are exactly those the format names (any order, any case): LF RF LH RH for '
    'OCS2 and CHAMP, AR BR CR CL BL AL for Syropod.')
IMPORT_ROBOT_JOINTS = ErrorCode(
    'G615', 'the --robot robot declares joints, which an OCS2 gait file has no trajectories for', 'error',
    'robot quad { leg LF leg RF leg LH leg RH joint hip rotary }',
    'Import onto a robot without joints (a contact-only robot), then add `shape` lines to the written gaits '
    'and switch them to the full robot.')
EXPORT_LEGS = ErrorCode(
    'G616', 'legs do not map to OCS2\'s LF RF LH RH', 'error',
    'robot hexapod { leg 1 … leg 6 }   (gaitc compile -f ocs2)',
    'Export quadrupeds whose leg ids are LF, RF, LH and RH (any order, any case); OCS2\'s modes name exactly '
    'those four legs.')
EXPORT_ROUNDED = ErrorCode(
    'G617', 'switching times rounded to 9 decimals', 'warning',
    'period 1 s  offset 0 1/3 …   (gaitc compile -f ocs2)',
    'Nothing to do if nanoseconds are fine. For exact times, choose a period and phases whose times in '
    'seconds are terminating decimals (period 0.9 s with thirds gives 0.3 s).')
EXPORT_ROUNDING_COLLAPSE = ErrorCode(
    'G618', 'two switching times become equal when rounded', 'error',
    '(two contact changes less than a nanosecond apart)',
    'Move the two events at least a nanosecond apart, or make them exact decimals.')

CHAMP_SYNTAX = ErrorCode(
    'G619', 'not a `KEY: VALUE` line in CHAMP gait parameters', 'error',
    'stance_duration 0.25',
    'Write flat `key: value` lines, as CHAMP\'s `gait.yaml` does (`stance_duration: 0.25`).')
CHAMP_STANCE_DURATION = ErrorCode(
    'G620', 'CHAMP gait parameters lack a positive stance_duration', 'error',
    'stance_duration: -0.1',
    'Give `stance_duration: SECONDS`, a positive decimal: the gait is a trot of period stance_duration + 0.25 s.')
CHAMP_DUPLICATE_KEY = ErrorCode(
    'G621', 'a key is set twice: the last one counts', 'warning',
    'stance_duration: 0.25\nstance_duration: 0.3',
    'Remove one: ROS loads parameter files with a YAML loader that keeps the last value of a key.')

SYROPOD_SYNTAX = ErrorCode(
    'G622', 'not a `KEY: VALUE` or `KEY:` line in Syropod gait parameters', 'error',
    'wave_gait stance_phase 10',
    'Write nested `key:` blocks of `key: value` lines indented with spaces, and flow mappings on one line '
    '(`offset_multiplier: {AR: 2, BR: 3, …}`), as Syropod\'s `gait.yaml` does.')
SYROPOD_PARAMETER = ErrorCode(
    'G623', 'a Syropod gait parameter is missing or wrong', 'error',
    'stance_phase: -2',
    'Give each gait `stance_phase` and `swing_phase` (positive whole numbers), `phase_offset` (≥ 0) and '
    '`offset_multiplier` with a whole number for each of AR BR CR CL BL AL.')


CODES: dict[str, ErrorCode] = {str(c): c for c in globals().copy().values() if isinstance(c, ErrorCode)}


def _by_code(code: str) -> ErrorCode:
    return CODES[code]
