"""Measure the simulator: ``python -m redundancy.sim [--seconds S] [--video out.mp4]``.

Drives every real joint and the vehicle along a slow smooth sinusoid (0.25 Hz) with a 1 ms
control period and prints, for each mode, the physics steps per wall-clock second, the
real-time factor and the worst tracking error; then the cost of one rendered frame. With
``--video`` it also writes the high-gain run as an MP4 (30 fps, 640×480, tracking camera).
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from redundancy.arrays import FloatArray
from redundancy.sim import Mode, Simulator

CONTROL_PERIOD_S = 0.001
FREQ_HZ = 0.25
VEHICLE_AMP = np.array([0.5, 0.2, 0.4])  # m, m, rad


def _reference(sim: Simulator) -> Callable[[float], tuple[FloatArray, FloatArray, FloatArray]]:
    lower, upper = sim.joint_limits
    lower = np.where(np.isfinite(lower), lower, -3.0)
    upper = np.where(np.isfinite(upper), upper, 3.0)
    centre, amp = 0.5 * (lower + upper), 0.3 * (upper - lower) / 2.0
    w = 2.0 * math.pi * FREQ_HZ

    def ref(t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        c, s = math.cos(w * t), math.sin(w * t)
        return centre + amp * (1 - c) / 2, amp * w * s / 2, amp * w * w * c / 2

    sim.reset(q=ref(0.0)[0])
    return ref


def run(mode: Mode, seconds: float, video: Path | None = None) -> None:
    """Run one mode for ``seconds`` of simulated time and print its figures."""
    sim = Simulator(mode=mode)
    ref = _reference(sim)
    w = 2.0 * math.pi * FREQ_HZ
    steps = round(seconds / CONTROL_PERIOD_S)
    offer: Callable[[float], object] = lambda t: None  # noqa: E731
    closers: list[Callable[[], None]] = []
    if video is not None:
        from redundancy.sim.render import SimRenderer, VideoWriter

        renderer, writer = SimRenderer(sim), VideoWriter(video, fps=30)
        closers += [writer.close, renderer.close]
        offer = lambda t: writer.offer(t, renderer.render)  # noqa: E731
    worst = 0.0
    start = time.perf_counter()
    for k in range(steps):
        t = (k + 1) * CONTROL_PERIOD_S
        q, dq, ddq = ref(t)
        c, s = math.cos(w * t), math.sin(w * t)
        sim.set_vehicle_pose(
            *(VEHICLE_AMP * (1 - c)),
            velocity=tuple(VEHICLE_AMP * w * s),
            acceleration=tuple(VEHICLE_AMP * w * w * c),
        )
        sim.step(q, dq, ddq, CONTROL_PERIOD_S)
        worst = max(worst, float(np.max(np.abs(sim.q_cur() - q))))
        offer(sim.time)
    wall = time.perf_counter() - start
    for close in closers:
        close()
    print(
        f"{mode:>9}: {steps / wall:9.0f} steps/s  real-time factor {seconds / wall:6.1f}x  "
        f"max |q_cur - q_ref| = {worst:.2e} rad  ({sim.n_real} joints, {seconds:g} s simulated)"
    )


def render_cost(frames: int = 20) -> None:
    """Print the wall-clock cost of one 640×480 frame, with and without shadows."""
    from redundancy.sim.render import SimRenderer, gl_status

    ok, why = gl_status()
    if not ok:
        print(f"rendering unavailable: {why}")
        return
    sim = Simulator()
    for shadows in (True, False):
        with SimRenderer(sim, shadows=shadows) as renderer:
            renderer.render()
            start = time.perf_counter()
            for _ in range(frames):
                renderer.render()
            ms = (time.perf_counter() - start) / frames * 1e3
        print(f"   render: {ms:6.1f} ms/frame 640x480 shadows={shadows} ({why})")


def main(argv: list[str] | None = None) -> None:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(prog="python -m redundancy.sim", description=__doc__)
    parser.add_argument("--seconds", type=float, default=5.0, help="simulated time per mode [s]")
    parser.add_argument("--video", type=Path, help="also write the high-gain run to this MP4")
    parser.add_argument("--no-render", action="store_true", help="skip the rendering figures")
    args = parser.parse_args(argv)
    run("high_gain", args.seconds)
    run("dynamic", args.seconds)
    if not args.no_render:
        render_cost()
    if args.video is not None:
        run("high_gain", args.seconds, args.video)
        print(f"video: {args.video}")


if __name__ == "__main__":
    main()
