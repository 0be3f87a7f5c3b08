"""The simulated Franka Hand squeezes with the force a grasp asks for, as the real hand does.

franky-sim drives each finger towards the commanded width with a spring (1,000 N/m) clipped at the
commanded force. A force grasp is commanded to close fully, so on franky-sim it squeezes only with that
spring's pull over the part's half width: 21 N per finger on a 4.2 cm gear, 29 N on a 5.8 cm one, whatever
force the grasp asked for (70 N). The real hand holds the commanded force once its fingers stall on the part.
Gears held that loosely by one tier pivot and slip out of the fingers on the way to their goal (the FR3
study's `part_slipped` failures). A stiffer spring reaches the commanded force a few millimetres short of
the target, so a grasp squeezes with the force it asks for and an opening still ends on its width.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sim.errors import SimError
from sim.franky_world import FRANKA_EXTRA

HAND_STIFFNESS = 20_000.0
"""N/m per finger: 70 N is reached 3.5 mm short of the target width. The fingers' armature (0.195 kg) keeps
this spring stable at the simulator's 1 ms step (ω·dt ≈ 0.3)."""


def squeeze_as_commanded(robot: Any) -> None:
    """Stiffen franky-sim's finger servo on ``robot`` (its ``FrankaMujocoRobot``); raises :class:`SimError` when
    the installed franky-sim keeps its hand servo elsewhere (the pinned 1.0.4 has ``_kp_hand``)."""
    gains = getattr(robot, "_kp_hand", None)
    if not isinstance(gains, np.ndarray) or gains.shape != (2,):
        raise SimError(
            f"this franky-sim ({type(robot).__module__}) has no two-finger hand gain '_kp_hand'; "
            f"install the pinned franky-sim==1.0.4 ({FRANKA_EXTRA})"
        )
    robot._kp_hand = np.full(2, HAND_STIFFNESS)
