"""The shared body of insert, engage, place and put_down: carry the held part above a goal,
lower it onto the goal, open the fingers, unweld, retreat."""

from __future__ import annotations

import numpy as np

from sim.skills.base import SUCCESS, Program, Skill, SkillStatus, failure
from sim.skills.common import lifted, tcp_for_part
from sim.skills.motion import hold_still, move, reachable, set_fingers

JAM_M = 0.004
"""A lowering that ends this far above its goal is jammed (a bore that missed its shaft)."""


def carry_and_release(
    skill: Skill,
    goal_xy: tuple[float, float],
    rest_z: float,
    clear_z: float,
    part_yaw: float | None,
    *,
    align_tol: float,
    tcp_yaw: float | None = None,
) -> Program:
    """Move the held part over ``goal_xy`` at ``clear_z`` (its bottom), lower it to ``rest_z``, release.

    ``tcp_yaw`` turns a round part's tool about the part's axis (None: keep the grasp's yaw).
    ``align_tol`` is the largest horizontal error of the perceived part frame over the goal before
    lowering (the bore's clearance). Returns FAILURE ``misaligned_insertion`` when the part cannot
    be lowered to its goal, ``part_slipped`` when it is no longer in the tool.
    """
    robot = skill.robot
    part = robot.held
    offset = robot.grasp_offset
    if part is None or offset is None:
        return failure("invalid", "nothing is held")
    x, y = goal_xy
    above = tcp_for_part(robot, offset, (x, y, clear_z + 0.03), part_yaw, tcp_yaw)
    over = tcp_for_part(robot, offset, (x, y, clear_z), part_yaw, tcp_yaw)
    down = tcp_for_part(robot, offset, (x, y, rest_z + 0.002), part_yaw, tcp_yaw)
    if not (reachable(above) and reachable(down)):
        return failure("unreachable", f"goal {np.round([x, y, rest_z], 3).tolist()} is out of reach")
    skill.phase = "transfer"
    if not (yield from move(robot, above, speed=0.4)):
        return failure("unreachable", "could not carry the part over its goal")
    if not (yield from move(robot, over, speed=0.15)):
        return failure("misaligned_insertion", "could not align the part over its goal")
    seen = skill.poses.pose(part)
    if seen is not None and np.linalg.norm(seen[0][:2] - np.array(goal_xy)) > align_tol:
        return failure(
            "misaligned_insertion", f"{part!r} is {np.linalg.norm(seen[0][:2] - goal_xy):.4f} m off its goal"
        )
    skill.phase = "lower"
    yield from move(robot, down, speed=0.05, settle_s=0.4)
    low = skill.poses.pose(part)
    if low is not None and float(low[0][2]) > rest_z + 0.002 + JAM_M:
        robot.sync()
        yield from move(robot, above, speed=0.1)
        return failure("misaligned_insertion", f"{part!r} stuck {float(low[0][2]) - rest_z:.4f} m above its goal")
    skill.phase = "release"
    opening = min(robot.max_opening(), robot.gripper_width() + 0.02)
    robot.detach_part()
    yield from set_fingers(robot, opening)
    yield from hold_still(robot, 0.1)
    skill.phase = "retreat"
    yield from move(robot, lifted(robot.tool_tcp(), 0.08), speed=0.3, settle_s=0.2)
    return SUCCESS


def check(ok: bool, reason: str) -> SkillStatus:
    """SUCCESS when the relation holds after release, else FAILURE ``misaligned_insertion``."""
    return SUCCESS if ok else failure("misaligned_insertion", reason)
