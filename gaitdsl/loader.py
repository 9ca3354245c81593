"""Files and imports: which `.gait` files a run reads, each parsed once.

Paths beginning with `@` name bundled libraries (`@rhex`, `@rise/tripod_up.gait`), on the
command line and in `import`. A file is shown in diagnostics and reports by the path the
user gave (or the `@…` path), and identified internally by its resolved path, so a file
imported from several places is loaded once.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

from . import ast, codes
from .errors import Collector, GaitError, Span, UsageError  # noqa: F401  (UsageError: also imported from here)
from .parse import parse_text
from .resources import bundled_names, library_root, resolve_bundled

MAX_FILE_BYTES = 1024 * 1024  # 1 MiB: ~150k tokens, parsed in about 10 s; gait files are a few kB
MAX_IMPORT_DEPTH = 64


@dataclass
class LoadedFile:
    key: str  # resolved path
    display: str  # as shown to the user
    text: str
    module: ast.Module | None  # None when it failed to parse
    imports: list[str] = field(default_factory=list)  # keys, in import order


@dataclass
class Program:
    files: dict[str, LoadedFile] = field(default_factory=dict)
    roots: list[str] = field(default_factory=list)  # keys of the files the user named
    diagnostics: Collector = field(default_factory=Collector)

    @property
    def sources(self) -> dict[str, str]:
        return {f.display: f.text for f in self.files.values()}

    def visible(self, key: str) -> list[str]:
        """The file itself and everything it imports, transitively (its scope)."""
        cache = self.__dict__.setdefault("_visible_cache", {})
        if key not in cache:
            cache[key] = self._visible(key)
        return cache[key]

    def _visible(self, key: str) -> list[str]:
        seen: list[str] = []
        stack = [key]
        while stack:
            k = stack.pop()
            if k in seen or k not in self.files:
                continue
            seen.append(k)
            stack.extend(reversed(self.files[k].imports))
        return seen

    def order(self) -> list[str]:
        """All loaded files, imports before importers (deterministic)."""
        out: list[str] = []
        done: set[str] = set()

        def visit(k: str, active: set[str]) -> None:
            if k in done or k in active or k not in self.files:
                return
            active.add(k)
            for dep in self.files[k].imports:
                visit(dep, active)
            active.discard(k)
            done.add(k)
            out.append(k)

        for k in self.roots:
            visit(k, set())
        for k in sorted(self.files):
            visit(k, set())
        return out


def _display_bundled(path: Path) -> str | None:
    try:
        rel = path.resolve().relative_to(library_root().resolve())
    except ValueError:
        return None
    return "@" + rel.as_posix()


def expand_paths(paths: list[str], unsaved: Mapping[str, str] | None = None) -> list[tuple[Path, str]]:
    """Command-line PATHs → (file, display) pairs; raises UsageError for a bad path. A path
    whose resolved form is a key of `unsaved` is a file even if it is not on disk yet."""
    out: list[tuple[Path, str]] = []
    for p in paths:
        if p.startswith("@"):
            real = resolve_bundled(p)
            if real is None or not real.exists():
                raise UsageError(f"no bundled library or file {p!r} (bundled: "
                                 + ", ".join("@" + n for n in bundled_names()) + ")")
            base_display = p.rstrip("/")
        else:
            real = Path(p)
            if not real.exists() and not (unsaved and str(real.resolve()) in unsaved):
                raise UsageError(f"no such file or folder: {p}")
            base_display = p
        if real.is_dir():
            files = sorted(f for f in real.rglob("*.gait") if f.is_file())
            if not files:
                raise UsageError(f"no .gait files under {p}")
            for f in files:
                rel = f.relative_to(real).as_posix()
                out.append((f, base_display.rstrip("/") + "/" + rel))
        else:
            out.append((real, base_display))
    return out


class _Reading(NamedTuple):
    """How files are read: texts not saved yet (an editor's buffers), and the parse function."""

    unsaved: Mapping[str, str]
    parse: Callable[[str, str], ast.Module]


def load(paths: list[str], *, unsaved: Mapping[str, str] | None = None,
         parse: Callable[[str, str], ast.Module] = parse_text) -> Program:
    """Read and parse the named files and all they import. Never raises for source errors:
    they are collected in `program.diagnostics`.

    For the language server: `unsaved` maps resolved paths to texts read instead of the
    disk (an editor's buffers), and `parse(text, display)` may be a memoised `parse_text`."""
    prog = Program()
    reading = _Reading(unsaved or {}, parse)
    for path, display in expand_paths(paths, reading.unsaved):
        key = _load_file(prog, path, display, [], None, reading)
        if key is not None and key not in prog.roots:
            prog.roots.append(key)
    return prog


def _read(path: Path, display: str, where: Span | None, col: Collector) -> str | None:
    # A file named on the command line has no import to point at: point at the file itself.
    where = where or Span(display, 1, 1, 1, 1)
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            col.add(codes.FILE_TOO_LARGE, f"{display} is {size} bytes; the limit is {MAX_FILE_BYTES}", where,
                    "split the file; gait files are small")
            return None
        data = path.read_bytes()
    except IsADirectoryError:
        hint = ("import one file of the folder, e.g. `import \"" + display.rstrip("/").rsplit("/", 1)[-1]
                + "/NAME.gait\"`")
        if display.startswith("@") and "/" not in display.strip("/"):
            files = _library_files(display.strip("/")[1:])
            if files:
                hint = (f"import one file of the library, e.g. `import \"{files[0]}\"` ({display} has "
                        + ", ".join(f[len(display.strip('/')) + 1:] for f in files[:12])
                        + (" …" if len(files) > 12 else "") + ")")
        col.add(codes.UNREADABLE_FILE, f"{display} is a folder, not a .gait file", where, hint)
        return None
    except OSError as e:
        col.add(codes.UNREADABLE_FILE, f"cannot read {display}: {e.strerror}", where, "check the file's permissions")
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        before = data[: e.start].decode("utf-8", "replace")
        line = before.count("\n") + 1
        column = len(before) - (before.rfind("\n") + 1) + 1
        col.add(codes.NOT_UTF8, f"{display} is not valid UTF-8 (byte 0x{data[e.start]:02x})",
                Span(display, line, column, line, column + 1), "save the file as UTF-8")
        return None


def _load_file(prog: Program, path: Path, display: str, stack: list[str], where: Span | None,
               reading: _Reading) -> str | None:
    try:
        key = str(path.resolve())
    except (OSError, RuntimeError, ValueError) as e:  # a name too long, a symlink loop, a NUL byte
        prog.diagnostics.add(codes.UNREADABLE_FILE, f"cannot read {display}: {getattr(e, 'strerror', None) or e}",
                             where or Span(display, 1, 1, 1, 1), "check the path")
        return None
    if key in prog.files:
        return key
    if len(stack) >= MAX_IMPORT_DEPTH:
        prog.diagnostics.add(codes.IMPORTS_TOO_DEEP, f"imports nested deeper than {MAX_IMPORT_DEPTH} files", where,
                             "import the files you need directly instead of through a long chain")
        return None
    text = reading.unsaved.get(key)
    if text is not None and len(text.encode("utf-8", "surrogatepass")) > MAX_FILE_BYTES:
        prog.diagnostics.add(codes.FILE_TOO_LARGE, f"{display} is {len(text.encode('utf-8', 'surrogatepass'))} "
                             f"bytes; the limit is {MAX_FILE_BYTES}", where or Span(display, 1, 1, 1, 1),
                             "split the file; gait files are small")
        return None
    if text is None:
        text = _read(path, display, where, prog.diagnostics)
    if text is None:
        return None
    text = text.removeprefix("\ufeff")
    lf = LoadedFile(key, display, text, None)
    prog.files[key] = lf
    try:
        lf.module = reading.parse(text, display)
    except GaitError as e:
        prog.diagnostics.extend(e.diagnostics)
        return key
    for imp in lf.module.imports:
        target, tdisplay = _resolve_import(imp.path, path, display)
        if target is None:
            prog.diagnostics.add(codes.UNKNOWN_LIBRARY, f"no bundled library {imp.path.split('/')[0]!r}", imp.span,
                                 "bundled: " + ", ".join("@" + n for n in bundled_names()))
            continue
        try:
            tkey = str(target.resolve())
            exists = target.exists() or tkey in reading.unsaved
        except (OSError, RuntimeError, ValueError) as e:  # a name too long, a symlink loop, a NUL byte
            prog.diagnostics.add(codes.IMPORT_NOT_FOUND, f"imported file not found: {imp.path[:200]}", imp.span,
                                 f"the path cannot be used: {getattr(e, 'strerror', None) or e}")
            continue
        if tkey == key or tkey in stack:
            chain = [prog.files[k].display for k in stack[stack.index(tkey):]] if tkey in stack else []
            cycle = " -> ".join(chain + [display, tdisplay])
            prog.diagnostics.add(codes.IMPORT_CYCLE, f"import cycle: {cycle}", imp.span,
                                 "remove one of the imports; shared declarations can live in a third file")
            continue
        if not exists:
            prog.diagnostics.add(codes.IMPORT_NOT_FOUND, f"imported file not found: {imp.path}", imp.span,
                                 _not_found_hint(imp.path, target, tdisplay))
            continue
        dep = _load_file(prog, target, tdisplay, stack + [key], imp.span, reading)
        if dep is not None and dep not in lf.imports:
            lf.imports.append(dep)
    return key


_ROBOT_DECL = re.compile(r"\brobot\s+([A-Za-z_][A-Za-z0-9_]*)\s*\{")
_NOT_CODE = re.compile(r'"([^"\\\n]|\\.)*"|#[^\n]*')
MAX_SCANNED_FILES = 200  # a folder searched for a robot's declaration (a G204 hint) is read this far


def robots_declared_in(folder: Path) -> dict[str, Path]:
    """Robot name -> the first `.gait` file directly in `folder` that declares it, by a
    lexical scan (comments and strings skipped), for hints about files not loaded."""
    out: dict[str, Path] = {}
    try:
        files = sorted(f for f in folder.glob("*.gait") if f.is_file())[:MAX_SCANNED_FILES]
    except OSError:
        return out
    for f in files:
        try:
            if f.stat().st_size > MAX_FILE_BYTES:
                continue
            text = f.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError):
            continue
        for m in _ROBOT_DECL.finditer(_NOT_CODE.sub(" ", text)):
            out.setdefault(m.group(1), f)
    return out


@lru_cache(maxsize=None)
def bundled_robots() -> dict[str, str]:
    """Robot name -> the `@lib/…` file of the bundled libraries that declares it."""
    out: dict[str, str] = {}
    for lib in bundled_names():
        files = _library_files(lib)  # the library's own `@lib/lib.gait` first
        found: dict[Path, dict[str, Path]] = {}
        for display in files:
            path = resolve_bundled(display)
            assert path is not None  # (the library's own file list)
            folder = path.parent
            if folder not in found:
                found[folder] = robots_declared_in(folder)
        where: dict[Path, list[str]] = {}
        for names in found.values():
            for name, f in names.items():
                where.setdefault(f, []).append(name)
        for display in files:
            for name in where.get(resolve_bundled(display) or Path(), ()):
                out.setdefault(name, display)
    return out


def _library_files(lib: str) -> list[str]:
    """`@lib/…` paths of the bundled library's `.gait` files: `@lib/lib.gait` (its robot, by
    convention) first, then the others sorted, top folder before subfolders."""
    root = library_root() / lib
    files = sorted(("@" + f.relative_to(library_root()).as_posix() for f in root.rglob("*.gait") if f.is_file()),
                   key=lambda f: (f != f"@{lib}/{lib}.gait", f.count("/"), f))
    return files


def _not_found_hint(spec: str, target: Path, tdisplay: str) -> str:
    """G201: the likely file (`NAME` for `NAME.gait`, a close spelling), and for a bundled
    library its files; a relative path is relative to the importing file."""
    import difflib

    if spec.startswith("@"):
        files = _library_files(spec[1:].partition("/")[0])
        want = spec.rstrip("/")
        guess = want + ".gait" if want + ".gait" in files else None
        if guess is None:
            close = difflib.get_close_matches(want, files, n=1, cutoff=0.6)
            guess = close[0] if close else None
        shown = ", ".join(f.rsplit("/", 1)[-1] if f.count("/") == 1 else f.split("/", 1)[1] for f in files[:12])
        listing = f"@{spec[1:].partition('/')[0]} has {shown}" + (" …" if len(files) > 12 else "")
        return (f"did you mean `import \"{guess}\"`? ({listing})" if guess
                else f"no {spec} in the bundled library; {listing}")
    try:
        with_ext = target.with_name(target.name + ".gait")
        if not target.name.endswith(".gait") and with_ext.is_file():
            return f"did you mean `import \"{spec}.gait\"`? (import paths are relative to the importing file)"
    except (OSError, ValueError):
        pass
    return f"looked for {tdisplay} (import paths are relative to the importing file)"


def resolve_import(spec: str, importer: Path, importer_display: str) -> tuple[Path | None, str]:
    """The file an `import` line names and how it is shown: None for an unknown library."""
    return _resolve_import(spec, importer, importer_display)


def library_files(lib: str) -> list[str]:
    """`@lib/…` paths of a bundled library's `.gait` files (its own `@lib/lib.gait` first)."""
    return _library_files(lib)


def _resolve_import(spec: str, importer: Path, importer_display: str) -> tuple[Path | None, str]:
    if spec.startswith("@"):
        try:
            real = resolve_bundled(spec)
        except (OSError, ValueError):  # a library name too long for the OS, a NUL byte
            real = None
        return real, spec
    target = importer.parent / spec
    bundled = _display_bundled(target) if _display_bundled(importer) else None
    if bundled:
        return target, bundled
    disp_dir = os.path.dirname(importer_display)
    return target, os.path.normpath(os.path.join(disp_dir, spec)) if disp_dir else os.path.normpath(spec)
