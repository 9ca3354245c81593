"""Where the grammar and the bundled gait libraries live.

In a source checkout they are the top-level `grammar/` and `gaits/` folders; in an installed
wheel the build copies them to `gaitdsl/_data/` (see `pyproject.toml`).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

_PKG = Path(__file__).resolve().parent


def _find(name: str) -> Path:
    for candidate in (_PKG / "_data" / name, _PKG.parent / name):
        if candidate.exists():
            return candidate
    raise FileNotFoundError(f"gaitc installation is missing its {name}/ folder")


@lru_cache(maxsize=None)
def grammar_file() -> Path:
    return _find("grammar") / "gait.lark"


@lru_cache(maxsize=None)
def library_root() -> Path:
    return _find("gaits")


def bundled_names() -> list[str]:
    return sorted(p.name for p in library_root().iterdir() if p.is_dir())


def resolve_bundled(at_path: str) -> Path | None:
    """`@rhex` → the library folder, `@rise/tripod_up.gait` → that file; None if unknown."""
    rest = at_path[1:]
    lib, _, sub = rest.partition("/")
    root = library_root() / lib
    if not lib or not root.is_dir():
        return None
    return root / sub if sub else root
