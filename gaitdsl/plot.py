"""The paper's figures, drawn from any gait or transition (Haynes & Rizzi 2006, Figs. 3-7, 9).

- leg diagram (Figs. 3/4): phase on x, each leg's joint angle on y wrapped into a 2π window
  centred on mid-stance, the wrap drawn as a dashed vertical segment, stance shaded;
- footfall diagram (Hildebrand): one bar row per leg, stance filled, left legs above right;
- stance count (Figs. 5/6): the exact step function l(φ) from the exact stance intervals (never
  sampled), the rule's `stance >= k` threshold as a line, invalid intervals in red;
- transition (Figs. 7/9): time on x, one source cycle before and one target cycle after, dotted
  lines at the transition's start and end, retimed flights shaded darker, stance count below;
- family (docs/families.md): one parameter, its range in valid and invalid pieces exactly as the
  analysis found them (an included end a filled dot, an excluded one an open dot), and below it
  each member's min stance count and (when the rule has a margin) min margin against the
  parameter; two parameters, a map of the box (valid boxes, the counterexample, members on a
  grid coloured by their own exact verdict).

Everything that decides *where* something is drawn (stance spans, steps, thresholds, wraps) is
computed here from exact fractions, before matplotlib sees it. Matplotlib is imported only
inside the drawing functions, so importing this module (and starting the CLI) stays light.
Artists carry a `gid` (`stance`, `position`, `wrap`, `footfall`, `stance-count`, `threshold`,
`invalid`, `retimed`, `pause`, `transition-start`, `transition-end`, `valid-piece`,
`invalid-piece`, `end-included`, `end-excluded`, `min-stance`, `min-margin`, `valid-box`,
`counterexample`, `member-valid`, `member-invalid`) and axes a label (`leg:ID:JOINT`,
`footfall`, `stance-count`, `family-range`, `family-stance`, `family-margin`, `family-map`),
so tests can read what was drawn.

Output bytes are deterministic: no timestamps or version strings in the metadata, a fixed
SVG hash salt, fixed fonts and sizes.
"""

from __future__ import annotations

import io
import itertools
import math
import textwrap
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Sequence

import numpy as np

from .rules import AllOf, Compare, rule_text
from .stance import Interval, merge_pieces, stance_in_time, sweep

if TYPE_CHECKING:
    from .analysis import FamilyAnalysis, Range

TWO_PI = 2 * math.pi
DPI = 100
FORMATS = ("png", "svg")

STANCE_FACE = "#cfd6de"
RETIMED_FACE = "#7d8894"
PAUSE_FACE = "#b08fc7"
INVALID_FACE = "#e04040"
VALID_FACE = "#3a9a52"
LINE = "#1f3b70"
THRESHOLD = "#d9822b"

STYLE = {
    "font.family": "DejaVu Sans",
    "font.size": 9,
    "axes.titlesize": 9,
    "axes.labelsize": 9,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "legend.fontsize": 8,
    "figure.titlesize": 11,
    "svg.fonttype": "path",
    "path.simplify": True,  # drops collinear samples from the SVG; invisible
    "axes.unicode_minus": True,
}

Span = tuple[Fraction, Fraction]


# ================================================================ exact data, no matplotlib

def sides(robot) -> list[list[int]]:
    """Leg indices grouped for display: the robot's `left` and `right` groups when it has
    both (legs in neither come last), else all legs in leg order."""
    n = len(robot.legs)
    groups = dict(robot.groups)
    if "left" in groups and "right" in groups:
        left = [i for i in range(n) if groups["left"] >> i & 1]
        right = [i for i in range(n) if groups["right"] >> i & 1 and i not in left]
        rest = [i for i in range(n) if i not in left and i not in right]
        return [s for s in (left, right, rest) if s]
    return [list(range(n))]


def panel_order(robot) -> list[int]:
    """Leg panels top to bottom: the left side's legs, then the right side's (leg order
    without sides), one column so every panel shares the phase axis."""
    return [i for side in sides(robot) for i in side]


def stance_thresholds(rule) -> list[tuple[str, Fraction]]:
    """(op, k) of each plain `stance OP k` in the rule: the rule itself, or a conjunct of it.
    Group counts, `or`, `not` and margins give no line on a stance-count plot."""
    if isinstance(rule, Compare):
        if rule.quantity == "stance" and rule.group is None:
            return [(rule.op, rule.threshold)]
        return []
    if isinstance(rule, AllOf):
        out = []
        for r in rule.items:
            if isinstance(r, Compare) or isinstance(r, AllOf):
                out.extend(stance_thresholds(r))
        return out
    return []


def count_steps(intervals: Sequence[Interval], end: Fraction | None = None) -> tuple[list[Fraction], list[int]]:
    """The exact step function of the stance count: breakpoints x₀ < x₁ < … < xₙ and counts
    c₀ … cₙ₋₁ (cₖ on [xₖ, xₖ₊₁)); neighbours with equal counts merged."""
    xs: list[Fraction] = []
    cs: list[int] = []
    for iv in intervals:
        if cs and cs[-1] == iv.count:
            continue
        xs.append(iv.start)
        cs.append(iv.count)
    xs.append(end if end is not None else intervals[-1].end)
    return xs, cs


def leg_spans(intervals: Sequence[Interval], leg: int) -> list[Span]:
    """Maximal spans in which `leg` is in stance, from swept intervals."""
    out: list[Span] = []
    for iv in intervals:
        if iv.mask >> leg & 1:
            if out and out[-1][1] == iv.start:
                out[-1] = (out[-1][0], iv.end)
            else:
                out.append((iv.start, iv.end))
    return out


def wrap_path(x: np.ndarray, theta: np.ndarray, lo: float):
    """Wrap a continuous angle path into [lo, lo + 2π).

    Returns (xs, ys, wraps): the wrapped polyline with NaN breaks where it wraps, and the
    wraps as (x, y_leaving, y_entering) — the dashed vertical segments of paper Fig. 3. The
    crossing is placed by linear interpolation between the samples around it (exact for
    piecewise-linear shapes whose knots are among the samples).
    """
    n = np.floor((theta - lo) / TWO_PI)
    w = theta - n * TWO_PI
    top = lo + TWO_PI
    xs: list[float] = []
    ys: list[float] = []
    wraps: list[tuple[float, float, float]] = []
    start = 0
    for c in np.nonzero(np.diff(n))[0].tolist():
        xs.extend(x[start:c + 1].tolist())
        ys.extend(w[start:c + 1].tolist())
        if abs(n[c + 1] - n[c]) == 1:
            level = lo + TWO_PI * max(n[c], n[c + 1])
            ta, tb = theta[c], theta[c + 1]
            xc = float(x[c] + (level - ta) / (tb - ta) * (x[c + 1] - x[c])) if tb != ta else float(x[c + 1])
            up = n[c + 1] > n[c]
            leave, enter = (top, lo) if up else (lo, top)
            xs += [xc, math.nan, xc]
            ys += [leave, math.nan, enter]
            wraps.append((xc, leave, enter))
        else:  # a jump in the data itself (never in a continuous path): just break the line
            xs.append(math.nan)
            ys.append(math.nan)
        start = c + 1
    xs.extend(x[start:].tolist())
    ys.extend(w[start:].tolist())
    return np.array(xs), np.array(ys), wraps


def window_low(theta: np.ndarray, stance: np.ndarray) -> float:
    """Lower edge of the 2π display window: centred on the circular mean of the stance
    angles (so stance never wraps), or of all angles when nothing is in stance."""
    sel = theta[stance] if stance.any() else theta.ravel()
    if sel.size == 0:
        return -math.pi
    centre = math.atan2(float(np.mean(np.sin(sel))), float(np.mean(np.cos(sel))))
    return centre - math.pi


def gait_leg_path(a, leg: int, joint: int, samples: int = 1000) -> tuple[np.ndarray, np.ndarray]:
    """Phase grid on [0, 1] (with the shape's knots) and the continuous joint angle there."""
    g = a.gait
    curve = a.curves[leg][joint]
    rho = float(g.offsets[leg])
    knots = [(rho + float(s)) % 1.0 for s in curve.starts] + [
        x for w in g.leg_windows(leg) for x in (float(w.start) % 1.0, (float(w.start) + float(w.length)) % 1.0)]
    x = np.unique(np.concatenate([np.linspace(0.0, 1.0, samples + 1), np.array(knots)]))
    ut = x - rho
    k = np.floor(ut)
    u = np.clip(ut - k, 0.0, np.nextafter(1.0, 0.0))
    theta, _ = curve.evaluate(u)
    return x, theta + curve.slope * k


def transition_window(ta) -> tuple[Fraction, Fraction]:
    """One source cycle before the transition and one target cycle after it."""
    t = ta.transition
    return -t.source_gait.period, Fraction(ta.duration) + t.target_period


def transition_stance_spans(ta) -> tuple[list[list[Span]], list[Interval]]:
    """Exact per-leg stance spans over the transition window (source gait before t = 0, the
    transition's own intervals on [0, duration], target gait after) and the swept intervals."""
    t = ta.transition
    A, B = t.source_gait, t.target_gait
    lo, hi = transition_window(ta)
    dur = Fraction(ta.duration)
    inner = ta.stance.intervals if ta.stance is not None else []
    spans: list[list[Span]] = []
    for i in range(len(t.robot.legs)):
        s = stance_in_time(A.offsets[i], A.duties[i], t.source_phase, A.period, lo, Fraction(0))
        s += leg_spans(inner, i)
        s += stance_in_time(B.offsets[i], B.duties[i], t.target_phase, t.target_period, dur, hi)
        spans.append(merge_pieces(s))
    return spans, sweep(spans, lo, hi)


# ================================================================ drawing

def _mpl():
    import matplotlib  # figures are drawn on an explicit Agg canvas: no pyplot, no global backend

    return matplotlib


def _new_figure(width: float, height: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _phase_ticks(ax, breaks: Sequence[float]) -> None:
    ticks = sorted(set(round(b, 12) for b in breaks))
    if len(ticks) <= 14 and all(b - a >= 0.035 for a, b in itertools.pairwise(ticks)):
        ax.set_xticks(ticks)
        ax.set_xticklabels([f"{t:.3g}" for t in ticks])


def _draw_angle(ax, x, theta, stance_mask, joint, lo: float | None):
    """Joint angle line, wrapped for a rotary joint; returns the window's low edge."""
    if joint.kind == "rotary":
        if lo is None:
            lo = window_low(theta, stance_mask)
        xs, ys, wraps = wrap_path(x, theta, lo)
        ax.plot(xs, ys, color=LINE, lw=1.4, gid="position")
        for xc, y0, y1 in wraps:
            ax.plot([xc, xc], [y0, y1], color=LINE, lw=1.0, ls=(0, (3, 2)), gid="wrap")
        ax.set_ylim(lo - 0.15, lo + TWO_PI + 0.15)
        ticks = [k for k in range(math.ceil(lo / (math.pi / 2) - 1e-9), math.floor((lo + TWO_PI) / (math.pi / 2)) + 1)]
        ax.set_yticks([k * math.pi / 2 for k in ticks])
        ax.set_yticklabels([_pi_label(k) for k in ticks])
    else:
        ax.plot(x, theta, color=LINE, lw=1.4, gid="position")
        ax.margins(y=0.1)
    return lo


def _pi_label(k: int) -> str:
    """k·π/2 as text: 0, π/2, π, 3π/2, −π, …"""
    if k == 0:
        return "0"
    sign = "−" if k < 0 else ""
    k = abs(k)
    if k % 2 == 0:
        m = k // 2
        return f"{sign}{'' if m == 1 else m}π"
    return f"{sign}{'' if k == 1 else k}π/2"


def _shade(ax, spans, face, gid, alpha=1.0, hatch=None):
    for a, b in spans:
        ax.axvspan(float(a), float(b), facecolor=face, edgecolor="none" if not hatch else "#5a3a70",
                   alpha=alpha, hatch=hatch, lw=0, zorder=0, gid=gid)


def _leg_title(robot, i: int, joint=None) -> str:
    leg = robot.legs[i]
    t = f"leg {leg.id}" + (f" ({leg.label})" if leg.label else "")
    if joint is not None and len(robot.joints) > 1:
        t += f" — {joint.name}"
    return t


def draw_leg_panels(fig, gs, a) -> list:
    """Leg diagram (paper Figs. 3/4) into the first rows of `gs`: one panel per leg and joint,
    stance shaded, rotary angles wrapped into one 2π window per joint (shared by the legs)."""
    g = a.gait
    robot = g.robot
    lows: dict[int, float] = {}
    paths: dict[tuple[int, int], tuple] = {}
    for j in range(len(robot.joints)):
        stance_angles = []
        for i in range(len(robot.legs)):
            x, th = gait_leg_path(a, i, j)
            paths[i, j] = (x, th)
            m = np.zeros(len(x), dtype=bool)
            for s, e in g.stance_pieces(i):
                m |= (x >= float(s)) & (x < float(e))
            stance_angles.append(th[m])
        allst = np.concatenate(stance_angles)
        lows[j] = window_low(allst, np.ones(len(allst), dtype=bool))
    axes: list = []  # matplotlib Axes (untyped: matplotlib is imported lazily)
    first = None
    for i in panel_order(robot):
        for j, joint in enumerate(robot.joints):
            ax = fig.add_subplot(gs[len(axes), 0], sharex=first)
            first = first or ax
            ax.set_label(f"leg:{robot.legs[i].id}:{joint.name}")
            _shade(ax, g.stance_pieces(i), STANCE_FACE, "stance")
            x, th = paths[i, j]
            _draw_angle(ax, x, th, None, joint, lows[j])
            ax.set_xlim(0, 1)
            ax.set_title(_leg_title(robot, i, joint), loc="left", pad=2)
            ax.set_ylabel(f"{joint.name} (rad)")
            ax.tick_params(labelbottom=False)
            axes.append(ax)
    if axes:
        axes[0].set_title("shaded: stance   ·   dashed: wrap-around", loc="right", pad=2, fontsize=8,
                          color="#555555")
    return axes


def draw_footfalls(ax, robot, spans_per_leg: Sequence[Sequence[Span]], x0: float, x1: float) -> None:
    """Hildebrand footfall diagram: a row per leg, stance filled; sides separated by a gap."""
    ax.set_label("footfall")
    y = 0.0
    ticks, labels = [], []
    groups = sides(robot)
    names = dict(robot.groups)
    group_names = (["left", "right", "other"] if "left" in names and "right" in names else [""])
    for gi, legs in enumerate(groups):
        for i in legs:
            bars = [(float(a), float(b - a)) for a, b in spans_per_leg[i]]
            ax.broken_barh(bars, (y - 0.35, 0.7), facecolors="#2b2b2b", edgecolors="none",
                           gid=f"footfall:{robot.legs[i].id}")
            ticks.append(y)
            leg = robot.legs[i]
            labels.append(f"{leg.id}" + (f"  {leg.label}" if leg.label else ""))
            y += 1
        if gi < len(groups) - 1:
            ax.axhline(y - 0.5 + 0.2, color="#999999", lw=0.6, ls="-", gid="side-separator")
            y += 0.4
    ax.set_yticks(ticks)
    ax.set_yticklabels(labels)
    ax.set_ylim(y - 0.4, -0.6)
    ax.set_xlim(x0, x1)
    ax.set_title("footfalls (stance filled)" + ("  —  left legs above right" if len(group_names) > 1 else ""),
                 loc="left", pad=2)
    ax.grid(axis="x", color="#dddddd", lw=0.5)
    ax.set_axisbelow(True)


def draw_stance_count(ax, intervals: Sequence[Interval], violations, rule, n_legs: int, x0, x1,
                      xlabel: str) -> None:
    """Exact stance-count step function (paper Figs. 5/6), threshold line, invalid spans red."""
    ax.set_label("stance-count")
    xs, cs = count_steps(intervals, x1)
    xf = [float(x) for x in xs]
    ax.plot(xf, cs + [cs[-1]], drawstyle="steps-post", color=LINE, lw=1.8, gid="stance-count",
            label="legs in stance")
    for v in violations:
        ax.axvspan(float(v.start), float(v.end), facecolor=INVALID_FACE, alpha=0.35, lw=0, zorder=0,
                   gid="invalid")
    for op, k in stance_thresholds(rule):
        ax.axhline(float(k), color=THRESHOLD, lw=1.2, ls="--", gid="threshold", label=f"rule: stance {op} {k}")
    if violations:
        ax.plot([], [], color=INVALID_FACE, alpha=0.5, lw=6, label="invalid")
    for a, b, c in zip(xf, xf[1:], cs):  # noqa: B905  (one colour per gap between x values)
        if (b - a) / max(float(x1 - x0), 1e-12) >= 0.04:
            ax.text((a + b) / 2, c + 0.15, str(c), ha="center", va="bottom", fontsize=8, color=LINE)
    ax.set_xlim(float(x0), float(x1))
    ax.set_ylim(-0.2, n_legs + 1.1)
    ax.set_yticks(range(0, n_legs + 1))
    ax.set_ylabel("legs in stance")
    ax.set_xlabel(xlabel)
    ax.grid(axis="y", color="#e5e5e5", lw=0.5)
    ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), ncols=3, frameon=False, borderaxespad=0.1)
    ax.set_title("stance count (exact)", loc="left", pad=2)


def _verdict(stance) -> str:
    from .report import verdict_text

    return verdict_text(stance, short=True)


def gait_figure(a, parts: Sequence[str] = ("legs", "footfall", "stance")):
    """One figure for a gait: leg diagram, footfalls and stance count (any subset, in order)."""
    g = a.gait
    robot = g.robot
    with _mpl().rc_context(STYLE):
        show_legs = bool("legs" in parts and robot.joints and a.curves)
        rows = len(robot.legs) * len(robot.joints) if show_legs else 0
        n = len(robot.legs)
        foot_h = 0.28 * n + 0.35 * (len(sides(robot)) - 1) + 0.7
        stance_h = 2.3
        heights = [0.95] * rows
        if "footfall" in parts:
            heights.append(foot_h)
        if "stance" in parts:
            heights.append(stance_h)
        fig = _new_figure(10.0, sum(heights) + 0.7)
        gs = fig.add_gridspec(len(heights), 1, height_ratios=heights)
        axes = draw_leg_panels(fig, gs, a) if show_legs else []
        row = rows
        share = axes[0] if axes else None
        last = None
        spans = [g.stance_pieces(i) for i in range(len(robot.legs))]
        if "footfall" in parts:
            ax = fig.add_subplot(gs[row, :], sharex=share)
            share = share or ax
            draw_footfalls(ax, robot, spans, 0.0, 1.0)
            ax.tick_params(labelbottom="stance" not in parts)
            last = ax
            row += 1
        if "stance" in parts:
            ax = fig.add_subplot(gs[row, :], sharex=share)
            s = a.stance
            draw_stance_count(ax, s.intervals, s.violations, g.rule, n, Fraction(0), Fraction(1),
                              f"phase (cycles; period {float(g.period):.4g} s)")
            last = ax
        if last is None and axes:
            last = axes[-1]
            for ax in axes[-len(robot.joints):]:
                ax.tick_params(labelbottom=True)
                ax.set_xlabel("phase (cycles)")
        if last is not None:
            breaks = [float(iv.start) for iv in a.stance.intervals] + [1.0]
            _phase_ticks(last, breaks)
        s = a.stance
        from .report import stance_range

        fig.suptitle(f"gait {g.name} on {robot.name}: {s.class_name} (stance {stance_range(s)}), "
                     f"{_verdict(s)}   ·   rule: {s.rule}")
    _finish_ids(fig, g.name)
    return fig


def transition_figure(ta, sampler=None, samples: int = 2000):
    """Paper Figs. 7/9: each leg's trajectory over one source cycle, the transition and one
    target cycle; dotted lines at its start and end; retimed flights darker; stance count."""
    if sampler is None:
        from .timeline import sample_transition as sampler
    t = ta.transition
    robot = t.robot
    lo, hi = transition_window(ta)
    dur = Fraction(ta.duration)
    spans, intervals = transition_stance_spans(ta)
    knots = {float(lo), 0.0, float(dur), float(hi)}
    switches = {sw.leg: sw for sw in ta.switches}  # snapped to the exact instants
    for sw in switches.values():
        knots |= {float(sw.start), float(sw.end)}
    for legs in spans:
        for a, b in legs:
            knots |= {float(a), float(b)}
    times = np.unique(np.concatenate([np.linspace(float(lo), float(hi), samples + 1), np.array(sorted(knots))]))
    nj = len(robot.joints)
    with _mpl().rc_context(STYLE):
        n = len(robot.legs)
        rows = n * nj
        heights = [1.0] * rows + [2.3]
        fig = _new_figure(12.0, sum(heights) + 0.8)
        gs = fig.add_gridspec(len(heights), 1, height_ratios=heights)
        first = None
        if nj:
            pos, _vel, contact = sampler(ta, times)
            pos = np.asarray(pos, dtype=float)
            contact = np.asarray(contact).astype(bool)
        r = 0
        for i in panel_order(robot):
            for j, joint in enumerate(robot.joints):
                ax = fig.add_subplot(gs[r, 0], sharex=first)
                first = first or ax
                ax.set_label(f"leg:{robot.legs[i].id}:{joint.name}")
                _shade(ax, spans[i], STANCE_FACE, "stance")
                sw = switches.get(i)
                if sw is not None and sw.kind != "pause":
                    _shade(ax, [(sw.start, sw.end)], RETIMED_FACE, "retimed")
                elif sw is not None:
                    _shade(ax, [(sw.start, sw.end)], PAUSE_FACE, "pause", alpha=0.6)
                low = window_low(pos[:, :, j], contact) if joint.kind == "rotary" else None
                _draw_angle(ax, times, pos[:, i, j], None, joint, low)
                ax.axvline(0.0, color="black", lw=1.0, ls=":", gid="transition-start")
                ax.axvline(float(dur), color="black", lw=1.0, ls=":", gid="transition-end")
                what = f"   ·   {sw.kind} {float(sw.start):.4g} s → {float(sw.end):.4g} s" if sw else ""
                ax.set_title(_leg_title(robot, i, joint) + what, loc="left", pad=2)
                ax.set_ylabel(f"{joint.name} (rad)")
                ax.tick_params(labelbottom=False)
                r += 1
        ax = fig.add_subplot(gs[r, 0], sharex=first)
        violations = ta.stance.violations if ta.stance is not None else []
        draw_stance_count(ax, intervals, violations, t.rule, n, lo, hi, "time (s)")
        ax.axvline(0.0, color="black", lw=1.0, ls=":", gid="transition-start")
        ax.axvline(float(dur), color="black", lw=1.0, ls=":", gid="transition-end")
        top = fig.axes[0]
        if nj:
            top.set_title("shaded: stance   ·   dark: retimed flight   ·   purple: stance pause   ·   "
                          "dashed: wrap-around", loc="right", pad=2, fontsize=8, color="#555555")
        for x, text in ((float(lo) / 2, t.source_gait.name), (float(dur) / 2, "transition"),
                        ((float(dur) + float(hi)) / 2, t.target_gait.name)):
            top.annotate(text, (x, 1.0), xycoords=("data", "axes fraction"), xytext=(0, 12),
                         textcoords="offset points", ha="center", va="bottom", fontsize=9, weight="bold")
        s = ta.stance
        verdict = f"{_verdict(s)} (stance ≥ {s.min_count})" if s is not None else "not checked"
        fig.suptitle(f"transition {t.name} on {robot.name}: {t.source_gait.name} → {t.target_gait.name}, "
                     f"{float(dur):.4g} s, {verdict}   ·   rule: {rule_text(t.rule)}")
    _finish_ids(fig, t.name)
    return fig


# ================================================================ families: exact data, no matplotlib

FAMILY_SAMPLES = 201  # members per parameter on a one-parameter figure (every breakpoint besides)
MAP_SAMPLES = 31  # members per parameter on a two-parameter map


@dataclass(frozen=True)
class MemberPoint:
    """One member drawn on a family's figure, with what its own ordinary analysis says."""

    point: tuple[Fraction, ...]
    valid: bool  # the member's own exact stance check (False when it is no gait there)
    min_count: int | None  # None when the member is no gait
    min_margin: float | None  # metres; None without positions, a foot down, or a gait


@dataclass(frozen=True)
class FamilyLinePlot:
    """What a one-parameter family's figure draws: the exact runs of valid and invalid
    pieces (from the analysis, not from the members), and members on a grid plus every
    breakpoint for the min stance count and min margin curves."""

    family: str
    param: str
    lo: Fraction
    hi: Fraction
    runs: tuple[Range, ...]  # maximal runs of equal validity, in order, covering [lo, hi]
    breakpoints: tuple[Fraction, ...]  # where the members' event order can change (lo, hi among them)
    members: tuple[MemberPoint, ...]  # sorted by value
    thresholds: tuple[tuple[str, Fraction], ...]  # the rule's plain `stance OP k`
    margin_thresholds: tuple[tuple[str, Fraction], ...]  # the rule's plain `margin OP x m`
    show_margin: bool  # whether the rule has a margin (else the margin panel is left out)


@dataclass(frozen=True)
class FamilyMapPlot:
    """What a two-parameter family's map draws: the exact verdict on the box, its valid
    boxes and counterexample (from the analysis), and members on a grid by their own verdict."""

    family: str
    params: tuple[str, str]
    box: tuple[tuple[Fraction, Fraction], tuple[Fraction, Fraction]]
    valid: bool  # every member of the box is valid (decided exactly)
    boxes: tuple[tuple[tuple[Fraction, Fraction], ...], ...]  # valid boxes, when not `valid`
    counterexample: tuple[tuple[Fraction, ...], str] | None
    members: tuple[MemberPoint, ...]  # the grid, row by row


def margin_thresholds(rule) -> list[tuple[str, Fraction]]:
    """(op, metres) of each plain `margin OP x` in the rule or a conjunct of it."""
    if isinstance(rule, Compare):
        return [(rule.op, rule.threshold)] if rule.quantity == "margin" else []
    if isinstance(rule, AllOf):
        return [t for r in rule.items for t in margin_thresholds(r)]
    return []


def validity_runs(fa: FamilyAnalysis) -> list[Range]:
    """A one-parameter family's range as maximal runs of valid or invalid pieces, exactly."""
    from .analysis import Range

    out: list[Range] = []
    for p in fa.pieces:
        if out and out[-1].valid == p.valid:
            r = out[-1]
            out[-1] = Range(r.lo, p.hi, r.lo_included, p.hi_included, None, r.valid)
        else:
            out.append(Range(p.lo, p.hi, p.lo_included, p.hi_included, None, p.valid))
    return out


def member_point(fa: FamilyAnalysis, point: tuple[Fraction, ...]) -> MemberPoint:
    """The member of `fa` at `point`, checked by its own ordinary analysis."""
    from .analysis import analyse

    assert fa.family.member is not None  # (every checked family builds its members)
    g, _ = fa.family.member(f"{fa.name}_member", point)
    if g is None:
        return MemberPoint(point, False, None, None)
    s = analyse(g).stance
    return MemberPoint(point, s.valid, s.min_count, s.min_margin)


def _grid(lo: Fraction, hi: Fraction, n: int) -> list[Fraction]:
    return [lo + (hi - lo) * k / (n - 1) for k in range(n)] if lo < hi else [lo]


def _family_rule(fa: FamilyAnalysis):
    """The rule the members are checked against (a family may give its own `valid when`)."""
    return next((p.gait.rule for p in fa.family.probes if p.gait is not None), fa.family.rule)


def family_line_data(fa: FamilyAnalysis, samples: int = FAMILY_SAMPLES) -> FamilyLinePlot:
    """The data of a one-parameter family's figure."""
    from .rules import uses_margin

    f = fa.family
    (p,) = f.params
    values = sorted(set(_grid(p.lo, p.hi, samples)) | set(f.breakpoints))
    rule = _family_rule(fa)
    return FamilyLinePlot(f.name, p.name, p.lo, p.hi, tuple(validity_runs(fa)), tuple(f.breakpoints),
                          tuple(member_point(fa, (x,)) for x in values), tuple(stance_thresholds(rule)),
                          tuple(margin_thresholds(rule)), uses_margin(rule))


def family_map_data(fa: FamilyAnalysis, samples: int = MAP_SAMPLES) -> FamilyMapPlot:
    """The data of a two-parameter family's map."""
    f = fa.family
    px, py = f.params
    members = tuple(member_point(fa, (x, y)) for y in _grid(py.lo, py.hi, samples)
                    for x in _grid(px.lo, px.hi, samples))
    return FamilyMapPlot(f.name, (px.name, py.name), ((px.lo, px.hi), (py.lo, py.hi)), fa.ok, tuple(f.boxes),
                         fa.counterexample, members)


def family_data(fa: FamilyAnalysis, samples: int | None = None) -> FamilyLinePlot | FamilyMapPlot:
    """The figure's data of a family of one or two parameters (ValueError for more)."""
    n = len(fa.family.params)
    if n == 1:
        return family_line_data(fa, samples or FAMILY_SAMPLES)
    if n == 2:
        return family_map_data(fa, samples or MAP_SAMPLES)
    raise ValueError(f"family {fa.name!r} has {n} parameters: its valid set is drawn for one or two")


# ================================================================ families: drawing

def _pad(lo: float, hi: float) -> tuple[float, float]:
    w = hi - lo
    return (lo - 0.03 * w, hi + 0.03 * w) if w > 0 else (lo - 0.5, hi + 0.5)


def _draw_runs(ax, data: FamilyLinePlot) -> None:
    """The parameter range as a bar: valid runs green, invalid red; a valid run's included
    end a filled dot, an excluded end an open dot (the invalid run beside it holds it)."""
    ax.set_label("family-range")
    for r in data.runs:
        a, b = float(r.lo), float(r.hi)
        face = VALID_FACE if r.valid else INVALID_FACE
        if r.lo < r.hi:
            ax.plot([a, b], [0, 0], color=face, lw=9, solid_capstyle="butt", zorder=1,
                    gid="valid-piece" if r.valid else "invalid-piece")
        if not r.valid:
            continue
        for x, inc in ((a, r.lo_included), (b, r.hi_included)) if r.lo < r.hi else ((a, True),):
            ax.plot([x], [0], marker="o", ms=8, mec=VALID_FACE, mew=1.6, mfc=VALID_FACE if inc else "white",
                    ls="none", zorder=3, gid="end-included" if inc else "end-excluded")
        ax.annotate(f"{data.param} ∈ {r.text()}", ((a + b) / 2, 0), xytext=(0, 9), textcoords="offset points",
                    ha="center", va="bottom", fontsize=8, color=VALID_FACE)
    ax.plot([], [], color=VALID_FACE, lw=6, label="valid")
    ax.plot([], [], color=INVALID_FACE, lw=6, label="invalid")
    ax.plot([], [], marker="o", mfc=VALID_FACE, mec=VALID_FACE, ls="none", label="end included")
    ax.plot([], [], marker="o", mfc="white", mec=VALID_FACE, ls="none", label="end excluded")
    ax.set_ylim(-1, 1.4)
    ax.set_yticks([])
    ax.set_xlim(*_pad(float(data.lo), float(data.hi)))
    ax.set_title("valid set (exact)", loc="left", pad=2)
    ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), ncols=4, frameon=False, borderaxespad=0.1)


def _draw_member_curve(ax, data: FamilyLinePlot, value, gid: str) -> None:
    """Members' values, one line per open piece and a dot at each breakpoint (the breakpoint
    member may differ from both sides); the invalid runs shaded red."""
    for r in data.runs:
        if not r.valid:
            a, b = float(r.lo), float(r.hi)
            if a == b:
                ax.axvline(a, color=INVALID_FACE, alpha=0.6, lw=1.2, zorder=0, gid="invalid")
            else:
                ax.axvspan(a, b, facecolor=INVALID_FACE, alpha=0.18, lw=0, zorder=0, gid="invalid")
    bps = set(data.breakpoints)
    cell: list[tuple[float, float]] = []

    def flush() -> None:
        if cell:
            ax.plot([x for x, _ in cell], [y for _, y in cell], color=LINE, lw=1.6, gid=gid)
            cell.clear()

    for m in data.members:
        y = value(m)
        x = m.point[0]
        if x in bps:
            flush()
            if y is not None:
                ax.plot([float(x)], [y], marker="o", ms=3.5, color=LINE, ls="none", gid=gid)
        elif y is None:
            flush()
        else:
            cell.append((float(x), y))
    flush()
    ax.set_xlim(*_pad(float(data.lo), float(data.hi)))


def family_line_figure(data: FamilyLinePlot, title: str):
    """A one-parameter family: its valid set, min stance count and (rule with a margin) min margin."""
    with _mpl().rc_context(STYLE):
        heights = [1.1, 2.3] + ([2.3] if data.show_margin else [])
        fig = _new_figure(10.0, sum(heights) + 0.9)
        gs = fig.add_gridspec(len(heights), 1, height_ratios=heights)
        top = fig.add_subplot(gs[0, 0])
        _draw_runs(top, data)
        top.tick_params(labelbottom=False)
        ax = fig.add_subplot(gs[1, 0], sharex=top)
        ax.set_label("family-stance")
        _draw_member_curve(ax, data, lambda m: m.min_count, "min-stance")
        for op, k in data.thresholds:
            ax.axhline(float(k), color=THRESHOLD, lw=1.2, ls="--", gid="threshold", label=f"rule: stance {op} {k}")
        counts = [m.min_count for m in data.members if m.min_count is not None]
        ax.set_ylim(-0.2, max([*counts, *(float(k) for _, k in data.thresholds), 1]) + 1.1)
        ax.yaxis.get_major_locator().set_params(integer=True)
        ax.set_ylabel("min legs in stance")
        ax.set_title("min stance count of each member (its own analysis)", loc="left", pad=2)
        ax.grid(axis="y", color="#e5e5e5", lw=0.5)
        if data.thresholds:
            ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), frameon=False, borderaxespad=0.1)
        last = ax
        if data.show_margin:
            ax.tick_params(labelbottom=False)
            mx = fig.add_subplot(gs[2, 0], sharex=top)
            mx.set_label("family-margin")
            _draw_member_curve(mx, data, lambda m: m.min_margin, "min-margin")
            for op, k in data.margin_thresholds:
                mx.axhline(float(k), color=THRESHOLD, lw=1.2, ls="--", gid="threshold",
                           label=f"rule: margin {op} {float(k):g} m")
            mx.set_ylabel("min margin (m)")
            mx.set_title("min support margin of each member (its own analysis)", loc="left", pad=2)
            mx.grid(axis="y", color="#e5e5e5", lw=0.5)
            if data.margin_thresholds:
                mx.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), frameon=False, borderaxespad=0.1)
            last = mx
        last.set_xlabel(data.param)
        fig.suptitle(textwrap.fill(title, 120))
    _finish_ids(fig, data.family)
    return fig


def family_map_figure(data: FamilyMapPlot, title: str):
    """A two-parameter family: the box, valid boxes, the counterexample, members by verdict."""
    from matplotlib.patches import Rectangle

    with _mpl().rc_context(STYLE):
        fig = _new_figure(7.5, 6.6)
        ax = fig.add_subplot(1, 1, 1)
        ax.set_label("family-map")
        (x0, x1), (y0, y1) = data.box
        boxes = [data.box] if data.valid else list(data.boxes)
        for k, ((a, b), (c, d)) in enumerate(boxes):
            ax.add_patch(Rectangle((float(a), float(c)), float(b - a), float(d - c), facecolor=VALID_FACE,
                                   alpha=0.22, edgecolor=VALID_FACE, lw=1.2, zorder=0, gid="valid-box",
                                   label=("whole box valid (exact)" if data.valid else "valid box (exact)")
                                   if k == 0 else None))
        ax.add_patch(Rectangle((float(x0), float(y0)), float(x1 - x0), float(y1 - y0), fill=False,
                               edgecolor="#333333", lw=1.0, zorder=1, gid="box"))
        for ok, gid, face, label in ((True, "member-valid", VALID_FACE, "member valid"),
                                     (False, "member-invalid", INVALID_FACE, "member invalid")):
            pts = [m.point for m in data.members if m.valid == ok]
            if pts:
                ax.plot([float(p[0]) for p in pts], [float(p[1]) for p in pts], marker="o", ms=2.6, ls="none",
                        color=face, zorder=2, gid=gid, label=label)
        if data.counterexample is not None:
            (cx, cy), why = data.counterexample
            ax.plot([float(cx)], [float(cy)], marker="X", ms=11, color="black", mfc=INVALID_FACE, ls="none",
                    zorder=4, gid="counterexample", label="counterexample")
            right = cx <= (x0 + x1) / 2
            ax.annotate(why, (float(cx), float(cy)), xytext=(9 if right else -9, -12 if cy > (y0 + y1) / 2 else 9),
                        textcoords="offset points", fontsize=7, color="#8a1c1c", ha="left" if right else "right",
                        bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1})
        ax.set_xlim(*_pad(float(x0), float(x1)))
        ax.set_ylim(*_pad(float(y0), float(y1)))
        ax.set_xlabel(data.params[0])
        ax.set_ylabel(data.params[1])
        ax.set_title("shaded: exact (whole box, or valid boxes)   ·   dots: members on a grid, by their own check",
                     loc="left", pad=2, fontsize=8, color="#555555")
        ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
        fig.suptitle(textwrap.fill(title, 84))
    _finish_ids(fig, data.family)
    return fig


def family_title(fa: FamilyAnalysis) -> str:
    from .report import family_summary_line

    f = fa.family
    return f"family {f.name} on {f.robot.name}: " + family_summary_line(fa).split(": family ", 1)[1].split(": ", 1)[1]


def family_figure(fa: FamilyAnalysis, samples: int | None = None):
    """The figure of a family of one or two parameters (ValueError for more)."""
    data = family_data(fa, samples)
    title = family_title(fa)
    if isinstance(data, FamilyLinePlot):
        return family_line_figure(data, title)
    return family_map_figure(data, title)


def render_family(fa: FamilyAnalysis, fmt: str = "png", samples: int | None = None) -> bytes:
    """PNG or SVG bytes of a family's figure."""
    return figure_bytes(family_figure(fa, samples), fmt, salt=f"gaitc-{fa.name}")


def _finish_ids(fig, name: str) -> None:
    """Make every tagged artist's gid unique (`NAME:ROLE-K`), so the SVG's ids are valid even
    when several figures share one HTML page."""
    counts: dict[str, int] = {}
    for art in fig.findobj(lambda a: a.get_gid() is not None):
        role = art.get_gid()
        k = counts.get(role, 0)
        counts[role] = k + 1
        art.set_gid(f"{name}:{role}-{k}")


def role_of(artist) -> str | None:
    """The role an artist was drawn in (`stance`, `wrap`, `threshold`, …), or None."""
    gid = artist.get_gid()
    if not gid or ":" not in gid:
        return None
    return gid.split(":", 1)[1].rsplit("-", 1)[0]


def tagged(container, role: str) -> list:
    """Artists of `role` inside a figure or axes, in drawing order."""
    return [a for a in container.findobj(lambda a: role_of(a) == role)]


def figure_bytes(fig, fmt: str, salt: str = "gaitc", svg_text: bool = False) -> bytes:
    """PNG or SVG bytes with no timestamps or version strings: two renders are identical.

    SVG text is drawn as glyph paths (looks the same everywhere) unless `svg_text`, which
    keeps it as <text> (smaller and selectable; used for the HTML page)."""
    if fmt not in FORMATS:
        raise ValueError(f"unknown figure format {fmt!r}")
    buf = io.BytesIO()
    with _mpl().rc_context({**STYLE, "svg.hashsalt": salt, "svg.fonttype": "none" if svg_text else "path"}):
        if fmt == "png":
            fig.savefig(buf, format="png", dpi=DPI, metadata={"Software": None})
        else:
            fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None})
    return buf.getvalue()


def figure_of(res, name: str):
    """The default figure of a gait or transition in a checked Result."""
    a = res.analyses[name]
    return gait_figure(a) if a.kind == "gait" else transition_figure(a)


def render(res, name: str, fmt: str = "png") -> bytes:
    return figure_bytes(figure_of(res, name), fmt, salt=f"gaitc-{name}")
