"""What a run's trace says: speed, roll and pitch, falls, flights, tracking, steps climbed.

`motion`, `stairs` and `transition` each return a part of the `gaitc simulate --json` report, its keys
in report order."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .model import STAIR_HALF_WIDTH_M, SimParams
from .trace import AFTER, BEFORE, DURING, Trace

DEG = 180 / math.pi


def fall_index(tr: Trace, fall_tilt_deg: float) -> int | None:
    """The first sample where the body tilted more than `fall_tilt_deg`, or None."""
    over = np.nonzero(tr.tilt * DEG > fall_tilt_deg)[0]
    return int(over[0]) if len(over) else None


def upright(tr: Trace, fall: int | None) -> np.ndarray:
    """Per sample: before any fall."""
    return np.arange(len(tr)) < (len(tr) if fall is None else fall)


def longest_run(mask: np.ndarray) -> int:
    """The most consecutive True samples."""
    best = cur = 0
    for a in mask:
        cur = cur + 1 if a else 0
        best = max(best, cur)
    return best


def angles(tr: Trace, sel: np.ndarray) -> dict[str, Any] | None:
    """Roll, pitch, tilt and body height over the samples `sel` (None when it selects none)."""
    return _angles(tr, sel) if sel.any() else None


def _angles(tr: Trace, sel: np.ndarray) -> dict[str, Any]:
    roll, pitch = tr.roll[sel], tr.pitch[sel]
    r, pch = np.abs(roll) * DEG, np.abs(pitch) * DEG
    return {"roll_mean_deg": float(r.mean()), "roll_max_deg": float(r.max()),
            "roll_rms_deg": float(np.sqrt((roll ** 2).mean()) * DEG),
            "pitch_mean_deg": float(pch.mean()), "pitch_max_deg": float(pch.max()),
            "pitch_rms_deg": float(np.sqrt((pitch ** 2).mean()) * DEG),
            "max_tilt_deg": float(tr.tilt[sel].max() * DEG),
            "min_body_height_m": float(tr.height[sel].min())}


def motion(tr: Trace, p: SimParams, duration: float) -> dict[str, Any]:
    """How the body moved over the whole run: speeds, drift, angles, falls, flights, tracking."""
    t = tr.time
    fall = fall_index(tr, p.fall_tilt_deg)
    airborne = ~(tr.feet_down | tr.body_down) & upright(tr, fall)  # a true flight: nothing touches, not tumbling
    second = t >= t[-1] / 2
    speed = (tr.x[-1] - tr.x_start) / duration
    steady = (tr.x[-1] - tr.x[second][0]) / (t[-1] - t[second][0]) if second.sum() > 1 else speed
    return {
        "forward_speed_m_s": float(speed),
        "steady_speed_m_s": float(steady),  # over the second half
        "lateral_drift_m": float(tr.y[-1] - tr.y[0]),
        "yaw_change_deg": float((tr.yaw[-1] - tr.yaw[0]) * DEG),
        **_angles(tr, np.ones(len(tr), dtype=bool)),
        "fell": fall is not None,
        "fell_at_s": float(t[fall]) if fall is not None else None,
        "body_ground_contact_fraction": float(tr.body_down.mean()),
        "airborne_fraction": float(airborne.mean()),
        "longest_airborne_s": float(longest_run(airborne) * p.timestep_s),
        "first_airborne_at_s": float(t[np.argmax(airborne)]) if airborne.any() else None,
        "max_hip_tracking_error_rad": float(tr.hip_error.max()),
        "mean_hip_tracking_error_rad": float(tr.hip_error.mean()),
        "max_joint_tracking_error_rad": float(tr.joint_error.max()),
        **foot_slip(tr, upright(tr, fall)),
        "final_x_m": float(tr.x[-1]),
        "final_height_above_ground_m": float(tr.height[-1]),
    }


def foot_slip(tr: Trace, sel: np.ndarray) -> dict[str, Any]:
    """The feet's mean horizontal speed while the table says they are in stance, over samples `sel`
    (before any fall): all feet together, per leg (None for a leg never in stance), and only
    while touching; and the fractions of the table's stance and of its flight the feet touched."""
    stance = tr.table_stance & sel[:, None]
    touching = stance & tr.foot_touch
    flight = ~tr.table_stance & sel[:, None]
    speeds = tr.foot_speed
    per_leg = [float(speeds[stance[:, i], i].mean()) if stance[:, i].any() else None
               for i in range(speeds.shape[1])]
    return {"foot_slip_m_s": float(speeds[stance].mean()) if stance.any() else None,
            "foot_slip_by_leg_m_s": per_leg,
            # the same, only while the foot does touch: the slip proper, without feet in the air
            "foot_slip_touching_m_s": float(speeds[touching].mean()) if touching.any() else None,
            # of the time the table says stance, how much the feet did touch the ground
            "stance_touch_fraction": float(touching.sum() / stance.sum()) if stance.any() else None,
            # of the time the table says flight, how much the feet touched the ground all the same
            "flight_touch_fraction": float((flight & tr.foot_touch).sum() / flight.sum()) if flight.any() else None}


def stairs(tr: Trace, p: SimParams) -> dict[str, Any]:
    """The steps climbed, with `p` the terrain's parameters (where the first step begins).

    Step k (1-based) begins at edge_k and its top is at k x rise. The body climbed it when,
    before any fall, its centre was over the step (past edge_k, and the whole body within the
    stairs' width, not walking beside them) and at least climb_clearance_m above its top."""
    before_fall = upright(tr, fall_index(tr, p.fall_tilt_deg))
    inside = np.abs(tr.y) + p.body_half_size_m[0] < STAIR_HALF_WIDTH_M
    climbed_at = []
    for k in range(1, p.stair_count + 1):
        edge = p.stair_start_m + (k - 1) * p.stair_tread_m
        on = before_fall & inside & (tr.x > edge) & (tr.z - k * p.stair_rise_m > p.climb_clearance_m)
        if not on.any():
            break
        climbed_at.append(float(tr.time[np.argmax(on)]))
    return {"start_m": p.stair_start_m, "rise_m": p.stair_rise_m, "tread_m": p.stair_tread_m,
            "count": p.stair_count, "steps_climbed": len(climbed_at), "climbed_at_s": climbed_at,
            "width_m": 2 * STAIR_HALF_WIDTH_M, "clearance_m": p.climb_clearance_m,
            "first_step_contact_s": tr.first_step_contact_s}


def transition(tr: Trace, history: list[tuple[float, str, str]], *, source: str, target: str,
               requested_at_s: float, duration_s: float, target_period_s: float) -> dict[str, Any]:
    """When the switch started and ended (from the player's history), and the body's angles
    before, during and after it."""
    started = next((at for at, what, _ in history if what == "transition"), None)
    ended = next((at for at, what, name in history if what == "gait" and name == target), None)
    x_at_end = None
    if ended is not None:
        x_at_end = float(tr.x[min(int(np.searchsorted(tr.time, ended - 1e-9)), len(tr) - 1)])
    return {"from": source, "to": target, "requested_at_s": requested_at_s, "started_at_s": started,
            "ended_at_s": ended, "x_at_end_m": x_at_end, "duration_s": duration_s,
            "target_period_s": target_period_s, "before": angles(tr, tr.mode == BEFORE),
            "during": angles(tr, tr.mode == DURING), "after": angles(tr, tr.mode == AFTER)}
