"""The best transition does not depend on where a gait's phase 0 is (issue 19).

A gait whose offsets are all shifted by the same c (mod 1) is the same gait: gait A at
phase φ + c with offsets ρ + c has every leg at the local phase it has in A at φ. So
`best_transition` must give the same (recirculation ratio, duration), exactly, for A and
for A shifted, and likewise for B; and the shifted problem's transition, read back in the
original origin (the source phase less c, or the target phase less c'), must be a valid
transition of the original pair with that same ratio and duration. (The phases themselves
are not compared: when several transitions are equally good, which one is returned may
depend on the origin.)

`max_cycles = K` counts K cycles of A from the transition's start, the earliest switch
(docs/language.md §8); it used to count them from A's phase 0, which made the answer depend
on the origin: tests/data/phase_origin/ keeps pairs where the old search (7f4aea3) gave
another ratio, no transition at all, or another duration, once A's offsets were shifted.
"""

from __future__ import annotations

import dataclasses
import re
from fractions import Fraction as F
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, assume, given, note, settings
from hypothesis import strategies as st

import gaitdsl
from gaitdsl.stance import stance_intervals
from gaitdsl.transition import NoTransition, best_transition, recheck, transition_source

DATA = Path(__file__).parent / "data" / "phase_origin"


@dataclasses.dataclass
class GaitRow:
    period: F
    offsets: list[F]
    duties: list[F]
    shapes: list[str] | None  # per leg, for a robot with a rotary hip
    stride: F | None  # the same for every leg's duty (equal ground speeds), or no strides


def _gait_text(name: str, g: GaitRow, shift: F = F(0)) -> str:
    lines = [f"gait {name} on bot {{", f"    period {g.period} s",
             f"    offset {' '.join(str((o + shift) % 1) for o in g.offsets)}",
             f"    duty {' '.join(map(str, g.duties))}"]
    if g.stride is not None:
        lines.append(f"    stride {' '.join(str(g.stride * d) for d in g.duties)} m")
    for i, s in enumerate(g.shapes or []):
        lines.append(f"    leg {i + 1} shape hip = {s}")
    return "\n".join(lines + ["}"]) + "\n"


@dataclasses.dataclass(repr=False)
class Pair:
    n: int
    joint: bool
    pause: bool
    k: int  # rule: stance >= k
    A: GaitRow
    B: GaitRow
    K: int

    def text(self, c_a: F = F(0), c_b: F = F(0)) -> str:
        """Robot `bot`, gaits A and B, and A2 and B2: A and B with offsets shifted by c_a, c_b."""
        robot = ["robot bot {"] + [f"    leg {i + 1}" for i in range(self.n)]
        if self.joint:
            robot.append("    joint hip rotary")
        robot += [f"    valid when stance >= {self.k}",
                  f"    stance pause {'allowed' if self.pause else 'forbidden'}", "}"]
        return "\n".join(robot) + "\n" + _gait_text("A", self.A) + _gait_text("B", self.B) \
            + _gait_text("A2", self.A, c_a) + _gait_text("B2", self.B, c_b)

    def __repr__(self):
        return f"Pair(K={self.K}):\n{self.text()}"


def _min_count(g: GaitRow) -> int:
    return min(iv.mask.bit_count() for iv in stance_intervals(g.offsets, g.duties))


@st.composite
def gait_rows(draw, n: int, joint: bool, stride: F | None):
    period = draw(st.sampled_from([F(1, 2), F(4, 5), F(1), F(6, 5)]))
    if draw(st.booleans()):  # a wave order, jittered
        order = draw(st.permutations(range(n)))
        offsets = [F(order[i], n) + F(draw(st.integers(0, 5)), 100) for i in range(n)]
    else:  # anywhere
        den = draw(st.sampled_from([20, 60, 100, 360]))
        offsets = [F(draw(st.integers(0, den - 1)), den) for _ in range(n)]
    offsets = [o % 1 for o in offsets]
    duties = [F(draw(st.integers(11, 18)), 20) for _ in range(n)]
    shapes = None
    if joint:
        one = draw(st.booleans())  # one shape for every leg, or one each
        shapes = []
        for _ in range(n):
            if not one or not shapes:
                sweep, center = draw(st.sampled_from([30, 40, 60])), draw(st.sampled_from([-10, 0, 10]))
                shape = f"buehler(sweep {sweep} deg, center {center} deg)"
            shapes.append(shape)
    return GaitRow(period, offsets, duties, shapes, stride)


@st.composite
def pairs(draw, legs=(4, 8), cycles=(1, 3)):
    n = draw(st.integers(*legs))
    joint = draw(st.booleans())
    stride = draw(st.sampled_from([None, F(1, 10), F(3, 20)]))
    A = draw(gait_rows(n, joint, stride))
    B = draw(gait_rows(n, joint, stride))
    top = min(_min_count(A), _min_count(B))
    assume(top >= 1)
    k = draw(st.sampled_from(sorted({top, max(1, top - 1), max(1, n // 2 - 1)} - {0})))
    assume(k <= top)
    return Pair(n, joint, draw(st.booleans()), k, A, B, draw(st.integers(*cycles)))


def _origins(c_a: F, c_b: F, text: str, K: int, tmp_path: Path, show=note):
    """The best transition of (A, B), (A2, B) and (A, B2), where A2 and B2 are A and B with
    their offsets shifted by c_a and c_b: the same (ratio, duration) each time, and the
    shifted ones valid transitions of (A, B) once read back in A's and B's origin."""
    show(f"K = {K}, c_a = {c_a}, c_b = {c_b}\n{text}")
    p = tmp_path / "pair.gait"
    p.write_text(text)
    res = gaitdsl.check([str(p)])
    assert not res.errors, [d.message for d in res.errors]
    g = res.gaits
    got = {}
    for label, a, b in (("A, B", "A", "B"), ("A2, B", "A2", "B"), ("A, B2", "A", "B2")):
        try:
            f = best_transition(g[a], g[b], max_cycles=K)
        except NoTransition as e:
            got[label] = None
            show(f"{label}: no transition ({e.reason})")
            continue
        got[label] = f
        show(f"{label}: ratio {f.ratio} ({float(f.ratio):.6g}), duration {f.duration} ({float(f.duration):.6g} s), "
             f"phases {f.source_phase}, {f.target_phase}{' (simple)' if f.simple else ''}")
    key = {label: None if f is None else (f.ratio, f.duration) for label, f in got.items()}
    assert key["A2, B"] == key["A, B"], f"shifting A's offsets by {c_a} changes the best transition: {key}"
    assert key["A, B2"] == key["A, B"], f"shifting B's offsets by {c_b} changes the best transition: {key}"
    # read back in the original origin: A2 at φ is A at φ − c_a, B2 at ψ is B at ψ − c_b
    for label, back in (("A2, B", lambda f: {"source": g["A"].gait, "source_phase": (f.source_phase - c_a) % 1}),
                        ("A, B2", lambda f: {"target": g["B"].gait, "target_phase": (f.target_phase - c_b) % 1})):
        f = got[label]
        if f is None:
            continue
        src = transition_source(dataclasses.replace(f, **back(f)), "back", ["pair.gait"])
        checked = recheck(src, tmp_path / "back.gait")
        assert not checked.errors, (label, [(d.code, d.message) for d in checked.errors], src)
        ta = checked.transitions["back"]
        assert ta.ok and ta.duration == f.duration, (label, ta.duration, f.duration, src)
        assert abs(ta.ratio - float(f.ratio)) < 1e-9, (label, ta.ratio, f.ratio, src)
    return key["A, B"]


# derandomized: CI sees the same examples every run
@settings(max_examples=30, deadline=None, derandomize=True, phases=[Phase.explicit, Phase.generate],
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                 HealthCheck.filter_too_much])
@given(pairs(), st.integers(1, 359), st.sampled_from([7, 100, 360]), st.integers(1, 99))
def test_the_best_transition_does_not_depend_on_the_phase_origin(tmp_path, pair, ca, den, cb):
    c_a, c_b = F(ca % den or 1, den), F(cb, 100)
    _origins(c_a, c_b, pair.text(c_a, c_b), pair.K, tmp_path)


def _recorded(path: Path) -> tuple[str, int, F]:
    """A recorded pair (robot bot, gaits A and B; A2, B2 are added shifted), its K and c."""
    text = path.read_text()
    K = int(re.search(r"^# K = (\d+)$", text, re.MULTILINE).group(1))
    c = F(re.search(r"^# c = (\S+)$", text, re.MULTILINE).group(1))
    return text, K, c


def _shifted_copies(text: str, c: F) -> str:
    """Append gaits A2 and B2: A and B with every offset shifted by c (mod 1)."""
    out = []
    for name in ("A", "B"):
        m = re.search(rf"^gait {name} on (\w+) \{{\n(.*?)^\}}", text, re.MULTILINE | re.DOTALL)
        body = re.sub(r"^(\s*offset) (.*)$", lambda o: o.group(1) + " " + " ".join(
            str((F(x) + c) % 1) for x in o.group(2).split()), m.group(2), flags=re.MULTILINE)
        out.append(f"gait {name}2 on {m.group(1)} {{\n{body}}}\n")
    return text + "".join(out)


@pytest.mark.parametrize("path", sorted(DATA.glob("*.gait")), ids=lambda p: p.stem)
def test_recorded_origin_dependence(tmp_path, path):
    """Pairs where the old search changed its answer when A's offsets were all shifted by c
    (the header says what it gave): now the same with A or B shifted by c."""
    text, K, c = _recorded(path)
    _origins(c, c, _shifted_copies(text, c), K, tmp_path, show=print)
