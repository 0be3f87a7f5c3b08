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
from typing import TYPE_CHECKING

import mink
import numpy as np
from numpy.typing import NDArray

from execution.franka.arm import RobotFault

if TYPE_CHECKING:
    from execution.franka.cell import FrankaCell

Step = Generator[None, None, None]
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
