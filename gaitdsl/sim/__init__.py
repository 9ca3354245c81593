"""A physics check in MuJoCo (optional extra `gaitdsl[sim]`): play a gait on a model of its robot.

The stages, one module each:
- `tables`: the gait or transition, from a checked `Result`, as runtime tables for the player;
- `model`: the MuJoCo model built from the robot declaration (`SimParams`, the terrain): RHex's
  C legs for one rotary joint per leg, `legged`'s thigh, shank and foot for a hip and a knee;
- `run`: the 1 kHz loop, the joints driven by `gaitdsl.runtime.Player`, recording a `Trace`;
- `trace`: the run as named arrays (time, body position, roll, pitch, yaw, tilt, contacts);
- `metrics`: what the trace says (speed, roll/pitch, falls, flights, steps climbed);
- `steer`: a one-parameter family steered live by (time, value) commands (`simulate_steered`);
- `video`: a video of the run, a frame at its end.

The C legs' numbers are "RHex-like", not identified from the robot; a legged robot's links
and masses are its `sim { … }` block's: see `SimParams`, `model.SimGeometry` and docs/sim.md.
What this checks is coarse and comparative: does the gait move the body
forward at about the speed the tables promise, does it keep the body level, does it fall.

`simulate(res, name, ...)` returns a plain dict (the `gaitc simulate --json` document).
"""

from __future__ import annotations

from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

from .. import codes
from .. import runtime as rt
from ..api import INVALIDITY, Result
from . import metrics, steer, tables
from .engine import SimUnavailable, available, import_mujoco
from .model import STAIR_HALF_WIDTH_M, SimParams, build_xml, hip_positions, leg_kind, load, terrain_height
from .run import run
from .steer import SteeredPlayer, SteerError, parse_steer
from .steer import plan as steer_plan
from .steer import report as steer_report
from .summary import summary_text
from .tables import Played, SimSourceError, played
from .trace import AFTER, DURING, Trace
from .video import VIDEO_FORMATS, Recorder
from .video import render as render_frame

__all__ = ["AFTER_SWITCH_S", "SIM_SCHEMA", "STAIR_HALF_WIDTH_M", "STEER_AFTER_S", "VIDEO_FORMATS", "SimParams",
           "SimSourceError", "SimUnavailable", "SteerError", "Trace", "available", "build_xml", "import_mujoco",
           "parse_steer", "simulate", "simulate_plan", "simulate_steered", "summary_text", "terrain_height"]

SIM_SCHEMA = 1
# how long a transition's target runs after the switch ends, by default (seconds)
AFTER_SWITCH_S = {"flat": 2.0, "stairs": 10.0}
# how long a steered run goes on after its last command, by default (seconds)
STEER_AFTER_S = 3.0


def simulate(res: Result, name: str, *, duration: float | None = None, terrain: str = "flat",
             render: str | None = None, video: str | None = None, params: SimParams | None = None,
             lead_s: float = 1.0, after_s: float | None = None, video_fps: int = 25) -> dict[str, Any]:
    """Simulate gait or transition `name` of the checked `res`.

    A gait runs for `duration` s, default 3. A transition runs its source gait for `lead_s`,
    then the switch, then its target; default duration: until `after_s` after the switch
    ends, by default 2 s on flat ground and 10 s on stairs. On stairs, the first step is
    `params.stair_start_m` ahead for a gait, `params.transition_stair_start_m` for a
    transition. `render` saves the last frame as a PNG; `video` (a .gif, or .mp4 where ffmpeg
    is installed) records the run at `video_fps` frames per second of simulated time.
    Returns the report dict (see docs/sim.md). Raises `SimUnavailable` without MuJoCo,
    `SimSourceError` when `res` has errors other than invalidity, `ValueError` for a run
    that cannot be set up (terrain, duration, video format, a robot the model cannot build)."""
    mujoco = import_mujoco()
    p = params or SimParams()
    what = played(res, name)
    kind = what.report["kind"]
    if terrain not in AFTER_SWITCH_S:
        raise ValueError(f"unknown terrain {terrain!r} (flat or stairs)")
    # the terrain's own parameters: only where the stairs begin depends on what is simulated
    tp = replace(p, stair_start_m=p.stair_start_m if kind == "gait" else p.transition_stair_start_m)
    hips = hip_positions(what.robot)
    leg_kind(what.robot)  # (a robot the model cannot build: ValueError before anything runs)
    player = rt.Player(what.library, what.start)
    if duration is None:
        duration = _default_duration(what, player, terrain, lead_s, after_s)
    if not duration > 0:
        raise ValueError("--duration must be positive")
    if video is not None and Path(video).suffix.lower() not in VIDEO_FORMATS:
        raise ValueError(f"--video must end in {' or '.join(VIDEO_FORMATS)}, not {Path(video).name!r}")

    m = load(mujoco, what.robot, tp, terrain, player.frame.position.copy())
    recorder = Recorder(mujoco, m.model, m.torso, video_fps, p.timestep_s) if video else None
    switch_to = what.report["to"] if kind == "transition" else None
    trace = run(mujoco, m, player, tp, terrain, duration, switch_to=switch_to, lead_s=lead_s, recorder=recorder)

    out = {
        "gaitc_sim": SIM_SCHEMA,
        "simulated": _simulated(what.report, terrain, duration, p, mujoco.__version__),
        "model": {"legs": len(hips), "hips_m": [list(h) for h in hips], **asdict(p), "geometry": m.geometry},
        **metrics.motion(trace, p, duration),
    }
    if terrain == "stairs":
        st = metrics.stairs(trace, tp)
        out["steps_climbed"] = st["steps_climbed"]
        out["stairs"] = st
    if kind == "gait":
        out["table_ground_speed_m_s"] = what.report.get("ground_speed_m_s")
        out["period_s"] = what.report["period_s"]
    else:
        rep = what.report
        out["transition"] = metrics.transition(trace, player.history, source=rep["from"], target=rep["to"],
                                               requested_at_s=lead_s, duration_s=rep["duration_s"],
                                               target_period_s=player.period_s)
    if render:
        out["render"] = render_frame(mujoco, m.model, m.data, m.torso, render)
    if recorder is not None and video:
        out["video"] = recorder.write(video)
    return out


def simulate_plan(res: Result, start: str, requests: list[tuple[float, str]], duration: float, *,
                  params: SimParams | None = None) -> dict[str, Any]:
    """Play gait `start` of the checked `res`, then request each (time s, gait) of `requests` in
    turn, the player routing through the transitions `res` holds, for `duration` s on flat ground.

    Returns the report's motion part (as `simulate`), with `switches`: the player's history,
    as (time s, "gait" or "transition", name), and the angles during the transitions and after
    the last. Raises as `simulate` does, and `gaitdsl.runtime.RouteError` for a request no
    transition reaches."""
    mujoco = import_mujoco()
    p = params or SimParams()
    lib, robots = tables.library(res)
    if start not in lib.gaits:
        raise ValueError(f"no gait {start!r} in the checked files")
    robot = robots[start]
    player = rt.Player(lib, start)
    m = load(mujoco, robot, p, "flat", player.frame.position.copy())
    trace = run(mujoco, m, player, p, "flat", duration, requests=requests)
    return {"start": start, "requests": [list(r) for r in requests],
            "switches": [[float(at), what, name] for at, what, name in player.history],
            "model": {"legs": len(robot.legs), **asdict(p), "geometry": m.geometry},
            **metrics.motion(trace, p, duration),
            "during": metrics.angles(trace, trace.mode == DURING), "after": metrics.angles(trace, trace.mode == AFTER)}


def simulate_steered(res: Result, family: str, commands: list[steer.Command], *, duration: float | None = None,
                     terrain: str = "flat", render: str | None = None, video: str | None = None,
                     params: SimParams | None = None, range_s: float = steer.STEER_RANGE_S,
                     quanta: int = steer.STEER_QUANTA, video_fps: int = 25) -> tuple[dict[str, Any], steer.Plan]:
    """Simulate one-parameter family `family` of the checked `res`, steered by `commands`
    (`parse_steer`): the played parameter moves toward each command at most the whole range in
    `range_s` s, on a grid of `quanta` steps, inside the exact valid set (docs/sim.md,
    "Steering a family"). Runs `duration` s, by default until `STEER_AFTER_S` after the last command.

    Returns the report dict (as `simulate`'s, with `steering`) and the plan, whose `clamps` say
    which commands were played at another value because theirs is not valid. Raises as
    `simulate` does; `ValueError` also for a family that cannot be steered (not one parameter,
    no valid member, members that are not gaits)."""
    mujoco = import_mujoco()
    p = params or SimParams()
    if family not in res.families:
        raise ValueError(f"no family {family!r} in the checked files")
    if [d for d in res.errors if d.code not in (*INVALIDITY, codes.FAMILY_INVALID)]:
        raise SimSourceError(res)  # (an invalid piece is fine: steering stays out of it)
    if terrain not in AFTER_SWITCH_S:
        raise ValueError(f"unknown terrain {terrain!r} (flat or stairs)")
    fa = res.families[family]
    steering = steer_plan(fa, commands, range_s=range_s, quanta=quanta)
    if duration is None:
        duration = commands[-1].at_s + STEER_AFTER_S
    if not duration > 0:
        raise ValueError("--duration must be positive")
    if video is not None and Path(video).suffix.lower() not in VIDEO_FORMATS:
        raise ValueError(f"--video must end in {' or '.join(VIDEO_FORMATS)}, not {Path(video).name!r}")
    robot = fa.family.robot
    hips = hip_positions(robot)
    leg_kind(robot)
    player = SteeredPlayer(fa, steering)
    m = load(mujoco, robot, p, terrain, player.frame.position.copy())
    recorder = Recorder(mujoco, m.model, m.torso, video_fps, p.timestep_s) if video else None
    trace = run(mujoco, m, player, p, terrain, duration, recorder=recorder)
    motion = metrics.motion(trace, p, duration)
    rep = {"kind": "family", "name": family, "robot": robot.name, "source": fa.family.source,
           "validity": {"valid": fa.ok}}
    out = {
        "gaitc_sim": SIM_SCHEMA,
        "simulated": _simulated(rep, terrain, duration, p, mujoco.__version__),
        "model": {"legs": len(hips), "hips_m": [list(h) for h in hips], **asdict(p), "geometry": m.geometry},
        **motion,
        "steering": steer_report(steering, player, trace, metrics.fall_index(trace, p.fall_tilt_deg), duration),
    }
    if terrain == "stairs":
        st = metrics.stairs(trace, p)
        out["steps_climbed"] = st["steps_climbed"]
        out["stairs"] = st
    if render:
        out["render"] = render_frame(mujoco, m.model, m.data, m.torso, render)
    if recorder is not None and video:
        out["video"] = recorder.write(video)
    return out, steering


def _default_duration(what: Played, player: rt.Player, terrain: str, lead_s: float, after_s: float | None) -> float:
    """A gait: 3 s. A transition: the lead, the wait for its source phase, the switch, and after it."""
    if what.report["kind"] != "transition":
        return 3.0
    tr = what.library.transitions[what.report["name"]]
    wait = ((tr.source_phase - (lead_s / player.period_s) % 1.0) % 1.0) * player.period_s
    return lead_s + wait + tr.duration_s + (AFTER_SWITCH_S[terrain] if after_s is None else after_s)


def _simulated(rep: dict[str, Any], terrain: str, duration: float, p: SimParams, version: str) -> dict[str, Any]:
    dt = p.timestep_s
    return {"kind": rep["kind"], "name": rep["name"], "robot": rep["robot"], "source": rep["source"],
            "valid": bool(rep["validity"]["valid"]), "terrain": terrain, "duration_s": duration,
            "settle_s": p.settle_s, "timestep_s": dt, "control_rate_hz": 1 / dt, "engine": f"MuJoCo {version}"}

