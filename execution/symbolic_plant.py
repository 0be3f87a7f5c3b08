"""A plant over :class:`bt.symbolic.SymbolicWorld`: the executor's loop tested in milliseconds.

ω^t *is* the symbolic world's facts (perfect perception); time advances by the tick period; the
disturber is a callable that may change the facts (a pose lost, a relation undone) at any moment.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from bt.symbolic import SymbolicWorld
from bt.world import World
from execution.plant import Disturbance, Moment
from schemas import Domain, Fact, Scene, WorldState

SymbolicDisturber = Callable[[Moment, SymbolicWorld], tuple[Disturbance, ...]]
"""Called at every disturber turn; edits the world and returns the disturbances it applied."""


class SymbolicPlant:
    """Implements :class:`execution.plant.Plant` on ground facts; ground truth and belief are the same."""

    def __init__(
        self,
        domain: Domain,
        scene: Scene,
        state: WorldState | None = None,
        *,
        ticks_per_action: int = 3,
        durations: Mapping[str, int] | None = None,
        disturber: SymbolicDisturber | None = None,
    ) -> None:
        self.symbolic = SymbolicWorld(domain, scene, state, ticks_per_action=ticks_per_action, durations=durations)
        self._disturber = disturber
        self._time = 0.0

    @property
    def world(self) -> World:
        """The symbolic world the leaves act on."""
        return self.symbolic

    def now(self) -> float:
        """Simulated seconds (tick periods advanced so far)."""
        return self._time

    def belief(self) -> WorldState:
        """ω^t: the symbolic facts."""
        return self.symbolic.state

    def perceive(self, moment: Moment) -> None:
        """Perception is perfect here: ω^t is the world."""

    def advance(self, dt: float) -> None:
        """Time passes; symbolic actions progress per step, not per second."""
        self._time += dt

    def clear_view(self) -> bool:
        """Nothing hides a symbolic world."""
        return False

    def disturb(self, moment: Moment) -> tuple[Disturbance, ...]:
        """Ask the configured disturber, if any."""
        return self._disturber(moment, self.symbolic) if self._disturber is not None else ()

    def holds(self, fact: Fact) -> bool:
        """Ground truth = the symbolic world."""
        return self.symbolic.evaluate(fact)
