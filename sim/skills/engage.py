"""``engage(tool, part, target, shaft)``: stack the held gear coaxially onto the target gear, release."""

from __future__ import annotations

from sim import relations
from sim.parts import bore_clearance, height
from sim.skills.base import Program, Skill, failure
from sim.skills.release import carry_and_release, check


class Engage(Skill):
    """Lower the held gear onto the target gear's top, on the target's shaft, so that they mesh."""

    action = "engage"

    def program(self) -> Program:
        tool, part, target, shaft = self.args
        robot = self.robot
        scene = robot.world.scene
        if robot.held != part or robot.mounted != tool:
            return failure("invalid", f"{tool!r} does not hold {part!r} (holds {robot.held!r})")
        target_pose = self.poses.pose(target)
        shaft_pose = self.poses.pose(shaft)
        if target_pose is None or shaft_pose is None:
            return failure("pose_unknown", f"no pose for {target if target_pose is None else shaft!r}")
        rest = float(target_pose[0][2]) + height(scene.object(target))
        clear = float(shaft_pose[0][2]) + height(scene.object(shaft)) + 0.012
        xy = (float(shaft_pose[0][0]), float(shaft_pose[0][1]))
        tol = bore_clearance(scene.object(part), scene.object(shaft))
        status = yield from carry_and_release(self, xy, rest, clear, None, align_tol=tol, tcp_yaw=robot.home_yaw())
        if status.reason is not None:
            return status
        facts = relations.geometric_relations(scene, self.poses.pose)
        done = relations.fact("is_engaged_with", part, target) in facts
        return check(done, f"{part!r} does not sit on {target!r} after release")
