"""``change_tool(robot, old, new)``: put the mounted tool back in its station, then take the other.

The robot's own fingers are the scene's ``mount: hand`` tool and need no station. Any other tool waits in a
station of the scene (its pose); how a robot couples one (clamping a handle, locking a changer) is the
robot's, where and in which order is this skill's.
"""

from __future__ import annotations

from collections.abc import Generator

from skills.base import SUCCESS, Program, Skill, SkillStatus, failure, free_hand
from skills.robot import APPROACH_HEIGHT, lifted

LIFT_OUT = 0.12
"""How high a tool is lifted out of (or lowered into) its station (m)."""


class ChangeTool(Skill):
    """Swap tools: store the mounted tool (unless it is the hand's own fingers), then fetch the new one."""

    action = "change_tool"
    timeout_s = 40.0

    def program(self) -> Program:
        _robot_id, old, new = self.args
        robot = self.robot
        busy = free_hand(robot, old)
        if busy is not None:
            return busy
        if old == new:
            return SUCCESS
        problem = robot.change_problem(old, new)
        if problem is not None:
            return failure("invalid", problem)
        for tool, coupling in ((old, False), (new, True)):
            if tool != robot.hand_tool:
                status = yield from self._visit(tool, coupling)
                if status is not None:
                    return status
        return SUCCESS

    def _visit(self, tool: str, coupling: bool) -> Generator[None, None, SkillStatus | None]:
        """Go to ``tool``'s station, couple it (or leave it there), come away; a failure, or None."""
        robot = self.robot
        station = robot.tool_station(tool, self.poses)
        if station is None:
            return failure("pose_unknown", f"no pose for tool {tool!r}")
        if not robot.reachable(station):
            return failure("unreachable", f"the station of {tool!r} is out of reach")
        self.phase = "approach"
        yield from robot.to_station(tool)
        # a tool being put back hangs below the hand: it comes down from higher to clear its holder
        if not (yield from robot.move(lifted(station, APPROACH_HEIGHT if coupling else LIFT_OUT), "transit")):
            return failure("unreachable", f"could not reach above the station of {tool!r}")
        self.phase = "descend"
        if not (yield from robot.move(station, "dock")):
            return failure("unreachable", f"could not reach {tool!r} in its station")
        self.phase = "grasp" if coupling else "release"
        why = yield from (robot.couple(tool) if coupling else robot.uncouple(tool))
        if why is not None:
            yield from robot.move(lifted(station, LIFT_OUT), "retreat")
            return failure("grasp_missed", why)
        if coupling:
            self.phase = "lift"
            if not (yield from robot.move(lifted(robot.tool_tcp(), LIFT_OUT), "withdraw")):
                return failure("unreachable", f"could not lift {tool!r} out of its station")
        else:  # the tool is stored: the way back up only has to be clear, not exact
            self.phase = "retreat"
            yield from robot.move(lifted(robot.tool_tcp()), "retreat")
        yield from robot.from_station()
        return None
