"""`gaitc report --html OUT.html`: one self-contained, offline page.

Each gait and transition the user named gets its figure (inline SVG, see `gaitdsl.plot`), its
parameters, its exact stance-interval table (paper Figs. 5/6 as a table) and its verdict.
No external resources (no scripts, fonts, stylesheets or images fetched), no timestamps: the
page is byte-for-byte deterministic, and it is written atomically.
"""

from __future__ import annotations

from collections.abc import Sequence
from html import escape
from pathlib import Path
from typing import TYPE_CHECKING

from .errors import Diagnostic, format_text
from .report import airborne_text, legs_of, num, stance_range, windows_text

if TYPE_CHECKING:
    from .analysis import StanceAnalysis
    from .api import Result
    from .model import Robot

CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:2rem auto;max-width:1200px;
     padding:0 1rem;color:#1d232b;line-height:1.4}
h1{font-size:1.5rem} h2{font-size:1.25rem;margin-top:2.5rem;border-bottom:1px solid #ccd;padding-bottom:.2rem}
h3{font-size:1rem;margin:1.2rem 0 .4rem}
table{border-collapse:collapse;margin:.4rem 0;font-size:.9rem}
th,td{border:1px solid #d5d9e0;padding:.2rem .6rem;text-align:right}
th{background:#eef1f5} td.l,th.l{text-align:left}
tr.bad td{background:#fbe0e0}
.verdict{font-weight:bold;padding:.1rem .5rem;border-radius:.3rem}
.ok{background:#d9f2dc;color:#145a1e} .bad{background:#f8d4d4;color:#8a1111} .dyn{background:#e6e0f5;color:#3d2a7a}
figure{margin:.8rem 0} figure svg{max-width:100%;height:auto}
pre{background:#f5f6f8;padding:.6rem;overflow-x:auto;font-size:.85rem}
nav a{margin-right:1rem}
"""


def _verdict_html(stance: StanceAnalysis | None) -> str:
    if stance is None:
        return '<span class="verdict bad">not checked (see diagnostics)</span>'
    from .report import verdict_text

    kind = "dyn" if stance.dynamic else "ok" if stance.valid else "bad"
    return f'<span class="verdict {kind}">{verdict_text(stance, short=True)}</span>'


def _stance_table(stance: StanceAnalysis | None, robot: Robot, unit: str) -> str:
    if stance is None:
        return ""
    bad = {(v.start, v.end): v.reason for v in stance.violations}
    rows = [f'<tr><th>start ({unit})</th><th>end ({unit})</th><th>count</th><th class="l">legs down</th>'
            f'<th class="l">verdict</th></tr>']
    for iv in stance.intervals:
        reason = bad.get((iv.start, iv.end))
        cls = ' class="bad"' if reason is not None else ""
        legs = " ".join(legs_of(robot, iv.mask)) or "—"
        rows.append(f"<tr{cls}><td>{num(iv.start)}</td><td>{num(iv.end)}</td><td>{iv.count}</td>"
                    f'<td class="l">{escape(legs)}</td>'
                    f'<td class="l">{escape("✗ " + reason if reason else "✓")}</td></tr>')
    return "<table>" + "".join(rows) + "</table>"


def _prefix_ids(svg: str, prefix: str) -> str:
    """Give one inline SVG's ids (and the references to them) a prefix, so several figures
    on one page never share an id (matplotlib numbers `axes_1`, `line2d_1`… per figure)."""
    import re

    p = re.sub(r"[^A-Za-z0-9_.-]", "_", prefix)
    svg = re.sub(r'\bid="([^"]+)"', lambda m: f'id="{p}{m.group(1)}"', svg)
    svg = re.sub(r"url\(#([^)]+)\)", lambda m: f"url(#{p}{m.group(1)})", svg)
    return re.sub(r'href="#([^"]+)"', lambda m: f'href="#{p}{m.group(1)}"', svg)


def _figure(res: Result, name: str) -> str:
    from .plot import figure_bytes, figure_of

    try:
        svg = figure_bytes(figure_of(res, name), "svg", salt=f"gaitc-{name}", svg_text=True).decode("utf-8")
    except Exception as e:  # a figure must never cost the user the rest of the report
        return f"<p><em>no figure: {escape(type(e).__name__)}: {escape(str(e))}</em></p>"
    svg = _prefix_ids(svg[svg.index("<svg"):], f"{name}-")
    return f'<figure aria-label="{escape(name)} figure">{svg}</figure>'


def _diagnostics(res: Result, items: Sequence[Diagnostic]) -> str:
    if not items:
        return ""
    text = "\n".join(format_text(d, res.sources) for d in items)
    return f"<h3>diagnostics</h3><pre>{escape(text)}</pre>"


def _gait_section(res: Result, name: str) -> str:
    a = res.gaits[name]
    g, r, s = a.gait, a.gait.robot, a.stance
    out = [f'<section id="{escape(name)}"><h2>gait {escape(name)} on {escape(r.name)}</h2>',
           f"<p>{_verdict_html(s)} &nbsp; {escape(s.class_name)} (stance {stance_range(s)}) "
           f"&nbsp;·&nbsp; rule: <code>{escape(s.rule)}</code>"
           + (f" &nbsp;·&nbsp; min margin {s.min_margin:.4g} m" if s.min_margin is not None else "")
           + (f" &nbsp;·&nbsp; {escape(airborne_text(s))}" if airborne_text(s) else "")
           + f"<br>source <code>{escape(g.source)}</code> &nbsp;·&nbsp; period {num(g.period)} s "
           f"({num(g.frequency, 4)} Hz)"
           + (f" &nbsp;·&nbsp; ground speed {num(a.ground_speed, 4)} m/s" if a.ground_speed is not None else "")
           + "</p>"]
    if not (r.joints and not a.curves):
        out.append(_figure(res, name))
    head = '<tr><th class="l">leg</th><th class="l">label</th><th>offset</th><th>duty</th>' + \
        ("<th>stride (m)</th>" if g.strides else "") + \
        ('<th class="l">stance windows</th>' if g.windowed else "") + "</tr>"
    rows = [head]
    for i, leg in enumerate(r.legs):
        windows = (f'<td class="l">{escape(windows_text(g.leg_windows(i)))}</td>' if g.windowed else "")
        rows.append(f'<tr><td class="l">{escape(leg.id)}</td><td class="l">{escape(leg.label or "")}</td>'
                    f"<td>{num(g.offsets[i])}</td><td>{num(g.duties[i])}</td>"
                    + (f"<td>{num(g.strides[i])}</td>" if g.strides else "") + windows + "</tr>")
    out.append("<h3>parameters</h3><table>" + "".join(rows) + "</table>")
    out.append("<h3>stance intervals</h3>" + _stance_table(s, r, "phase"))
    out.append(_diagnostics(res, a.diagnostics))
    out.append("</section>")
    return "\n".join(out)


def _transition_section(res: Result, name: str) -> str:
    ta = res.transitions[name]
    t, r, s = ta.transition, ta.transition.robot, ta.stance
    out = [f'<section id="{escape(name)}"><h2>transition {escape(name)} on {escape(r.name)}</h2>',
           f"<p>{_verdict_html(s)} &nbsp; {escape(t.source_gait.name)} → {escape(t.target_gait.name)}, "
           f"duration {num(ta.duration)} s"
           + (f" &nbsp;·&nbsp; stance {stance_range(s)} &nbsp;·&nbsp; rule: <code>{escape(s.rule)}</code>"
              if s is not None else "")
           + f"<br>source <code>{escape(t.source)}</code> &nbsp;·&nbsp; from {escape(t.source_gait.name)} at "
           f"phase {num(t.source_phase)} (period {num(t.source_gait.period)} s) to {escape(t.target_gait.name)} "
           f"at phase {num(t.target_phase)} (period {num(t.target_period)} s)</p>"]
    if s is not None and getattr(ta, "ok", True):
        out.append(_figure(res, name))
    rows = ['<tr><th class="l">leg</th><th class="l">kind</th><th>start (s)</th><th>end (s)</th></tr>']
    for sw in sorted(getattr(ta, "switches", t.switches), key=lambda w: w.leg):
        rows.append(f'<tr><td class="l">{escape(r.legs[sw.leg].id)}</td><td class="l">{sw.kind}</td>'
                    f"<td>{num(sw.start)}</td><td>{num(sw.end)}</td></tr>")
    out.append("<h3>schedule</h3><table>" + "".join(rows) + "</table>")
    out.append("<h3>stance intervals</h3>" + _stance_table(s, r, "s"))
    out.append(_diagnostics(res, getattr(ta, "diagnostics", [])))
    out.append("</section>")
    return "\n".join(out)


def html_page(res: Result) -> str:
    """The whole page as text (deterministic)."""
    names = [n for n in res.reported if n in res.gaits or n in res.transitions]
    summary = ['<tr><th class="l">name</th><th class="l">kind</th><th class="l">class / duration</th>'
               '<th class="l">verdict</th></tr>']
    for n in names:
        if n in res.gaits:
            s = res.gaits[n].stance
            what, kind = s.class_name, "gait"
        else:
            ta = res.transitions[n]
            assert ta.stance is not None  # (a transition without a timeline is a source error)
            s, kind = ta.stance, "transition"
            what = f"{num(ta.duration)} s"
        summary.append(f'<tr><td class="l"><a href="#{escape(n)}">{escape(n)}</a></td><td class="l">{kind}</td>'
                       f'<td class="l">{escape(what)}</td><td class="l">{_verdict_html(s)}</td></tr>')
    sections = [(_gait_section if n in res.gaits else _transition_section)(res, n) for n in names]
    reported_diags = {id(d) for n in names for d in getattr(res.analysis(n), "diagnostics", [])}
    other = [d for d in res.diagnostics if id(d) not in reported_diags]
    body = ["<h1>gaitc report</h1>",
            f"<p>{len(names)} declaration{'s' * (len(names) != 1)}; "
            f"{len(res.errors)} error{'s' * (len(res.errors) != 1)}. Stance intervals are exact; figures show "
            "the paper's leg diagram (Figs. 3/4), footfalls, and stance count (Figs. 5/6), or a transition "
            "(Figs. 7/9).</p>",
            "<table>" + "".join(summary) + "</table>" if names else "<p>Nothing to report.</p>",
            _diagnostics(res, other), *sections]
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
            f"<title>gaitc report: {escape(', '.join(names) or 'empty')}</title>\n<style>{CSS}</style>\n</head>\n"
            "<body>\n" + "\n".join(b for b in body if b) + "\n</body>\n</html>\n")


def write_html(res: Result, html_path: str | Path) -> Path:
    """Write the page atomically; returns its path."""
    from .emit import write_all

    path = Path(html_path)
    write_all([(path, html_page(res).encode("utf-8"))])
    return path
