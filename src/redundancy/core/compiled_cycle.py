"""The compiled implementation of one cycle, around the numba kernels of :mod:`.compiled`.

:class:`CompiledCycle` is mixed into :class:`~.core.RedundancySolutionCore`, which owns the
state it reads and writes (declared below), as :class:`~.reference.ReferenceCycle` is for the
NumPy cycle: it packs every array of the compiled cycle into one :class:`~.workspace.Workspace`
(:meth:`_setup_compiled`), runs a whole :meth:`~.core.RedundancySolutionCore.execute` in one
kernel call when nothing needs Python around it (:meth:`_execute_fused`), and the cycle alone
(:meth:`_compiled_cycle`). Units: port units (mm, degree) at the inputs and outputs, SI inside.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..kinematics.kinematics import COMPILED_BUFFERS, COMPILED_TABLES
from .lead import FOLLOWING
from .output import CycleOutput
from .packed import NOT_RUN, packed_cycle, packed_execute, scratch_size
from .reference import SWIVEL_MARGIN, ReferenceCycle
from .workspace import (
    COLLISION,
    ESCAPE,
    ESCAPE_FIELDS,
    LEAD_FIELDS,
    PLAN_FIELDS,
    STATE_FIELDS,
    Workspace,
)

if TYPE_CHECKING:
    from ..model.ports import PortLayout
    from .escape import EscapeMonitor

__all__ = ["CompiledCycle"]

_FLOAT64 = np.dtype(np.float64)


def _port_array(value: Any) -> np.ndarray:
    """A port value (an array, a sequence, or an object with ``data`` and a time stamp ``tm``)
    as a float array; ValueError for a non-finite stamp."""
    if type(value) is np.ndarray:
        return np.asarray(value, dtype=float)
    if not math.isfinite(getattr(value, "tm", 0.0)):
        raise ValueError("non-finite time stamp")
    return np.asarray(getattr(value, "data", value), dtype=float)


class CompiledCycle(ReferenceCycle):
    """The compiled cycle, for the core that mixes it in (with the NumPy cycle it derives
    from: the core chooses between them, ``implementation``)."""

    # the core's state besides the NumPy cycle's (set by RedundancySolutionCore.__init__)
    _layout_q: PortLayout
    _input_lower: np.ndarray
    _input_upper: np.ndarray
    _follow: bool
    _escape: EscapeMonitor | None
    _relation: int
    _base: np.ndarray
    _last: CycleOutput | None
    _values: tuple[np.ndarray, np.ndarray, np.ndarray] | None

    # the core's, used here
    def _as_measured(self, out: CycleOutput, base: np.ndarray, measured: np.ndarray) -> CycleOutput:
        raise NotImplementedError

    def _reject(self, reason: str) -> CycleOutput:
        raise NotImplementedError

    def _remember(self, out: CycleOutput) -> None:
        raise NotImplementedError

    def _setup_compiled(self) -> None:
        """Pack every array of the compiled cycle into one :class:`Workspace`; this object and
        its kinematics keep views into it (see :mod:`.workspace`)."""
        cfg = self.config
        kin, check = self.kinematics, self._check
        self._layout_q_len = len(self._layout_q)
        self._layout_xyzr_len = len(self._layout_xyzr)
        self._no_redun = np.zeros(self.robot.n_redundant)
        self._shape_q = (self._layout_q_len,)
        self._shape_xyzr = (self._layout_xyzr_len,)
        self._shape_redun = (self.robot.n_redundant,)
        arrays: dict[str, np.ndarray] = dict(
            zip((name for name, _ in COMPILED_TABLES), kin.compiled_tables(), strict=True)
        )
        owners: dict[str, tuple[Any, str]] = {"offset": (kin, dict(COMPILED_TABLES)["offset"])}
        for field, attr in COMPILED_BUFFERS:
            arrays[field] = getattr(kin, attr)
            arrays[f"check_{field}"] = getattr(check, attr)
            owners[field] = (kin, attr)
            owners[f"check_{field}"] = (check, attr)
        for field, attr in STATE_FIELDS:
            arrays[field] = getattr(self, attr)
            owners[field] = (self, attr)
        plan = self._plan
        for field, attr in PLAN_FIELDS:
            arrays[field] = np.asarray(getattr(plan, attr))
        a_off, a_on, b_off, b_on = cfg.swivel_fade
        arrays.update(
            to_si=self._to_si,
            vehicle_slots=np.array(self._vehicle_slots, dtype=np.int64),
            vehicle_cols=np.array(self._vehicle, dtype=np.int64),
            redundant_to_si=self._redundant_to_si,
            model_lower=self._model_lower,
            model_upper=self._model_upper,
            weights=self._weights,
            max_step=self._velocity * self.period,
            scalars=np.array([
                self.period, cfg.position_tolerance, cfg.angle_tolerance,
                cfg.redundant_angle_tolerance, cfg.max_linear_speed, cfg.max_angular_speed,
                a_off, a_on, b_off, b_on, cfg.damping.threshold, cfg.damping.max_damping,
                SWIVEL_MARGIN, cfg.limit_margin, cfg.limit_gain,
            ]),
            iscalars=np.array([cfg.max_iterations, int(self._differential)], dtype=np.int64),
            slot_lower=self._slot_lower,
            slot_upper=self._slot_upper,
            slot_step=self._slot_step,
            input_lower=self._input_lower,
            input_upper=self._input_upper,
        )  # fmt: skip
        col = self.collision
        col_arrays = (
            *col.tables(),
            *(getattr(col, attr) for attr in col.BUFFERS),
            np.array([
                float(cfg.collision_avoidance), cfg.collision_safe_distance,
                cfg.collision_influence_distance, cfg.collision_damper_speed,
            ]),
        )  # fmt: skip
        arrays.update(zip(COLLISION, col_arrays, strict=True))
        for attr in col.BUFFERS:
            owners[f"col_{attr}"] = (col, attr)
        for field, attr in LEAD_FIELDS:
            arrays[field] = getattr(self, attr)
            owners[field] = (self, attr)
        arrays["lead_scalars"] = np.array([cfg.lead_match_tolerance, float(self._follow)])
        monitor = getattr(self, "_escape", None)
        if monitor is None:  # arrays of the monitor's types that nothing reads
            no_monitor = (
                np.zeros(1, dtype=np.int64), np.zeros(6), np.zeros(2), np.zeros(1),
                np.zeros(3, dtype=np.int64),
            )  # fmt: skip
            arrays.update(zip(ESCAPE, no_monitor, strict=True))
        else:
            for field, attr in ESCAPE_FIELDS:
                arrays[field] = getattr(monitor, attr)
                owners[field] = (monitor, attr)
        size = scratch_size(
            self.robot.n_slots, len(arrays["active"]), kin.n_arms, len(arrays["coord_cols"]),
            len(col.rows),
        )  # fmt: skip
        arrays["cycle_scratch"] = np.zeros(size)
        self._workspace = Workspace.pack(arrays)
        for field, (owner, attr) in owners.items():
            setattr(owner, attr, self._workspace.views[field])
        n_q, n_x, n_r = self.robot.n_slots, self._layout_xyzr_len, self.robot.n_redundant
        self._out_len = n_q + n_x + n_r + 2
        # what every compiled cycle reads back (the slices and the view, not made per cycle)
        self._out_parts = (
            slice(0, n_q), slice(n_q, n_q + n_x), slice(n_q + n_x, -2), slice(-2, None)
        )  # fmt: skip
        self._col_result = self._workspace.views["col_result"]

    def _execute_fused(self, q_cur_in: Any, xyzR_in: Any, redun_ref_in: Any) -> CycleOutput | None:
        """:meth:`execute` of the compiled implementation in one kernel call
        (:func:`.packed.packed_execute`: input check, continuity base, cycle, the command
        remembered, the stall detector), the same steps in the same order as the general path
        below; None (nothing changed) when that path must run: an escape under way (its
        monitor works around the cycle), inputs that are not plain float arrays of the right
        lengths with finite stamps, or that the quick check refuses (then validated)."""
        monitor = self._escape
        if monitor is not None and monitor.escaping:
            return None
        if (  # the common case, checked inline: what _fast_inputs takes as it is
            redun_ref_in is None
            and type(q_cur_in) is np.ndarray
            and type(xyzR_in) is np.ndarray
            and q_cur_in.dtype is _FLOAT64
            and xyzR_in.dtype is _FLOAT64
            and q_cur_in.shape == self._shape_q
            and xyzR_in.shape == self._shape_xyzr
            and q_cur_in.flags.c_contiguous
            and xyzR_in.flags.c_contiguous
        ):
            qa, xa, ra, has_redun = q_cur_in, xyzR_in, self._no_redun, False
        else:
            try:
                arrays = self._fast_inputs(q_cur_in, xyzR_in, redun_ref_in)
            except Exception:  # an odd input object: the general path reports it
                return None
            if arrays is None:
                return None
            qa, xa, ra, has_redun = arrays
        tracking = monitor is not None and monitor.tracking()
        out = np.empty(self._out_len)
        ws = self._workspace
        try:
            code = packed_execute(qa, xa, ra, has_redun, ws.F, ws.I, ws.L, out, tracking)
            if code == NOT_RUN:
                return None
            relation, found = code & 3, code >> 2
            self._relation = relation
            q_part, x_part, r_part, s_part = self._out_parts
            d, closest, _, active = self._col_result.tolist()
            result = CycleOutput.of_cycle(
                out[q_part],
                out[x_part],
                out[r_part],
                out[s_part],
                d * 1e3,
                self.collision.link_pairs[int(closest)] if closest >= 0 else None,
                active > 0,
            )
            if relation == FOLLOWING:  # report the measured configuration's values
                result = self._as_measured(result, self._base, qa)
                self._last = result
                if monitor is not None:
                    monitor.after(xa, result)
                return result
            self._last_q_port = qa
            self._values = None
            self._last = result
            if found:
                assert monitor is not None
                monitor.found(found, xa, result)
            return result
        except Exception as exc:  # a bug must not take the robot down: keep the last command
            rejected = self._reject(f"internal error in the cycle: {type(exc).__name__}: {exc}")
            self._remember(rejected)
            return rejected

    def _fast_inputs(
        self, q: Any, xyzr: Any, redun: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool] | None:
        """The inputs as contiguous float arrays of the right lengths with finite stamps, else
        None (a NumPy float array is used as it is)."""
        try:
            qa = q if type(q) is np.ndarray and q.dtype is _FLOAT64 else _port_array(q)
            xa = xyzr if type(xyzr) is np.ndarray and xyzr.dtype is _FLOAT64 else _port_array(xyzr)
            has_redun = redun is not None
            ra = (
                (
                    redun
                    if type(redun) is np.ndarray and redun.dtype is _FLOAT64
                    else _port_array(redun)
                )
                if has_redun
                else self._no_redun
            )
        except (TypeError, ValueError):
            return None
        if (
            qa.shape != self._shape_q
            or xa.shape != self._shape_xyzr
            or ra.shape != self._shape_redun
        ):
            return None
        if not (qa.flags.c_contiguous and xa.flags.c_contiguous and ra.flags.c_contiguous):
            # the kernels are compiled for contiguous arrays (a strided one: a new compilation)
            qa, xa, ra = (np.ascontiguousarray(a) for a in (qa, xa, ra))
        return qa, xa, ra, has_redun

    def _compiled_cycle(
        self, q: np.ndarray, xyzr: np.ndarray, redun: np.ndarray, has_redun: bool
    ) -> CycleOutput | None:
        """The compiled cycle; None when the quick input check fails (then the full validation
        says why, or the inputs pass it and run with the check skipped)."""
        out = np.empty(self._out_len)
        ws = self._workspace
        if not packed_cycle(q, xyzr, redun, has_redun, ws.F, ws.I, ws.L, out):
            return None
        self._last_q_port = q
        q_part, x_part, r_part, s_part = self._out_parts
        d, closest, _, active = self._col_result.tolist()
        return CycleOutput(
            out[q_part],
            out[x_part],
            out[r_part],
            out[s_part],
            None,
            d * 1e3,
            self.collision.link_pairs[int(closest)] if closest >= 0 else None,
            active > 0,
        )
