"""``insert(tool, part, target)``: slide the held part's bore down onto the shaft, release it."""

from __future__ import annotations

import numpy as np

from schemas.scene import Scene
from sim import relations
from sim.parts import bore_clearance, height
from sim.poses import PoseSource
from sim.skills.base import Program, Skill, failure
from sim.skills.release import carry_and_release, check


def stack_top(poses: PoseSource, scene_ids: list[str], world_scene: Scene, shaft: str, exclude: str) -> float:
    """Height where a part slid onto ``shaft`` comes to rest: the plate, or the parts already on it."""
    shaft_pose = poses.pose(shaft)
    assert shaft_pose is not None
    sx, sy, sz = (float(v) for v in shaft_pose[0])
    top = sz
    for pid in scene_ids:
        if pid == exclude:
            continue
        p = poses.pose(pid)
        if p is None:
            continue
        if np.hypot(float(p[0][0]) - sx, float(p[0][1]) - sy) < 0.003 and float(p[0][2]) < sz + 0.07:
            top = max(top, float(p[0][2]) + height(world_scene.object(pid)))
    return top


class Insert(Skill):
    """Put the held part's bore over the shaft's axis and lower it until it rests on the plate or the stack."""

    action = "insert"

    def program(self) -> Program:
        tool, part, target = self.args
        robot = self.robot
        scene = robot.world.scene
        if robot.held != part or robot.mounted != tool:
            return failure("invalid", f"{tool!r} does not hold {part!r} (holds {robot.held!r})")
        shaft_pose = self.poses.pose(target)
        if shaft_pose is None:
            return failure("pose_unknown", f"no pose for {target!r}")
        shaft = scene.object(target)
        clearance = bore_clearance(scene.object(part), shaft)
        if clearance <= 0:
            return failure("invalid", f"the bore of {part!r} does not fit {target!r}")
        rest = stack_top(self.poses, list(scene.ids("part")), scene, target, part)
        clear = float(shaft_pose[0][2]) + height(shaft) + 0.012
        xy = (float(shaft_pose[0][0]), float(shaft_pose[0][1]))
        # fingers along world x (the home wrist): clear of the cover-plate standoffs beside the shafts
        status = yield from carry_and_release(
            self, xy, rest, clear, None, align_tol=clearance, tcp_yaw=robot.home_yaw()
        )
        if status.done and status.reason is not None:
            return status
        facts = relations.geometric_relations(scene, self.poses.pose)
        done = relations.fact("is_inserted_to", part, target) in facts
        return check(done, f"{part!r} is not on {target!r} after release")
