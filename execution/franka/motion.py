"""Motion steps of the Franka skills, written as generators that yield once per executor poll.

Each helper starts a franky motion or gripper command and yields while it runs, so a skill's
``step()`` never blocks. They speak the arm's own frames (end effector, the hand's finger opening); the
mounted tool's tcp and opening are the cell's (:class:`execution.franka.cell.FrankaCell`).
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Generator, Sequence

import mink

from execution.franka.arm import FrankaArm, RobotFault

Step = Generator[None, None, None]
SETTLE_S = 0.3
"""Dwell after a motion that ends in contact: the arm's tracking catches up with its trajectory."""


def move(arm: FrankaArm, ee: Sequence[float], yaw: float, *, slow: bool, carrying: bool, settle: float = 0.0) -> Step:
    """Move the end effector to ``ee`` (hand pointing down, fingers closing across ``yaw``)."""
    arm.move_to(ee, yaw, slow=slow, carrying=carrying)
    yield
    while arm.moving():
        yield
    yield from dwell(settle)


def move_joints(arm: FrankaArm, q: tuple[float, ...]) -> Step:
    """A joint motion (a safe transit through a known configuration)."""
    arm.move_joints(q)
    yield
    while arm.moving():
        yield


def dwell(seconds: float) -> Step:
    """Hold still for ``seconds`` of wall time."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        yield


def hand_idle(arm: FrankaArm) -> Step:
    """Wait for a hand command a halted skill left running (the hand takes one command at a time)."""
    while arm.gripper_busy():
        yield
    with contextlib.suppress(RobotFault):
        arm.gripper_result()  # that skill is gone: its outcome is nobody's


def open_to(arm: FrankaArm, width: float) -> Generator[None, None, bool]:
    """Open (or close without force) the hand's fingers to ``width``; whether the hand got there."""
    yield from hand_idle(arm)
    arm.open_hand(width)
    yield
    while arm.gripper_busy():
        yield
    return arm.gripper_result()


def squeeze(arm: FrankaArm, width: float, tolerance: float, force: float) -> Generator[None, None, bool]:
    """Close the hand's fingers on something ``width`` wide; whether they stopped within ``tolerance``."""
    yield from hand_idle(arm)
    arm.grasp(width, tolerance, force)
    yield
    while arm.gripper_busy():
        yield
    return arm.gripper_result()


def tcp_yaw(tcp: mink.SE3) -> float:
    """The yaw of a downward-pointing tcp: the direction of its x axis in the table plane."""
    mat = tcp.rotation().as_matrix()
    return math.atan2(float(mat[1, 0]), float(mat[0, 0]))


def wrap_hand(yaw: float) -> float:
    """The hand is symmetric under a half turn: the equivalent yaw in [−π/2, π/2) (the wrist's easy range)."""
    return (yaw + math.pi / 2) % math.pi - math.pi / 2
