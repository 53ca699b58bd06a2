"""Offscreen rendering of the simulator and MP4 writing.

Rendering needs an OpenGL context. Without a display, MuJoCo's ``egl`` backend works with Mesa's
software renderer (llvmpipe, no GPU); ``redundancy.sim`` sets ``MUJOCO_GL=egl`` unless the
variable is already set, which must happen before anything imports ``mujoco``. Nothing here
touches OpenGL until a :class:`SimRenderer` is created, and ``imageio`` (with the ffmpeg binary
of ``imageio-ffmpeg``) is imported only when a :class:`VideoWriter` is created.

Typical use, one video frame every 1/fps s of simulated time::

    with SimRenderer(sim) as renderer, VideoWriter("run.mp4", fps=30) as video:
        for ...:
            sim.step(q_ref, dq_ref, ddq_ref, dt)
            video.offer(sim.time, renderer.render)
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import numpy.typing as npt

from redundancy._closing import Closing
from redundancy.sim.engine import Simulator
from redundancy.sim.mjcf import TRACKING_CAMERA

__all__ = ["Image", "RenderingUnavailableError", "SimRenderer", "VideoWriter", "gl_status"]

Image = npt.NDArray[np.uint8]
"""An RGB image, shape (height, width, 3), dtype uint8."""


class RenderingUnavailableError(RuntimeError):
    """No OpenGL context could be created for offscreen rendering."""


def gl_status() -> tuple[bool, str]:
    """Whether an offscreen OpenGL context can be created here, and a one-line reason.

    Creates and frees a 16×16 context of the backend selected by ``MUJOCO_GL``.
    """
    backend = os.environ.get("MUJOCO_GL", "<unset>")
    try:
        ctx = mujoco.GLContext(16, 16)
        ctx.make_current()
        ctx.free()
    except Exception as exc:  # any backend failure means "no GL here"
        return False, f"MUJOCO_GL={backend}: {type(exc).__name__}: {exc}"
    return True, f"MUJOCO_GL={backend}: ok"


class SimRenderer(Closing):
    """Renders a :class:`Simulator` offscreen from one of its cameras.

    Args:
        sim: the simulator to look at (its current state, after :meth:`Simulator.sync`).
        width, height: image size [px]. The model's offscreen framebuffer is enlarged if needed.
        camera: a camera name of the model: ``"tracking"`` (follows the vehicle, default) or
            ``"head"`` (the robot's head camera).
        shadows: draw shadows.
        multisamples: MSAA samples of the offscreen buffer (0 = off). Anti-aliasing is the most
            expensive part with the software renderer (×2.5 per frame at 4 samples).
        shadow_size: shadow-map size [px] (MuJoCo's default 4096 costs ×1.6 per frame).

    Raises:
        RenderingUnavailableError: if no OpenGL context can be created (see :func:`gl_status`).
        ValueError: for a bad size or an unknown camera.
    """

    def __init__(
        self,
        sim: Simulator,
        width: int = 640,
        height: int = 480,
        camera: str = TRACKING_CAMERA,
        *,
        shadows: bool = True,
        multisamples: int = 0,
        shadow_size: int = 1024,
    ) -> None:
        if width < 1 or height < 1:
            raise ValueError(f"image size must be positive, got {width}x{height}")
        model = sim.model
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera) < 0:
            raise ValueError(f"unknown camera {camera!r}")
        vis = model.vis.global_
        vis.offwidth = max(int(vis.offwidth), width)
        vis.offheight = max(int(vis.offheight), height)
        model.vis.quality.offsamples = multisamples
        model.vis.quality.shadowsize = shadow_size
        self.sim = sim
        self.width = width
        self.height = height
        self.camera = camera
        try:
            self._renderer: Any = mujoco.Renderer(model, height=height, width=width)
        except Exception as exc:
            ok, why = gl_status()
            raise RenderingUnavailableError(why if not ok else str(exc)) from exc
        self._option = mujoco.MjvOption()
        self._shadows = shadows

    def render(self) -> Image:
        """Render the simulator's current state: RGB, shape (height, width, 3), uint8."""
        self.sim.sync()
        self._renderer.update_scene(self.sim.data, camera=self.camera, scene_option=self._option)
        self._renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self._shadows
        image: Image = self._renderer.render()
        return image

    def close(self) -> None:
        """Free the OpenGL context."""
        self._renderer.close()


class VideoWriter(Closing):
    """Writes RGB frames to an MP4 file (H.264, yuv420p) at a fixed frame rate.

    Frame k stands for simulated time k / fps (k = 0, 1, …). :meth:`offer` subsamples the
    simulation: it renders and writes only when a frame is due, and repeats the frame if the
    simulation jumped over several frame times.

    Args:
        path: output file (``.mp4``); its folder is created.
        fps: frames per second of the video = frames per simulated second.
        quality: ``imageio`` quality, 0 (worst) … 10 (best).
    """

    def __init__(self, path: str | Path, fps: float = 30.0, *, quality: float = 7.0) -> None:
        if not (fps > 0.0 and math.isfinite(fps)):
            raise ValueError(f"fps must be positive, got {fps}")
        # lazy: only video writing needs imageio (and the ffmpeg binary of imageio-ffmpeg)
        import imageio.v2 as iio  # type: ignore[import-not-found, unused-ignore]

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.fps = float(fps)
        self.frames_written = 0
        self._shape: tuple[int, ...] | None = None
        self._writer = iio.get_writer(
            str(self.path),
            format="FFMPEG",
            mode="I",
            fps=self.fps,
            codec="libx264",
            pixelformat="yuv420p",
            quality=quality,
            macro_block_size=2,
        )

    def due(self, t: float) -> int:
        """Number of frames due at simulated time ``t`` [s] and not yet written."""
        return max(0, math.floor(t * self.fps + 1e-9) + 1 - self.frames_written)

    def write(self, frame: Image) -> None:
        """Append one RGB frame; every frame must have the size of the first."""
        if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
            raise ValueError(f"expected an (H, W, 3) uint8 image, got {frame.shape} {frame.dtype}")
        if self._shape is None:
            self._shape = frame.shape
        elif frame.shape != self._shape:
            raise ValueError(f"frame size changed from {self._shape} to {frame.shape}")
        self._writer.append_data(frame)
        self.frames_written += 1

    def offer(self, t: float, render: Callable[[], Image]) -> int:
        """Write the frames due at simulated time ``t`` [s], calling ``render`` at most once.

        Returns the number of frames written (0 when none is due).
        """
        n = self.due(t)
        if n:
            frame = render()
            for _ in range(n):
                self.write(frame)
        return n

    def close(self) -> None:
        """Finish the file."""
        self._writer.close()
