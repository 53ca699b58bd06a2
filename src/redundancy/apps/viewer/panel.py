"""The operator panel: the five service operations, teleoperation, playback and status.

Every control acts through the :class:`~.session.ViewerSession` (never on components):

* **Run** — *Play*, *Pause*, *Restart*; readouts *Time* and *Phase* (replays: a *Replay time*
  slider to seek).
* **Status** — readouts of ``status_out`` (*Converged*, *Condition σmin/σmax*), the core's
  service state (*Core state*), *Problems* (rejected inputs, components in ERROR) and a live
  plot of the tracking error (distance between target and control point, mm, per hand).
* **Service** (``toRedundancy``) — one group per operation, each with its own button: the
  arguments are edited first and sent together. The reply (``ReturnID`` id and comment) is
  shown in *Reply*. When the core's state changes (an operator call or a phase of the
  scenario), the controls of ``selectMode``, ``selectRedundancy`` and
  ``setRedundantAxesLimit`` are updated to it.
* **Teleoperation** — *Teleoperate hands*: the hand gizmos (``/O/teleop/<arm>``, drawn at
  the targets) feed ``xyzR_in``; grabbing a gizmo switches it on; *Targets to current* takes
  over at the current control points. *Override redundant axes*:
  the sliders feed ``redun_ref_in`` (used by modes 1 and 2); moving a slider switches it on.
  While either is on the scenario is held; switching both off resumes it, and the targets
  blend back to the scenario's (see :mod:`.inproc`).

A session that cannot teleoperate (``can_teleoperate``) or control the run
(``can_control_run``), such as the distributed one (:mod:`.remote`), gets those controls
disabled and its note (``teleoperation_note``, ``run_note``) shown in their folder.

Units on every control are the ports': mm and degree.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import viser
import viser.uplot

from redundancy.arrays import FloatArray
from redundancy.components.names import ComponentType
from redundancy.components.ports import port_catalog
from redundancy.core.types import LimitValue, Mode, ReturnID, RightLeft
from redundancy.model.description import SlotKind
from redundancy.model.ports import PortLayout, poses_from_port
from redundancy.model.rotations import rpy_matrix

from .geometry import matrix_to_wxyz, wxyz_to_matrix
from .reach import Reach, check_reach
from .session import CoreState, Snapshot, ViewerSession

__all__ = ["MODE_OPTIONS", "OperatorPanel", "axis_label"]

REACH_EVERY_S = 0.25
"""Shortest time between two reach checks of a dragged target [s] (and one when it is let go)."""


def axis_label(name: str) -> str:
    """The panel label of a redundant axis or slot name: words, capitalised, θ for theta
    (``vehicle_theta`` → "Vehicle θ", ``right_elbow`` → "Right elbow")."""
    words = ["θ" if w == "theta" else w for w in name.split("_")]
    return " ".join(words).capitalize() if words[0] != "θ" else " ".join(words)


MODE_OPTIONS: tuple[str, ...] = tuple(f"{int(m)} {m.name}" for m in Mode)
TYPE_OPTIONS: tuple[str, ...] = tuple(t.name for t in RightLeft)
SLIDER_RANGE = {"mm": (-2000.0, 2000.0, 1.0), "deg": (-180.0, 180.0, 0.5)}
PLOT_POINTS = 250
"""The tracking-error plot shows at most this many points."""
PLOT_EVERY_S = 0.25
"""Seconds between two updates of the plot."""
GIZMO_SCALE = 0.2


def _assign(handle: Any, value: object) -> None:
    """Set a viser input's ``value`` (its setter is defined apart from its getter, which mypy
    reads as a read-only property)."""
    handle.value = value


def _reply_text(operation: str, reply: ReturnID) -> str:
    status = "OK" if reply.id == 0 else "REJECTED"
    return f"{operation}: {int(reply.id)} {status} — {reply.comment}"


class OperatorPanel:
    """The GUI of one :class:`~.session.ViewerSession` on a viser server (module docs)."""

    def __init__(self, server: viser.ViserServer, session: ViewerSession) -> None:
        self.server = server
        self.session = session
        robot = session.robot
        ports = port_catalog(robot).ports(ComponentType.CORE)
        self.layout_xyzr: PortLayout = ports["xyzR_in"]
        self.layout_redun: PortLayout = ports["redun_ref_in"]
        self.arms = self.layout_xyzr.pose_names
        self._dummies = {
            a.name
            for a in robot.redundant
            if a.slot is not None and robot.slots[a.slot].kind is SlotKind.DUMMY
        }
        self._seen_teleop = False
        self._seen_override = False
        self._lock = threading.Lock()
        self._core_state: CoreState | None = None
        self._model_limits: dict[str, LimitValue] | None = None
        self._last_plot = -math.inf
        gui = server.gui
        enabled = session.can_command
        self._build_run(gui)
        self._build_status(gui)
        with gui.add_folder("Service (toRedundancy)"):
            self.reply = gui.add_text("Reply", "", disabled=True, hint="the last ReturnID")
            self._build_select_mode(gui, enabled)
            self._build_select_redundancy(gui, enabled)
            self._build_limits(gui, enabled)
            self._build_offset(gui, enabled)
            with gui.add_folder("resetOriginalFrame"):
                self.reset_frame = gui.add_button(
                    "Reset original frame", disabled=not enabled,
                    hint="O := the vehicle frame now",
                )  # fmt: skip
                self.reset_frame.on_click(lambda _: self._reset_frame())
        self._build_teleop(gui, enabled and session.can_teleoperate)

    # ------------------------------------------------------------------ building
    def _build_run(self, gui: viser.GuiApi) -> None:
        with gui.add_folder("Run"):
            running = self.session.can_control_run
            self.play = gui.add_button("Play", icon=viser.Icon.PLAYER_PLAY, disabled=not running)
            self.pause = gui.add_button("Pause", icon=viser.Icon.PLAYER_PAUSE, disabled=not running)
            self.restart = gui.add_button("Restart", icon=viser.Icon.REFRESH, disabled=not running)
            self.run_note: viser.GuiMarkdownHandle | None = None
            if not running and self.session.run_note:
                self.run_note = gui.add_markdown(self.session.run_note)
            self.play.on_click(lambda _: self.session.play())
            self.pause.on_click(lambda _: self.session.pause())
            self.restart.on_click(lambda _: self.session.restart())
            self.time = gui.add_text("Time", "0.00 s", disabled=True)
            self.phase = gui.add_text("Phase", "", disabled=True)
            duration = self.session.duration_s
            self.seek: viser.GuiSliderHandle[float] | None = None
            if duration is not None:
                self.seek = gui.add_slider("Replay time [s]", 0.0, max(duration, 0.01), 0.01, 0.0)

                @self.seek.on_update
                def _(event: viser.GuiEvent[Any]) -> None:
                    if event.client is not None and self.seek is not None:
                        self.session.seek(float(self.seek.value))

    def _build_status(self, gui: viser.GuiApi) -> None:
        with gui.add_folder("Status"):
            self.converged = gui.add_text("Converged", "–", disabled=True)
            self.condition = gui.add_text("Condition σmin/σmax", "–", disabled=True)
            self.core_state = gui.add_text("Core state", "–", disabled=True)
            self.problems = gui.add_text("Problems", "none", disabled=True)
            self.closest = gui.add_text(
                "Closest pair", "–", disabled=True,
                hint="the two links of the robot closest to each other and their distance",
            )  # fmt: skip
            self.show_shapes = gui.add_checkbox(
                "Collision shapes", False, hint="show the self-collision shapes of the robot file"
            )
            empty = np.zeros(1)
            self.plot = gui.add_uplot(
                data=(empty, empty, empty),
                series=(
                    viser.uplot.Series(label="t [s]"),
                    viser.uplot.Series(label="right [mm]", stroke="#dc3c3c", width=2),
                    viser.uplot.Series(label="left [mm]", stroke="#28963c", width=2),
                ),
                title="Tracking error [mm]",
                scales={"x": viser.uplot.Scale(time=False, auto=True)},
                legend=viser.uplot.Legend(show=True),
                aspect=2.0,
            )

    def _build_select_mode(self, gui: viser.GuiApi, enabled: bool) -> None:
        with gui.add_folder("selectMode"):
            self.mode = gui.add_dropdown(
                "Mode", MODE_OPTIONS, initial_value=MODE_OPTIONS[0], disabled=not enabled,
                hint="0 CP; 1 redundant axes follow redun_ref_in; 2 both",
            )  # fmt: skip
            self.type = gui.add_dropdown(
                "Type", TYPE_OPTIONS, initial_value="DUAL", disabled=not enabled
            )
            self.hold = gui.add_checkbox(
                "HOLD other arm", False, disabled=not enabled,
                hint="the arm not in Type keeps its control point (RIGHT / LEFT, mode 0)",
            )  # fmt: skip
            self.select_mode = gui.add_button("Select mode", disabled=not enabled)
            self.select_mode.on_click(lambda _: self._select_mode())

    def _build_select_redundancy(self, gui: viser.GuiApi, enabled: bool) -> None:
        with gui.add_folder("selectRedundancy"):
            self.mask: dict[str, viser.GuiCheckboxHandle] = {}
            for axis in self.session.robot.redundant_names:
                self.mask[axis] = gui.add_checkbox(axis_label(axis), True, disabled=not enabled)
            self.select_redundancy = gui.add_button("Select redundancy", disabled=not enabled)
            self.select_redundancy.on_click(lambda _: self._select_redundancy())

    def _build_limits(self, gui: viser.GuiApi, enabled: bool) -> None:
        with gui.add_folder("setRedundantAxesLimit", expand_by_default=False):
            self.lower: dict[str, viser.GuiNumberHandle[float]] = {}
            self.upper: dict[str, viser.GuiNumberHandle[float]] = {}
            for axis in self.session.robot.redundant_names:
                unit = self.layout_redun.unit(axis).value
                label = axis_label(axis)
                self.lower[axis] = gui.add_number(
                    f"{label} lower [{unit}]", 0.0, step=0.1, disabled=not enabled
                )
                self.upper[axis] = gui.add_number(
                    f"{label} upper [{unit}]", 0.0, step=0.1, disabled=not enabled
                )
            self.set_limits = gui.add_button("Set limits", disabled=not enabled)
            self.set_limits.on_click(lambda _: self._set_limits())
            self.model_limits = gui.add_button(
                "Model limits", disabled=not enabled, hint="fill in the limits at start-up"
            )
            self.model_limits.on_click(lambda _: self._fill_limits(self._model_limits))

    def _build_offset(self, gui: viser.GuiApi, enabled: bool) -> None:
        with gui.add_folder("setControlPointOffset", expand_by_default=False):
            self.offset_type = gui.add_dropdown(
                "Offset arm", TYPE_OPTIONS, initial_value="DUAL", disabled=not enabled
            )
            self.offset_xyz = gui.add_vector3(
                "Offset xyz [mm]", (0.0, 0.0, 0.0), step=1.0, disabled=not enabled
            )
            self.offset_rpy = gui.add_vector3(
                "Offset rpy [deg]", (0.0, 0.0, 0.0), step=1.0, disabled=not enabled
            )
            self.set_offset = gui.add_button(
                "Set offset", disabled=not enabled,
                hint="control point = hand frame ∘ offset (HgMatrix: R(rpy) | xyz)",
            )  # fmt: skip
            self.set_offset.on_click(lambda _: self._set_offset())

    def _build_teleop(self, gui: viser.GuiApi, enabled: bool) -> None:
        scene = self.server.scene
        with gui.add_folder("Teleoperation"):
            self.teleop_note: viser.GuiMarkdownHandle | None = None
            if not self.session.can_teleoperate and self.session.teleoperation_note:
                self.teleop_note = gui.add_markdown(self.session.teleoperation_note)
            self.teleop = gui.add_checkbox(
                "Teleoperate hands", False, disabled=not enabled,
                hint="the hand gizmos feed xyzR_in; the scenario is held meanwhile",
            )  # fmt: skip
            self.teleop.on_update(lambda _: self.session.set_teleoperation(self.teleop.value))
            self.snap_targets = gui.add_button(
                "Targets to current", disabled=not enabled,
                hint="teleoperate from the current control points (gizmos moved there)",
            )  # fmt: skip
            self.snap_targets.on_click(lambda _: self._targets_to_current())
            self.reach = gui.add_text(
                "Target reach", "–", disabled=True,
                hint="whether the dragged hand target can be reached (rd.solve_ik from the "
                "current configuration with the selected redundant axes)",
            )  # fmt: skip
            self.override = gui.add_checkbox(
                "Override redundant axes", False, disabled=not enabled,
                hint="the sliders feed redun_ref_in (modes 1, 2); the scenario is held",
            )  # fmt: skip
            self.override.on_update(
                lambda _: self.session.set_redundant_override(self.override.value)
            )
            self.sliders: list[viser.GuiSliderHandle[float]] = []
            for name, unit in self.layout_redun.items():
                lo, hi, step = SLIDER_RANGE.get(unit.value, (-180.0, 180.0, 0.5))
                slider = gui.add_slider(
                    f"{axis_label(name)} target [{unit.value}]", lo, hi, step, 0.0,
                    disabled=not enabled or name in self._dummies,
                    hint="dummy axis: passed through" if name in self._dummies else None,
                )  # fmt: skip
                slider.on_update(self._slider_moved)
                self.sliders.append(slider)
        self.gizmos: dict[str, viser.TransformControlsHandle] = {}
        self.reach_labels: dict[str, viser.LabelHandle] = {}
        self.last_reach: Reach | None = None
        self._reach_at = -math.inf
        self._snap: Snapshot | None = None
        for a, arm in enumerate(self.arms):
            self.reach_labels[arm] = scene.add_label(
                f"/O/target/{arm}/reach", "out of reach", position=(0.0, 0.0, -0.04),
                visible=False,
            )  # fmt: skip
            gizmo = scene.add_transform_controls(
                f"/O/teleop/{arm}", scale=GIZMO_SCALE, depth_test=False, line_width=3.0,
                visible=enabled,
            )  # fmt: skip
            gizmo.on_update(self._gizmo_callback(a, gizmo))
            self.gizmos[arm] = gizmo

    # ------------------------------------------------------------------ actions
    def _call(self, operation: str, *args: object) -> ReturnID:
        reply = self.session.call(operation, *args)
        _assign(self.reply, _reply_text(operation, reply))
        return reply

    def _reset_frame(self) -> None:
        self._call("reset_original_frame")

    def _select_mode(self) -> None:
        mode = int(self.mode.value.split()[0])
        kind = int(RightLeft[self.type.value])
        self._call("select_mode", mode, kind, bool(self.hold.value))

    def _select_redundancy(self) -> None:
        self._call("select_redundancy", {k: bool(h.value) for k, h in self.mask.items()})

    def _set_limits(self) -> None:
        limit = {k: (float(self.lower[k].value), float(self.upper[k].value)) for k in self.lower}
        self._call("set_redundant_axes_limit", limit)

    def _set_offset(self) -> None:
        R = rpy_matrix([math.radians(v) for v in self.offset_rpy.value])
        xyz = self.offset_xyz.value
        hg = [[*(float(v) for v in R[i]), float(xyz[i])] for i in range(3)]
        self._call("set_control_point_offset", int(RightLeft[self.offset_type.value]), hg)

    def _targets_to_current(self) -> None:
        """Take over the hands at the current control points (teleoperation on)."""
        snap = self.session.snapshot()
        if snap.xyzR_out is None:
            return
        if not self.teleop.value:
            _assign(self.teleop, True)
        poses = poses_from_port(self.layout_xyzr, snap.xyzR_out)
        for a, arm in enumerate(self.arms):
            self.session.set_hand_target(a, poses[a])
            self.gizmos[arm].position = poses[a][:3, 3]
            self.gizmos[arm].wxyz = matrix_to_wxyz(poses[a])

    def _gizmo_callback(
        self, arm: int, gizmo: viser.TransformControlsHandle
    ) -> Callable[[viser.TransformControlsEvent], None]:
        def moved(event: viser.TransformControlsEvent) -> None:
            if event.phase == "start" and not self.teleop.value:
                _assign(self.teleop, True)  # grabbing a gizmo takes over the hands
            pose = np.eye(4)
            pose[:3, :3] = wxyz_to_matrix(gizmo.wxyz)
            pose[:3, 3] = gizmo.position
            self.session.set_hand_target(arm, pose)
            now = time.monotonic()
            if event.phase == "end" or now - self._reach_at >= REACH_EVERY_S:
                self._reach_at = now
                self.check_target(arm, pose)

        return moved

    def check_target(self, arm: int, pose_in_O: FloatArray) -> Reach | None:
        """Whether hand ``arm`` can reach ``pose_in_O`` (4 × 4, m, in O) from the current
        configuration: shown in "Target reach" and, when it cannot, as "out of reach" at the
        target (None: no configuration to start from yet)."""
        snap = self.session.snapshot()
        if snap.q_cur is None:
            return None
        selection = snap.core.redundancy if snap.core is not None else None
        reach = check_reach(
            self.session.robot, self.layout_xyzr, arm, pose_in_O, snap.q_cur, snap.frame_O,
            selection,
        )  # fmt: skip
        self.last_reach = reach
        name = self.arms[arm]
        _assign(self.reach, reach.text(name))
        self.reach_labels[name].visible = not reach.reachable
        return reach

    def _slider_moved(self, event: viser.GuiEvent[Any]) -> None:
        if event.client is None:
            return  # the panel following the targets, not the operator
        if not self.override.value:
            _assign(self.override, True)  # moving a slider takes over the redundant axes
        self.session.set_redundant_targets(np.array([float(s.value) for s in self.sliders]))

    def show_closest(self, closest: tuple[str, str, float] | None) -> None:
        """The closest pair readout: links and distance [mm] (None: the robot has no pairs)."""
        text = "–" if closest is None else f"{closest[0]} ↔ {closest[1]}: {closest[2]:.1f} mm"
        _assign(self.closest, text)

    def _fill_limits(self, limits: Mapping[str, LimitValue] | None) -> None:
        if limits is None:
            return
        for k, value in limits.items():
            _assign(self.lower[k], round(float(value.lower), 3))
            _assign(self.upper[k], round(float(value.upper), 3))

    # ------------------------------------------------------------------ refresh
    def update(self, snap: Snapshot, readouts: bool = True) -> None:
        """Show ``snap``: the gizmos and sliders follow the targets; with ``readouts`` also
        the readouts, the controls of the core's state and the plot."""
        with self._lock:
            self._follow(snap)
            if readouts:
                self._readouts(snap)

    def _follow(self, snap: Snapshot) -> None:
        # the check boxes follow the session's state when it changes (a restart, another
        # browser), not a stale snapshot taken before the operator's click
        if snap.teleoperating != self._seen_teleop:
            self._seen_teleop = snap.teleoperating
            if self.teleop.value != snap.teleoperating:
                _assign(self.teleop, snap.teleoperating)
        if snap.redundant_override != self._seen_override:
            self._seen_override = snap.redundant_override
            if self.override.value != snap.redundant_override:
                _assign(self.override, snap.redundant_override)
        if not (snap.teleoperating or self.teleop.value) and snap.xyzR_in is not None:
            poses = poses_from_port(self.layout_xyzr, snap.xyzR_in)
            for a, arm in enumerate(self.arms):
                self.gizmos[arm].position = poses[a][:3, 3]
                self.gizmos[arm].wxyz = matrix_to_wxyz(poses[a])

    def _readouts(self, snap: Snapshot) -> None:
        _assign(self.time, f"{snap.time_s:.2f} s" + ("" if snap.playing else " (paused)"))
        _assign(self.phase, snap.phase)
        if self.seek is not None and snap.scenario_s is not None:
            _assign(self.seek, round(snap.scenario_s, 2))
        if snap.status is not None and len(snap.status) >= 2:
            _assign(self.converged, "yes" if snap.status[0] >= 0.5 else "no")
            _assign(self.condition, f"{snap.status[1]:.4f}")
        problems = list(snap.problems)
        if snap.rejected:
            problems.insert(0, f"input rejected: {snap.rejected}")
        _assign(self.problems, "; ".join(problems) if problems else "none")
        if snap.core is not None:
            self._show_core(snap.core)
        values = snap.redun_ref if snap.redun_ref is not None else snap.redun_cur
        if not (snap.redundant_override or self.override.value) and values is not None:
            for slider, value in zip(self.sliders, values, strict=True):
                v = min(
                    slider.max, max(slider.min, round(float(value) / slider.step) * slider.step)
                )
                _assign(slider, round(v, 6))
        self._update_plot()

    def _show_core(self, state: CoreState) -> None:
        if self._model_limits is None:
            self._model_limits = state.limits
            self._fill_limits(state.limits)
        mode, kind = Mode(state.mode), RightLeft(state.type)
        hold = ", HOLD" if state.hold_other_arm else ""
        x, y, theta = state.original_frame
        _assign(
            self.core_state,
            f"mode {int(mode)} {mode.name}, {kind.name}{hold}; "
            f"O at ({x * 1e3:.1f} mm, {y * 1e3:.1f} mm, {math.degrees(theta):.2f}°)",
        )
        previous, self._core_state = self._core_state, state
        if previous == state:
            return
        # the core's state changed (a call or a phase): show it in the controls
        if previous is None or (previous.mode, previous.type, previous.hold_other_arm) != (
            state.mode, state.type, state.hold_other_arm,
        ):  # fmt: skip
            _assign(self.mode, MODE_OPTIONS[int(mode)])
            _assign(self.type, kind.name)
            _assign(self.hold, state.hold_other_arm)
        if previous is None or previous.redundancy != state.redundancy:
            for k, handle in self.mask.items():
                _assign(handle, bool(state.redundancy.get(k, False)))
        if previous is not None and previous.limits != state.limits:
            self._fill_limits(state.limits)

    def _update_plot(self) -> None:
        import time

        now = time.monotonic()
        if now - self._last_plot < PLOT_EVERY_S:
            return
        self._last_plot = now
        t, right, left = self.session.history()
        if len(t) < 2:
            return
        stride = max(1, math.ceil(len(t) / PLOT_POINTS))
        keep = np.arange(len(t) - 1, -1, -stride)[::-1]
        self.plot.data = (
            t[keep],
            np.nan_to_num(right[keep], nan=0.0),
            np.nan_to_num(left[keep], nan=0.0),
        )
