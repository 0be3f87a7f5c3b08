"""Where a held part goes, from perceived poses and the scene spec: the goal geometry both robots' skills use.

Each function answers (goal xy, rest height of the part's bottom, clearance height to carry it at, the part's
yaw or None to keep it) or the name of the pose it lacks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from schemas.features import HoleFeature, PegFeature
from schemas.scene import Scene
from schemas.shapes import total_height
from sim.parts import grip, height, shafts, support_top
from sim.poses import PoseSource, PoseTuple, planar_point, wrap_half_turn, yaw_of


def _world_xy(pose: PoseTuple, local: tuple[float, ...]) -> np.ndarray:
    """World (x, y) of a point given in an upright object's frame."""
    return planar_point(pose[0], yaw_of(pose[1]), local)


def stack_top(
    poses: PoseSource, scene_ids: list[str], world_scene: Scene, shaft: str, exclude: str, peg: PegFeature | None = None
) -> float:
    """Height where a part slid onto ``shaft`` (its ``peg``; default: its first) comes to rest: the peg's foot,
    or the top of the parts already on it (those with a hole on the peg's axis)."""
    shaft_pose = poses.pose(shaft)
    assert shaft_pose is not None
    peg = peg or world_scene.object(shaft).pegs()[0]
    axis = _world_xy(shaft_pose, peg.position)
    foot = float(shaft_pose[0][2]) + peg.position[2]
    top = foot
    for pid in scene_ids:
        if pid == exclude:
            continue
        p = poses.pose(pid)
        if p is None:
            continue
        obj = world_scene.object(pid)
        on_axis = any(np.hypot(*(_world_xy(p, h.position) - axis)) < 0.003 for h in obj.holes())
        if on_axis and float(p[0][2]) < foot + peg.height + 0.02:
            top = max(top, float(p[0][2]) + height(obj))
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


def insert_goal(poses: PoseSource, scene: Scene, part: str, target: str) -> ReleaseGoal | str:
    """Onto ``target``: the part's hole over the target's peg, resting on the peg's foot or on what the peg already
    carries; or the part's own peg (a pin) into the target's hole, seated where its peg's top meets the hole's top.

    A round part whose hole is its own axis may turn about it (``yaw`` None); any other keeps the yaw it is held
    at, which places its hole (or peg) exactly over the goal."""
    target_pose, part_pose = poses.pose(target), poses.pose(part)
    if target_pose is None or part_pose is None:
        return target if target_pose is None else part
    pobj, tobj = scene.object(part), scene.object(target)
    fit = pobj.best_fit(tobj)
    if fit is None:
        return target
    psi = yaw_of(part_pose[1])
    if isinstance(fit[0], HoleFeature):
        hole, peg = fit
        axis = _world_xy(target_pose, peg.position)
        rest = stack_top(poses, list(scene.ids("part")), scene, target, part, peg) - hole.position[2]
        clear = float(target_pose[0][2]) + peg.position[2] + peg.height + 0.012
        local = hole.position
    else:
        pin, hole = fit
        axis = _world_xy(target_pose, hole.position)
        rest = float(target_pose[0][2]) + hole.position[2] + hole.depth - pin.height - pin.position[2]
        clear = float(target_pose[0][2]) + total_height(tobj.solid) + 0.012 - pin.position[2]
        local = pin.position
    round_about_origin = abs(local[0]) < 1e-6 and abs(local[1]) < 1e-6 and grip(pobj).across == "any"
    xy = axis - planar_point((0.0, 0.0), psi, local)  # the part's frame, so that its feature lands on the axis
    yaw = None if round_about_origin else psi
    return ReleaseGoal((float(xy[0]), float(xy[1])), rest, max(clear, rest), yaw)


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
