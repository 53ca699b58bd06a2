"""The checks of a scenario beyond its JSON schema: the rules of the specification (which mode
and HOLD a function implies, which (function, type) pairs exist, which targets and calls a
function uses) and the numbers themselves (finite, orthonormal rotations, joint limits of the
initial configuration, targets that end within their phase); :class:`ScenarioBuilder` collects
every problem and builds the :class:`~.scenario_model.Scenario`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import numpy.typing as npt

from ..core.service_forms import has_idl_axes
from ..core.types import IDL_FIELDS, LimitValue, Mode, RedundantAxesMask, RightLeft
from ..model import RobotDescription
from .scenario_model import (
    ARM_OF_TYPE,
    FUNCTION_MODE,
    FUNCTION_NAMES,
    ROTATION_INPUT_TOLERANCE,
    AxisTarget,
    HandTarget,
    OffsetSpec,
    PhaseSpec,
    Reference,
    Scenario,
    VehicleTarget,
    rpy_to_matrix,
)
from .scenario_schema import key_problem, path_text
from .scenario_yaml import DocPath, Locations, Problem, ScenarioError

__all__ = ["ScenarioBuilder"]

_AXIS_FIELD = {axis: name for name, (_, axis) in IDL_FIELDS.items()}  # waist_ry → lumbar_ry


def _nearest_rotation(matrix: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    u, _, vt = np.linalg.svd(matrix)
    rotation: npt.NDArray[np.float64] = u @ vt
    return rotation


class ScenarioBuilder:
    """Checks the rules beyond the schema and builds the :class:`Scenario`."""

    def __init__(self, data: dict[str, Any], locs: Locations, robot: RobotDescription) -> None:
        self.data, self.locs, self.robot = data, locs, robot
        self.problems: list[Problem] = []

    def error(self, path: DocPath, message: str, *, key: bool = False) -> None:
        where = self.locs.key(path) if key else self.locs.value(path)
        self.problems.append(Problem(where, f"{path_text(path)}: {message}"))

    def build(self, initial: dict[str, float]) -> Scenario:
        phases: list[PhaseSpec] = []
        names: dict[str, int] = {}
        start = 0.0
        for i, raw in enumerate(self.data["phases"]):
            path: DocPath = ("phases", i)
            name = raw["name"]
            if name in names:
                self.error((*path, "name"), f"duplicate phase name {name!r} (phase {names[name]})")
            names.setdefault(name, i)
            phase = self._phase(i, raw, path, start)
            if phase is not None:
                phases.append(phase)
            start += float(raw["duration_s"])
        if self.problems:
            raise ScenarioError(self.problems)
        file = self.locs.file
        return Scenario(
            name=str(self.data.get("name", Path(file).stem)),
            description=str(self.data.get("description", "")),
            file=file,
            initial=MappingProxyType(initial),
            phases=tuple(phases),
            robot=self.robot,
        )

    # ------------------------------------------------------------------ initial
    def initial(self) -> dict[str, float]:
        """The ``initial`` slots by name (port units), checking names, units and joint limits;
        values that are not numbers are left to the schema."""
        robot = self.robot
        allowed = {f"{s.name}_{s.unit}": s for s in robot.slots}
        out: dict[str, float] = {}
        given = self.data.get("initial") if isinstance(self.data, dict) else None
        for key, value in (given if isinstance(given, dict) else {}).items():
            path: DocPath = ("initial", key)
            slot = allowed.get(key)
            if slot is None:
                self.problems.append(
                    Problem(self.locs.key(path), key_problem(str(key), list(allowed), "initial"))
                )
                continue
            if isinstance(value, bool) or not isinstance(value, int | float):
                continue
            v = float(value)
            lower, upper = -math.inf, math.inf
            for joint_name, coef in slot.drives:
                joint = robot.joints[joint_name]
                lo, hi = sorted((joint.lower / coef, joint.upper / coef))
                lower, upper = max(lower, lo / slot.to_si), min(upper, hi / slot.to_si)
            if not lower - 1e-9 <= v <= upper + 1e-9:
                self.error(
                    path,
                    f"{v:g} {slot.unit} is outside the joint limits of {slot.name}: expected "
                    f"{lower:.6g} ≤ value ≤ {upper:.6g} {slot.unit}",
                )
            out[slot.name] = v
        return out

    # -------------------------------------------------------------------- phase
    def _phase(self, i: int, raw: dict[str, Any], path: DocPath, start: float) -> PhaseSpec | None:
        n_before = len(self.problems)
        function = int(raw["function"])
        type_ = RightLeft[raw["type"]]
        mode = FUNCTION_MODE[function]
        arms = ARM_OF_TYPE[type_]
        duration = float(raw["duration_s"])
        fname = f"function {function} ({FUNCTION_NAMES[function]})"
        if function == 3 and type_ == RightLeft.DUAL:
            self.error(
                (*path, "type"),
                "function 3 (HOLD of the other arm) moves one arm and holds the other: expected "
                "type RIGHT or LEFT, not DUAL (spec §3 has no [3] for DUAL)",
            )
        if "mode" in raw and int(raw["mode"]) != int(mode):
            self.error(
                (*path, "mode"),
                f"{fname} uses mode {int(mode)} (spec §3), got mode {raw['mode']}; "
                "the mode follows from the function and may be left out",
            )
        hold = function == 3
        if "hold_other_arm" in raw:
            given = bool(raw["hold_other_arm"])
            if function == 3 and not given:
                self.error(
                    (*path, "hold_other_arm"), "function 3 holds the other arm: expected true"
                )
            elif given and type_ == RightLeft.DUAL:
                self.error(
                    (*path, "hold_other_arm"),
                    "type DUAL controls both arms (spec §3 marks isHoldOtherArm ×): expected "
                    "false or no hold_other_arm",
                )
            elif given and function in (4, 5):
                self.error(
                    (*path, "hold_other_arm"),
                    f"{fname} ignores isHoldOtherArm (spec §3 ×; the other arm's joints do not "
                    "move): expected false or no hold_other_arm",
                )
            hold = hold or (given and function in (1, 2) and type_ != RightLeft.DUAL)
        mask = self._mask(raw, path, function, fname)
        limits = self._limits(raw, path, function, fname)
        offsets = self._offsets(raw, path, type_)
        hands: dict[str, HandTarget] = {}
        for arm in ("right", "left"):
            if arm not in raw:
                continue
            hpath: DocPath = (*path, arm)
            if function == 4:
                self.error(
                    hpath,
                    "function 4 keeps the control points where they are (mode 1): hand targets "
                    "are not used; use function 5 to move the hands with the redundant axes",
                    key=True,
                )
            elif arm not in arms:
                self.error(
                    hpath,
                    f"type {type_.name} does not control the {arm} hand: expected targets for "
                    f"{' and '.join(arms)} only",
                    key=True,
                )
            target = self._hand(raw[arm], hpath, duration)
            if target is not None:
                hands[arm] = target
        vehicle = self._vehicle(raw, path, mode, fname, duration)
        elbows: dict[str, AxisTarget] = {}
        for arm in ("right", "left"):
            key = f"{arm}_elbow"
            if key in raw:
                if mode != Mode.CP and arm not in arms:
                    self.error(
                        (*path, key),
                        f"type {type_.name} moves the redundant axes of {' and '.join(arms)} "
                        f"only (Part B, modes 1 and 2): the {arm} elbow does not follow targets",
                        key=True,
                    )
                elbows[arm] = self._axis(raw, (*path, key), "elbow_deg", mode, fname, duration)
        waist = (
            self._axis(raw, (*path, "waist"), "ry_deg", mode, fname, duration)
            if "waist" in raw
            else None
        )
        if waist is not None:
            moving = [n for n in self.robot.torso_names if not self.robot.is_dummy(n)]
            unit = self.robot.slot(moving[0]).unit if moving else None
            if unit != "deg":
                what = f"{moving[0]} is in {unit}" if moving else "it has no moving torso axis"
                self.error(
                    (*path, "waist"),
                    f"waist: ry_deg targets the first moving torso axis in degrees; on "
                    f"{self.robot.name} {what}",
                    key=True,
                )
        if len(self.problems) > n_before:
            return None
        return PhaseSpec(
            index=i,
            name=str(raw["name"]),
            function=function,
            type=type_,
            mode=mode,
            hold_other_arm=hold,
            duration_s=duration,
            start_s=start,
            redundancy=mask,
            limits=MappingProxyType(limits),
            offsets=offsets,
            reset_original_frame=bool(raw.get("reset_original_frame", False)),
            hands=MappingProxyType(hands),
            vehicle=vehicle,
            elbows=MappingProxyType(elbows),
            waist=waist,
            description=str(raw.get("description", "")),
            location=self.locs.value(path),
        )

    def _mask(
        self, raw: dict[str, Any], path: DocPath, function: int, fname: str
    ) -> RedundantAxesMask | Mapping[str, bool] | None:
        given: dict[str, bool] = raw.get("redundancy", {})
        names = self.robot.redundant_names
        unknown = [str(k) for k in given if k not in names]
        for key in unknown:
            where = path_text((*path, "redundancy"))
            self.problems.append(
                Problem(self.locs.key((*path, "redundancy", key)), key_problem(key, names, where))
            )
        if unknown:
            return None
        if "redundancy" in raw and function in (4, 5):
            self.error(
                (*path, "redundancy"),
                f"{fname} ignores selectRedundancy (spec §3 ×): remove 'redundancy', or use "
                "function 1-3",
                key=True,
            )
            return None
        if function in (4, 5):
            return None
        if function == 1 and not all(given.values()):
            self.error(
                (*path, "redundancy"),
                "function 1 uses every redundant axis (spec §3: selectRedundancy all true): to "
                "choose the axes use function 2",
                key=True,
            )
        if function == 2 and "redundancy" not in raw:
            self.error(
                path,
                "function 2 moves with chosen redundant axes: expected a 'redundancy' mapping "
                "(e.g. {vehicle_x: false, vehicle_y: false})",
            )
        if has_idl_axes(self.robot):
            return RedundantAxesMask(**{_AXIS_FIELD[a]: bool(v) for a, v in given.items()})
        return MappingProxyType({n: bool(given.get(n, True)) for n in names})

    def _limits(
        self, raw: dict[str, Any], path: DocPath, function: int, fname: str
    ) -> dict[str, LimitValue]:
        if "limits" not in raw:
            return {}
        if function in (4, 5):
            self.error(
                (*path, "limits"),
                f"{fname} ignores setRedundantAxesLimit (spec §3 ×, Part B: limits apply in "
                "mode 0): remove 'limits', or use function 1-3",
                key=True,
            )
            return {}
        out: dict[str, LimitValue] = {}
        names = self.robot.redundant_names
        for axis, bounds in raw["limits"].items():
            lpath: DocPath = (*path, "limits", axis)
            if axis not in names:
                where = path_text((*path, "limits"))
                self.problems.append(
                    Problem(self.locs.key(lpath), key_problem(str(axis), names, where))
                )
                continue
            unit = self.robot.redundant[self.robot.redundant_index(axis)].unit
            wanted = (f"lower_{unit}", f"upper_{unit}")
            if set(bounds) != set(wanted):
                self.error(
                    lpath,
                    f"{axis} is in {unit}: expected {{{wanted[0]}: …, {wanted[1]}: …}}, got "
                    f"{{{', '.join(str(k) for k in bounds)}}}",
                )
                continue
            lower, upper = float(bounds[f"lower_{unit}"]), float(bounds[f"upper_{unit}"])
            if lower > upper:
                self.error(
                    (*path, "limits", axis),
                    f"lower_{unit} {lower:g} > upper_{unit} {upper:g}: expected lower ≤ upper",
                )
            out[axis] = LimitValue(upper=upper, lower=lower)
        return out

    def _rotation(self, raw: dict[str, Any], path: DocPath) -> tuple[float, ...] | None:
        if "rpy_deg" in raw and "R" in raw:
            self.error((*path, "R"), "give the rotation once: rpy_deg or R, not both", key=True)
            return None
        if "rpy_deg" in raw:
            return tuple(rpy_to_matrix(raw["rpy_deg"]).ravel().tolist())
        if "R" not in raw:
            return None
        matrix = np.array(raw["R"], dtype=float).reshape(3, 3)
        error = float(np.abs(matrix.T @ matrix - np.eye(3)).max())
        if error > ROTATION_INPUT_TOLERANCE:
            self.error(
                (*path, "R"),
                f"not a rotation matrix: max|RᵀR − I| = {error:.3g}, expected an orthonormal "
                f"matrix (within {ROTATION_INPUT_TOLERANCE:g}), row-major",
            )
            return None
        if np.linalg.det(matrix) < 0:
            self.error(
                (*path, "R"),
                "determinant −1: a reflection, expected a rotation matrix (determinant +1)",
            )
            return None
        return tuple(_nearest_rotation(matrix).ravel().tolist())

    def _time(self, raw: dict[str, Any], path: DocPath, duration: float) -> float:
        time_s = float(raw["time_s"])
        if time_s > duration + 1e-9:
            self.error(
                (*path, "time_s"),
                f"the target takes {time_s:g} s but its phase lasts {duration:g} s: expected "
                "time_s ≤ duration_s (leave time to come to rest)",
            )
        return time_s

    def _hand(self, raw: dict[str, Any], path: DocPath, duration: float) -> HandTarget | None:
        rotation = self._rotation(raw, path)
        xyz = raw.get("xyz_mm")
        return HandTarget(
            xyz_mm=(float(xyz[0]), float(xyz[1]), float(xyz[2])) if xyz is not None else None,
            rotation=rotation,
            time_s=self._time(raw, path, duration),
            reference=Reference(raw.get("reference", "previous")),
        )

    def _redundant_only(self, path: DocPath, mode: Mode, fname: str) -> None:
        if mode == Mode.CP:
            self.error(
                path,
                f"{fname} runs in mode 0, where the redundant axes move by themselves and "
                "redun_ref_in is ignored (spec §3): redundant-axis targets need function 4 or 5",
                key=True,
            )

    def _vehicle(
        self, raw: dict[str, Any], path: DocPath, mode: Mode, fname: str, duration: float
    ) -> VehicleTarget | None:
        if "vehicle" not in raw:
            return None
        vpath: DocPath = (*path, "vehicle")
        self._redundant_only(vpath, mode, fname)
        v = raw["vehicle"]

        def num(key: str) -> float | None:
            return float(v[key]) if key in v else None

        return VehicleTarget(
            x_mm=num("x_mm"),
            y_mm=num("y_mm"),
            theta_deg=num("theta_deg"),
            time_s=self._time(v, vpath, duration),
            reference=Reference(v.get("reference", "previous")),
        )

    def _axis(
        self,
        raw: dict[str, Any],
        path: DocPath,
        key: str,
        mode: Mode,
        fname: str,
        duration: float,
    ) -> AxisTarget:
        self._redundant_only(path, mode, fname)
        value = raw[str(path[-1])]
        return AxisTarget(
            value_deg=float(value[key]),
            time_s=self._time(value, path, duration),
            reference=Reference(value.get("reference", "previous")),
        )

    def _offsets(
        self, raw: dict[str, Any], path: DocPath, type_: RightLeft
    ) -> tuple[OffsetSpec, ...]:
        if "offset" not in raw:
            return ()
        given = raw["offset"]
        entries: list[tuple[DocPath, dict[str, Any]]] = (
            [((*path, "offset"), given)]
            if isinstance(given, dict)
            else [((*path, "offset", k), item) for k, item in enumerate(given)]
        )
        out: list[OffsetSpec] = []
        covered: dict[str, DocPath] = {}
        for opath, item in entries:
            t = RightLeft[item.get("type", type_.name)]
            for arm in ARM_OF_TYPE[t]:
                if arm in covered:
                    self.error(
                        opath,
                        f"a second offset for the {arm} hand (first at "
                        f"{path_text(covered[arm])}): expected one offset per hand and phase",
                    )
                covered[arm] = opath
            rotation = self._rotation(item, opath)
            xyz = item.get("xyz_mm", (0.0, 0.0, 0.0))
            out.append(
                OffsetSpec(
                    type=t,
                    xyz_mm=(float(xyz[0]), float(xyz[1]), float(xyz[2])),
                    rotation=rotation if rotation is not None else tuple(np.eye(3).ravel()),
                )
            )
        return tuple(out)
