"""The run as the core saw it: one row per core cycle, from ``RedundancySolutionCore.state_out``.

The per-phase figures need, for every cycle of the core, its state (mode, type, HOLD, the
original frame O), the values it used (the control-point and redundant-axis targets) and those
it wrote (control points, redundant axes, command, status). The core writes all of them in one
``state_out`` sample per cycle (:func:`redundancy.components.core_component.state_layout`), so
that an observer gets them in one piece, from the same process (the in-process run reads the
port after every step) or from another one over DDS (``redundancy run --distributed``); both
then compute the same :class:`~redundancy.apps.report.metrics.RunData`.

**Phases.** A phase of the planner starts, for the metrics, with the first core cycle after its
first ``RedundancyConfig`` call was served (the calls take effect in that cycle; in-process it
is the cycle the planner starts the phase). Every phase starts with ``selectMode``, and
``state_out`` counts the operations the core has served (``config_calls``), so cycle ``k``
belongs to the last phase ``j`` with ``calls_before[j] < config_calls[k]``, where
``calls_before[j]`` is the number of calls of the phases before ``j`` in the compiled scenario.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from redundancy.apps.report.metrics import PhaseInfo, RunData
from redundancy.arrays import FloatArray

if TYPE_CHECKING:
    from redundancy.components.core_component import StateLayout
    from redundancy.components.scenario_plan import PlannedPhase

__all__ = ["Timeline"]

_INITIAL_ROWS = 4096


class Timeline:
    """Rows of ``state_out`` values and the phases they belong to (module documentation).

    Args:
        layout: where things are in a ``state_out`` value.
        phases: the compiled scenario's phases, in order.

    Attributes:
        phases: the phases started so far, with the time of their first cycle.
        rows: the number of rows.
    """

    def __init__(self, layout: StateLayout, phases: Sequence[PlannedPhase]) -> None:
        self.layout = layout
        self._planned = tuple(phases)
        before = [0]
        for phase in self._planned:
            before.append(before[-1] + len(phase.calls))
        self._calls_before = before[:-1]
        self._calls_column = layout.header["config_calls"]
        self._time_column = layout.header["time"]
        self._data = np.empty((_INITIAL_ROWS, len(layout)))
        self._phase = np.empty(_INITIAL_ROWS, dtype=np.int64)
        self.rows = 0
        self.phases: list[PhaseInfo] = []

    def add(self, values: Sequence[float] | FloatArray) -> list[PhaseInfo]:
        """Append one ``state_out`` value; the phases that start with it (usually none)."""
        i = self.rows
        if i == len(self._data):
            self._grow()
        row = self._data[i]
        row[:] = values
        calls = row[self._calls_column]
        started: list[PhaseInfo] = []
        while (
            len(self.phases) < len(self._planned) and calls > self._calls_before[len(self.phases)]
        ):
            planned = self._planned[len(self.phases)]
            info = PhaseInfo(
                planned.name,
                int(planned.function),
                planned.type.name,
                int(planned.mode),
                float(row[self._time_column]),
            )
            self.phases.append(info)
            started.append(info)
        self._phase[i] = len(self.phases) - 1
        self.rows = i + 1
        return started

    def _grow(self) -> None:
        size = 2 * len(self._data)
        data = np.empty((size, self._data.shape[1]))
        data[: self.rows] = self._data[: self.rows]
        phase = np.empty(size, dtype=np.int64)
        phase[: self.rows] = self._phase[: self.rows]
        self._data, self._phase = data, phase

    @property
    def time(self) -> FloatArray:
        """The cycle times [s] (a view)."""
        return self._data[: self.rows, self._time_column]

    def row(self, index: int) -> FloatArray:
        """The ``state_out`` value of row ``index`` (a view)."""
        if not -self.rows <= index < self.rows:
            raise IndexError(f"row {index} of {self.rows}")
        row: FloatArray = self._data[index % self.rows]
        return row

    def column(self, name: str) -> FloatArray:
        """One field of the header (``"stale"``, ``"converged"`` …) over the rows (a view)."""
        return self._data[: self.rows, self.layout.header[name]]

    def phase_end_s(self, index: int) -> float | None:
        """When phase ``index`` ends by the scenario: its first cycle + its duration [s]."""
        if index >= len(self.phases):
            return None
        return self.phases[index].start_s + self._planned[index].duration_s

    def run_data(self, until_s: float | None = None) -> RunData:
        """The rows (those before ``until_s`` [s] if given) as :class:`RunData`."""
        n = self.rows
        if until_s is not None:
            n = int(np.count_nonzero(self.time < until_s - 1e-9))
        data = self._data[:n]
        h, blocks = self.layout.header, self.layout.blocks
        frame = data[:, [h["frame_x"], h["frame_y"], h["frame_theta"]]].copy()
        frame[:, :2] *= 1e-3
        frame[:, 2] *= math.pi / 180.0
        return RunData(
            time=data[:, h["time"]].copy(),
            phase=self._phase[:n].copy(),
            core_state=data[:, [h["mode"], h["type"], h["hold_other_arm"]]].copy(),
            xyzr_out=data[:, blocks["xyzR_out"]].copy(),
            xyzr_ref=data[:, blocks["xyzR_in"]].copy(),
            redun_cur=data[:, blocks["redun_cur_out"]].copy(),
            redun_ref=data[:, blocks["redun_ref_in"]].copy(),
            q_ref=data[:, blocks["q_ref_out"]].copy(),
            status=data[:, [h["converged"], h["condition"]]].copy(),
            rejected=data[:, [h["rejected"]]].copy(),
            frame=frame,
            min_distance=data[:, h["min_distance"]].copy(),
        )
