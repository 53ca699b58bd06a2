"""Suite-wide settings.

Hypothesis: no deadline on any example. A deadline is a wall-clock assertion (200 ms by
default): on a loaded machine an example once took 276 ms and failed a correct test
(``tests/kinematics/test_omni_drive.py``); what a property test asserts must hold under any
load. Speed lives in ``make bench``.
"""

from __future__ import annotations

from hypothesis import settings

settings.register_profile("any-load", deadline=None)
settings.load_profile("any-load")
