"""Motion steps of the Franka skills, written as generators that yield once per executor poll.

Each helper starts a franky motion or gripper command and yields while it runs, so a skill's
``step()`` never blocks. Tool-tcp targets become end-effector targets here (the wide gripper's tcp lies
below franky's end-effector frame).
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Generator

import mink
import numpy as np
from numpy.typing import NDArray

from execution.franka.arm import RobotFault
from execution.franka.cell import FrankaCell

Step = Generator[None, None, None]
APPROACH_HEIGHT = 0.08
"""Clearance above a grasp or release pose for the approach and the retreat (m)."""
SETTLE_S = 0.3
"""Dwell after a motion that ends in contact: the arm's tracking catches up with its trajectory."""


def move(cell: FrankaCell, tcp: NDArray[np.float64], yaw: float, *, slow: bool = False, settle: float = 0.0) -> Step:
    """Move the mounted tool's tcp to ``tcp`` (hand pointing down, fingers closing across ``yaw``)."""
    ee = np.asarray(tcp, float) + np.array([0.0, 0.0, cell.tcp_below_ee()])
    cell.arm.move_to(ee, yaw, slow=slow, carrying=cell.held is not None)
    yield
    while cell.arm.moving():
        yield
    yield from dwell(settle)


def move_joints(cell: FrankaCell, q: tuple[float, ...]) -> Step:
    """A joint motion (a safe transit through a known configuration)."""
    cell.arm.move_joints(q)
    yield
    while cell.arm.moving():
        yield


def dwell(seconds: float) -> Step:
    """Hold still for ``seconds`` of wall time."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        yield


def hand_idle(cell: FrankaCell) -> Step:
    """Wait for a hand command a halted skill left running (the hand takes one command at a time)."""
    while cell.arm.gripper_busy():
        yield
    with contextlib.suppress(RobotFault):
        cell.arm.gripper_result()  # that skill is gone: its outcome is nobody's


def open_to(cell: FrankaCell, opening: float) -> Generator[None, None, bool]:
    """Open (or close without force) the mounted tool to ``opening``; whether the hand got there."""
    yield from hand_idle(cell)
    cell.arm.open_hand(opening - cell.tool_extra())
    yield
    while cell.arm.gripper_busy():
        yield
    return cell.arm.gripper_result()


def squeeze(cell: FrankaCell, width: float, tolerance: float, force: float) -> Generator[None, None, bool]:
    """Close the mounted tool on a part ``width`` wide; whether the fingers stopped within ``tolerance``."""
    yield from hand_idle(cell)
    cell.arm.grasp(width - cell.tool_extra(), tolerance, force)
    yield
    while cell.arm.gripper_busy():
        yield
    return cell.arm.gripper_result()


def tcp_yaw(tcp: mink.SE3) -> float:
    """The yaw of a downward-pointing tcp: the direction of its x axis in the table plane."""
    mat = tcp.rotation().as_matrix()
    return math.atan2(float(mat[1, 0]), float(mat[0, 0]))


def wrap_hand(yaw: float) -> float:
    """The hand is symmetric under a half turn: the equivalent yaw in [−π/2, π/2) (the wrist's easy range)."""
    return (yaw + math.pi / 2) % math.pi - math.pi / 2


def tcp_for_held(
    cell: FrankaCell, part_pos: tuple[float, float, float], part_yaw: float | None
) -> tuple[NDArray[np.float64], float]:
    """(tcp position, tcp yaw) that put the held part's frame at ``part_pos`` (yawed ``part_yaw``, or as now).

    The hand always points down, so the grasp offset reduces to a planar one: where the part lies in the
    tcp's horizontal frame, how far below, and how it is turned against the tcp.
    """
    assert cell.grasp_offset is not None
    off = cell.grasp_offset
    local = off.translation()
    flip = np.diag([1.0, -1.0, -1.0])  # the tcp frame points down: a half turn about its x axis
    along = flip @ local
    turned = flip @ off.rotation().as_matrix()
    beta = math.atan2(float(turned[1, 0]), float(turned[0, 0]))
    now = tcp_yaw(cell.tool_tcp())
    yaw = now if part_yaw is None else wrap_hand(part_yaw - beta)
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = c * along[0] - s * along[1], s * along[0] + c * along[1]
    x, y, z = part_pos
    return np.array([x - dx, y - dy, z - along[2]]), yaw


def lifted(tcp: NDArray[np.float64], dz: float = APPROACH_HEIGHT) -> NDArray[np.float64]:
    """The same position ``dz`` higher."""
    return np.asarray(tcp, float) + np.array([0.0, 0.0, dz])
