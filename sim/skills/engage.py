"""``engage(tool, part, target, shaft)``: stack the held gear coaxially onto the target gear, release."""

from __future__ import annotations

from sim import relations
from sim.parts import bore_clearance
from sim.skills.base import Program, Skill, failure
from sim.skills.goals import engage_goal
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
        goal = engage_goal(self.poses, scene, target, shaft)
        if isinstance(goal, str):
            return failure("pose_unknown", f"no pose for {goal!r}")
        tol = bore_clearance(scene.object(part), scene.object(shaft))
        status = yield from carry_and_release(
            self, goal.xy, goal.rest_z, goal.clear_z, None, align_tol=tol, tcp_yaw=robot.home_yaw()
        )
        if status.reason is not None:
            return status
        facts = relations.geometric_relations(scene, self.poses.pose)
        done = relations.fact("is_engaged_with", part, target) in facts
        return check(done, f"{part!r} does not sit on {target!r} after release")
