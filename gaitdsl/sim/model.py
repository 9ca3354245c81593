"""The MuJoCo model built from a robot declaration, on flat ground or stairs; here RHex's C legs.

(Legs with a hip and a knee are `legged`'s; `load` builds either.) A box body; one
position-controlled hip per declared leg, at the leg's declared `at (x, y)`,
turning about the body's lateral axis; on each hip a C-shaped leg (a half circle from hip to
toe, made of capsules) with a compliant passive joint half-way along it (a torsion spring and
damper), so the leg gives under load like RHex's fibreglass legs. Only legs (and the body)
touch the ground.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import Any, Literal

import numpy as np

from ..model import Robot, SimGeometry
from . import legged

STAIR_HALF_WIDTH_M = 1.5  # the steps are 3 m wide, centred on the start line


@dataclass
class SimParams:
    """Model and controller parameters (SI units). Defaults are RHex-like (7 kg, 0.17 m legs)."""

    body_mass_kg: float = 6.5  # + 6 legs = about 7 kg, RHex's published mass
    body_half_size_m: tuple[float, float, float] = (0.25, 0.09, 0.025)  # box: 0.5 x 0.18 x 0.05 m
    leg_length_m: float = 0.17  # hip to toe (the half circle's diameter)
    # which way the C's arc bulges at hip angle 0 (toe straight down): "backward" or "forward".
    # The gaits sweep their stance mostly ahead of the hip (tripod: -0.52 to +0.17 rad), and a C
    # only rolls on its arc on the side it bulges to; on the other side it stands on its toe tip
    # like a spoke (a rimless wheel), and the tripod bounced on 1-2 legs and veered (docs/sim.md).
    leg_bulge: str = "backward"
    leg_mass_kg: float = 0.08
    leg_radius_m: float = 0.012  # capsule radius
    leg_segments: int = 6  # capsules per C
    knee_stiffness_nm_rad: float = 18.0  # ≈ 2500 N/m radial at the toe
    knee_damping_nms_rad: float = 0.05
    hip_kp_nm_rad: float = 40.0
    hip_kv_nms_rad: float = 1.0
    hip_torque_limit_nm: float = 15.0
    hip_armature_kgm2: float = 0.005  # reflected motor inertia
    friction: float = 1.0
    # legs with a hip and a knee (gaitdsl.sim.legged): the servos and drives of MuJoCo Menagerie's
    # anybotics_anymal_c/anymal_c.xml (position kp 100, force range ±80 N·m, joint damping 1);
    # kv and the armature are designed here
    joint_kp_nm_rad: float = 100.0
    joint_kv_nms_rad: float = 2.0
    joint_torque_limit_nm: float = 80.0
    joint_damping_nms_rad: float = 1.0
    joint_armature_kgm2: float = 0.01
    timestep_s: float = 0.001  # physics and control rate: 1 kHz
    settle_s: float = 0.5  # hold the start pose this long before playing
    fall_tilt_deg: float = 60.0  # "fell": the body tilted more than this
    stair_rise_m: float = 0.05
    stair_tread_m: float = 0.30
    stair_count: int = 6
    stair_start_m: float = 0.6  # flat run-up before the first step, for a gait
    # for a transition: its source gait's 1 s lead and the switch (they end at about 0.53 m with
    # the tripod -> stair transitions) happen on flat ground, then its target meets the stairs
    transition_stair_start_m: float = 1.3
    climb_clearance_m: float = 0.1  # "climbed step k": body centre past its edge, this high above its top


def leg_points(p: SimParams, n: int) -> np.ndarray:
    """Points of the C in the hip frame (x forward, z up) at hip angle 0: hip to toe.

    The arc bulges to -x for `leg_bulge` "backward", to +x for "forward". A positive hip angle
    moves the toe backward, so in a stance ahead of the hip (negative angles) a backward-bulging
    C touches the ground on its arc and rolls along it toward the toe, as RHex's legs do."""
    if p.leg_bulge not in ("backward", "forward"):
        raise ValueError(f"leg_bulge must be 'backward' or 'forward', not {p.leg_bulge!r}")
    r = p.leg_length_m / 2
    side = -1.0 if p.leg_bulge == "backward" else 1.0
    a = np.linspace(0.0, math.pi, n + 1)
    return np.stack([side * r * np.sin(a), np.zeros_like(a), -r + r * np.cos(a)], axis=1)


def c_leg_advance(p: SimParams, q0: float, q1: float, samples: int = 400) -> float:
    """How far a rigid C rolling without slip from hip angle `q0` to `q1` (rad) carries the hip,
    per radian (m/rad): the arc rolled on the ground plus the hip's move over the contact point.
    The tables' strides assume `leg_length_m` (docs/sim.md, "Why the tripod is slower")."""
    pts = leg_points(p, 4000)
    r = p.leg_length_m / 2
    xs = []
    for q in np.linspace(q0, q1, samples):
        rot = _rot_y(float(q), pts)
        i = int(np.argmin(rot[:, 2]))  # the lowest point of the C touches the ground
        xs.append(r * math.pi * i / (len(pts) - 1) - rot[i, 0])
    return float((xs[-1] - xs[0]) / (q1 - q0))


def _rot_y(theta: float, pts: np.ndarray) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    x, z = pts[:, 0], pts[:, 2]
    return np.stack([x * c + z * s, pts[:, 1], -x * s + z * c], axis=1)


def _terrain_xml(p: SimParams, terrain: str) -> str:
    """The floor, and for `stairs` one box per step (p.stair_start_m is where the first begins)."""
    out = ['<geom name="floor" type="plane" size="30 30 0.1" contype="1" conaffinity="1" material="grid"/>']
    if terrain == "stairs":
        for k in range(p.stair_count):
            top = (k + 1) * p.stair_rise_m
            x0 = p.stair_start_m + k * p.stair_tread_m
            length = (p.stair_count - k) * p.stair_tread_m + 2.0  # each step runs on to the landing
            out.append(f'<geom name="step{k}" type="box" contype="1" conaffinity="1" rgba=".6 .6 .65 1" '
                       f'pos="{x0 + length / 2:.4f} 0 {top - p.stair_rise_m / 2:.4f}" '
                       f'size="{length / 2:.4f} {STAIR_HALF_WIDTH_M} {p.stair_rise_m / 2:.4f}"/>')
    elif terrain != "flat":
        raise ValueError(f"unknown terrain {terrain!r} (flat or stairs)")
    return "\n    ".join(out)


def terrain_height(p: SimParams, terrain: str, x: float, y: float = 0.0) -> float:
    """Height of the ground under (x, y), metres."""
    if terrain != "stairs" or x < p.stair_start_m or abs(y) > STAIR_HALF_WIDTH_M:
        return 0.0
    k = min(int((x - p.stair_start_m) / p.stair_tread_m) + 1, p.stair_count)
    return k * p.stair_rise_m


def build_xml(hips: list[tuple[float, float]], p: SimParams, terrain: str = "flat", z0: float = 0.3) -> str:
    """MJCF for a box body with one C leg per hip position (x, y), metres."""
    pts = leg_points(p, p.leg_segments)
    half = p.leg_segments // 2
    knee = pts[half]
    seg_mass = p.leg_mass_kg / p.leg_segments
    legs = []
    for i, (x, y) in enumerate(hips):
        up = "".join(
            f'<geom type="capsule" size="{p.leg_radius_m}" mass="{seg_mass:.5f}" contype="2" conaffinity="1" '
            f'rgba=".15 .15 .15 1" fromto="{a[0]:.5f} {a[1]:.5f} {a[2]:.5f} {b[0]:.5f} {b[1]:.5f} {b[2]:.5f}"/>'
            for a, b in zip(pts[:half], pts[1:half + 1], strict=True))
        low = "".join(
            f'<geom type="capsule" size="{p.leg_radius_m}" mass="{seg_mass:.5f}" contype="2" conaffinity="1" '
            f'rgba=".8 .3 .1 1" fromto="{a[0] - knee[0]:.5f} 0 {a[2] - knee[2]:.5f} '
            f'{b[0] - knee[0]:.5f} 0 {b[2] - knee[2]:.5f}"/>'
            for a, b in zip(pts[half:-1], pts[half + 1:], strict=True))
        legs.append(
            f'<body name="leg{i}" pos="{x:.5f} {y:.5f} 0">'
            f'<joint name="j{i}_0" type="hinge" axis="0 1 0" armature="{p.hip_armature_kgm2}"/>{up}'
            f'<body name="shin{i}" pos="{knee[0]:.5f} 0 {knee[2]:.5f}">'
            f'<joint name="knee{i}" type="hinge" axis="0 1 0" stiffness="{p.knee_stiffness_nm_rad}" '
            f'damping="{p.knee_damping_nms_rad}" range="-0.6 0.6" limited="true"/>{low}'
            f'</body></body>')
    acts = "".join(
        f'<position joint="j{i}_0" kp="{p.hip_kp_nm_rad}" kv="{p.hip_kv_nms_rad}" ctrllimited="false" '
        f'forcelimited="true" forcerange="{-p.hip_torque_limit_nm} {p.hip_torque_limit_nm}"/>'
        for i in range(len(hips)))
    hx, hy, hz = p.body_half_size_m
    torso = (f'<geom name="torso" type="box" size="{hx} {hy} {hz}" mass="{p.body_mass_kg}" contype="2" '
             f'conaffinity="1" rgba=".2 .35 .6 1"/>')
    return _mjcf("rhex_like", p, terrain, z0, torso, "\n      ".join(legs), acts)


def build_legged_xml(hips: list[tuple[float, float]], g: SimGeometry, limits: list[tuple[float, float] | None],
                     p: SimParams, terrain: str = "flat", z0: float = 0.6) -> str:
    """MJCF for a box body with a thigh, a shank and a foot sphere per hip position (gaitdsl.sim.legged)."""
    hx, hy, hz = legged.body_half_size(hips)
    torso = (f'<geom name="torso" type="box" size="{hx} {hy} {hz}" mass="{g.body_mass_kg}" contype="2" '
             f'conaffinity="1" rgba=".2 .35 .6 1"/>' + legged.hips_xml(hips, g))
    legs = legged.legs_xml(hips, g, limits, p.joint_armature_kgm2, p.joint_damping_nms_rad)
    acts = "".join(
        f'<position joint="j{i}_{j}" kp="{p.joint_kp_nm_rad}" kv="{p.joint_kv_nms_rad}" ctrllimited="false" '
        f'forcelimited="true" forcerange="{-p.joint_torque_limit_nm} {p.joint_torque_limit_nm}"/>'
        for i in range(len(hips)) for j in range(2))
    return _mjcf("legged", p, terrain, z0, torso, legs, acts)


def _mjcf(name: str, p: SimParams, terrain: str, z0: float, torso: str, legs: str, acts: str) -> str:
    return f"""<mujoco model="{name}">
  <compiler angle="radian"/>
  <option timestep="{p.timestep_s}" integrator="implicitfast"/>
  <default><geom friction="{p.friction} 0.005 0.0001" condim="3"/></default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1=".85 .85 .85" rgb2=".7 .7 .7" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="20 20"/>
  </asset>
  <visual><global offwidth="640" offheight="480"/><quality shadowsize="4096"/></visual>
  <worldbody>
    <!-- a shadowless sun for the whole floor, and a spot over the robot for its shadow: a
         shadow map stretched over the whole floor is too coarse and speckles it with acne -->
    <light pos="0 0 4" dir="0 0 -1" directional="true" castshadow="false" diffuse=".7 .7 .7"/>
    {_terrain_xml(p, terrain)}
    <body name="torso" pos="0 0 {z0:.5f}">
      <freejoint name="root"/>
      <light name="spot" mode="trackcom" pos="0 0 2.5" dir="0 0 -1" cutoff="35" exponent="2" diffuse=".35 .35 .35"
             castshadow="true"/>
      {torso}
      {legs}
    </body>
  </worldbody>
  <actuator>{acts}</actuator>
</mujoco>
"""


LegKind = Literal["c_leg", "hip_knee"]


def hip_positions(robot: Robot) -> list[tuple[float, float]]:
    """Each leg's hip (x, y), metres; `ValueError` for a leg without `at`."""
    hips = []
    for leg in robot.legs:
        if leg.position is None:
            raise ValueError(f"robot {robot.name}: leg {leg.id} has no `at` position; the model needs hip positions")
        hips.append((float(leg.position[0]), float(leg.position[1])))
    return hips


def leg_kind(robot: Robot) -> LegKind:
    """Which model the robot's legs get: RHex's C legs (one rotary joint) or a hip and a knee
    (two joints: the first the hip's pitch, the second the knee); `ValueError` otherwise."""
    js = robot.joints
    if len(js) == 1 and js[0].kind == "rotary":
        return "c_leg"
    if len(js) == 2:
        return "hip_knee"
    raise ValueError(f"robot {robot.name}: the model needs one rotary joint per leg (RHex-like C legs) or two "
                     f"joints, a hip pitch then a knee (it has "
                     f"{', '.join(j.name + ' ' + j.kind for j in js) or 'none'})")


def start_height(p: SimParams, hip_angles: np.ndarray) -> float:
    """Body height at which, at these hip angles, the lowest toe is 2 mm above the ground."""
    pts = leg_points(p, p.leg_segments)
    lowest = min(_rot_y(float(q), pts)[:, 2].min() for q in hip_angles) - p.leg_radius_m
    return float(-lowest + 0.002)


@dataclass
class Model:
    """A compiled MuJoCo model and its state, with the ids the run reads."""

    model: Any  # mujoco.MjModel
    data: Any  # mujoco.MjData
    joint_qpos: list[int]  # qpos address of each driven joint, leg-major ([leg, joint] flattened)
    torso: int  # body id
    torso_geom: int
    ground: set[int]  # geoms that are ground: the floor and the steps
    steps: set[int]
    kind: LegKind
    geom_leg: np.ndarray  # per geom: the leg it belongs to, or -1
    foot_body: list[int]  # per leg: the body that carries its foot
    foot_point: np.ndarray  # per leg: the foot's point in that body's frame (toe, or sphere bottom at rest)
    ctrl_lo: np.ndarray  # per actuator: the joint's limits (-inf, inf for a rotary joint)
    ctrl_hi: np.ndarray
    max_speed: np.ndarray  # per actuator: the joint's `max speed`, inf without one
    feed_forward: np.ndarray  # per actuator: kv/kp, the velocity feed-forward gain
    geometry: dict[str, Any]  # what the report's `model` says of the legs


def load(mujoco: Any, robot: Robot, p: SimParams, terrain: str, angles: np.ndarray) -> Model:
    """Compile `robot`'s model, standing at the [leg, joint] `angles`, its lowest foot just above the ground."""
    hips = hip_positions(robot)
    kind = leg_kind(robot)
    n = len(hips)
    joints = robot.joints
    if kind == "c_leg":
        g_sim = robot.sim
        if g_sim is not None:  # RHex's C legs read only the body's mass and the feet's friction
            p = replace(p, body_mass_kg=g_sim.body_mass_kg if "body mass" in g_sim.declared else p.body_mass_kg,
                        friction=g_sim.foot_friction if "foot friction" in g_sim.declared else p.friction)
        xml = build_xml(hips, p, terrain, start_height(p, angles[:, 0]))
        ff = np.full(n, p.hip_kv_nms_rad / p.hip_kp_nm_rad)
        pts = leg_points(p, p.leg_segments)
        toe = pts[-1] - pts[p.leg_segments // 2]
        geometry: dict[str, Any] = {"legs": "c_leg"}
    else:
        g = legged.geometry(robot)
        sides = legged.knee_sides(hips, g)
        limits = [(j.lower, j.upper) if j.kind == "limited" and j.lower is not None and j.upper is not None
                  else None for j in joints]
        xml = build_legged_xml(hips, g, limits, p, terrain,
                               legged.start_height(g, sides, angles))
        ff = np.full(2 * n, p.joint_kv_nms_rad / p.joint_kp_nm_rad)
        geometry = {"legs": "hip_knee", "knee_sides": ["forward" if d > 0 else "backward" for d in sides],
                    **{k: (sorted(v) if isinstance(v, frozenset) else v) for k, v in asdict(g).items()}}
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)

    def ident(kind: Any, name: str) -> int:
        return int(mujoco.mj_name2id(model, kind, name))

    J = mujoco.mjtObj.mjOBJ_JOINT
    nj = angles.shape[1]
    joint_qpos = [int(model.jnt_qposadr[ident(J, f"j{i}_{j}")]) for i in range(n) for j in range(nj)]
    data.qpos[joint_qpos] = angles.reshape(-1)
    data.ctrl[:] = angles.reshape(-1)
    mujoco.mj_forward(model, data)
    steps = set()
    if terrain == "stairs":
        steps = {ident(mujoco.mjtObj.mjOBJ_GEOM, f"step{k}") for k in range(p.stair_count)}
    B = mujoco.mjtObj.mjOBJ_BODY
    geom_leg = np.full(model.ngeom, -1, dtype=np.int64)
    leg_bodies = {}
    for i in range(n):
        for b in ((f"leg{i}", f"shin{i}") if kind == "c_leg" else (f"thigh{i}", f"shank{i}")):
            leg_bodies[ident(B, b)] = i
    for gi in range(model.ngeom):
        geom_leg[gi] = leg_bodies.get(int(model.geom_bodyid[gi]), -1)
    if kind == "c_leg":
        foot_body = [ident(B, f"shin{i}") for i in range(n)]
        foot_point = np.array([toe] * n)
    else:
        foot_body = [ident(B, f"shank{i}") for i in range(n)]
        foot_point = np.array([model.geom_pos[ident(mujoco.mjtObj.mjOBJ_GEOM, f"foot{i}")]
                               - np.array([0.0, 0.0, g.foot_radius_m]) for i in range(n)])
    lo = np.array([j.lower if j.kind == "limited" and j.lower is not None else -np.inf for j in joints] * n)
    hi = np.array([j.upper if j.kind == "limited" and j.upper is not None else np.inf for j in joints] * n)
    vmax = np.array([j.max_speed if j.max_speed is not None else np.inf for j in joints] * n)
    return Model(model=model, data=data, joint_qpos=joint_qpos, torso=ident(B, "torso"),
                 torso_geom=ident(mujoco.mjtObj.mjOBJ_GEOM, "torso"),
                 ground={ident(mujoco.mjtObj.mjOBJ_GEOM, "floor")} | steps, steps=steps, kind=kind,
                 geom_leg=geom_leg, foot_body=foot_body, foot_point=foot_point, ctrl_lo=lo, ctrl_hi=hi,
                 max_speed=vmax, feed_forward=ff, geometry=geometry)
