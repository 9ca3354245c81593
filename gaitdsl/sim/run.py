"""The run: hold the start pose, then step the physics at 1 kHz with the joints driven by the player.

Each joint is a PD servo (MuJoCo's position actuator) tracking `gaitdsl.runtime.Player`'s
positions (slewed at the joint's `max speed`, within its limits), with its velocities as
feed-forward.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .. import runtime as rt
from .model import Model, SimParams, terrain_height
from .steer import SteeredPlayer
from .trace import AFTER, BEFORE, DURING, Trace
from .video import Recorder


def orientation(q: Any) -> tuple[float, float, float, float]:
    """(roll, pitch, yaw, tilt) in radians of the unit quaternion (w, x, y, z)."""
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


def settle(mujoco: Any, m: Model, p: SimParams) -> None:
    """Hold the start pose for `p.settle_s`, letting the body come to rest on its legs."""
    for _ in range(int(round(p.settle_s / p.timestep_s))):
        mujoco.mj_step(m.model, m.data)


def run(mujoco: Any, m: Model, player: rt.Player | SteeredPlayer, p: SimParams, terrain: str, duration: float, *,
        switch_to: str | None = None, lead_s: float = 1.0, recorder: Recorder | None = None,
        requests: list[tuple[float, str]] | None = None) -> Trace:
    """Settle, then play `duration` s; with `switch_to`, request that gait after `lead_s` s, or
    each (time s, gait) of `requests` in turn (each after the previous switch has started).
    `player` may be a `steer.SteeredPlayer` (a family steered by its own commands; no requests).

    `recorder` (a `video.Recorder`) is offered every step."""
    plan = list(requests or [])
    if switch_to is not None:
        plan.insert(0, (lead_s, switch_to))
    plan.sort(key=lambda r: r[0])
    settle(mujoco, m, p)
    dt = p.timestep_s
    n = int(round(duration / dt))
    legs = len(m.foot_body)
    tr = Trace.zeros(n, legs)
    jacp = np.zeros((3, m.model.nv))
    # the servo's set point: the player's position, slewed at the joint's `max speed` and held
    # within its limits; velocity feed-forward likewise capped
    held = m.data.ctrl.copy()
    tr.x_start = float(m.data.xpos[m.torso][0])
    requested = False
    last: str | None = None
    for k in range(n):
        t = k * dt
        # the next request waits for the previous one's gait to be running
        if plan and t >= plan[0][0] and not player.in_transition and player.gait == (last or player.gait):
            last = plan.pop(0)[1]
            player.request(last)
            requested = True
        f = player.step(dt)
        want = f.position.reshape(-1)
        held, m.data.ctrl[:] = set_points(held, want, f.velocity.reshape(-1), m, dt)
        mujoco.mj_step(m.model, m.data)
        _sample(tr, k, t + dt, m, p, terrain, want, f.position.shape[1])
        tr.table_stance[k] = f.contact.astype(bool)
        _foot_speeds(mujoco, m, tr.foot_speed[k], tr.foot_touch[k], jacp)
        if player.in_transition:
            tr.mode[k] = DURING
        else:
            tr.mode[k] = AFTER if requested and len(player.history) > 1 else BEFORE
        if recorder is not None:
            recorder.maybe_capture(k, m.data)
    return tr


def set_points(held: np.ndarray, position: np.ndarray, velocity: np.ndarray, m: Model,
               dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The servos' next (held position, control): the player's `position` approached from `held`
    at most at each joint's `max speed`, within its limits; the control adds the velocity
    feed-forward, the velocity capped at the same speed."""
    step = m.max_speed * dt
    nxt = np.clip(np.clip(position, held - step, held + step), m.ctrl_lo, m.ctrl_hi)
    return nxt, nxt + m.feed_forward * np.clip(velocity, -m.max_speed, m.max_speed)


def _foot_speeds(mujoco: Any, m: Model, out: np.ndarray, touch: np.ndarray, jacp: np.ndarray) -> None:
    """Each foot's horizontal speed at its ground point: where it touches the ground, else its
    lowest point (the toe, or the sphere's bottom), as a point moving with the leg."""
    data = m.data
    point: dict[int, tuple[np.ndarray, int]] = {}
    for c in data.contact[:data.ncon]:
        g1, g2 = int(c.geom[0]), int(c.geom[1])
        if g1 in m.ground or g2 in m.ground:
            g = g2 if g1 in m.ground else g1
            leg = int(m.geom_leg[g])
            if leg >= 0 and leg not in point:
                point[leg] = (np.array(c.pos), int(m.model.geom_bodyid[g]))
    for leg, foot in enumerate(m.foot_body):
        touching = point.get(leg)
        touch[leg] = touching is not None
        if touching is not None:
            at, body = touching
        else:
            at, body = data.xpos[foot] + data.xmat[foot].reshape(3, 3) @ m.foot_point[leg], foot
        mujoco.mj_jac(m.model, data, jacp, None, at, body)
        v = jacp @ data.qvel
        out[leg] = math.hypot(v[0], v[1])


def _sample(tr: Trace, k: int, t: float, m: Model, p: SimParams, terrain: str, commanded: np.ndarray,
            joints: int) -> None:
    """Record sample `k` (time `t`) of the model's state after a step."""
    data = m.data
    x, y, z = (float(v) for v in data.xpos[m.torso])
    tr.time[k], tr.x[k], tr.y[k], tr.z[k] = t, x, y, z
    tr.height[k] = z - terrain_height(p, terrain, x, y)
    tr.roll[k], tr.pitch[k], tr.yaw[k], tr.tilt[k] = orientation(data.xquat[m.torso])
    err = np.abs(data.qpos[m.joint_qpos] - commanded)
    tr.hip_error[k] = float(err[::joints].max())
    tr.joint_error[k] = float(err.max())
    on_feet = on_body = False
    for g1, g2 in data.contact.geom[:data.ncon].tolist():
        if tr.first_step_contact_s is None and (g1 in m.steps or g2 in m.steps):
            tr.first_step_contact_s = t
        if g1 in m.ground or g2 in m.ground:
            if g1 == m.torso_geom or g2 == m.torso_geom:
                on_body = True
            else:
                on_feet = True
    tr.feet_down[k], tr.body_down[k] = on_feet, on_body
