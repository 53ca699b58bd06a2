"""The viewer marks a dragged hand target it cannot reach (a bounded rd.solve_ik from the
current configuration), on SmartPal5 and TIAGo++."""

from __future__ import annotations

import pytest

from redundancy.apps.viewer import CoreOnlySession, Viewer
from redundancy.model import load_robot
from redundancy.model.ports import poses_from_port


@pytest.mark.parametrize("name", ["smartpal5", "tiago_dual"])
def test_an_unreachable_target_is_marked(name: str) -> None:
    session = CoreOnlySession(robot=load_robot(name), playing=False)
    viewer = Viewer(session, port=0)
    try:
        session.step(5)
        viewer.refresh()
        panel = viewer.panel
        snap = session.snapshot()
        assert snap.xyzR_out is not None
        right = poses_from_port(panel.layout_xyzr, snap.xyzR_out)[0]
        near = right.copy()
        near[:3, 3] += (0.03, -0.02, 0.02)  # m: a few cm from the hand
        reach = panel.check_target(0, near)
        assert reach is not None and reach.reachable, reach
        assert panel.reach.value == "right: reachable"
        assert not panel.reach_labels["right"].visible
        far = right.copy()
        far[:3, 3] += (0.0, 0.0, 3.0)  # 3 m above the hand: beyond any arm and torso
        reach = panel.check_target(0, far)
        assert reach is not None and not reach.reachable
        assert reach.position_error_mm > 500.0
        assert panel.reach.value.startswith("right: out of reach by")
        assert panel.reach_labels["right"].visible
        reach = panel.check_target(0, near)  # back within reach: the mark goes
        assert reach is not None and reach.reachable and not panel.reach_labels["right"].visible
    finally:
        viewer.close()
