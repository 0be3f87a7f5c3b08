"""Where a held part goes, from perceived poses and the scene spec: the goal geometry both robots' skills use.

Each function answers (goal xy, rest height of the part's bottom, clearance height to carry it at, the part's
yaw or None to keep it) or the name of the pose it lacks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from schemas.scene import Scene
from sim.parts import height, shafts, support_top
from sim.poses import PoseSource, wrap_half_turn, yaw_of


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


@dataclass(frozen=True)
class ReleaseGoal:
    """Where to lower a held part and let go."""

    xy: tuple[float, float]
    rest_z: float
    """the part's bottom once it rests"""
    clear_z: float
    """its bottom while it is carried over the goal"""
    yaw: float | None = None
    """the part's yaw at the goal (None: as it is held)"""


def insert_goal(poses: PoseSource, scene: Scene, part: str, shaft: str) -> ReleaseGoal | str:
    """Onto ``shaft``: it rests on the plate or on what the shaft already carries."""
    shaft_pose = poses.pose(shaft)
    if shaft_pose is None:
        return shaft
    rest = stack_top(poses, list(scene.ids("part")), scene, shaft, part)
    clear = float(shaft_pose[0][2]) + height(scene.object(shaft)) + 0.012
    return ReleaseGoal((float(shaft_pose[0][0]), float(shaft_pose[0][1])), rest, clear)


def engage_goal(poses: PoseSource, scene: Scene, target: str, shaft: str) -> ReleaseGoal | str:
    """Onto gear ``target``'s top, coaxial with its ``shaft``."""
    target_pose, shaft_pose = poses.pose(target), poses.pose(shaft)
    if target_pose is None or shaft_pose is None:
        return target if target_pose is None else shaft
    rest = float(target_pose[0][2]) + height(scene.object(target))
    clear = float(shaft_pose[0][2]) + height(scene.object(shaft)) + 0.012
    return ReleaseGoal((float(shaft_pose[0][0]), float(shaft_pose[0][1])), rest, clear)


def place_goal(poses: PoseSource, scene: Scene, part: str, target: str) -> ReleaseGoal | str:
    """Onto ``target``'s support surface, above its shafts, aligned with its frame (a plate is symmetric under
    a half turn: the target's yaw nearest the part's)."""
    target_pose, part_pose = poses.pose(target), poses.pose(part)
    if target_pose is None or part_pose is None:
        return target if target_pose is None else part
    tobj = scene.object(target)
    rest = float(target_pose[0][2]) + support_top(tobj)
    highest = max([rest] + [float(target_pose[0][2]) + height(s) for s in shafts(scene) if s.parent == target])
    yaw = wrap_half_turn(yaw_of(target_pose[1]), yaw_of(part_pose[1]))
    return ReleaseGoal((float(target_pose[0][0]), float(target_pose[0][1])), rest, highest + 0.015, yaw)
