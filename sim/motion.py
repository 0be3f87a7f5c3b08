"""Motion building blocks for skills: Cartesian moves of the tool tcp and finger actions."""

from __future__ import annotations

import math
from collections.abc import Generator

import mink
import numpy as np

from sim.robot import Robot

Motion = Generator[None, None, bool]
"""Yields once per control period; returns whether it reached its goal."""

REACH_RADIUS = 0.85
"""Beyond this distance from the shoulder (m) a tcp target is unreachable for the Panda."""
SHOULDER = np.array([0.0, 0.0, 0.333])
ROT_TOL = 0.035
"""Orientation tolerance of a reached pose (rad, ~2°): a 12 mm gear tilts < 0.4 mm."""


def reachable(target: mink.SE3) -> bool:
    """A quick workspace test before moving (a far target fails with ``unreachable`` at once)."""
    p = np.asarray(target.translation())
    return bool(np.linalg.norm(p - SHOULDER) < REACH_RADIUS and p[2] > -0.01)


def move(
    robot: Robot,
    target: mink.SE3,
    *,
    speed: float = 0.3,
    angular_speed: float = 2.0,
    tol: float = 0.0015,
    settle_s: float = 1.0,
) -> Motion:
    """Drive the tool tcp along a straight line (slerp for the rotation) to ``target``."""
    start = robot.tool_tcp()
    delta = start.inverse() @ target
    dist = float(np.linalg.norm(target.translation() - start.translation()))
    angle = float(np.linalg.norm(delta.rotation().log()))
    duration = max(dist / speed, angle / angular_speed, robot.dt)
    steps = math.ceil(duration / robot.dt)
    p0, p1 = start.translation(), target.translation()
    for i in range(1, steps + 1):
        s = i / steps
        s = s * s * (3 - 2 * s)  # smooth start and stop
        rot = start.rotation() @ mink.SO3.exp(delta.rotation().log() * s)
        robot.control_step(mink.SE3.from_rotation_and_translation(rot, p0 + (p1 - p0) * s))
        yield
    # settle with integral action on the position: removes what the servos' stiffness leaves
    bias = np.zeros(3)
    for _ in range(math.ceil(settle_s / robot.dt)):
        bias = np.clip(bias + 0.3 * (target.translation() - robot.tool_tcp().translation()), -0.01, 0.01)
        robot.control_step(mink.SE3.from_rotation_and_translation(target.rotation(), target.translation() + bias))
        pos_err, rot_err = robot.pose_error(target)
        if pos_err < tol and rot_err < ROT_TOL:
            return True
        yield
    return False


def hold_still(robot: Robot, seconds: float) -> Generator[None, None, None]:
    """Keep the current commanded pose for a while (let fingers or parts settle)."""
    for _ in range(max(1, math.ceil(seconds / robot.dt))):
        robot.control_step(None)
        yield


def set_fingers(robot: Robot, width: float, *, min_s: float = 0.15, max_s: float = 1.5) -> Generator[None, None, float]:
    """Command the mounted tool's fingers and wait until they stop; returns the final opening."""
    robot.set_gripper(width)
    t = 0.0
    while t < max_s:
        robot.control_step(None)
        t += robot.dt
        yield
        if t >= min_s and robot.finger_speed() < 0.002:
            break
    return robot.gripper_width()
