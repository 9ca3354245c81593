"""The language server's features as plain functions of a checked document and a position.

Positions are 0-based lines and character indexes into the line (Python string indexes);
`server` converts them to and from the client's units. Nothing here imports pygls.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, NamedTuple

from .. import ast
from ..analysis import Analysis
from ..errors import Diagnostic, Span
from ..loader import MAX_SCANNED_FILES, library_files, resolve_import
from ..resources import bundled_names
from .session import CheckedDocument


class Range(NamedTuple):
    """A 0-based range, the end one past the last character."""

    start_line: int
    start_char: int
    end_line: int
    end_char: int


def range_of(span: Span) -> Range:
    return Range(span.line - 1, span.column - 1, span.end_line - 1, span.end_column - 1)


# ----------------------------------------------------------------- diagnostics

@dataclass(frozen=True)
class Problem:
    """A diagnostic as the editor shows it, in one document."""

    range: Range
    severity: str  # "error" | "warning"
    code: str
    message: str
    hint: str | None
    notes: tuple[str, ...]


def diagnostics(doc: CheckedDocument) -> list[Problem]:
    """The CLI's diagnostics of the check, each in this document: one in an imported file
    (or in a file that one imports) is shown on the `import` line that leads to it."""
    program = doc.result.checked.program
    key_of = {f.display: k for k, f in program.files.items()}
    imports = import_targets(doc)
    out = []
    for d in doc.diagnostics:
        out.append(_problem(d, doc, key_of, imports, program.visible))
    return out


def _problem(d: Diagnostic, doc: CheckedDocument, key_of, imports, visible) -> Problem:
    s = d.span
    if s is None:
        return Problem(Range(0, 0, 0, 0), d.severity, d.code, d.message, d.hint, d.notes)
    if s.file == doc.display:
        return Problem(range_of(s), d.severity, d.code, d.message, d.hint, d.notes)
    where = Range(0, 0, 0, 0)
    file_key = key_of.get(s.file)
    for imp, target in imports:
        if target is not None and file_key is not None and file_key in visible(target):
            where = range_of(imp.span)
            break
    return Problem(where, d.severity, d.code, f"in {s.file}:{s.line}:{s.column}: {d.message}", d.hint, d.notes)


def import_targets(doc: CheckedDocument) -> list[tuple[ast.Import, str | None]]:
    """The document's `import` lines and the loader key of the file each loaded (or None)."""
    module = doc.module
    files = doc.result.checked.program.files
    out: list[tuple[ast.Import, str | None]] = []
    for imp in module.imports if module else ():
        target, _ = resolve_import(imp.path, doc.path, doc.display)
        try:
            key = str(target.resolve()) if target is not None else None
        except (OSError, RuntimeError, ValueError):
            key = None
        out.append((imp, key if key in files else None))
    return out


# ----------------------------------------------------------------- names in the text

Role = Literal["robot", "gait", "shape", "transition", "group", "leg", "joint", "param", "import"]


class Ref(NamedTuple):
    """A name written in the text: what it names, and the declaration it is written in."""

    name: str
    span: Span
    role: Role
    decl: ast.Decl | None
    declares: bool  # the name's own declaration (`gait walk …`), not a use of it


def refs(module: ast.Module) -> Iterator[Ref]:
    """Every name in a module, in source order."""
    for imp in module.imports:
        yield Ref(imp.path, imp.span, "import", None, False)
    for d in module.decls:
        yield from _decl_refs(d)


def _decl_refs(d: ast.Decl) -> Iterator[Ref]:  # noqa: C901  (one case per kind of line)
    match d:
        case ast.RobotDecl():
            yield Ref(d.name.text, d.name.span, "robot", d, True)
            for it in d.items:
                match it:
                    case ast.LegDecl():
                        yield Ref(it.id.text, it.id.span, "leg", d, True)
                    case ast.JointDecl():
                        yield Ref(it.name.text, it.name.span, "joint", d, True)
                    case ast.GroupDecl():
                        yield Ref(it.name.text, it.name.span, "group", d, True)
                        yield from (Ref(leg.text, leg.span, "leg", d, False) for leg in it.legs)
                    case ast.ValidDecl():
                        yield from _rule_refs(it.rule, d)
        case ast.ShapeDecl():
            yield Ref(d.name.text, d.name.span, "shape", d, True)
            yield from _shape_refs(d.shape, d)
        case ast.GaitDecl():
            yield Ref(d.name.text, d.name.span, "gait", d, True)
            yield Ref(d.robot.text, d.robot.span, "robot", d, False)
            for s in d.settings:
                if s.leg is not None:
                    yield Ref(s.leg.text, s.leg.span, "leg", d, False)
                if s.joint is not None:
                    yield Ref(s.joint.text, s.joint.span, "joint", d, False)
                if not isinstance(s.value, (ast.Values, ast.Windows)):
                    yield from _shape_refs(s.value, d)
            for v in d.rules:
                yield from _rule_refs(v.rule, d)
        case ast.TransitionDecl():
            yield Ref(d.name.text, d.name.span, "transition", d, True)
            yield Ref(d.robot.text, d.robot.span, "robot", d, False)
            for at in (*d.source, *d.target):
                yield Ref(at.gait.text, at.gait.span, "gait", d, False)
            for sw in d.switches:
                yield Ref(sw.leg.text, sw.leg.span, "leg", d, False)
            for v in d.rules:
                yield from _rule_refs(v.rule, d)


def _shape_refs(e: ast.ShapeExpr, d: ast.Decl) -> Iterator[Ref]:
    if isinstance(e, ast.ShapeRef):
        yield Ref(e.name.text, e.name.span, "shape", d, False)
    elif isinstance(e, ast.Buehler):
        yield from (Ref(a.name.text, a.name.span, "param", d, False) for a in e.args)


def _rule_refs(r: ast.RuleNode, d: ast.Decl) -> Iterator[Ref]:
    stack = [r]
    while stack:
        n = stack.pop()
        match n:
            case ast.And() | ast.Or():
                stack += [n.right, n.left]
            case ast.Not():
                stack.append(n.inner)
            case ast.Compare() if n.group is not None:
                yield Ref(n.group.text, n.group.span, "group", d, False)


def _contains(span: Span, line: int, char: int) -> bool:
    """Whether 0-based (line, char) is in the span or just after it (a cursor at a word's end)."""
    at = (line + 1, char + 1)
    return (span.line, span.column) <= at <= (span.end_line, span.end_column)


def ref_at(module: ast.Module, line: int, char: int) -> Ref | None:
    found = [r for r in refs(module) if _contains(r.span, line, char)]
    return found[0] if found else None


def robot_of(decl: ast.Decl | None) -> str | None:
    """The robot a declaration is about: its own name, or the one after `on`."""
    if isinstance(decl, ast.RobotDecl):
        return decl.name.text
    if isinstance(decl, (ast.GaitDecl, ast.TransitionDecl)):
        return decl.robot.text
    return None


# ----------------------------------------------------------------- hover

def hover(doc: CheckedDocument, line: int, char: int) -> str | None:
    """Markdown about what is under the cursor: a gait, a transition, a leg id, a group, a
    robot, a shape, or a rule (where it fails)."""
    module = doc.module
    if module is None:
        return None
    ref = ref_at(module, line, char)
    res = doc.result
    if ref is not None:
        text = _hover_ref(doc, ref)
        if text is not None:
            return text
    for decl, valid in _valid_decls(module):
        if _contains(valid.span, line, char):
            return _rule_hover(res.analyses.values(), valid, decl)
    return None


def _hover_ref(doc: CheckedDocument, ref: Ref) -> str | None:  # noqa: C901  (one case per kind of name)
    checked = doc.result.checked
    if ref.role == "import":
        for imp, key in import_targets(doc):
            if imp.span == ref.span and key is not None:
                names = checked.declared_in(key)
                return (f"**import** {checked.program.files[key].display}: declares "
                        + (", ".join(f"`{n}`" for n in names) or "nothing"))
        return None
    a = doc.result.analyses.get(ref.name)
    if ref.role in ("gait", "transition"):
        if a is None:
            return f"**{ref.role} {ref.name}**: not analysed (it has errors)"
        return gait_hover(a) if a.kind == "gait" else transition_hover(a)
    robot = checked.robots.get(robot_of(ref.decl) or "") if ref.role in ("leg", "group", "joint") else None
    if ref.role == "leg" and robot is not None:
        for leg in robot.legs:
            if leg.id == ref.name:
                label = f' "{leg.label}"' if leg.label else " (no label)"
                at = (f"at ({_num(leg.position[0])}, {_num(leg.position[1])}) m" if leg.position
                      else "no position")
                return f"**leg {leg.id}**{label} of robot `{robot.name}`, {at}"
    if ref.role == "group" and robot is not None:
        for name, mask in robot.groups:
            if name == ref.name:
                legs = " ".join(leg.id for i, leg in enumerate(robot.legs) if mask >> i & 1)
                return f"**group {name}** of robot `{robot.name}`: legs {legs}"
    if ref.role == "joint" and robot is not None:
        for j in robot.joints:
            if j.name == ref.name:
                return f"**joint {j.name}** of robot `{robot.name}`: {j.kind}"
    if ref.role == "robot" and ref.name in checked.robots:
        r = checked.robots[ref.name]
        return (f"**robot {r.name}** ({r.source}): {len(r.legs)} legs ({' '.join(r.leg_ids)}), joints "
                f"{', '.join(j.name for j in r.joints) or 'none'}; groups "
                f"{', '.join(g for g, _ in r.groups) or 'none'}")
    if ref.role == "shape" and ref.name in checked.shapes:
        return f"**shape {ref.name}**: {checked.shapes[ref.name].kind}"
    return None


def _num(x) -> str:
    return f"{float(x):.6g}"


def gait_hover(a: Analysis) -> str:
    """A gait's class, stance range, verdict, minimum margin and ground speed."""
    from ..report import stance_range, verdict_text

    s = a.stance
    assert s is not None  # (a gait's stance is always analysed)
    speed = getattr(a, "ground_speed", None)
    margin = "—" if s.min_margin is None else f"{s.min_margin:.4g} m"
    return "\n".join([
        f"**gait {a.name}** on `{a.robot.name}` ({a.span.file})", "",
        f"- class: {s.class_name}",
        f"- stance: {stance_range(s)} legs down",
        f"- verdict: {verdict_text(s)}" + ("" if a.ok or not s.valid else " (joint errors)"),
        f"- min margin: {margin}",
        f"- ground speed: {'—' if speed is None else _num(speed) + ' m/s'}",
    ])


def transition_hover(a: Analysis) -> str:
    """A transition's recirculation ratio and duration (and verdict)."""
    from ..report import verdict_text

    ratio = getattr(a, "ratio", None)
    duration = getattr(a, "duration", None)
    lines = [f"**transition {a.name}** on `{a.robot.name}` ({a.span.file})", "",
             f"- ratio: {'—' if ratio is None else f'{ratio:.4g}'}",
             f"- duration: {'—' if duration is None else _num(duration) + ' s'}"]
    if a.stance is not None:
        lines.append(f"- verdict: {verdict_text(a.stance)}")
    return "\n".join(lines)


def _valid_decls(module: ast.Module) -> Iterator[tuple[ast.Decl, ast.ValidDecl]]:
    for d in module.decls:
        if isinstance(d, ast.RobotDecl):
            yield from ((d, it) for it in d.items if isinstance(it, ast.ValidDecl))
        elif isinstance(d, (ast.GaitDecl, ast.TransitionDecl)):
            yield from ((d, v) for v in d.rules)


def _rule_span(a: Analysis) -> Span | None:
    # the one place that asks for the model behind an analysis: where its rule was written
    model = getattr(a, "gait", None) or getattr(a, "transition", None)
    return getattr(model, "rule_span", None)


def _rule_hover(analyses, valid: ast.ValidDecl, decl: ast.Decl) -> str:
    """Where the rule fails, for each gait and transition that is checked under it."""
    lines = [f"**rule** of {type(decl).__name__.removesuffix('Decl').lower()} `{decl.name.text}`", ""]
    under = [a for a in analyses if _rule_span(a) == valid.span]
    for a in under:
        s = a.stance
        unit = "of the cycle" if a.kind == "gait" else "s"
        if s is None:
            lines.append(f"- {a.kind} {a.name}: not analysed")
        elif s.dynamic:
            lines.append(f"- {a.kind} {a.name}: dynamic (`valid when always`)")
        elif not s.violations:
            lines.append(f"- {a.kind} {a.name}: holds everywhere")
        else:
            where = ", ".join(f"[{_num(v.start)}, {_num(v.end)}) {unit}: {v.reason}" for v in s.violations[:5])
            more = f" and {len(s.violations) - 5} more" if len(s.violations) > 5 else ""
            lines.append(f"- {a.kind} {a.name}: fails on {where}{more}")
    if not under:
        lines.append("no gait or transition is checked under this rule")
    return "\n".join(lines)


# ----------------------------------------------------------------- definition

class Location(NamedTuple):
    path: str  # a file on disk (a bundled file: inside the installed package)
    range: Range


def definition(doc: CheckedDocument, line: int, char: int) -> list[Location]:
    """Where the robot, shape, gait, transition, group, leg or joint under the cursor is
    declared (across imports, into bundled files); an import line's file."""
    module = doc.module
    if module is None:
        return []
    ref = ref_at(module, line, char)
    if ref is None:
        return []
    program = doc.result.checked.program
    if ref.role == "import":
        for imp, key in import_targets(doc):
            if imp.span == ref.span and key is not None:
                return [Location(key, Range(0, 0, 0, 0))]
        return []
    scope = program.visible(doc.key)
    owner = robot_of(ref.decl) if ref.role in ("group", "leg", "joint") else None
    out = []
    for key in scope:
        m = program.files[key].module
        for r in refs(m) if m else ():
            if not (r.declares and r.role == ref.role and r.name == ref.name):
                continue
            if owner is not None and robot_of(r.decl) != owner:
                continue
            out.append(Location(key, range_of(r.span)))
    return out


# ----------------------------------------------------------------- document symbols

@dataclass
class Symbol:
    name: str
    kind: str  # "robot" | "gait" | "shape" | "transition" | "leg" | "joint" | "group" | "import"
    detail: str
    range: Range
    selection: Range
    children: list[Symbol] = field(default_factory=list)


def symbols(module: ast.Module) -> list[Symbol]:
    """The outline: imports, then each declaration (a robot with its legs, joints, groups)."""
    out = [Symbol(i.path, "import", "import", range_of(i.span), range_of(i.span)) for i in module.imports]
    for d in module.decls:
        match d:
            case ast.RobotDecl():
                kids = []
                for it in d.items:
                    if isinstance(it, ast.LegDecl):
                        kids.append(Symbol(it.id.text, "leg", it.label or "", range_of(it.span),
                                           range_of(it.id.span)))
                    elif isinstance(it, ast.JointDecl):
                        kids.append(Symbol(it.name.text, "joint", it.kind, range_of(it.span), range_of(it.name.span)))
                    elif isinstance(it, ast.GroupDecl):
                        kids.append(Symbol(it.name.text, "group", " ".join(n.text for n in it.legs),
                                           range_of(it.span), range_of(it.name.span)))
                out.append(Symbol(d.name.text, "robot", "robot", range_of(d.span), range_of(d.name.span), kids))
            case ast.GaitDecl() | ast.TransitionDecl():
                kind = "gait" if isinstance(d, ast.GaitDecl) else "transition"
                out.append(Symbol(d.name.text, kind, f"{kind} on {d.robot.text}", range_of(d.span),
                                  range_of(d.name.span)))
            case ast.ShapeDecl():
                out.append(Symbol(d.name.text, "shape", "shape", range_of(d.span), range_of(d.name.span)))
    return out


# ----------------------------------------------------------------- formatting

def formatting(text: str, source: str) -> str | None:
    """The document as `gaitc fmt` writes it, or None when that changes nothing (or the text
    has errors, or the formatter is not installed)."""
    try:
        from ..fmt import format_source  # type: ignore[import-not-found,import-untyped,unused-ignore]
    except ImportError:  # the formatter is another module's work: until it exists, no edits
        return None
    out = format_source(text, source=source).text
    return out if out is not None and out != text else None


# ----------------------------------------------------------------- completion

@dataclass(frozen=True)
class Item:
    label: str
    kind: str  # "keyword" | "robot" | "gait" | "shape" | "transition" | "leg" | "joint" | "group"
    #            | "unit" | "file" | "param"
    detail: str = ""
    replace: Range | None = None  # the text the item replaces (import paths: inside the quotes)


_IMPORT_BEFORE = re.compile(r'\bimport\s+"([^"\n]*)\Z')
_WORD_BEFORE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def completion(doc: CheckedDocument | None, path: Path, text: str, line: int, char: int) -> list[Item]:
    """What may be written at the cursor: the keywords the grammar accepts there, names in
    scope where a name goes (robots, gaits, shapes; the robot's legs, joints and groups),
    units after a number, and files inside an import's quotes. `doc` is the latest check
    whose text parsed (for names); `text` is the buffer as it is now."""
    lines = text.split("\n")
    if line >= len(lines):
        return []
    before_line = lines[line][:char]
    m = _IMPORT_BEFORE.search(before_line)
    if m is not None:
        start = char - len(m.group(1))
        return [Item(p, "file", "import path", Range(line, start, line, char)) for p in _import_paths(path)]
    offset = sum(len(ln) + 1 for ln in lines[:line]) + char
    w = _WORD_BEFORE.search(before_line)
    if w is not None:
        offset -= len(w.group(0))
    tokens, accepts = _parse_prefix(text[:offset])
    if accepts is None:
        return []
    items = [Item(k, "keyword") for k in sorted(_words(accepts))]
    if "UNIT" in accepts:
        from ..parse import UNITS

        items += [Item(u, "unit") for u in UNITS]
    if accepts & {"NAME", "LEG_INT"}:
        items += _names(doc, tokens)
    return items


def _parse_prefix(text: str):
    """The tokens of `text` and the terminals the parser accepts after them (None when the
    text has a syntax error before the cursor)."""
    from ..parse import parser

    ip = parser().parse_interactive(text)
    tokens = []
    try:
        for tok in ip.iter_parse():
            tokens.append(tok)
        return tokens, set(ip.accepts())
    except Exception:  # a syntax error before the cursor (lark's, or a keyword glued to a word)
        return tokens, None


_ALTERNATION = re.compile(r"\(\?:([^()\\]*)\)")


def _words(terminals: set[str]) -> set[str]:
    from ..parse import parser

    p = parser()
    out: set[str] = set()
    for name in terminals:
        if name in ("NAME", "LEG_INT", "UNIT", "NUM", "STRING", "$END"):
            continue
        try:
            pat = p.get_terminal(name).pattern
        except KeyError:
            continue
        if pat.type == "str":
            alternatives = [pat.value]
        else:
            m = _ALTERNATION.fullmatch(pat.value)
            alternatives = m.group(1).split("|") if m else []
        out.update(a for a in alternatives if a.isidentifier())
    return out


def _block(tokens) -> tuple[str, str | None, int]:
    """The declaration the cursor is in: (kind, robot name, index of its first token);
    kind "" at the top level."""
    stack: list[tuple[str, str | None, int]] = []
    start = 0
    for i, t in enumerate(tokens):
        v = str(t)
        if v == "{":
            head = [str(x) for x in tokens[start:i]]
            if head[:1] == ["robot"] and len(head) >= 2:
                stack.append(("robot", head[1], start))
            elif head[:1] in (["gait"], ["transition"]) and len(head) >= 4:
                stack.append((head[0], head[3], start))
            else:  # `keyframes linear {`, inside a gait or shape
                outer = stack[-1] if stack else ("", None, start)
                stack.append(("keyframes", outer[1], outer[2]))
        elif v == "}":
            if stack:
                stack.pop()
            start = i + 1
        elif not stack and v in ("robot", "gait", "shape", "transition", "import"):
            start = i
    return stack[-1] if stack else ("", None, len(tokens))


def _names(doc: CheckedDocument | None, tokens) -> list[Item]:  # noqa: C901  (one case per place a name goes)
    if doc is None:
        return []
    checked = doc.result.checked
    scope = set(checked.program.visible(doc.key))

    def in_scope(names) -> list[str]:
        return [n for n in names if checked.origin.get(n) in scope]

    kind, robot_name, _ = _block(tokens)
    robot = checked.robots.get(robot_name or "")
    words = [str(t) for t in tokens[-3:]]
    prev = words[-1] if words else ""
    prev2 = words[-2] if len(words) >= 2 else ""
    legs = [Item(leg.id, "leg", leg.label or "") for leg in robot.legs] if robot else []
    if prev == "on":
        return [Item(n, "robot") for n in in_scope(checked.robots)]
    if prev in ("from", "to") and kind == "transition":
        return [Item(n, "gait") for n in in_scope(checked.gaits)]
    if prev == "=" and len(words) == 3 and words[0] == "shape":
        return [Item(n, "shape") for n in in_scope(checked.shapes)]
    if prev == "(" and prev2 == "stance":
        return [Item(g, "group") for g, _ in robot.groups] if robot else []
    if prev == "leg" and kind in ("gait", "transition"):
        return legs
    if prev == "shape" and kind == "gait":
        return [Item(j.name, "joint", j.kind) for j in robot.joints] if robot else []
    if kind == "robot" and _in_group_list(tokens):
        return legs
    if prev in ("(", ",") and "buehler" in [str(t) for t in tokens[-8:]]:
        from ..check.shapes import BUEHLER_PARAMETERS

        return [Item(p, "param") for p in BUEHLER_PARAMETERS]
    return []


def _in_group_list(tokens) -> bool:
    """After `group NAME =` and the leg ids written so far."""
    i = len(tokens)
    while i > 0 and tokens[i - 1].type in ("NAME", "LEG_INT"):
        i -= 1
    return i >= 3 and str(tokens[i - 1]) == "=" and str(tokens[i - 3]) == "group"


def _import_paths(path: Path) -> list[str]:
    """Import paths: the bundled libraries' files, and `.gait` files under the document's
    folder, relative to it."""
    out = [f for lib in bundled_names() for f in library_files(lib)]
    folder = path.parent
    try:
        found = sorted(f for f in folder.rglob("*.gait") if f.is_file())[:MAX_SCANNED_FILES]
    except OSError:
        found = []
    for f in found:
        if f.resolve() != path.resolve():
            out.append(f.relative_to(folder).as_posix())
    return out
