"""``retrieve_pose(obj)``: clear the camera's view, then ask the pose source for the object's pose."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from sim.poses import top_down
from sim.robot import Robot
from sim.skills.base import SUCCESS, Program, Skill, failure
from sim.skills.motion import Motion, hold_still, move

OBSERVE_TCP = (0.30, 0.0, 0.45)
"""Where the tool waits while the camera looks (out of the way of the workspace)."""
LOOKS = 6
LOOK_S = 0.2
"""A part is declared lost only after this many looks this far apart with the view clear: one frame may
catch a part mid-fall after a push, or a track that the tracker re-detects on the next frame."""


def tcp_in_view(pos: NDArray[np.float64] | Sequence[float]) -> bool:
    """True when a tool tcp at ``pos`` is over the workspace or low, where it may hide parts from the camera."""
    return bool(pos[0] > 0.4 or pos[2] < 0.3)


def in_view(robot: Robot) -> bool:
    """:func:`tcp_in_view` for the simulated Panda's mounted tool."""
    return tcp_in_view(robot.tool_tcp().translation())


def clear_view(robot: Robot) -> Motion:
    """Move the tool to the observation pose if it may be in the camera's way; returns whether it got there."""
    if not in_view(robot):
        return True
    return (yield from move(robot, top_down(OBSERVE_TCP, robot.home_yaw()), speed=0.4, settle_s=0.2))


class RetrievePose(Skill):
    """Move out of the camera's way, let the scene settle, estimate ``obj``'s pose."""

    action = "retrieve_pose"

    def program(self) -> Program:
        (obj,) = self.args
        robot = self.robot
        self.phase = "observe"
        yield from clear_view(robot)
        for _ in range(LOOKS):
            yield from hold_still(robot, LOOK_S)
            self.result = self.poses.pose(obj)
            if self.result is not None:
                return SUCCESS
        return failure("pose_unknown", f"the camera cannot locate {obj!r} ({LOOKS} looks over {LOOKS * LOOK_S:.1f} s)")
