"""What the executor drives: a ``Plant`` is the world a BT acts in plus the time that passes between ticks.

The executor (thread A of Algorithm 1) ticks the tree, then lets the plant advance by one tick period
(physics with the skills' control loop inside); before each tick the plant's perception (thread B)
updates ω^t, and an external disturber may act. The plant also answers ground-truth questions used only
to *score* a run (does the assembly really hold?), never to drive the robot.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, Protocol

from bt.world import World
from schemas import Action, Fact, Subtask, WorldState

Trigger = Literal["tick", "stage_start", "action_done", "replan", "verify"]
"""When the executor offers the disturber a chance to act."""


@dataclass(frozen=True, slots=True)
class Moment:
    """What the executor is doing now, as a disturber or perception sees it."""

    trigger: Trigger
    tick: int
    time: float
    stage: int
    subtasks: tuple[Subtask, ...]
    completed: tuple[int, ...]
    """stages the executor has finished so far (in order, a rolled-back stage is removed)"""
    running: Action | None = None
    """the action running now (``tick``), or the one that just succeeded (``action_done``)"""


@dataclass(frozen=True, slots=True)
class Disturbance:
    """A disturbance that was applied: its type, the part it moved and the stage that part belongs to."""

    type: str
    part: str
    stage: int | None
    detail: str = ""


@dataclass
class Profile:
    """Wall seconds by activity, filled by the executor (``bt``) and the plant (the rest)."""

    seconds: dict[str, float] = field(default_factory=dict)

    def add(self, what: str, dt: float) -> None:
        """Count ``dt`` wall seconds against ``what``."""
        self.seconds[what] = self.seconds.get(what, 0.0) + dt


class Plant(Protocol):
    """The simulated (or symbolic) robot cell the executor runs a plan on."""

    @property
    def world(self) -> World:
        """The World the BT leaves act on: conditions read ω^t, actions drive skills."""
        ...

    def now(self) -> float:
        """Simulated seconds since the run started."""
        ...

    def belief(self) -> WorldState:
        """ω^t, the world state kept by perception (what the robot believes)."""
        ...

    def perceive(self, moment: Moment) -> None:
        """Thread B: update ω^t from observations (``update_state``); a no-op when state updates are off."""
        ...

    def advance(self, dt: float) -> None:
        """Let ``dt`` seconds pass: physics steps with the running skill's control loop inside."""
        ...

    def clear_view(self) -> bool:
        """Between actions: move the robot out of the camera's view, a step per ``advance``; True while
        it is still on its way (the final check looks at the assembly with nothing in front of it)."""
        ...

    def disturb(self, moment: Moment) -> tuple[Disturbance, ...]:
        """The external disturber's turn; returns the disturbances it applied now (usually none)."""
        ...

    def holds(self, fact: Fact) -> bool:
        """Ground truth for scoring: does the relation really hold (geometry, not belief)?"""
        ...
