"""Stage 2: syntax trees → the semantic model, collecting every error in every file.

Names are resolved in each file's scope (its own declarations and everything it imports,
transitively) and are unique across the run. Units are checked and converted; vectors are
expanded to one value per leg; per-leg overrides applied. Gait analysis (stance, validity,
joints) is in `gaitdsl.analysis`, transition checking in `gaitdsl.timeline`.

One module per concern: `names` (declarations, references, did-you-mean), `units`,
`rules`, `shapes`, `robot`, `gait`, `transition`; `context` holds what a run shares, and
`driver` checks the declarations in order (robots, shapes, gaits, transitions).
"""

from __future__ import annotations

from .context import Checked, Declared
from .driver import Builder, build
from .robot import MAX_LEGS
from .rules import MAX_RULE_DEPTH
from .units import ANGLE, EXAMPLE_UNIT, FREQUENCY, KINDS, LENGTH, SPEED, TIME, convert

__all__ = ["ANGLE", "EXAMPLE_UNIT", "FREQUENCY", "KINDS", "LENGTH", "MAX_LEGS", "MAX_RULE_DEPTH", "SPEED",
           "TIME", "Builder", "Checked", "Declared", "build", "convert"]
