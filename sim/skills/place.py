"""``place(tool, part, target)``: lay the held part onto the target (cover plate: holes over the shafts)."""

from __future__ import annotations

from sim import relations
from sim.parts import height, shafts, support_top
from sim.poses import wrap_half_turn, yaw_of
from sim.skills.base import Program, Skill, failure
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
        target_pose = self.poses.pose(target)
        part_pose = self.poses.pose(part)
        if target_pose is None or part_pose is None:
            return failure("pose_unknown", f"no pose for {target if target_pose is None else part!r}")
        tobj = scene.object(target)
        rest = float(target_pose[0][2]) + support_top(tobj)
        highest = max([rest] + [float(target_pose[0][2]) + height(s) for s in shafts(scene) if s.parent == target])
        # a plate is symmetric under a half turn: take the target's yaw nearest to the part's
        yaw = wrap_half_turn(yaw_of(target_pose[1]), yaw_of(part_pose[1]))
        xy = (float(target_pose[0][0]), float(target_pose[0][1]))
        status = yield from carry_and_release(self, xy, rest, highest + 0.015, yaw, align_tol=PLACE_TOL)
        if status.reason is not None:
            return status
        facts = relations.geometric_relations(scene, self.poses.pose)
        done = relations.fact("is_placed_on", part, target) in facts
        return check(done, f"{part!r} does not rest on {target!r} after release")
