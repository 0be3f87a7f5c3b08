"""``place(tool, part, target)``: lay the held part onto the target (cover plate: holes over the shafts)."""

from __future__ import annotations

from sim import relations
from sim.skills.base import Program, Skill, failure
from sim.skills.goals import place_goal
from sim.skills.release import carry_and_release, check

PLACE_TOL = 0.003
"""Largest horizontal error of the part over its target before lowering (m)."""


class Place(Skill):
    """Lower the held part onto the target's support surface, aligned with the target's frame."""

    action = "place"

    def program(self) -> Program:
        tool, part, target = self.args
        robot = self.robot
        scene = robot.world.scene
        if robot.held != part or robot.mounted != tool:
            return failure("invalid", f"{tool!r} does not hold {part!r} (holds {robot.held!r})")
        goal = place_goal(self.poses, scene, part, target)
        if isinstance(goal, str):
            return failure("pose_unknown", f"no pose for {goal!r}")
        status = yield from carry_and_release(self, goal.xy, goal.rest_z, goal.clear_z, goal.yaw, align_tol=PLACE_TOL)
        if status.reason is not None:
            return status
        facts = relations.geometric_relations(scene, self.poses.pose)
        done = relations.fact("is_placed_on", part, target) in facts
        return check(done, f"{part!r} does not rest on {target!r} after release")
