"""The MuJoCo model of a robot whose legs have a hip pitch and a knee (a quadruped like ANYmal).

Each leg, at its declared `at (x, y)`: a thigh hinged at the hip about the lateral axis, a
shank hinged at the knee, and a foot sphere at the shank's end, the only part of the leg that
touches the ground. Links and masses come from the robot's `sim { … }` block
(`model.SimGeometry`, with its defaults for what the block does not set).

The sign convention, per robot and explicit here (docs/sim.md, "Legs with a hip and a knee"):

- hip angle q (the robot's first joint): positive swings the foot forward (+x). At q = 0 the
  thigh is tilted from vertical by `thigh pitch` toward the side the knee points to;
- knee angle k (the second joint): the flexion magnitude, positive folded, 0 straight. Folding
  moves the foot away from the knee's side;
- the knee's side per leg, from `knees`: `inward` (ANYmal's X layout: front knees point
  backward, hind knees forward; a leg at x = 0 counts as front), `outward` (the mirror),
  `backward` or `forward` (all knees alike).

So a front and a hind leg playing the same angles are mirror images about the hip's vertical
when the layout is `inward` or `outward`, and the foot of a leg at (q, k) is, in the hip's
sagittal plane, with d = +1 for a knee pointing forward and -1 backward:
    a_t = d·pitch + q,  a_s = a_t − d·k,
    foot = thigh·(sin a_t, −cos a_t) + shank·(sin a_s, −cos a_s).
"""

from __future__ import annotations

import math

import numpy as np

from ..model import Robot, SimGeometry


def geometry(robot: Robot) -> SimGeometry:
    """The robot's declared geometry, or the defaults."""
    return robot.sim or SimGeometry()


def knee_sides(hips: list[tuple[float, float]], g: SimGeometry) -> list[int]:
    """Per leg: +1 when its knee points forward, -1 backward."""
    out = []
    for x, _ in hips:
        front = x >= 0
        if g.knees == "inward":
            out.append(-1 if front else 1)
        elif g.knees == "outward":
            out.append(1 if front else -1)
        else:
            out.append(1 if g.knees == "forward" else -1)
    return out


def foot_xz(g: SimGeometry, d: int, q: float, k: float) -> tuple[float, float]:
    """The foot sphere's centre relative to the hip (x forward, z up) at hip q, knee k (rad)."""
    a_t = d * g.thigh_pitch_rad + q
    a_s = a_t - d * k
    return (g.thigh_length_m * math.sin(a_t) + g.shank_length_m * math.sin(a_s),
            -g.thigh_length_m * math.cos(a_t) - g.shank_length_m * math.cos(a_s))


def start_height(g: SimGeometry, sides: list[int], angles: np.ndarray) -> float:
    """Body height at which, at these [leg, joint] angles, the lowest foot is 2 mm above the ground."""
    lowest = min(foot_xz(g, d, float(a[0]), float(a[1]))[1] for d, a in zip(sides, angles, strict=True))
    return -lowest + g.foot_radius_m + 0.002


def legs_xml(hips: list[tuple[float, float]], g: SimGeometry, limits: list[tuple[float, float] | None],
             armature: float, damping: float) -> str:
    """The legs' bodies: thigh, shank and foot per hip position, joints `j{leg}_{0|1}`."""
    out = []
    for i, ((x, y), d) in enumerate(zip(hips, knee_sides(hips, g), strict=True)):
        # the thigh's direction at q = 0 and the shank's at k = 0 (straight on from the thigh)
        tx, tz = d * math.sin(g.thigh_pitch_rad), -math.cos(g.thigh_pitch_rad)
        kx, kz = g.thigh_length_m * tx, g.thigh_length_m * tz
        fx, fz = g.shank_length_m * tx, g.shank_length_m * tz
        ranges = [f'range="{lim[0]:.6f} {lim[1]:.6f}" limited="true"' if lim else 'limited="false"'
                  for lim in limits]
        out.append(
            f'<body name="thigh{i}" pos="{x:.5f} {y:.5f} 0">'
            f'<joint name="j{i}_0" type="hinge" axis="0 -1 0" armature="{armature}" damping="{damping}" '
            f'{ranges[0]}/>'
            f'<geom type="capsule" size="0.025" mass="{g.thigh_mass_kg}" contype="0" conaffinity="0" '
            f'rgba=".15 .15 .15 1" fromto="0 0 0 {kx:.5f} 0 {kz:.5f}"/>'
            f'<body name="shank{i}" pos="{kx:.5f} 0 {kz:.5f}">'
            f'<joint name="j{i}_1" type="hinge" axis="0 {d} 0" armature="{armature}" damping="{damping}" '
            f'{ranges[1]}/>'
            f'<geom type="capsule" size="0.018" mass="{g.shank_mass_kg}" contype="0" conaffinity="0" '
            f'rgba=".8 .3 .1 1" fromto="0 0 0 {fx:.5f} 0 {fz:.5f}"/>'
            f'<geom name="foot{i}" type="sphere" size="{g.foot_radius_m}" mass="0.001" pos="{fx:.5f} 0 {fz:.5f}" '
            f'contype="2" conaffinity="1" friction="{g.foot_friction} 0.005 0.0001" rgba=".1 .1 .1 1"/>'
            f'</body></body>')
    return "\n      ".join(out)


def hips_xml(hips: list[tuple[float, float]], g: SimGeometry) -> str:
    """The hips' masses (the abduction motors, not modelled as joints), fixed on the body."""
    if g.hip_mass_kg <= 0:
        return ""
    return "".join(f'<geom type="sphere" size="0.05" mass="{g.hip_mass_kg}" pos="{x:.5f} {y:.5f} 0" contype="0" '
                   f'conaffinity="0" rgba=".3 .3 .3 1"/>' for x, y in hips)


def body_half_size(hips: list[tuple[float, float]]) -> tuple[float, float, float]:
    """The body box: from hip to hip in x and y (at least 5 cm), 0.18 m tall (ANYmal C's collision box)."""
    return (max(0.05, max(abs(x) for x, _ in hips)), max(0.05, max(abs(y) for _, y in hips)), 0.09)
