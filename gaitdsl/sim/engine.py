"""MuJoCo, imported on demand: it is an optional extra (`gaitdsl[sim]`)."""

from __future__ import annotations

import os
from typing import Any


class SimUnavailable(ImportError):
    """MuJoCo is not installed."""


def import_mujoco() -> Any:
    """The `mujoco` module (headless rendering set up), or `SimUnavailable` with the install hint."""
    if "MUJOCO_GL" not in os.environ:
        os.environ["MUJOCO_GL"] = "egl"  # headless rendering; only matters for --render and --video
    try:
        import mujoco  # noqa: F401
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise SimUnavailable("MuJoCo is not installed: install the sim extra (in a clone of gaitc: "
                             "pip install '.[sim]'; or pip install mujoco)") from e
    return mujoco


def available() -> bool:
    """Whether MuJoCo can be imported here."""
    try:
        import_mujoco()
        return True
    except SimUnavailable:
        return False
