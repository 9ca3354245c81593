"""What one run recorded: named arrays, one sample after each physics step."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Trace.mode: where the player was, for a transition's before/during/after angles
BEFORE, DURING, AFTER = 0, 1, 2


@dataclass
class Trace:
    """The body's motion, its contacts and the hips' tracking, sampled at the physics rate."""

    time: np.ndarray  # s since the player started, at the end of each step
    x: np.ndarray  # body centre in the world frame, m
    y: np.ndarray
    z: np.ndarray
    height: np.ndarray  # body centre above the terrain under it, m
    roll: np.ndarray  # body orientation, rad
    pitch: np.ndarray
    yaw: np.ndarray
    tilt: np.ndarray  # angle between the body's up axis and the world's, rad
    feet_down: np.ndarray  # bool: some leg touches the ground
    body_down: np.ndarray  # bool: the body box touches the ground
    hip_error: np.ndarray  # worst hip's |position - commanded|, rad (the first joint)
    joint_error: np.ndarray  # worst joint's |position - commanded|, rad (all joints)
    foot_speed: np.ndarray  # [sample, leg] horizontal speed of the foot's ground point, m/s
    table_stance: np.ndarray  # [sample, leg] bool: the player's table says the leg is in stance
    foot_touch: np.ndarray  # [sample, leg] bool: the leg touches the ground
    mode: np.ndarray  # int8: BEFORE a requested switch, DURING it, AFTER it
    x_start: float = 0.0  # body x when the player started (after settling)
    first_step_contact_s: float | None = None  # first time anything touched a step (stairs)

    @classmethod
    def zeros(cls, n: int, legs: int = 0) -> Trace:
        """A trace of `n` samples (of `legs` legs), to be filled in."""
        z = np.zeros
        return cls(time=z(n), x=z(n), y=z(n), z=z(n), height=z(n), roll=z(n), pitch=z(n), yaw=z(n), tilt=z(n),
                   feet_down=z(n, dtype=bool), body_down=z(n, dtype=bool), hip_error=z(n),
                   joint_error=z(n), foot_speed=z((n, legs)), table_stance=z((n, legs), dtype=bool),
                   foot_touch=z((n, legs), dtype=bool),
                   mode=z(n, dtype=np.int8))

    def __len__(self) -> int:
        return len(self.time)
