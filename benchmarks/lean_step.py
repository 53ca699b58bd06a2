"""Issue 13: the cost of the component framework against the work it carries.

The in-process sample system (``redundancy run SCENARIO --no-video --period 0.001``, the stepped
execution context) is run with a probe installed through ``RunOptions.setup``:

* **system step** — ``time.perf_counter_ns`` around every ``ExecutionContext.step`` (every
  component's ``execute``, the execution context, the ports and connectors), without the run's
  step listeners, which are timed on their own: the run's observer (the timeline the metrics
  need, the vehicle path, the stop test) and, when on, the MCAP log (``McapLog.__call__``; its
  ``close`` — the last chunk, the summary — is timed too and spread over the steps);
* **in the system** — the core's ``RedundancySolutionCore.execute`` and the engine's
  ``Simulator.step`` (MuJoCo's ``mj_forward`` in the high-gain mode) timed where the components
  call them;
* **alone** — every ``block`` steps, the calls just recorded are replayed, outside the timed
  step, on a scratch core (the planner's ``RedundancyConfig`` calls replayed in their order, so
  it goes through the same states; its commands are checked to be bit-identical to the
  system's) and on a scratch engine: the work itself, timed alone, interleaved with the system
  block by block.

Two configurations, interleaved run by run: the MCAP log off (``RunOptions(out=None)``) and on
(``log.mcap`` written, as by default). Goals (issue 13): system step ≤ 2 × (execute + physics
step, alone), medians; the log adds ≤ 15 % to a step (means, ``close`` included).

Run alone: ``python -m benchmarks.lean_step [--quick]``.
"""

from __future__ import annotations

import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .report import quick_main, table

__all__ = ["LOG_GOAL", "STEP_GOAL", "section"]

STEP_GOAL = 2.0
"""System step at most this many times execute + physics step alone (issue 13)."""
LOG_GOAL = 0.15
"""The MCAP log adds at most this fraction to a step (issue 13)."""
PERIOD_S = 0.001
BLOCK = 500


class _Recorder:
    """Stands for the core behind the ``toRedundancy`` service port: forwards every operation
    and records it (name, args, kwargs) in ``calls``, in order with the cycles."""

    def __init__(self, core: Any, calls: list[tuple[str, Any, Any]]) -> None:
        self._core = core
        self._calls = calls

    def __getattr__(self, name: str) -> Any:
        method = getattr(self._core, name)
        if name.startswith("_") or not callable(method):
            return method

        def call(*args: Any, **kwargs: Any) -> Any:
            self._calls.append((name, args, kwargs))
            return method(*args, **kwargs)

        return call


@dataclass
class _Samples:
    step: list[int] = field(default_factory=list)
    observer: list[int] = field(default_factory=list)
    log: list[int] = field(default_factory=list)
    execute_in: list[int] = field(default_factory=list)
    physics_in: list[int] = field(default_factory=list)
    execute_alone: list[int] = field(default_factory=list)
    physics_alone: list[int] = field(default_factory=list)
    close_ns: int = 0
    mismatches: int = 0


class _Probe:
    """Installed by ``RunOptions.setup``: see the module documentation."""

    def __init__(self, block: int) -> None:
        self.block = block
        self.s = _Samples()
        self._core_calls: list[tuple[str, Any, Any]] = []
        self._engine_calls: list[tuple[Any, Any, Any, float]] = []
        self._scratch_core: Any = None
        self._scratch_engine: Any = None
        self._engine_wrapped = False

    def setup(self, system: Any, context: Any) -> None:
        from redundancy.components.core_component import (
            ObservedCore,
            RedundancySolutionCoreComponent,
        )
        from redundancy.components.simulator import SimulatorComponent

        clock = time.perf_counter_ns
        s = self.s
        self.core_c = next(
            c for c in system.components if isinstance(c, RedundancySolutionCoreComponent)
        )
        self.sim_c = next(c for c in system.components if isinstance(c, SimulatorComponent))
        core = self.core_c.core
        self._scratch_core = ObservedCore(period=self.core_c.period_s, robot=core.robot)
        calls = self._core_calls
        self.core_c.toRedundancy.implementation = _Recorder(core, calls)
        execute = core.execute

        def timed_execute(q: Any, x: Any, r: Any) -> Any:
            t0 = clock()
            out = execute(q, x, r)
            s.execute_in.append(clock() - t0)
            calls.append(("execute", (q, x, r), out.q_ref_out))
            return out

        core.execute = timed_execute
        listeners = context._listeners  # instrumentation only: wrap what the run registered
        for k, listener in enumerate(listeners):
            is_log = type(listener).__name__ == "McapLog"
            listeners[k] = self._timed(listener, s.log if is_log else s.observer)
            if is_log:
                close = listener.close

                def timed_close(close: Callable[[], None] = close) -> None:
                    t0 = clock()
                    close()
                    s.close_ns += clock() - t0

                listener.close = timed_close
        step = context.step

        def timed_step() -> None:
            if not self._engine_wrapped:
                self._wrap_engine()
            observed, logged = len(s.observer), len(s.log)
            t0 = clock()
            step()
            elapsed = clock() - t0
            # the step listeners run inside the step (its end): their time is not the system's
            s.step.append(elapsed - sum(s.observer[observed:]) - sum(s.log[logged:]))
            if len(self._engine_calls) >= self.block:
                self._replay()

        context.step = timed_step
        self._context = context

    def _timed(self, fn: Callable[[float], None], out: list[int]) -> Callable[[float], None]:
        clock = time.perf_counter_ns

        def call(now: float) -> None:
            t0 = clock()
            fn(now)
            out.append(clock() - t0)

        return call

    def _wrap_engine(self) -> None:
        """Wrap the engine's ``step`` (it exists once the simulator is initialized)."""
        from redundancy.sim import Simulator

        self._engine_wrapped = True
        engine = self.sim_c.engine
        clock = time.perf_counter_ns
        s, calls = self.s, self._engine_calls
        physics = engine.step

        def timed_physics(q: Any, dq: Any, ddq: Any, dt: float) -> None:
            t0 = clock()
            physics(q, dq, ddq, dt)
            s.physics_in.append(clock() - t0)
            calls.append((q, dq, ddq, dt))

        engine.step = timed_physics
        scratch = Simulator(self.sim_c.description, timestep=engine.timestep, mode=engine.mode)
        scratch.reset(q=engine.q_cur(), vehicle_pose=engine.vehicle_pose())
        self._scratch_engine = scratch

    def _replay(self) -> None:
        """The recorded calls again, alone, on the scratch core and engine (timed)."""
        clock = time.perf_counter_ns
        s, core = self.s, self._scratch_core
        for name, args, extra in self._core_calls:
            if name != "execute":
                getattr(core, name)(*args, **extra)
                continue
            t0 = clock()
            out = core.execute(*args)
            s.execute_alone.append(clock() - t0)
            same = (out.q_ref_out is None and extra is None) or (
                out.q_ref_out is not None
                and extra is not None
                and np.array_equal(out.q_ref_out, extra)
            )
            s.mismatches += not same
        engine = self._scratch_engine
        for q, dq, ddq, dt in self._engine_calls:
            t0 = clock()
            engine.step(q, dq, ddq, dt)
            s.physics_alone.append(clock() - t0)
        self._core_calls.clear()
        self._engine_calls.clear()

    def finish(self) -> None:
        if self._engine_calls or self._core_calls:
            self._replay()


def _run(scenario: str, log: bool, block: int = BLOCK) -> tuple[_Samples, dict[str, Any]]:
    from redundancy.apps.session import RunOptions, run_scenario

    probe = _Probe(block)
    with tempfile.TemporaryDirectory() as folder:
        options = RunOptions(
            scenario=scenario,
            out=Path(folder) if log else None,
            period_s=PERIOD_S,
            video=False,
            log=log,
            plots=False,
            progress=False,
            setup=probe.setup,
        )
        result = run_scenario(options, echo=lambda line: None)
    probe.finish()
    if result.status != 0:
        failed = [p.name for p in result.phases if not p.passed]
        raise RuntimeError(f"the run did not pass (status {result.status}): {failed}")
    return probe.s, result.summary


def _us(values: Sequence[int], how: str) -> float:
    if not values:
        return 0.0
    if how == "median":
        return float(np.median(values)) * 1e-3
    return float(np.mean(values)) * 1e-3


def _per_step(s: _Samples) -> list[int]:
    """Each step's system step, observer and log together [ns]."""
    log = s.log if s.log else [0] * len(s.step)
    return [a + b + c for a, b, c in zip(s.step, s.observer, log, strict=True)]


def _merge(runs: list[_Samples]) -> _Samples:
    out = _Samples()
    for r in runs:
        for name in ("step", "observer", "log", "execute_in", "physics_in"):
            getattr(out, name).extend(getattr(r, name))
        out.execute_alone.extend(r.execute_alone)
        out.physics_alone.extend(r.physics_alone)
        out.close_ns += r.close_ns
        out.mismatches += r.mismatches
    return out


def measure(scenario: str, repeats: int) -> dict[str, _Samples]:
    """``repeats`` runs with the log off and on, interleaved; the samples of each."""
    _run("short", log=False, block=BLOCK)  # warm-up: compiled code, caches
    runs: dict[str, list[_Samples]] = {"off": [], "on": []}
    for _ in range(repeats):
        for name, log in (("off", False), ("on", True)):
            samples, _ = _run(scenario, log)
            runs[name].append(samples)
    return {name: _merge(r) for name, r in runs.items()}


def section(quick: bool = False) -> list[str]:
    """The issue-13 tables; printed as they are measured, returned as Markdown lines."""
    import os

    scenario = "short" if quick else "default"
    repeats = 1 if quick else 2
    load = os.getloadavg()
    head = [
        f"### Issue 13 — lean execution: the framework against the work it carries ({scenario} "
        f"scenario, {PERIOD_S * 1e3:g} ms period, no video, {repeats} run(s) with the log off "
        "and on, interleaved)",
        "",
    ]
    print("\n".join(head), flush=True)
    started = time.perf_counter()
    m = measure(scenario, repeats)
    off, on = m["off"], m["on"]
    steps_off, steps_on = len(off.step), len(on.step)
    rows: list[list[str]] = []

    def row(label: str, values: Sequence[int]) -> None:
        rows.append(
            [label, f"{_us(values, 'median'):.1f}", f"{_us(values, 'mean'):.1f}", str(len(values))]
        )

    row("system step (components, execution context, ports), log off", off.step)
    row("system step, log on", on.step)
    row("the run's observer (timeline, vehicle, stop test), a step", off.observer)
    row("MCAP log `__call__`, a step", on.log)
    row("core `execute`, in the system", off.execute_in)
    row("engine `Simulator.step` (mj_forward), in the system", off.physics_in)
    row("core `execute`, alone (replayed, same states)", off.execute_alone)
    row("engine `Simulator.step`, alone (replayed)", off.physics_alone)
    work = _us(off.execute_alone, "median") + _us(off.physics_alone, "median")
    step = _us(off.step, "median")
    ratio = step / work
    framework = step - _us(off.execute_in, "median") - _us(off.physics_in, "median")
    close_us = on.close_ns * 1e-3 / max(steps_on, 1)
    whole_off = _us(_per_step(off), "median")
    whole_on = _us(_per_step(on), "median") + close_us
    log_extra = whole_on / whole_off - 1.0
    log_share = (_us(on.log, "median") + close_us) / whole_off  # within the run, less noisy
    lines = [
        *table(["measurement", "median µs", "mean µs", "calls"], rows),
        "",
        f"- (a) system step / (execute + physics step, alone), medians: {step:.1f} / {work:.1f} "
        f"= **{ratio:.2f}×** (goal ≤ {STEP_GOAL:g}: **{'met' if ratio <= STEP_GOAL else 'NOT met'}"
        f"**); the framework's own part (step minus the two calls in it): {framework:.1f} µs.",
        f"- (b) with the MCAP log: a whole step (system step, the run's observer and the log) "
        f"{whole_off:.1f} µs (median) without, {whole_on:.1f} µs with the log "
        f"(its `close` {on.close_ns * 1e-6:.0f} ms "
        f"spread over the {steps_on} steps: {close_us:.1f} µs): **+{100 * log_extra:.1f} %** "
        f"(goal ≤ {100 * LOG_GOAL:g} %: **{'met' if log_extra <= LOG_GOAL else 'NOT met'}**); "
        f"measured within the run (the log's median `__call__` plus its `close` per step, over "
        f"the whole step without it): **+{100 * log_share:.1f} %** "
        f"(**{'met' if log_share <= LOG_GOAL else 'NOT met'}**). The two runs differ by more "
        "than the log costs when the machine is loaded: the second figure is the steadier one.",
        f"- replayed commands bit-identical to the system's: "
        f"{len(off.execute_alone) + len(on.execute_alone) - off.mismatches - on.mismatches} of "
        f"{len(off.execute_alone) + len(on.execute_alone)}; {steps_off} + {steps_on} steps; "
        f"load average at the start {load[0]:.2f}, {time.perf_counter() - started:.0f} s in all.",
    ]
    print("\n".join(lines), flush=True)
    return [*head, *lines]


def main(argv: Sequence[str] | None = None) -> int:
    return quick_main("python -m benchmarks.lean_step", __doc__, section, argv)


if __name__ == "__main__":
    sys.exit(main())
