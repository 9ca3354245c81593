"""Names: declarations (unique in a run), references resolved in a file's scope, and the
did-you-mean hints of G203–G208."""

from __future__ import annotations

from typing import TypeVar

from .. import ast, codes
from ..model import Gait, Robot
from .context import Context, Declared

T = TypeVar("T")

def kind_of(d: ast.Decl) -> str:
    """`robot`, `shape`, `gait`, `transition` or `family`, from the declaration's node type
    (a family's member, `gait NAME = FAMILY(…)`, is a gait)."""
    if isinstance(d, ast.MemberDecl):
        return "gait"
    return type(d).__name__.removesuffix("Decl").lower()


def declare_all(ctx: Context) -> None:
    """Record every declaration of every file, in load order; G203 for a name taken."""
    for key in ctx.program.order():
        lf = ctx.program.files[key]
        if lf.module is None:
            continue
        for d in lf.module.decls:
            kind, name = kind_of(d), d.name.text
            first = ctx.declared.get(name)
            if first is not None:
                fs = first.span
                ctx.col.add(codes.DUPLICATE_NAME, f"{kind} {name!r} is already declared as a {first.kind} "
                            f"at {fs.file}:{fs.line}:{fs.column}", d.name.span,
                            "names of robots, shapes, gaits, families and transitions are unique in a run")
                continue
            ctx.declared[name] = Declared(kind, key, d.name.span)
            ctx.decl_nodes[name] = d
            ctx.out.origin[name] = key


def import_text(ctx: Context, target: str, importer: str) -> str:
    """What `importer` would write to import `target`: the bundled name, or a path
    relative to the importing file."""
    display = ctx.display(target)
    if display.startswith("@"):
        return display
    import os.path

    return os.path.relpath(target, os.path.dirname(importer)).replace(os.sep, "/")


def _known(ctx: Context, kind: str, key: str) -> list[str]:
    """The names of `kind` visible from file `key`, sorted."""
    visible = ctx.program.visible(key)
    return sorted(n for n, x in ctx.declared.items() if x.kind == kind and x.file in visible)


def lookup(ctx: Context, ref: ast.Name, kind: str, key: str, code: str) -> ast.Decl | None:
    """Resolve `ref` to a declaration node of `kind` visible from file `key`; None (after
    diagnostic `code`) when it is not one."""
    d = ctx.declared.get(ref.text)
    if d is None:
        _unknown(ctx, ref, kind, key, code)
    elif d.kind != kind:
        ctx.col.add(code, f"{ref.text!r} is a {d.kind}, not a {kind}", ref.span,
                    did_you_mean(ref.text, _known(ctx, kind, key), f"known {kind}s: "))
    elif d.file in ctx.program.visible(key):
        return ctx.decl_nodes[ref.text]
    else:
        ctx.col.add(code, f"{kind} {ref.text!r} is not imported here", ref.span,
                    f"it is declared in {ctx.display(d.file)}: add `import \"{import_text(ctx, d.file, key)}\"`")
    return None


def _unknown(ctx: Context, ref: ast.Name, kind: str, key: str, code: str) -> None:
    """G204/G207/G208 for a name nothing declares, with where it is declared or what is known."""
    known = _known(ctx, kind, key)
    hint = declared_elsewhere(ctx, ref.text, key) if kind == "robot" else None
    ctx.col.add(code, f"unknown {kind} {ref.text!r}", ref.span,
                hint or did_you_mean(ref.text, known, f"known {kind}s: ")
                or (f"declare it (`robot {ref.text} {{ leg 1 … }}`) or import the file that declares it"
                    if kind == "robot" else None))


def declared_elsewhere(ctx: Context, robot: str, key: str) -> str | None:
    """A G204 hint for a robot no loaded file declares: the import line, when a `.gait`
    file next to the importing one, or a bundled library file, declares it."""
    from pathlib import Path

    from ..loader import bundled_robots, robots_declared_in

    here = Path(key).parent
    if here not in ctx.robots_near:
        ctx.robots_near[here] = robots_declared_in(here) if Path(key).is_file() else {}
    f = ctx.robots_near[here].get(robot)
    if f is not None and str(f.resolve()) != key:
        return f"it is declared in {f.name}, next to this file: add `import \"{f.name}\"`"
    at = bundled_robots().get(robot)
    if at is not None:
        return f"the bundled library declares it in {at}: add `import \"{at}\"`"
    return None


def robot_ref(ctx: Context, ref: ast.Name, key: str) -> Robot | None:
    """The checked robot `ref` names, visible from file `key`; None after a diagnostic, or
    silently when the robot itself failed (its own errors were reported)."""
    return _checked_ref(ctx, ref, key, ctx.out.robots, "robot", codes.UNKNOWN_ROBOT)


def gait_ref(ctx: Context, ref: ast.Name, key: str) -> Gait | None:
    """As `robot_ref`, for a gait (G208)."""
    return _checked_ref(ctx, ref, key, ctx.out.gaits, "gait", codes.UNKNOWN_GAIT)


def _checked_ref(ctx: Context, ref: ast.Name, key: str, checked: dict[str, T], kind: str, code: str) -> T | None:
    if ref.text in checked and ctx.visible(ref.text, key):
        return checked[ref.text]
    if ref.text in ctx.out.failed and ctx.declared[ref.text].kind == kind:
        return None
    lookup(ctx, ref, kind, key, code)
    return None
    lookup(ctx, ref, "gait", key, codes.UNKNOWN_GAIT)
    return None


def did_you_mean(name: str, known: list[str], prefix: str) -> str | None:
    """The closest known name, or the list of known names; None when there are none."""
    import difflib

    if not known:
        return None
    close = difflib.get_close_matches(name, known, n=1)
    if close:
        return f"did you mean {close[0]!r}?"
    return prefix + ", ".join(known[:12]) + (" …" if len(known) > 12 else "")
