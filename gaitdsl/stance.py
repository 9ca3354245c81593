"""Exact stance analysis (SPEC §1, paper eqs. 7–8).

Leg i is in stance on [ρᵢ, ρᵢ + δᵢ) mod 1. The stance intervals of a gait are the maximal
half-open intervals of constant stance set between consecutive breakpoints
{0} ∪ {ρᵢ, ρᵢ + δᵢ mod 1}, computed by an event sweep in rational arithmetic: O(B log B)
for B breakpoints, no sampling. Stance sets are bitmasks (bit i = leg i in leg order).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Iterable, Sequence

CLASS_NAMES = {0: "aerial", 1: "monopod", 2: "bipod", 3: "tripod", 4: "tetrapod",
               5: "pentapod", 6: "hexapod"}


@dataclass(frozen=True)
class Interval:
    """[start, end) with a constant stance set `mask`."""

    start: Fraction
    end: Fraction
    mask: int

    @property
    def count(self) -> int:
        return self.mask.bit_count()


def class_name(min_count: int) -> str:
    return CLASS_NAMES.get(min_count, f"{min_count}-pod")


def in_stance(phase: Fraction, offset: Fraction, duty: Fraction) -> bool:
    """Direct evaluation of eq. 8: phase ∈ [ρ, ρ + δ) mod 1."""
    return (phase - offset) % 1 < duty


def leg_stance_pieces(offset: Fraction, duty: Fraction) -> list[tuple[Fraction, Fraction]]:
    """Leg stance as disjoint half-open pieces inside [0, 1)."""
    if duty <= 0:
        return []
    if duty >= 1:
        return [(Fraction(0), Fraction(1))]
    s = offset % 1
    e = s + duty
    if e <= 1:
        return [(s, e)]
    return [(Fraction(0), e - 1), (s, Fraction(1))]


def sweep(pieces: Sequence[Iterable[tuple[Fraction, Fraction]]], lo: Fraction, hi: Fraction) -> list[Interval]:
    """Constant-set intervals covering [lo, hi) from per-leg half-open stance pieces.

    Cuts only where the set changes, plus at `lo` and `hi`. Pieces must lie in [lo, hi].
    """
    events: dict[Fraction, int] = {}  # position -> XOR of legs toggling there
    mask = 0
    for leg, legs_pieces in enumerate(pieces):
        bit = 1 << leg
        for a, b in legs_pieces:
            if a >= b:
                continue
            if a <= lo:
                mask ^= bit
            else:
                events[a] = events.get(a, 0) ^ bit
            if b < hi:
                events[b] = events.get(b, 0) ^ bit
    out: list[Interval] = []
    start = lo
    for pos in sorted(events):
        toggle = events[pos]
        if toggle == 0:
            continue
        if pos > start:
            out.append(Interval(start, pos, mask))
            start = pos
        mask ^= toggle
    if hi > start:
        out.append(Interval(start, hi, mask))
    # merge neighbours with equal sets (events that cancelled across a shared position)
    merged: list[Interval] = []
    for iv in out:
        if merged and merged[-1].mask == iv.mask:
            merged[-1] = Interval(merged[-1].start, iv.end, iv.mask)
        else:
            merged.append(iv)
    return merged


def stance_intervals(offsets: Sequence[Fraction], duties: Sequence[Fraction]) -> list[Interval]:
    """Exact stance intervals of a gait over one cycle [0, 1)."""
    return sweep([leg_stance_pieces(o, d) for o, d in zip(offsets, duties, strict=True)], Fraction(0), Fraction(1))



# ----------------------------------------------------------------- stance in time

def stance_in_time(offset: Fraction, duty: Fraction, phase0: Fraction, period: Fraction,
                   lo: Fraction, hi: Fraction) -> list[tuple[Fraction, Fraction]]:
    """One leg's stance pieces inside [lo, hi) seconds, its gait running at phase
    phase0 + t / period (touchdown k at t = (offset + k − phase0)·period); exact."""
    if hi <= lo or duty <= 0:
        return []
    if duty >= 1:
        return [(lo, hi)]
    out = []
    k = math.floor(phase0 + lo / period - offset) - 1
    while True:
        td = (offset + k - phase0) * period
        if td >= hi:
            break
        a, b = max(td, lo), min(td + duty * period, hi)
        if a < b:
            out.append((a, b))
        k += 1
    return out


def merge_pieces(pieces: Iterable[tuple[Fraction, Fraction]]) -> list[tuple[Fraction, Fraction]]:
    """The union of half-open pieces, as sorted disjoint pieces (touching ones joined)."""
    out: list[tuple[Fraction, Fraction]] = []
    for a, b in sorted(x for x in pieces if x[0] < x[1]):
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out
