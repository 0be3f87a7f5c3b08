"""The shared body of insert, engage, place and put_down: carry the held part above a goal, lower it onto the
goal, let go, retreat."""

from __future__ import annotations

import math

import mink
import numpy as np

from sim.parts import grip
from sim.poses import se3, top_down, yaw_of
from skills.base import SUCCESS, Program, Skill, failure
from skills.goals import ReleaseGoal
from skills.robot import SkillRobot, lifted

JAM_M = 0.004
"""A lowering that ends this far above its goal is jammed (a bore that missed its shaft)."""
CLEAR_ABOVE_M = 0.03
"""How far above its clearance height a held part is carried to its goal (m)."""


def tcp_for_part(
    robot: SkillRobot,
    grasp_offset: mink.SE3,
    part_pos: tuple[float, float, float],
    part_yaw: float | None,
    tcp_yaw: float | None = None,
) -> mink.SE3:
    """Tool-tcp pose that puts the held part's frame at ``part_pos``, upright, yawed to ``part_yaw``.

    ``grasp_offset`` is the part's pose in the tool-tcp frame, measured at grasp time. With ``part_yaw``
    None the part keeps the yaw it has now; with ``tcp_yaw`` (round parts) the tool turns about the part's
    axis to that yaw instead.
    """
    if tcp_yaw is not None:
        rot = top_down((0.0, 0.0, 0.0), tcp_yaw).rotation()
        return top_down(np.asarray(part_pos, float) - rot.apply(grasp_offset.translation()), tcp_yaw)
    now = robot.tool_tcp() @ grasp_offset
    yaw = yaw_of(np.asarray(now.rotation().wxyz)) if part_yaw is None else part_yaw
    part_target = se3(part_pos, (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)))
    tcp = part_target @ grasp_offset.inverse()
    # keep the tool pointing straight down whatever small tilt the grasp had
    mat = tcp.rotation().as_matrix()
    if mat[2, 2] > -0.9:
        return tcp
    return top_down(tcp.translation(), math.atan2(mat[1, 0], mat[0, 0]))


def carry_and_release(skill: Skill, goal: ReleaseGoal, *, align_tol: float, tcp_yaw: float | None = None) -> Program:
    """Move the held part over ``goal`` at its clearance height (the part's bottom), lower it to its rest
    height, let go.

    ``tcp_yaw`` turns a round part's tool about the part's axis (None: keep the grasp's yaw). ``align_tol``
    is the largest horizontal error of the perceived part over the goal before lowering (the bore's
    clearance; the robot's pose noise comes on top). Returns FAILURE ``misaligned_insertion`` when the part
    cannot be lowered to its goal, ``part_slipped`` when it is no longer in the tool.
    """
    robot = skill.robot
    part = robot.held
    offset = robot.grasp_offset
    if part is None or offset is None:
        return failure("invalid", "nothing is held")
    (x, y), rest_z, clear_z, part_yaw = goal.xy, goal.rest_z, goal.clear_z, goal.yaw
    above = tcp_for_part(robot, offset, (x, y, clear_z + CLEAR_ABOVE_M), part_yaw, tcp_yaw)
    over = tcp_for_part(robot, offset, (x, y, clear_z), part_yaw, tcp_yaw)
    down = tcp_for_part(robot, offset, (x, y, rest_z + 0.002), part_yaw, tcp_yaw)
    if not (robot.reachable(above) and robot.reachable(down)):
        return failure("unreachable", f"goal {np.round([x, y, rest_z], 3).tolist()} is out of reach")
    skill.phase = "transfer"
    if not (yield from robot.move(above, "transit")):
        return failure("unreachable", "could not carry the part over its goal")
    if not (yield from robot.move(over, "align")):
        return failure("misaligned_insertion", "could not align the part over its goal")
    width = robot.gripper_width()
    if width < 0.8 * grip(robot.scene.object(part), robot.mounted).width:
        robot.let_go()
        return failure(
            "part_slipped", f"{part!r} slipped out of {robot.mounted!r} on the way (fingers at {width:.3f} m)"
        )
    seen = skill.poses.pose(part)
    off = None if seen is None else float(np.linalg.norm(seen[0][:2] - np.array(goal.xy)))
    if off is not None and off > align_tol + robot.pose_noise_m:
        return failure("misaligned_insertion", f"{part!r} is {off:.4f} m off its goal")
    skill.phase = "lower"
    yield from robot.move(down, "lower")
    jam = _jammed(skill, part, down, rest_z)
    if jam is not None:
        robot.begin()
        yield from robot.move(above, "back")
        return failure("misaligned_insertion", f"{part!r} {jam}")
    skill.phase = "release"
    opening = min(robot.max_opening(), robot.gripper_width() + 0.02)
    robot.let_go()
    yield from robot.open_fingers(opening)
    yield from robot.wait(0.1)
    skill.phase = "retreat"
    yield from robot.move(lifted(robot.tool_tcp()), "retreat")
    return SUCCESS


def _jammed(skill: Skill, part: str, down: mink.SE3, rest_z: float) -> str | None:
    """How a lowering jammed, or None: the part is seen stuck above its goal, or the hand stopped short of its
    goal (a bore on the shaft's rim stops the arm; no force sensing needed). Says what the robot saw and felt
    at that moment, for the run's log."""
    robot = skill.robot
    low = skill.poses.pose(part)  # where the hand put it: the pose the release check and perception start from
    above_goal = None if low is None else float(low[0][2]) - rest_z
    short = float(robot.tool_tcp().translation()[2] - down.translation()[2])
    if (above_goal is None or above_goal <= 0.002 + JAM_M) and short <= JAM_M:
        return None
    seen = "not seen" if low is None else f"seen at {np.round(low[0], 4).tolist()}"
    stuck = above_goal if above_goal is not None else short
    return (
        f"stuck {stuck:.4f} m above its goal ({seen}; the hand {short:.4f} m above its goal, "
        f"fingers at {robot.gripper_width():.3f} m)"
    )
