"""Offscreen rendering (needs an OpenGL context: MUJOCO_GL=egl with Mesa works) and MP4 output."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip(
    "mujoco", reason="mujoco==4.0.1 is not installed (.venv/bin/pip install mujoco==4.0.1)"
)

from redundancy.sim import Simulator, sim_joints  # noqa: E402

N_REAL = sim_joints().n_real
from redundancy.sim.render import Image, SimRenderer, VideoWriter, gl_status  # noqa: E402

GL_OK, GL_WHY = gl_status()
needs_gl = pytest.mark.skipif(not GL_OK, reason=f"no offscreen OpenGL context ({GL_WHY})")


def assert_not_blank(image: Image) -> None:
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    assert image.std() > 10.0  # sky, floor and robot, not one flat colour
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 50


@needs_gl
def test_default_render_is_640x480_and_not_blank(high_gain: Simulator) -> None:
    with SimRenderer(high_gain) as renderer:
        image = renderer.render()
    assert image.shape == (480, 640, 3)
    assert_not_blank(image)


@needs_gl
@pytest.mark.parametrize(("camera", "size"), [("tracking", (320, 240)), ("head", (1400, 200))])
def test_render_size_and_camera(high_gain: Simulator, camera: str, size: tuple[int, int]) -> None:
    width, height = size  # 1400 px is wider than the model's default offscreen buffer
    with SimRenderer(high_gain, width, height, camera=camera) as renderer:
        image = renderer.render()
    assert image.shape == (height, width, 3)
    assert_not_blank(image)


@needs_gl
def test_render_shows_the_state_and_the_camera_follows_the_vehicle(high_gain: Simulator) -> None:
    with SimRenderer(high_gain, 160, 120, shadows=False) as renderer:
        rest = renderer.render()
        q = np.zeros(N_REAL)
        q[2] = q[9] = 1.5  # both arms forward
        high_gain.step(q, None, None, 0.001)
        arms_up = renderer.render()
        assert np.mean(np.abs(arms_up.astype(int) - rest.astype(int))) > 1.0
        # the tracking camera keeps the robot in view: moving the vehicle only shifts the floor
        high_gain.set_vehicle_pose(3.0, 2.0, 0.0)
        moved = renderer.render()
    robot_rows = slice(20, 100)
    assert np.mean(np.abs(moved[robot_rows].astype(int) - arms_up[robot_rows].astype(int))) < 25


def test_unknown_camera_is_rejected(high_gain: Simulator) -> None:
    with pytest.raises(ValueError, match="camera"):
        SimRenderer(high_gain, camera="nope")


def test_video_writer_subsamples_simulated_time(tmp_path: Path) -> None:
    iio = pytest.importorskip("imageio.v2", reason="imageio is not installed")
    path = tmp_path / "sub" / "frames.mp4"
    frame = np.zeros((48, 64, 3), dtype=np.uint8)
    calls = 0

    def render() -> Image:
        nonlocal calls
        calls += 1
        return frame

    with VideoWriter(path, fps=10) as video:
        for k in range(1, 1001):  # 1 s at 1 ms
            video.offer(k * 0.001, render)
        assert video.offer(1.35, render) == 3  # a jump over frame times repeats the frame
    assert video.frames_written == 11 + 3 and calls == 12
    reader = iio.get_reader(str(path))
    assert reader.count_frames() == 14
    reader.close()


@needs_gl
def test_short_mp4_of_a_simulation_is_readable(tmp_path: Path, high_gain: Simulator) -> None:
    iio = pytest.importorskip("imageio.v2", reason="imageio is not installed")
    path = tmp_path / "run.mp4"
    q = np.zeros(N_REAL)
    with SimRenderer(high_gain, 320, 240) as renderer, VideoWriter(path, fps=20) as video:
        for k in range(1, 501):  # 0.5 s at 1 ms
            q[2] = q[9] = 1.5 * k / 500
            q[16:20] = 0.01 * k
            high_gain.set_vehicle_pose(0.2 * k / 500, 0.0, 0.3 * k / 500)
            high_gain.step(q, None, None, 0.001)
            video.offer(high_gain.time, renderer.render)
    assert video.frames_written == 11
    assert path.stat().st_size > 1000
    reader = iio.get_reader(str(path))
    assert reader.get_meta_data()["fps"] == pytest.approx(20.0)
    frames = [frame for frame in reader.iter_data()]  # list(reader) trips on nframes=inf
    reader.close()
    assert len(frames) == 11
    assert frames[0].shape == (240, 320, 3)
    assert_not_blank(frames[-1])
