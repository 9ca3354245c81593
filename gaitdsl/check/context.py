"""What one run of the checker shares: the program, its diagnostics, the declarations, and
the model built so far."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from .. import ast
from ..errors import Collector, Span
from ..loader import Program
from ..model import Family, Gait, Robot, Shape, Transition


@dataclass
class Declared:
    """Where each name was declared (for duplicates and scoping)."""

    kind: str
    file: str  # loader key
    span: Span


@dataclass
class Checked:
    """The model of a run: every declaration that checked, keyed by name."""

    program: Program
    robots: dict[str, Robot] = field(default_factory=dict)
    shapes: dict[str, Shape] = field(default_factory=dict)
    gaits: dict[str, Gait] = field(default_factory=dict)
    transitions: dict[str, Transition] = field(default_factory=dict)
    families: dict[str, Family] = field(default_factory=dict)
    origin: dict[str, str] = field(default_factory=dict)  # name -> loader key of its file
    failed: set[str] = field(default_factory=set)  # declared names whose model failed

    @property
    def diagnostics(self) -> Collector:
        return self.program.diagnostics

    def declared_in(self, key: str) -> list[str]:
        """Names declared in one file, in source order."""
        lf = self.program.files[key]
        return [d.name.text for d in (lf.module.decls if lf.module else ())]


@dataclass(frozen=True)
class WrittenKeyframes:
    """A keyframe shape and the source it was built from, for G311 hints. The shape is kept
    so that its id, the key it is found by, is not reused."""

    shape: Shape
    source: ast.Keyframes


@dataclass
class Context:
    """The state of one run of the checker."""

    program: Program
    out: Checked = field(init=False)
    declared: dict[str, Declared] = field(default_factory=dict)
    decl_nodes: dict[str, ast.Decl] = field(default_factory=dict)
    keyframes_written: dict[int, WrittenKeyframes] = field(default_factory=dict)
    # folder -> robots declared by the .gait files in it (G204 hints), read once per folder
    robots_near: dict[Path, dict[str, Path]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.out = Checked(self.program)

    @property
    def col(self) -> Collector:
        return self.program.diagnostics

    def display(self, key: str) -> str:
        """How the file with loader key `key` is shown in diagnostics and the model."""
        return self.program.files[key].display

    def visible(self, name: str, key: str) -> bool:
        """Whether the declaration `name` is in scope in file `key`."""
        return self.out.origin[name] in self.program.visible(key)
