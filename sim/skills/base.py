"""The skill protocol: ``start()``, ``step() -> SkillStatus``, ``halt()``, never blocking.

A skill is written as a generator of control periods: each ``step()`` runs exactly one control
period (one IK step and the physics substeps behind it) and returns RUNNING until the generator
returns its final :class:`SkillStatus`.
"""

from __future__ import annotations

import enum
from collections.abc import Generator
from dataclasses import dataclass
from typing import Literal

from sim.poses import PoseSource, PoseTuple
from sim.robot import Robot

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


class Skill:
    """Base class: subclasses implement :meth:`program`; the arguments are the domain action's."""

    action: str = ""
    timeout_s: float = 30.0
    """Simulated seconds before the skill fails with ``timeout``."""

    def __init__(self, robot: Robot, poses: PoseSource, *args: str) -> None:
        self.robot = robot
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
        """The skill's motion, one yield per control period."""
        raise NotImplementedError

    def start(self) -> None:
        """Begin (or restart) the skill from the robot's current state."""
        self.robot.sync()
        self._program = self.program()
        self._status = None
        self._t0 = self.robot.world.time

    def step(self) -> SkillStatus:
        """Run one control period; RUNNING until done, then the final status (repeated)."""
        if self._status is not None:
            return self._status
        if self._program is None:
            self.start()
        assert self._program is not None
        if self.robot.world.time - self._t0 > self.timeout_s:
            self.halt()
            self._status = failure("timeout", f"{self.action} did not finish within {self.timeout_s:.0f} s")
            return self._status
        try:
            next(self._program)
        except StopIteration as stop:
            self._status = stop.value if isinstance(stop.value, SkillStatus) else SUCCESS
            return self._status
        return RUNNING

    def halt(self) -> None:
        """Stop where the robot is: keep the commanded pose, keep any grasp."""
        if self._program is not None:
            self._program.close()
        self._program = None
        self.robot.sync()

    def run(self, max_steps: int = 100_000) -> SkillStatus:
        """Step until done (for tests and scripts; the BT steps instead)."""
        self.start()
        for _ in range(max_steps):
            status = self.step()
            if status.done:
                return status
        return failure("timeout", f"{self.action} still running after {max_steps} steps")
