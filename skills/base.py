"""The skill protocol: ``start()``, ``step() -> SkillStatus``, ``halt()``, never blocking.

A skill is written as a generator of control periods: each ``step()`` runs exactly one control
period (one IK step and the physics substeps behind it) and returns RUNNING until the generator
returns its final :class:`SkillStatus`.
"""

from __future__ import annotations

import enum
from collections.abc import Generator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from sim.poses import PoseSource, PoseTuple

if TYPE_CHECKING:
    from skills.robot import SkillRobot

FailureReason = Literal[
    "unreachable", "grasp_missed", "part_slipped", "misaligned_insertion", "timeout", "pose_unknown", "invalid"
]
"""Why a skill failed."""


class SkillState(enum.Enum):
    """RUNNING until the skill ends in SUCCESS or FAILURE."""

    RUNNING = "running"
    SUCCESS = "success"
    FAILURE = "failure"


@dataclass(frozen=True)
class SkillStatus:
    """What one ``step()`` reports."""

    state: SkillState
    reason: FailureReason | None = None
    detail: str = ""

    @property
    def done(self) -> bool:
        """True once the skill has ended."""
        return self.state is not SkillState.RUNNING


RUNNING = SkillStatus(SkillState.RUNNING)
SUCCESS = SkillStatus(SkillState.SUCCESS)


def failure(reason: FailureReason, detail: str = "") -> SkillStatus:
    """A FAILURE status."""
    return SkillStatus(SkillState.FAILURE, reason, detail)


Program = Generator[None, None, SkillStatus]
"""A skill body: yields once per control period, returns the final status."""


class SteppedSkill:
    """The lifecycle every skill shares, whatever moves the arm: ``start()``, ``step()``, ``halt()`` over a
    generator :meth:`program`, a timeout on the subclass's clock, the final status repeated once done.

    Subclasses give the clock (:meth:`now`), what starting and halting do to the robot, and may turn an
    exception of the program into a status (:meth:`on_error`).
    """

    action: str = ""
    timeout_s: float = 30.0
    """Seconds on :meth:`now`'s clock before the skill fails with ``timeout``."""

    def __init__(self, poses: PoseSource, *args: str) -> None:
        self.poses = poses
        self.args = args
        self._program: Program | None = None
        self._status: SkillStatus | None = None
        self._t0 = 0.0
        self.result: PoseTuple | None = None
        """What the skill found out (``retrieve_pose``: the pose), once it succeeded."""
        self.phase = "idle"
        """Where the skill is (approach, descend, grasp, lift, insert, release, retreat…), for the disturber."""

    def program(self) -> Program:
        """The skill's motion, one yield per step."""
        raise NotImplementedError

    def now(self) -> float:
        """The clock the timeout runs on."""
        raise NotImplementedError

    def on_start(self) -> None:
        """Before the program begins (e.g. take the robot's current state as the command)."""

    def on_halt(self) -> None:
        """After the program was stopped (e.g. hold the arm where it is)."""

    def on_error(self, exc: Exception) -> SkillStatus:
        """A status for an exception the program raised; the default lets it propagate."""
        raise exc

    def start(self) -> None:
        """Begin (or restart) the skill from the robot's current state."""
        self.on_start()
        self._program = self.program()
        self._status = None
        self._t0 = self.now()

    def step(self) -> SkillStatus:
        """Run one step; RUNNING until done, then the final status (repeated)."""
        if self._status is not None:
            return self._status
        if self._program is None:
            self.start()
        assert self._program is not None
        if self.now() - self._t0 > self.timeout_s:
            self.halt()
            self._status = failure("timeout", f"{self.action} did not finish within {self.timeout_s:.0f} s")
            return self._status
        try:
            next(self._program)
        except StopIteration as stop:
            self._status = stop.value if isinstance(stop.value, SkillStatus) else SUCCESS
            return self._status
        except Exception as exc:
            self._status = self.on_error(exc)
            return self._status
        return RUNNING

    def halt(self) -> None:
        """Stop where the robot is: keep the commanded pose, keep any grasp."""
        if self._program is not None:
            self._program.close()
        self._program = None
        self.on_halt()


def free_hand(robot: SkillRobot, tool: str) -> SkillStatus | None:
    """FAILURE ``invalid`` unless ``tool`` is mounted and holds nothing (before a grasp or a tool change)."""
    if robot.mounted != tool:
        return failure("invalid", f"{tool!r} is not mounted; the robot holds {robot.mounted!r}")
    if robot.held is not None:
        return failure("invalid", f"{tool!r} already holds {robot.held!r}")
    return None


class Skill(SteppedSkill):
    """A skill of any :class:`skills.robot.SkillRobot`: one control period or executor poll per ``step()``."""

    timeout_s: float = 30.0
    """Seconds on the robot's clock before the skill fails with ``timeout`` (times its ``timeout_scale``)."""

    def __init__(self, robot: SkillRobot, poses: PoseSource, *args: str) -> None:
        super().__init__(poses, *args)
        self.robot = robot
        self.timeout_s = self.timeout_s * robot.timeout_scale

    def now(self) -> float:
        """The robot's clock."""
        return self.robot.now()

    def on_start(self) -> None:
        """The robot's current state becomes the command."""
        self.robot.begin()

    def on_halt(self) -> None:
        """Stop where the arm is."""
        self.robot.stop()

    def on_error(self, exc: Exception) -> SkillStatus:
        """A robot error becomes the skill's failure where the robot says it is one (it stops the arm)."""
        return self.robot.on_error(exc)

    def run(self, max_steps: int = 100_000) -> SkillStatus:
        """Step until done (for tests and scripts; the BT steps instead)."""
        self.start()
        for _ in range(max_steps):
            status = self.step()
            if status.done:
                return status
        return failure("timeout", f"{self.action} still running after {max_steps} steps")
