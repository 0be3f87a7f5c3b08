"""The World protocol: all a behaviour tree sees of the world it acts in.

A tree evaluates ground predicates and starts, steps and halts ground actions; nothing else.
The symbolic world (:mod:`bt.symbolic`) implements it over ground facts, the MuJoCo executor
implements it on the simulator, so the same tree runs on both.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import ClassVar, Protocol, runtime_checkable

from schemas import Action, Fact


class Outcome(StrEnum):
    """Progress of an action, or the result of ticking a tree."""

    RUNNING = "running"
    SUCCESS = "success"
    FAILURE = "failure"


@dataclass(frozen=True, slots=True)
class ActionStatus:
    """What :meth:`World.step` reports: running, succeeded, or failed (with a reason)."""

    outcome: Outcome
    reason: str = ""

    RUNNING: ClassVar[ActionStatus]
    SUCCESS: ClassVar[ActionStatus]

    @classmethod
    def failure(cls, reason: str) -> ActionStatus:
        """A failed step, with a reason meant for a person (and a model)."""
        return cls(Outcome.FAILURE, reason)


ActionStatus.RUNNING = ActionStatus(Outcome.RUNNING)
ActionStatus.SUCCESS = ActionStatus(Outcome.SUCCESS)


@runtime_checkable
class World(Protocol):
    """The world a behaviour tree acts in. Implementations must never block."""

    def evaluate(self, fact: Fact) -> bool:
        """True when the ground predicate holds now."""
        ...

    def start(self, action: Action) -> None:
        """Begin executing the action (called once, before the first :meth:`step`)."""
        ...

    def step(self, action: Action) -> ActionStatus:
        """Advance the started action by one tick and report its progress."""
        ...

    def halt(self, action: Action) -> None:
        """Stop a running action now (pre-emption by a higher-priority branch)."""
        ...
