"""The run's video: offscreen MuJoCo frames of the simulator, written to MP4 while it runs.

:func:`open_video` checks for an OpenGL context first (``MUJOCO_GL=egl`` works with Mesa's
software renderer, no GPU needed) and returns the reason instead of a video when there is
none. A :class:`RunVideo` is a simulator step hook: after every step it renders and writes the
frames due at that simulated time (one frame every 1/fps s, the simulation is subsampled).

:func:`replay_video` renders a run after the fact from recorded states (the simulator's
``q_cur_out`` and ``vehicle_out``), on a scratch engine: ``redundancy run --distributed``
records them from another process and renders once the run is over, so that rendering does not
compete with the real-time processes.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt

from redundancy._closing import Closing
from redundancy.sim import Simulator
from redundancy.sim.render import Image, SimRenderer, VideoWriter, gl_status

__all__ = ["Caption", "RunVideo", "VideoSettings", "open_video", "replay_video"]

Caption = Callable[[float], str]
"""The text drawn on the frame of simulated time ``now`` [s] (top left)."""


class VideoSettings:
    """Size [px], frame rate [1/s] and shadows of the video."""

    def __init__(
        self, width: int = 480, height: int = 360, fps: float = 20.0, shadows: bool = False
    ) -> None:
        self.width = width
        self.height = height
        self.fps = fps
        self.shadows = shadows

    def __repr__(self) -> str:
        shadows = "shadows" if self.shadows else "no shadows"
        return f"{self.width}×{self.height} px, {self.fps:g} fps, {shadows}"


class RunVideo(Closing):
    """Renders ``engine`` into ``path`` (see :func:`open_video`); call it with ``now`` [s].

    ``caption`` (optional) gives the text drawn on each frame (time, phase …)."""

    def __init__(
        self,
        path: Path,
        engine: Simulator,
        settings: VideoSettings,
        caption: Caption | None = None,
    ) -> None:
        self.path = path
        self.settings = settings
        self.caption = caption
        self._now = 0.0
        self._renderer = SimRenderer(
            engine, settings.width, settings.height, shadows=settings.shadows
        )
        try:
            self._writer = VideoWriter(path, fps=settings.fps)
        except Exception:
            self._renderer.close()
            raise

    @property
    def frames(self) -> int:
        """Frames written so far."""
        return self._writer.frames_written

    def due(self, now: float) -> bool:
        """Whether a frame is due at simulated time ``now`` [s]."""
        return self._writer.due(now) > 0

    def __call__(self, now: float) -> None:
        """Write the frames due at simulated time ``now`` [s]."""
        self._now = now
        self._writer.offer(now, self._frame)

    def _frame(self) -> Image:
        image = self._renderer.render()
        if self.caption is None:
            return image
        from PIL import Image as PilImage  # pillow: a dependency of imageio
        from PIL import ImageDraw

        picture = PilImage.fromarray(image)
        draw = ImageDraw.Draw(picture)
        text = self.caption(self._now)
        draw.rectangle(draw.textbbox((6, 4), text), fill=(255, 255, 255))
        draw.text((6, 4), text, fill=(20, 20, 20))
        framed: Image = np.asarray(picture)
        return framed

    def close(self) -> None:
        """Finish the MP4 and free the OpenGL context."""
        try:
            self._writer.close()
        finally:
            self._renderer.close()


def open_video(
    path: Path, engine: Simulator, settings: VideoSettings, caption: Caption | None = None
) -> RunVideo | str:
    """A :class:`RunVideo` of ``engine`` into ``path``, or why there cannot be one."""
    ok, why = gl_status()
    if not ok:
        return f"no OpenGL context for offscreen rendering ({why})"
    try:
        return RunVideo(path, engine, settings, caption)
    except Exception as exc:  # no renderer or no ffmpeg: the run goes on without a video
        return f"cannot write the video: {type(exc).__name__}: {exc}"


def replay_video(
    path: Path,
    times: Sequence[float],
    q_real: Sequence[npt.ArrayLike],
    vehicle: Sequence[tuple[float, float, float]],
    settings: VideoSettings,
    caption: Caption | None = None,
) -> RunVideo | str:
    """Render recorded states into ``path``: at ``times[k]`` [s] (from 0) the robot at
    ``q_real[k]`` (23 real joints [rad]) with the vehicle at ``vehicle[k]`` (x [m], y [m],
    θ [rad]); a scratch high-gain engine is teleported to each state a frame is due at. Returns
    the (closed) video, or why there is none."""
    engine = Simulator(mode="high_gain")
    video = open_video(path, engine, settings, caption)
    if isinstance(video, str):
        return video
    try:
        for t, q, pose in zip(times, q_real, vehicle, strict=True):
            if video.due(t):
                engine.reset(q=np.asarray(q, dtype=np.float64), vehicle_pose=pose)
                video(t)
    finally:
        video.close()
    return video
