"""``pick_up(robot, tool, part)``: approach from above, descend, close the fingers on the part, lift."""

from __future__ import annotations

import numpy as np

from sim.poses import se3
from skills.base import SUCCESS, Program, Skill, failure, free_hand
from skills.grasping import grasp_target, resting_bottom
from skills.robot import lifted

RETARGET_M = 0.004
"""Re-plan the grasp when the part's estimated pose moved more than this during the approach."""
MAX_RETARGETS = 4
LIFT_M = 0.1
"""How high a grasped part is lifted (m)."""


class PickUp(Skill):
    """Grasp ``part`` with the mounted ``tool``: the fingers close on it, the grasp is checked, then lift."""

    action = "pick_up"

    def program(self) -> Program:
        _robot_id, tool, part = self.args
        robot = self.robot
        busy = free_hand(robot, tool)
        if busy is not None:
            return busy
        obj = robot.scene.object(part)
        for _ in range(MAX_RETARGETS):
            pose = self.poses.pose(part)
            if pose is None:
                return failure("pose_unknown", f"no pose estimate for {part!r}")
            target, spec = grasp_target(robot, obj, pose, self.poses)
            if spec.max_width + 0.01 > robot.max_opening() + 0.02:
                return failure(
                    "invalid", f"{part!r} is {spec.max_width:.3f} m wide; {tool!r} opens {robot.max_opening():.3f} m"
                )
            if not robot.reachable(target):
                return failure("unreachable", f"{part!r} at {np.round(pose[0], 3).tolist()} is out of reach")
            opening = min(robot.max_opening(), spec.max_width + 0.02)
            self.phase = "approach"
            yield from robot.open_fingers(opening, wait=False)
            if not (yield from robot.move(lifted(target), "transit")):
                return failure("unreachable", f"could not reach above {part!r}")
            yield from robot.open_fingers(opening)
            again = self.poses.pose(part)
            if again is not None and np.linalg.norm(again[0] - pose[0]) > RETARGET_M:
                continue  # the part moved while we approached it: plan again
            self.phase = "descend"
            if not (yield from robot.move(target, "descend")):
                return failure("unreachable", f"could not descend onto {part!r}")
            break
        else:
            return failure("grasp_missed", f"{part!r} kept moving during {MAX_RETARGETS} approaches")
        self.phase = "grasp"
        holding, width = yield from robot.grasp(part, spec)
        if not holding:
            yield from robot.open_fingers(opening)
            yield from robot.move(lifted(target), "retreat")
            return failure("grasp_missed", f"fingers closed to {width:.3f} m without {part!r} between them")
        seen_pos, seen_quat = self.poses.pose(part) or pose
        seen_pos = np.array([*seen_pos[:2], resting_bottom(robot, float(seen_pos[2]))], float)
        if spec.across == "any":  # closing fingers push a round part onto their mid-line
            mid, axis = robot.finger_midline()
            seen_pos[:2] -= float((seen_pos[:2] - mid) @ axis) * axis
        robot.grasp_offset = robot.tool_tcp().inverse() @ se3(seen_pos, seen_quat)
        yield from robot.wait(0.05)
        self.phase = "lift"
        if not (yield from robot.move(lifted(target, LIFT_M), "lift")):
            return failure("unreachable", f"could not lift {part!r}")
        if robot.gripper_width() < 0.8 * spec.width:
            robot.let_go()
            return failure("part_slipped", f"{part!r} slipped out of {tool!r} while lifting")
        return SUCCESS
