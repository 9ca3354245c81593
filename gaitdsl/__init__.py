"""gaitc: a declarative gait language and compiler for legged robots.

Stages, one module each: `parse` (text → syntax tree) → `check` (names, units → model)
→ `analysis` (exact stance intervals, validity, joints) → `compile` (checked numpy
tables) → `emit` (json, csv, npz, C, ROS 2 yaml) → `transition` (search) and `plot`.
The plain functions below are the front door; `gaitdsl.cli` is a thin layer over them.
"""

from .api import Result, check, compile_paths, table_of
from .errors import Diagnostic, GaitError
from .parse import parse_text
from .stance import stance_intervals

__version__ = "0.1.0"

__all__ = ["Result", "check", "compile_paths", "table_of", "Diagnostic", "GaitError", "parse_text",
           "stance_intervals", "__version__"]
