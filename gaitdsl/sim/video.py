"""Pictures of a run: a video recorded during it (`--video`), a frame at its end (`--render`).

A machine without GL still gets the numbers: a failure to render is reported in the result,
never raised."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np

VIDEO_FORMATS = (".gif", ".mp4")  # --video: Pillow writes GIF; MP4 needs ffmpeg on PATH


def _gl_error(e: Exception) -> str:
    return f"{type(e).__name__}: {e} (MUJOCO_GL={os.environ.get('MUJOCO_GL')})"


class Recorder:
    """Frames of the run from a camera following the body, written once at the end."""

    def __init__(self, mujoco: Any, model: Any, torso: int, fps: int, dt: float):
        self.mujoco, self.torso = mujoco, torso
        self.every = max(1, int(round(1.0 / (fps * dt))))
        self.fps = 1.0 / (self.every * dt)
        self.frames: list[np.ndarray] = []
        self.error: str | None = None
        try:
            self.renderer = mujoco.Renderer(model, 360, 480)
        except Exception as e:  # no GL here: say so, keep the numbers
            self.renderer = None
            self.error = _gl_error(e)

    def maybe_capture(self, k: int, data: Any) -> None:
        """Capture step `k`'s frame if it falls on the frame rate."""
        if self.renderer is None or k % self.every:
            return
        self.renderer.update_scene(data, camera=follow_camera(self.mujoco, data, self.torso, 1.5))
        self.frames.append(self.renderer.render().copy())

    def write(self, path: str) -> dict[str, Any]:
        """Write the video to `path` (.gif or .mp4) through a temporary file; the report's `video`."""
        if self.renderer is not None:
            self.renderer.close()
        if self.error or not self.frames:
            return {"ok": False, "error": self.error or "no frames (the run was shorter than one frame)"}
        target = Path(path)
        tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp{target.suffix}")
        try:
            if target.suffix.lower() == ".gif":
                self._write_gif(tmp)
            else:
                failed = self._write_mp4(tmp)
                if failed:
                    return {"ok": False, "error": failed}
            os.replace(tmp, target)
        finally:
            if tmp.exists():
                tmp.unlink()
        return {"ok": True, "path": str(target), "frames": len(self.frames), "fps": self.fps}

    def _write_gif(self, tmp: Path) -> None:
        from PIL import Image  # Pillow comes with matplotlib

        images = [Image.fromarray(f) for f in self.frames]
        images[0].save(tmp, save_all=True, append_images=images[1:], duration=round(1000 / self.fps), loop=0)

    def _write_mp4(self, tmp: Path) -> str | None:
        """None when written, else why not."""
        ffmpeg = shutil.which("ffmpeg")
        if ffmpeg is None:
            return "writing .mp4 needs ffmpeg on PATH (none here); use a .gif"
        h, w, _ = self.frames[0].shape
        cmd = [ffmpeg, "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}",
               "-r", f"{self.fps:g}", "-i", "-", "-pix_fmt", "yuv420p", str(tmp)]
        r = subprocess.run(cmd, input=b"".join(f.tobytes() for f in self.frames), capture_output=True)
        if r.returncode != 0:
            return f"ffmpeg failed: {r.stderr.decode(errors='replace').strip()[:200]}"
        return None


def follow_camera(mujoco: Any, data: Any, torso: int, distance: float) -> Any:
    """A camera looking at the body from behind and to the side, `distance` m away."""
    cam = mujoco.MjvCamera()
    cam.lookat[:] = data.xpos[torso]
    cam.distance, cam.azimuth, cam.elevation = distance, 135.0, -20.0
    return cam


def render(mujoco: Any, model: Any, data: Any, torso: int, path: str) -> dict[str, Any]:
    """Save the current frame as a PNG at `path`; the report's `render`."""
    try:
        r = mujoco.Renderer(model, 480, 640)
        r.update_scene(data, camera=follow_camera(mujoco, data, torso, 1.3))
        img = r.render()
        r.close()
    except Exception as e:  # no GL here: say so, but keep the numbers
        return {"ok": False, "error": _gl_error(e)}
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    plt.imsave(path, img)
    return {"ok": True, "path": str(path), "backend": os.environ.get("MUJOCO_GL")}
