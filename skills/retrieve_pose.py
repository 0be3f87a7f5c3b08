"""``retrieve_pose(obj)``: clear the camera's view, then look for the object's pose a few times."""

from __future__ import annotations

from collections.abc import Generator, Sequence

import numpy as np
from numpy.typing import NDArray

from sim.poses import PoseSource, PoseTuple, top_down
from skills.base import SUCCESS, Program, Skill, failure
from skills.robot import Motion, SkillRobot

OBSERVE_TCP = (0.30, 0.0, 0.45)
"""Where the tool waits while the camera looks (out of the way of the workspace)."""
LOOKS = 6
LOOK_S = 0.2
"""A part is declared lost only after this many looks this far apart with the view clear: one frame may
catch a part mid-fall after a push, or a track that the tracker re-detects on the next frame."""
LOOKED = f"{LOOKS} looks over {LOOKS * LOOK_S:.1f} s"
"""What a failed search for a pose tried (in its failure detail)."""


def tcp_in_view(pos: NDArray[np.float64] | Sequence[float]) -> bool:
    """True when a tool tcp at ``pos`` is over the workspace or low, where it may hide parts from the camera."""
    return bool(pos[0] > 0.4 or pos[2] < 0.3)


def in_view(robot: SkillRobot) -> bool:
    """:func:`tcp_in_view` for the robot's mounted tool."""
    return tcp_in_view(robot.tool_tcp().translation())


def clear_view(robot: SkillRobot) -> Motion:
    """Move the tool to the observation pose if it may be in the camera's way; returns whether it got there."""
    if not in_view(robot):
        return True
    return (yield from robot.move(top_down(OBSERVE_TCP, robot.home_yaw()), "observe"))


def look_for(robot: SkillRobot, poses: PoseSource, name: str) -> Generator[None, None, PoseTuple | None]:
    """Clear the camera's view and look for ``name`` up to :data:`LOOKS` times, :data:`LOOK_S` apart."""
    yield from clear_view(robot)
    for _ in range(LOOKS):
        yield from robot.wait(LOOK_S)
        robot.refresh_view()
        pose = poses.pose(name)
        if pose is not None:
            return pose
    return None


class RetrievePose(Skill):
    """Move out of the camera's way, let the scene settle, estimate ``obj``'s pose."""

    action = "retrieve_pose"

    def program(self) -> Program:
        (obj,) = self.args
        self.phase = "observe"
        self.result = yield from look_for(self.robot, self.poses, obj)
        if self.result is None:
            return failure("pose_unknown", f"the camera cannot locate {obj!r} ({LOOKED})")
        return SUCCESS
