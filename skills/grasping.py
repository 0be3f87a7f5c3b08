"""Where the fingers go around a part: the grasp's tcp pose and, for round parts, the yaw with most room."""

from __future__ import annotations

import math

import mink
import numpy as np

from schemas.scene import CylinderGeometry, GearGeometry, SceneObject, ShaftGeometry
from schemas.shapes import bounds, footprint_radius
from sim.parts import GripSpec, grip
from sim.poses import PoseSource, PoseTuple, top_down, wrap_half_turn, yaw_of
from skills.robot import SkillRobot

HAND_HALF_LENGTH = 0.115
"""Half the hand's length along the fingers' closing axis (m): what may hit tall neighbours."""
FINGER_HALF = 0.012
"""A fingertip's half thickness along the closing axis, with a little margin (m)."""
RACK_HALF = (0.06, 0.11)
"""Half extents (m) of the room a tool station takes around its pose: the hand keeps clear of it."""


def resting_bottom(robot: SkillRobot, z: float) -> float:
    """A part's bottom height from its estimate: on the table plane (z = 0, calibrated) when the estimate is
    within the robot's pose noise of it, so the grasp height comes from the table, not from depth noise (a
    6 mm plate gripped 3 mm too high slips out)."""
    return 0.0 if abs(z) < robot.pose_noise_m else z


def grasp_target(
    robot: SkillRobot, obj: SceneObject, pose: PoseTuple, poses: PoseSource | None = None
) -> tuple[mink.SE3, GripSpec]:
    """Tool-tcp pose that puts the mounted tool's fingertips around ``obj`` at ``pose``.

    A part with a grip direction (``across`` x or y) is gripped across it. A round part's closing axis is
    free: it is chosen (when ``poses`` is given) to keep the hand clear of fixtures, tool stations and the
    neighbouring parts, preferring the home wrist.
    """
    spec = grip(obj, robot.mounted)
    pos, quat = pose
    tip = max(spec.z_low, spec.z_high - 0.010)
    z = resting_bottom(robot, float(pos[2])) + tip + robot.finger_tip_below_tcp()
    if spec.across != "any":  # the tcp's y (closing) axis along the part's x: a quarter turn from its yaw
        yaw = wrap_half_turn(yaw_of(quat) + (math.pi / 2 if spec.across == "x" else 0.0), robot.home_yaw())
    elif poses is None:
        yaw = robot.home_yaw()
    else:
        yaw = clear_yaw(robot, poses, obj.id, (float(pos[0]), float(pos[1])), spec.max_width + 0.02)
    return top_down((float(pos[0]), float(pos[1]), z), yaw), spec


def clear_yaw(robot: SkillRobot, poses: PoseSource, part: str, xy: tuple[float, float], opening: float) -> float:
    """The grasp yaw (within ±90° of the home wrist) with the most room around the hand and fingers."""
    rects: list[tuple[float, float, float, float, float]] = []  # x, y, yaw, half x, half y: tall things
    discs: list[tuple[float, float, float]] = []  # x, y, radius: parts on the table
    for obj in robot.scene.objects:
        if obj.id == part or obj.parent is not None or obj.kind == "robot" or obj.id == robot.hand_tool:
            continue
        if obj.kind == "tool":
            x, y, _ = obj.pose.position  # a tool station the robot knows
            rects.append((x, y, obj.pose.yaw, *RACK_HALF))
            continue
        p = poses.pose(obj.id)
        if p is None:
            continue
        solid = obj.solid
        if obj.kind == "fixed" and not isinstance(solid, GearGeometry | ShaftGeometry | CylinderGeometry):
            hx, hy, _ = bounds(solid)  # a square fixture: the hand must clear its edges
            rects.append((float(p[0][0]), float(p[0][1]), yaw_of(p[1]), hx, hy))
        else:
            discs.append((float(p[0][0]), float(p[0][1]), footprint_radius(solid)))
    home = robot.home_yaw()
    best, best_score = home, -math.inf
    for k in (0, 1, -1, 2, -2, 3, -3, 4):
        yaw = home + k * math.pi / 8
        axis = np.array([math.sin(yaw), -math.cos(yaw)])
        c = np.array(xy)
        hand = [c + t * HAND_HALF_LENGTH * axis for t in np.linspace(-1, 1, 9)]
        fingers = [c + sgn * (0.5 * opening + FINGER_HALF) * axis for sgn in (-1, 1)]
        score = min(
            [_rect_gap(q, r) for q in hand for r in rects] + [_disc_gap(q, d) for q in fingers for d in discs] + [1.0]
        )
        if score > best_score + 1e-9:
            best, best_score = yaw, score
        if k == 0 and score > 0.015:
            break  # the home wrist has room enough
    return best


def _rect_gap(q: np.ndarray, rect: tuple[float, float, float, float, float]) -> float:
    x, y, yaw, hx, hy = rect
    d = q - np.array([x, y])
    lx = abs(math.cos(yaw) * d[0] + math.sin(yaw) * d[1]) - hx
    ly = abs(-math.sin(yaw) * d[0] + math.cos(yaw) * d[1]) - hy
    outside = math.hypot(max(lx, 0.0), max(ly, 0.0))
    return outside if outside > 0 else max(lx, ly)


def _disc_gap(q: np.ndarray, disc: tuple[float, float, float]) -> float:
    return float(math.hypot(q[0] - disc[0], q[1] - disc[1]) - disc[2])
