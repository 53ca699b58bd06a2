"""The packed workspace against its one declaration (core/workspace.py): every field reaches the
compiled cycle as the view the declaration names, and the owners see the packed arrays."""

from __future__ import annotations

import numpy as np
import pytest

import redundancy as rd
from redundancy.core import workspace as ws
from redundancy.core.packed import _unpack, _unpack_escape, _unpack_lead
from redundancy.kinematics.kinematics import COMPILED_BUFFERS, COMPILED_TABLES
from tests.robots import robot_named


def _marked(core: rd.RedundancySolutionCore) -> ws.Workspace:
    """A copy of ``core``'s workspace whose field ``k`` holds the value ``k`` everywhere."""
    w = core._workspace
    F, I = w.F.copy(), w.I.copy()  # noqa: E741
    for k, row in enumerate(w.L):
        pack, offset, d0, d1, d2 = (int(v) for v in row)
        (I if pack else F)[offset : offset + d0 * d1 * d2] = k
    return ws.Workspace(F=F, I=I, L=w.L, views={})


def _check(view: np.ndarray, name: str, core: rd.RedundancySolutionCore) -> None:
    k = ws.FIELDS.index(name)
    declared = core._workspace.views[name]
    assert view.shape == declared.shape, name
    assert (view.dtype.kind in "iu") == (declared.dtype.kind in "biu"), name
    assert np.all(view == k), f"{name}: the kernel reads another field"


@pytest.mark.parametrize("name", ["smartpal5", "tiago_dual", "synthetic"])
def test_the_kernel_unpacks_every_field_as_declared(name: str) -> None:
    core = rd.RedundancySolutionCore(robot=robot_named(name))
    w = _marked(core)
    K, B, C, S, plan, par, Col = _unpack(w.F, w.I, w.L)
    groups = [
        (K, ws.KINEMATIC_TABLES),
        (B, ws.KINEMATIC_BUFFERS),
        (C, tuple(f"check_{b}" for b in ws.KINEMATIC_BUFFERS)),
        (S, ws.STATE),
        (plan, ws.PLAN),
        (Col, ws.COLLISION),
        (_unpack_lead(w.F, w.I, w.L), ws.LEAD),
        (_unpack_escape(w.F, w.I, w.L), ws.ESCAPE),
    ]
    for views, names in groups:
        assert len(views) == len(names)
        for view, field in zip(views, names, strict=True):
            _check(view, field, core)
    # the parameters: arrays, then the scalars unpacked, the integer scalars
    arrays, scalars, max_iterations, bounds, differential = par
    for view, field in zip(arrays, ws.PARAMETERS[:8], strict=True):
        _check(view, field, core)
    for view, field in zip(bounds, ws.PARAMETERS[10:], strict=True):
        _check(view, field, core)
    assert set(scalars) == {ws.FIELDS.index("scalars")}
    assert max_iterations == differential == ws.FIELDS.index("iscalars")
    assert len(ws.PARAMETERS) == 15


def test_the_owners_hold_the_packed_views() -> None:
    core = rd.RedundancySolutionCore()
    views = core._workspace.views
    for field, attribute in COMPILED_BUFFERS:
        assert np.shares_memory(getattr(core.kinematics, attribute), views[field]), field
        assert np.shares_memory(getattr(core._check, attribute), views[f"check_{field}"])
    for field, attribute in ws.STATE_FIELDS:
        assert np.shares_memory(getattr(core, attribute), views[field]), field
    for attribute in core.collision.BUFFERS:
        assert np.shares_memory(getattr(core.collision, attribute), views[f"col_{attribute}"])
    for field, attribute in ws.LEAD_FIELDS:
        assert np.shares_memory(getattr(core, attribute), views[field]), field
    assert core._escape is not None
    for field, attribute in ws.ESCAPE_FIELDS:
        assert np.shares_memory(getattr(core._escape, attribute), views[field]), field
    offset = dict(COMPILED_TABLES)["offset"]
    assert np.shares_memory(getattr(core.kinematics, offset), views["offset"])


def test_a_field_missing_or_unknown_is_refused() -> None:
    core = rd.RedundancySolutionCore()
    arrays = {name: np.asarray(view) for name, view in core._workspace.views.items()}
    with pytest.raises(KeyError, match="missing: \\['weights'\\]"):
        ws.Workspace.pack({k: v for k, v in arrays.items() if k != "weights"})
    with pytest.raises(KeyError, match="unknown: \\['extra'\\]"):
        ws.Workspace.pack({**arrays, "extra": np.zeros(1)})
