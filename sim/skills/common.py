"""Helpers shared by the skills: grasp targets, held-part targets, touch checks."""

from __future__ import annotations

import math

import mink
import numpy as np

from schemas.scene import SceneObject
from sim.parts import GripSpec, grip
from sim.poses import PoseTuple, se3, top_down, wrap_half_turn, yaw_of
from sim.robot import FINGER_TIP_BELOW_TCP, Robot

APPROACH_HEIGHT = 0.08
"""Clearance above a grasp or insertion pose for the approach and the retreat (m)."""


def grasp_target(robot: Robot, obj: SceneObject, pose: PoseTuple) -> tuple[mink.SE3, GripSpec]:
    """Tool-tcp pose that puts the mounted tool's fingertips around ``obj`` at ``pose``."""
    spec = grip(obj)
    pos, quat = pose
    part_yaw = yaw_of(quat)
    tip = max(spec.z_low, spec.z_high - 0.010)
    z = float(pos[2]) + tip + FINGER_TIP_BELOW_TCP[robot.mounted]
    # gears are round: close the fingers along world x (the home wrist), which also keeps them clear
    # of the cover-plate standoffs when the gear goes onto its shaft; plates: across their width
    yaw = wrap_half_turn(part_yaw + math.pi / 2, robot.home_yaw()) if spec.across_x else robot.home_yaw()
    return top_down((float(pos[0]), float(pos[1]), z), yaw), spec


def lifted(target: mink.SE3, dz: float = APPROACH_HEIGHT) -> mink.SE3:
    """The same pose ``dz`` higher."""
    return mink.SE3.from_rotation_and_translation(target.rotation(), target.translation() + np.array([0, 0, dz]))


def tcp_for_part(
    robot: Robot, grasp_offset: mink.SE3, part_pos: tuple[float, float, float], part_yaw: float | None
) -> mink.SE3:
    """Tool-tcp pose that puts the held part's frame at ``part_pos``, upright, yawed to ``part_yaw``.

    ``grasp_offset`` is the part's pose in the tool-tcp frame, measured at grasp time. With
    ``part_yaw`` None the part keeps the yaw it has now (gears are symmetric).
    """
    now = robot.tool_tcp() @ grasp_offset
    yaw = yaw_of(np.asarray(now.rotation().wxyz)) if part_yaw is None else part_yaw
    part_target = se3(part_pos, (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)))
    tcp = part_target @ grasp_offset.inverse()
    # keep the tool pointing straight down whatever small tilt the grasp had
    rot = tcp.rotation().as_matrix()
    if rot[2, 2] > -0.9:
        return tcp
    return top_down(tcp.translation(), math.atan2(rot[1, 0], rot[0, 0]))


def touching(robot: Robot, body_a: str, bodies_b: tuple[str, ...]) -> bool:
    """Whether any geom of a body in ``bodies_b`` touches ``body_a`` (the fingers' touch sense)."""
    m, d = robot.world.model, robot.world.data
    a = m.body(body_a).id
    bs = {m.body(b).id for b in bodies_b}
    for c in d.contact[: d.ncon]:
        b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
        if (b1 == a and b2 in bs) or (b2 == a and b1 in bs):
            return True
    return False


def finger_bodies(tool: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The bodies of a tool's two fingers (left, right)."""
    if tool == "parallel_gripper":
        return ("left_finger",), ("right_finger",)
    return (f"{tool}_left_finger",), (f"{tool}_right_finger",)
