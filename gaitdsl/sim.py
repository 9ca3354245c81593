"""A physics check in MuJoCo (optional extra `gaitdsl[sim]`): play a gait on a RHex-like model.

The model is built from the robot declaration: a box body; one position-controlled hip per
declared leg, at the leg's declared `at (x, y)`, turning about the body's lateral axis; on
each hip a C-shaped leg (a half circle from hip to toe, bulging backward, made of capsules)
with a compliant passive joint half-way along it (a torsion spring and damper), so the leg
gives under load like RHex's fibreglass legs. Only legs (and the body) touch the ground.
The hips are driven by `gaitdsl.runtime.Player` at the physics rate (1 kHz): a PD servo
tracking the player's positions with its velocities as feed-forward.

The numbers are "RHex-like", not identified from the robot: see `SimParams` (and
docs/sim.md). What this checks is coarse and comparative: does the gait move the body
forward at about the speed the tables promise, does it keep the body level, does it fall.

`simulate(...)` returns a plain dict (the `gaitc simulate --json` document).
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from . import runtime as rt

SIM_SCHEMA = 1
# how long a transition's target runs after the switch ends, by default (seconds)
AFTER_SWITCH_S = {"flat": 2.0, "stairs": 10.0}
VIDEO_FORMATS = (".gif", ".mp4")  # --video: Pillow writes GIF; MP4 needs ffmpeg on PATH
STAIR_HALF_WIDTH_M = 1.5  # the steps are 3 m wide, centred on the start line


class SimUnavailable(ImportError):
    """MuJoCo is not installed."""


class SimSourceError(Exception):
    """The gait files have errors (diagnostics attached)."""

    def __init__(self, res):
        super().__init__("source errors")
        self.res = res


def import_mujoco():
    if "MUJOCO_GL" not in os.environ:
        os.environ["MUJOCO_GL"] = "egl"  # headless rendering; only matters for --render
    try:
        import mujoco  # noqa: F401
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise SimUnavailable("MuJoCo is not installed: install the sim extra (in a clone of gaitc: "
                             "pip install '.[sim]'; or pip install mujoco)") from e
    return mujoco


def available() -> bool:
    try:
        import_mujoco()
        return True
    except SimUnavailable:
        return False


@dataclass
class SimParams:
    """Model and controller parameters (SI units). Defaults are RHex-like (7 kg, 0.17 m legs)."""

    body_mass_kg: float = 6.5  # + 6 legs = about 7 kg, RHex's published mass
    body_half_size_m: tuple = (0.25, 0.09, 0.025)  # box: 0.5 x 0.18 x 0.05 m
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


# ----------------------------------------------------------------- model

def _leg_points(p: SimParams, n: int) -> np.ndarray:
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
    if terrain != "stairs" or x < p.stair_start_m or abs(y) > STAIR_HALF_WIDTH_M:
        return 0.0
    k = min(int((x - p.stair_start_m) / p.stair_tread_m) + 1, p.stair_count)
    return k * p.stair_rise_m


def build_xml(hips: list[tuple[float, float]], p: SimParams, terrain: str = "flat", z0: float = 0.3) -> str:
    """MJCF for a box body with one C leg per hip position (x, y), metres."""
    hx, hy, hz = p.body_half_size_m
    pts = _leg_points(p, p.leg_segments)
    half = p.leg_segments // 2
    knee = pts[half]
    seg_mass = p.leg_mass_kg / p.leg_segments
    legs = []
    for i, (x, y) in enumerate(hips):
        up = "".join(
            f'<geom type="capsule" size="{p.leg_radius_m}" mass="{seg_mass:.5f}" contype="2" conaffinity="1" '
            f'rgba=".15 .15 .15 1" fromto="{a[0]:.5f} {a[1]:.5f} {a[2]:.5f} {b[0]:.5f} {b[1]:.5f} {b[2]:.5f}"/>'
            for a, b in zip(pts[:half], pts[1:half + 1]))
        low = "".join(
            f'<geom type="capsule" size="{p.leg_radius_m}" mass="{seg_mass:.5f}" contype="2" conaffinity="1" '
            f'rgba=".8 .3 .1 1" fromto="{a[0] - knee[0]:.5f} 0 {a[2] - knee[2]:.5f} '
            f'{b[0] - knee[0]:.5f} 0 {b[2] - knee[2]:.5f}"/>'
            for a, b in zip(pts[half:-1], pts[half + 1:]))
        legs.append(
            f'<body name="leg{i}" pos="{x:.5f} {y:.5f} 0">'
            f'<joint name="hip{i}" type="hinge" axis="0 1 0" armature="{p.hip_armature_kgm2}"/>{up}'
            f'<body name="shin{i}" pos="{knee[0]:.5f} 0 {knee[2]:.5f}">'
            f'<joint name="knee{i}" type="hinge" axis="0 1 0" stiffness="{p.knee_stiffness_nm_rad}" '
            f'damping="{p.knee_damping_nms_rad}" range="-0.6 0.6" limited="true"/>{low}'
            f'</body></body>')
    acts = "".join(
        f'<position joint="hip{i}" kp="{p.hip_kp_nm_rad}" kv="{p.hip_kv_nms_rad}" ctrllimited="false" '
        f'forcelimited="true" forcerange="{-p.hip_torque_limit_nm} {p.hip_torque_limit_nm}"/>'
        for i in range(len(hips)))
    legs_xml = "\n      ".join(legs)
    return f"""<mujoco model="rhex_like">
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
      <geom name="torso" type="box" size="{hx} {hy} {hz}" mass="{p.body_mass_kg}" contype="2" conaffinity="1"
            rgba=".2 .35 .6 1"/>
      {legs_xml}
    </body>
  </worldbody>
  <actuator>{acts}</actuator>
</mujoco>
"""


# ----------------------------------------------------------------- tables from source

def _runtime_tables(path: str, name: str | None, allow_invalid: bool = True):
    """Check `path` and compile what it declares into runtime tables.

    Returns (library, start gait, the gait or transition simulated, its report dict, robot).
    """
    from .api import check, table_of
    from .loader import UsageError
    from .report import gait_report

    res = check([path])
    blocking = [d for d in res.errors if not (allow_invalid and d.code in ("G320", "G407"))]
    if blocking:
        raise SimSourceError(res)
    names = [n for n in res.reported if n in res.gaits or n in res.transitions]
    if name is not None:
        if name not in names:
            raise UsageError(f"{path} declares no gait or transition {name!r} (it has: {', '.join(names) or 'none'})")
    elif len(names) == 1:
        name = names[0]
    elif not names:
        raise UsageError(f"{path} declares no gait or transition")
    else:
        # a file with a transition and the gaits it imports: prefer the transition
        trs = [n for n in names if n in res.transitions]
        if len(trs) == 1:
            name = trs[0]
        else:
            raise UsageError(f"{path} declares several: {', '.join(names)}; choose one with --name")

    def gait_rt(gname):
        a = res.gaits[gname]
        t = table_of(res, gname)
        return rt.make_table("gait", {"name": gname, "period_s": float(a.gait.period)}, t.grid, t.position,
                             t.velocity, t.contact, t.legs, t.joints), gait_report(a)

    if name in res.gaits:
        tab, rep = gait_rt(name)
        return rt.Library([tab]), name, rep, res.gaits[name].gait.robot
    from .timeline import transition_report

    ta = res.transitions[name]
    rep = transition_report(ta)
    t = table_of(res, name)
    ttab = rt.make_table("transition", rep, t.grid, t.position, t.velocity, t.contact, t.legs, t.joints)
    src, _ = gait_rt(rep["from"])
    dst, _ = gait_rt(rep["to"])
    lib = rt.Library([src, dst, ttab])
    lib.check()
    return lib, rep["from"], rep, ta.transition.robot


# ----------------------------------------------------------------- simulation

def _roll_pitch_yaw(q) -> tuple[float, float, float, float]:
    w, x, y, z = q
    # rotation matrix rows used: R[2, :] (world z of body axes)
    r20 = 2 * (x * z - w * y)
    r21 = 2 * (y * z + w * x)
    r22 = 1 - 2 * (x * x + y * y)
    r10 = 2 * (x * y + w * z)
    r00 = 1 - 2 * (y * y + z * z)
    roll = math.atan2(r21, r22)
    pitch = math.asin(max(-1.0, min(1.0, -r20)))
    yaw = math.atan2(r10, r00)
    tilt = math.acos(max(-1.0, min(1.0, r22)))
    return roll, pitch, yaw, tilt


def simulate(path: str, duration: float | None = None, terrain: str = "flat", name: str | None = None,
             render: str | None = None, params: SimParams | None = None, lead_s: float = 1.0,
             after_s: float | None = None, video: str | None = None, video_fps: int = 25) -> dict:
    """Simulate a gait (for `duration` s, default 3) or a transition (its source gait for
    `lead_s`, then the switch, then its target; default duration: until `after_s` after the
    switch ends, by default 2 s on flat ground and 10 s on stairs). On stairs, the first step
    is `params.stair_start_m` ahead for a gait, `params.transition_stair_start_m` for a
    transition. `video` (a .gif, or .mp4 where ffmpeg is installed) records the run at
    `video_fps` frames per second of simulated time. Returns the report dict (see docs/sim.md)."""
    mujoco = import_mujoco()
    p = params or SimParams()
    lib, start, rep, robot = _runtime_tables(path, name)
    kind = rep["kind"]
    if terrain not in AFTER_SWITCH_S:
        raise ValueError(f"unknown terrain {terrain!r} (flat or stairs)")
    # the terrain's own parameters: only where the stairs begin depends on what is simulated
    tp = replace(p, stair_start_m=p.stair_start_m if kind == "gait" else p.transition_stair_start_m)
    hips = []
    for leg in robot.legs:
        if leg.position is None:
            raise ValueError(f"robot {robot.name}: leg {leg.id} has no `at` position; the model needs hip positions")
        hips.append((float(leg.position[0]), float(leg.position[1])))
    if len(robot.joints) != 1 or robot.joints[0].kind != "rotary":
        raise ValueError(f"robot {robot.name}: the RHex-like model needs exactly one rotary hip joint per leg "
                         f"(it has {', '.join(j.name + ' ' + j.kind for j in robot.joints) or 'none'})")
    player = rt.Player(lib, start)
    if kind == "transition":
        tr = lib.transitions[rep["name"]]
        if duration is None:
            wait = ((tr.source_phase - (lead_s / player.period_s) % 1.0) % 1.0) * player.period_s
            duration = lead_s + wait + tr.duration_s + (AFTER_SWITCH_S[terrain] if after_s is None else after_s)
    elif duration is None:
        duration = 3.0
    if not duration > 0:
        raise ValueError("--duration must be positive")
    if video is not None and Path(video).suffix.lower() not in VIDEO_FORMATS:
        raise ValueError(f"--video must end in {' or '.join(VIDEO_FORMATS)}, not {Path(video).name!r}")

    # start pose: the player's first frame; body high enough that the lowest toe just touches
    q0 = player.frame.position[:, 0].copy()
    pts = _leg_points(p, p.leg_segments)
    lowest = min(_rot_y(float(q), pts)[:, 2].min() for q in q0) - p.leg_radius_m
    z0 = -lowest + 0.002
    model = mujoco.MjModel.from_xml_string(build_xml(hips, tp, terrain, z0))
    data = mujoco.MjData(model)
    hip_q = [model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"hip{i}")] for i in range(len(hips))]
    data.qpos[hip_q] = q0
    data.ctrl[:] = q0
    mujoco.mj_forward(model, data)
    torso = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "torso")
    torso_geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "torso")
    ground = {mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")}
    steps = set()
    if terrain == "stairs":
        steps = {mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"step{k}") for k in range(p.stair_count)}
        ground |= steps
    first_step_contact = None
    ff = p.hip_kv_nms_rad / p.hip_kp_nm_rad
    dt = p.timestep_s

    for _ in range(int(round(p.settle_s / dt))):  # hold the start pose, let the body settle
        mujoco.mj_step(model, data)

    n = int(round(duration / dt))
    recorder = _Recorder(mujoco, model, torso, video_fps, dt) if video else None
    log = np.zeros((n, 9))  # t, x, y, z above terrain, roll, pitch, yaw, tilt, z
    feet = np.zeros(n, dtype=bool)  # any leg on the ground
    body = np.zeros(n, dtype=bool)  # the body box on the ground
    err = np.zeros(n)  # worst hip tracking error
    mode = np.zeros(n, dtype=np.int8)  # 0 before a requested switch, 1 in it, 2 after
    requested = False
    x0 = float(data.xpos[torso][0])
    for k in range(n):
        t = k * dt
        if kind == "transition" and not requested and t >= lead_s:
            player.request(rep["to"])
            requested = True
        f = player.step(dt)
        data.ctrl[:] = f.position[:, 0] + ff * f.velocity[:, 0]
        mujoco.mj_step(model, data)
        pos = data.xpos[torso]
        roll, pitch, yaw, tilt = _roll_pitch_yaw(data.xquat[torso])
        log[k] = (t + dt, pos[0], pos[1], pos[2] - terrain_height(tp, terrain, float(pos[0]), float(pos[1])), roll, pitch, yaw,
                  tilt, pos[2])
        err[k] = float(np.abs(data.qpos[hip_q] - f.position[:, 0]).max())
        on_feet = on_body = False
        for g1, g2 in data.contact.geom[:data.ncon].tolist():
            if first_step_contact is None and (g1 in steps or g2 in steps):
                first_step_contact = t + dt
            if g1 in ground or g2 in ground:
                if g1 == torso_geom or g2 == torso_geom:
                    on_body = True
                else:
                    on_feet = True
        feet[k], body[k] = on_feet, on_body
        mode[k] = 1 if player.in_transition else (2 if requested and len(player.history) > 1 else 0)
        if recorder is not None:
            recorder.maybe_capture(k, data)

    deg = 180 / math.pi
    tt = log[:, 0]
    over = np.nonzero(log[:, 7] * deg > p.fall_tilt_deg)[0]
    upright = np.arange(n) < (over[0] if len(over) else n)  # before any fall
    airborne = ~(feet | body) & upright  # a true flight: nothing touches, and not tumbling
    first_air = float(tt[np.argmax(airborne)]) if airborne.any() else None
    runs, cur = [], 0
    for a in airborne:
        cur = cur + 1 if a else 0
        runs.append(cur)
    second = tt >= tt[-1] / 2
    speed = (log[-1, 1] - x0) / duration
    steady = (log[-1, 1] - log[second][0, 1]) / (tt[-1] - log[second][0, 0]) if second.sum() > 1 else speed

    def angles(sel):
        if not sel.any():
            return None
        r, pch = np.abs(log[sel, 4]) * deg, np.abs(log[sel, 5]) * deg
        return {"roll_mean_deg": float(r.mean()), "roll_max_deg": float(r.max()),
                "roll_rms_deg": float(np.sqrt((log[sel, 4] ** 2).mean()) * deg),
                "pitch_mean_deg": float(pch.mean()), "pitch_max_deg": float(pch.max()),
                "pitch_rms_deg": float(np.sqrt((log[sel, 5] ** 2).mean()) * deg),
                "max_tilt_deg": float(log[sel, 7].max() * deg),
                "min_body_height_m": float(log[sel, 3].min())}

    every = np.ones(n, dtype=bool)
    out = {
        "gaitc_sim": SIM_SCHEMA,
        "simulated": {"kind": kind, "name": rep["name"], "robot": rep["robot"], "source": rep["source"],
                      "valid": bool(rep["validity"]["valid"]), "terrain": terrain, "duration_s": duration,
                      "settle_s": p.settle_s, "timestep_s": dt, "control_rate_hz": 1 / dt,
                      "engine": f"MuJoCo {mujoco.__version__}"},
        "model": {"legs": len(hips), "hips_m": [list(h) for h in hips], **asdict(p)},
        "forward_speed_m_s": float(speed),
        "steady_speed_m_s": float(steady),  # over the second half
        "lateral_drift_m": float(log[-1, 2] - log[0, 2]),
        "yaw_change_deg": float((log[-1, 6] - log[0, 6]) * deg),
        **angles(every),
        "fell": bool(len(over)),
        "fell_at_s": float(tt[over[0]]) if len(over) else None,
        "body_ground_contact_fraction": float(body.mean()),
        "airborne_fraction": float(airborne.mean()),
        "longest_airborne_s": float(max(runs, default=0) * dt),
        "first_airborne_at_s": first_air,
        "max_hip_tracking_error_rad": float(err.max()),
        "mean_hip_tracking_error_rad": float(err.mean()),
        "final_x_m": float(log[-1, 1]),
        "final_height_above_ground_m": float(log[-1, 3]),
    }
    if terrain == "stairs":
        # step k (1-based) begins at edge_k and its top is at k x rise. The body climbed it when,
        # before any fall, its centre was over the step (past edge_k, and the whole body within the
        # stairs' width, not walking beside them) and at least climb_clearance_m above its top.
        climbed_at = []
        inside = np.abs(log[:, 2]) + p.body_half_size_m[0] < STAIR_HALF_WIDTH_M
        for k in range(1, p.stair_count + 1):
            edge = tp.stair_start_m + (k - 1) * p.stair_tread_m
            on = upright & inside & (log[:, 1] > edge) & (log[:, 8] - k * p.stair_rise_m > p.climb_clearance_m)
            if not on.any():
                break
            climbed_at.append(float(tt[np.argmax(on)]))
        out["steps_climbed"] = len(climbed_at)
        out["stairs"] = {"start_m": tp.stair_start_m, "rise_m": p.stair_rise_m, "tread_m": p.stair_tread_m,
                         "count": p.stair_count, "steps_climbed": len(climbed_at), "climbed_at_s": climbed_at,
                         "width_m": 2 * STAIR_HALF_WIDTH_M, "clearance_m": p.climb_clearance_m,
                         "first_step_contact_s": first_step_contact}
    if kind == "gait":
        out["table_ground_speed_m_s"] = rep.get("ground_speed_m_s")
        out["period_s"] = rep["period_s"]
    else:
        starts = [h for h in player.history if h[1] == "transition"]
        ended = next((h[0] for h in player.history if h[1] == "gait" and h[2] == rep["to"]), None)
        out["transition"] = {
            "from": rep["from"], "to": rep["to"], "requested_at_s": lead_s,
            "started_at_s": starts[0][0] if starts else None,
            "ended_at_s": ended,
            "x_at_end_m": float(log[min(np.searchsorted(tt, ended - 1e-9), n - 1), 1]) if ended is not None else None,
            "duration_s": rep["duration_s"], "target_period_s": player.period_s,
            "before": angles(mode == 0), "during": angles(mode == 1), "after": angles(mode == 2),
        }
    if render:
        out["render"] = _render(mujoco, model, data, torso, render)
    if recorder is not None:
        out["video"] = recorder.write(video)
    return out


class _Recorder:
    """Frames of the run from a camera following the body, written once at the end."""

    def __init__(self, mujoco, model, torso, fps: int, dt: float):
        self.mujoco, self.torso = mujoco, torso
        self.every = max(1, int(round(1.0 / (fps * dt))))
        self.fps = 1.0 / (self.every * dt)
        self.frames: list[np.ndarray] = []
        self.error = None
        try:
            self.renderer = mujoco.Renderer(model, 360, 480)
        except Exception as e:  # no GL here: say so, keep the numbers
            self.renderer = None
            self.error = f"{type(e).__name__}: {e} (MUJOCO_GL={os.environ.get('MUJOCO_GL')})"

    def maybe_capture(self, k: int, data) -> None:
        if self.renderer is None or k % self.every:
            return
        self.renderer.update_scene(data, camera=_follow_camera(self.mujoco, data, self.torso, 1.5))
        self.frames.append(self.renderer.render().copy())

    def write(self, path: str) -> dict:
        if self.renderer is not None:
            self.renderer.close()
        if self.error or not self.frames:
            return {"ok": False, "error": self.error or "no frames (the run was shorter than one frame)"}
        target = Path(path)
        tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp{target.suffix}")
        try:
            if target.suffix.lower() == ".gif":
                from PIL import Image  # Pillow comes with matplotlib

                images = [Image.fromarray(f) for f in self.frames]
                images[0].save(tmp, save_all=True, append_images=images[1:], duration=round(1000 / self.fps), loop=0)
            else:
                ffmpeg = shutil.which("ffmpeg")
                if ffmpeg is None:
                    return {"ok": False, "error": "writing .mp4 needs ffmpeg on PATH (none here); use a .gif"}
                h, w, _ = self.frames[0].shape
                cmd = [ffmpeg, "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}",
                       "-r", f"{self.fps:g}", "-i", "-", "-pix_fmt", "yuv420p", str(tmp)]
                r = subprocess.run(cmd, input=b"".join(f.tobytes() for f in self.frames), capture_output=True)
                if r.returncode != 0:
                    return {"ok": False, "error": f"ffmpeg failed: {r.stderr.decode(errors='replace').strip()[:200]}"}
            os.replace(tmp, target)
        finally:
            if tmp.exists():
                tmp.unlink()
        return {"ok": True, "path": str(target), "frames": len(self.frames), "fps": self.fps}


def _follow_camera(mujoco, data, torso, distance: float):
    """A camera looking at the body from behind and to the side, `distance` m away."""
    cam = mujoco.MjvCamera()
    cam.lookat[:] = data.xpos[torso]
    cam.distance, cam.azimuth, cam.elevation = distance, 135.0, -20.0
    return cam


def _render(mujoco, model, data, torso, path) -> dict:
    try:
        r = mujoco.Renderer(model, 480, 640)
        r.update_scene(data, camera=_follow_camera(mujoco, data, torso, 1.3))
        img = r.render()
        r.close()
    except Exception as e:  # no GL here: say so, but keep the numbers
        return {"ok": False, "error": f"{type(e).__name__}: {e} (MUJOCO_GL={os.environ.get('MUJOCO_GL')})"}
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    plt.imsave(path, img)
    return {"ok": True, "path": str(path), "backend": os.environ.get("MUJOCO_GL")}


def summary_text(r: dict) -> str:
    s = r["simulated"]
    lines = [f"simulated {s['kind']} {s['name']} on {s['robot']} ({'valid' if s['valid'] else 'INVALID'}), "
             f"{s['terrain']} terrain, {s['duration_s']:.3g} s at {s['control_rate_hz']:.0f} Hz, {s['engine']}",
             f"  forward speed    {r['forward_speed_m_s']:.3f} m/s (second half {r['steady_speed_m_s']:.3f} m/s"
             + (f"; tables say {r['table_ground_speed_m_s']:.3f} m/s)" if r.get("table_ground_speed_m_s") else ")"),
             f"  roll             mean {r['roll_mean_deg']:.2f}°, max {r['roll_max_deg']:.2f}°",
             f"  pitch            mean {r['pitch_mean_deg']:.2f}°, max {r['pitch_max_deg']:.2f}°",
             f"  min body height  {r['min_body_height_m']:.3f} m above the ground",
             f"  body on ground   {100 * r['body_ground_contact_fraction']:.1f} % of the time; airborne "
             f"{100 * r['airborne_fraction']:.1f} % (longest {r['longest_airborne_s'] * 1000:.0f} ms)",
             f"  hip tracking     max error {r['max_hip_tracking_error_rad']:.3f} rad",
             f"  fell             {'yes' if r['fell'] else 'no'}"]
    if "stairs" in r:
        st = r["stairs"]
        lines.append(f"  stairs           climbed {st['steps_climbed']} of {st['count']} steps "
                     f"({st['rise_m']:g} m rise, {st['tread_m']:g} m tread, first at {st['start_m']:g} m)")
    if "transition" in r:
        t = r["transition"]
        if t["ended_at_s"] is None:  # --duration ended the run first
            lines.append(f"  transition       {t['from']} -> {t['to']}: requested at {t['requested_at_s']:.3f} s, "
                         + (f"started {t['started_at_s']:.3f} s, " if t["started_at_s"] is not None else "")
                         + "not finished when the run ended")
        else:
            lines.append(f"  transition       {t['from']} -> {t['to']}: started {t['started_at_s']:.3f} s, ended "
                         f"{t['ended_at_s']:.3f} s; {t['to']} then ran at {t['target_period_s']:.4g} s")
        d = t["during"]
        if d:
            lines.append(f"  during it        roll max {d['roll_max_deg']:.2f}°, pitch max {d['pitch_max_deg']:.2f}°, "
                         f"min height {d['min_body_height_m']:.3f} m")
    if "render" in r:
        rr = r["render"]
        lines.append(f"  render           {'wrote ' + rr['path'] if rr['ok'] else 'failed: ' + rr['error']}")
    if "video" in r:
        v = r["video"]
        done = f"wrote {v['path']} ({v['frames']} frames at {v['fps']:g} fps)" if v["ok"] else f"failed: {v['error']}"
        lines.append(f"  video            {done}")
    return "\n".join(lines)
