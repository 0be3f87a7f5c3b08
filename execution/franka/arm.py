"""The FR3 through franky: non-blocking Cartesian and joint motions, the gripper, and robot errors as values.

Every call returns at once; a motion is asked about with :meth:`FrankaArm.moving` (franky's
``join_motion(timeout=0)``), so the executor keeps ticking while the arm moves. A robot error (a reflex,
a lost connection, a motion the planner refuses) never escapes as franky's exception: it becomes a
:class:`RobotFault` with a kind the plant maps to a skill failure (``unreachable``, ``timeout``) or to a
halted run (``communication``).

``RealtimeConfig.Ignore`` is used only when the user says the host is a simulator (``simulated=True``):
a real FR3 needs a real-time kernel, and libfranka refuses to run without one unless told otherwise.
"""

from __future__ import annotations

import contextlib
import math
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, TypeVar

import numpy as np
from numpy.typing import NDArray

from execution.errors import ExecutionError

if TYPE_CHECKING:
    pass

T = TypeVar("T")
FRANKA_EXTRA = "pip install 'video2bt[franka]'"
FaultKind = Literal["reflex", "communication", "unreachable", "gripper", "other"]
HAND_MAX_OPENING = 0.08
"""The FR3 hand's finger opening (m)."""
HOME_Q = (0.0, 0.0, 0.0, -1.571, 0.0, 1.571, 0.785)
"""The FR3's start joint configuration: the hand points down over the table, fingers along world y."""
REACH = (0.25, 0.78)
"""Horizontal distance from the base axis the hand may be commanded to (m): a guard, not the full workspace."""
GRIPPER_WAIT_S = 10.0
"""Longest wait for the hand's previous command before a new one (it settles in well under a second)."""
TABLE_CLEARANCE = 0.002
"""Lowest end-effector height above the table (z = 0) a motion may ask for (m)."""


CONNECT_TIMEOUT_S = 30.0
"""How long to wait for the robot to accept a connection (it serves one client at a time)."""


def _within(seconds: float, connect: Callable[[], T], host: str) -> T:
    """``connect()`` in a helper thread, given up after ``seconds`` (libfranka waits forever for a robot that
    is busy with another client)."""
    done: list[T] = []
    failed: list[BaseException] = []

    def run() -> None:
        try:
            done.append(connect())
        except BaseException as exc:  # handed to the caller below
            failed.append(exc)

    worker = threading.Thread(target=run, daemon=True, name="franka-connect")
    worker.start()
    worker.join(seconds)
    if failed:
        raise failed[0]
    if not done:
        raise RobotFault(
            "communication",
            f"the Franka at {host} did not take the connection within {seconds:.0f} s: another client "
            "(franky, Desk, a previous run) holds it",
        )
    return done[0]


class RobotFault(ExecutionError):
    """The robot refused or aborted a command; ``kind`` says what the executor can do about it."""

    def __init__(self, kind: FaultKind, message: str) -> None:
        super().__init__(message)
        self.kind: FaultKind = kind


@dataclass(frozen=True)
class MotionLimits:
    """Scale of franky's velocity, acceleration and jerk limits (``relative_dynamics_factor``) per motion kind."""

    transfer: float = 0.5
    carry: float = 0.3
    """moving with a part in the hand (the grip holds by friction)"""
    approach: float = 0.25
    """descending onto a part or a shaft"""
    joint: float = 0.5


def down_quat(yaw: float) -> NDArray[np.float64]:
    """franky's (x, y, z, w) quaternion of a hand pointing down, its fingers closing along ``yaw`` + 90°."""
    # R_z(yaw) · R_x(π): the end-effector z axis points down, x stays horizontal
    c, s = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([c, s, 0.0, 0.0])


def closing_axis(yaw: float) -> NDArray[np.float64]:
    """World xy direction from the left to the right finger of a hand at ``yaw``."""
    return np.array([-math.sin(yaw), math.cos(yaw)])


def check_reachable(position: Sequence[float]) -> str | None:
    """Why the hand cannot be sent to ``position``, or None (franky-sim would try anything; a real arm reflexes)."""
    x, y, z = (float(v) for v in position)
    r = math.hypot(x, y)
    if not REACH[0] <= r <= REACH[1]:
        return f"({x:.3f}, {y:.3f}) is {r:.3f} m from the base axis; the hand works within {REACH[0]}–{REACH[1]} m"
    if z < TABLE_CLEARANCE:
        return f"z = {z:.3f} m is below the table"
    return None


class FrankaArm:
    """One FR3 and its hand at ``host`` (the Franka network protocol, via franky)."""

    def __init__(self, host: str, *, simulated: bool, limits: MotionLimits | None = None) -> None:
        try:
            import franky
        except ImportError as exc:
            raise ExecutionError(f"franky is not installed ({exc.name}); {FRANKA_EXTRA}") from None
        self._franky = franky
        self.host = host
        self.simulated = simulated
        self.limits = limits or MotionLimits()
        config = franky.RealtimeConfig.Ignore if simulated else franky.RealtimeConfig.Enforce
        try:
            self.robot = _within(CONNECT_TIMEOUT_S, lambda: franky.Robot(host, realtime_config=config), host)
            self.gripper = _within(CONNECT_TIMEOUT_S, lambda: franky.Gripper(host), host)
        except RobotFault:
            raise
        except Exception as exc:  # franky raises its own classes and RuntimeError alike
            hint = (
                "is `video2bt franka-sim` running there?"
                if simulated
                else "is FCI enabled in Desk, the brakes open, and this machine on the robot's network?"
            )
            raise RobotFault("communication", f"cannot connect to the Franka at {host}: {exc}; {hint}") from None
        self.robot.relative_dynamics_factor = self.limits.transfer
        self._gripper_job: Any = None
        self._band: tuple[float, float] | None = None
        """the width a running grasp must stop within"""

    # ------------------------------------------------------------------ state
    def ee_position(self) -> NDArray[np.float64]:
        """The end-effector frame's position (base frame, m)."""
        return np.asarray(self.robot.current_cartesian_state.pose.end_effector_pose.translation, float)

    def ee_pose(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(position, quaternion w x y z) of the end-effector frame."""
        pose = self.robot.current_cartesian_state.pose.end_effector_pose
        x, y, z, w = (float(v) for v in pose.quaternion)
        return np.asarray(pose.translation, float), np.array([w, x, y, z])

    def width(self) -> float:
        """The hand's finger opening now (m)."""
        return float(self.gripper.width)

    # ------------------------------------------------------------------ motions
    def move_to(self, position: Sequence[float], yaw: float, *, slow: bool = False, carrying: bool = False) -> None:
        """Start a straight Cartesian motion of the end-effector frame (returns at once)."""
        why = check_reachable(position)
        if why is not None:
            raise RobotFault("unreachable", why)
        f = self._franky
        limits = self.limits
        factor = limits.approach if slow else limits.carry if carrying else limits.transfer
        target = f.Affine([float(v) for v in position], down_quat(yaw))
        motion = f.CartesianMotion(target, f.ReferenceType.Absolute, relative_dynamics_factor=factor)
        self._start(motion)

    def move_joints(self, q: Sequence[float]) -> None:
        """Start a joint motion (returns at once)."""
        f = self._franky
        self._start(f.JointMotion([float(v) for v in q], relative_dynamics_factor=self.limits.joint))

    def moving(self) -> bool:
        """True while the current motion runs; a robot error raises :class:`RobotFault`."""
        try:
            return not bool(self.robot.join_motion(0.0))
        except Exception as exc:
            raise self._fault(exc) from None

    def stop(self) -> None:
        """Stop the arm where it is (a grasp is kept)."""
        # nothing running, or the connection is gone: either way it no longer moves
        with contextlib.suppress(Exception):
            self.robot.stop()

    def recover(self) -> bool:
        """franky's automatic error recovery after a reflex."""
        try:
            return bool(self.robot.recover_from_errors())
        except Exception:
            return False

    def _start(self, motion: Any) -> None:
        # a motion this arm stopped or replaced ends with "preempted"; that is ours, not a robot error
        with contextlib.suppress(Exception):
            self.robot.join_motion(0.0)
        try:
            self.robot.move(motion, asynchronous=True)
        except Exception as exc:
            raise self._fault(exc) from None

    def _fault(self, exc: BaseException) -> RobotFault:
        f = self._franky
        text = f"{type(exc).__name__}: {exc}".strip()
        if isinstance(exc, f.NetworkException | f.ProtocolException | f.IncompatibleVersionException):
            return RobotFault("communication", f"lost the robot at {self.host}: {text}")
        if isinstance(exc, f.ControlException):
            return RobotFault("reflex", f"the robot stopped (reflex or limit): {text}")
        if "planner" in text.lower() or isinstance(exc, f.InvalidOperationException):
            return RobotFault("unreachable", f"the motion was refused: {text}")
        return RobotFault("other", text)

    # ------------------------------------------------------------------ gripper
    def _free_gripper(self) -> None:
        """Let the last hand command finish before the next (the skills wait for it without blocking, see
        ``execution.franka.motion``). Never ``stop()`` it: franky-sim's gripper then drops the pending answer, and
        libfranka, which sends one command at a time, waits for it forever."""
        job = self._gripper_job
        if job is not None and not job.wait(GRIPPER_WAIT_S):
            raise RobotFault("gripper", f"the hand did not finish its last command within {GRIPPER_WAIT_S:.0f} s")
        self._gripper_job, self._band = None, None

    def open_hand(self, width: float, speed: float = 0.05) -> None:
        """Start opening (or closing without force) to ``width``."""
        self._free_gripper()
        self._gripper_job = self.gripper.move_async(min(max(width, 0.0), HAND_MAX_OPENING), speed)

    def grasp(self, width: float, tolerance: float, force: float, speed: float = 0.04) -> None:
        """Start a force grasp of a part ``width`` wide; :meth:`gripper_result` says whether the fingers
        stopped within ``tolerance`` of it.

        The fingers are sent to close fully and the band is checked here, from the width they stopped at:
        the same test as libfranka's epsilons on a real hand. On franky-sim the fingers push with ``force``
        because ``video2bt franka-sim`` stiffens its hand servo (:mod:`sim.franky_hand`).
        """
        self._free_gripper()
        self._band = (width - tolerance, width + tolerance)
        self._gripper_job = self.gripper.grasp_async(
            0.0, speed, force, epsilon_inner=0.0, epsilon_outer=width + tolerance
        )

    def gripper_busy(self) -> bool:
        """True while the last gripper command runs."""
        return self._gripper_job is not None and not self._gripper_job.wait(0.0)

    def gripper_result(self) -> bool:
        """Whether the last gripper command succeeded (a grasp: the fingers stopped inside its band)."""
        job, self._gripper_job = self._gripper_job, None
        band, self._band = self._band, None
        if job is None:
            return True
        try:
            done = bool(job.get())
        except Exception as exc:
            raise RobotFault("gripper", f"the hand failed: {type(exc).__name__}: {exc}") from None
        if band is None:
            return done
        return done and band[0] <= self.width() <= band[1]

    def close(self) -> None:
        """Stop, and let go of the connection now: the robot serves one client at a time, and libfranka hangs
        up only when its objects die (a lingering one makes the next connection wait forever)."""
        if not hasattr(self, "robot"):
            return
        self.stop()
        self._gripper_job = None
        del self.robot, self.gripper
