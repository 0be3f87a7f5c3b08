"""A World over ground facts: actions take a few ticks, then apply their STRIPS effects.

An action fails when its domain preconditions do not hold when it starts or at any step while
it runs; static constraints (C) are read from ``scene.constraints``. The world is mutable by
design (it *is* the state of a simulation); callers that need their ω untouched copy it in.
"""

from __future__ import annotations

from collections.abc import Mapping

from bt.errors import BTError
from bt.model import GroundAction, ground, label, static_predicates
from bt.world import ActionStatus
from schemas import Action, Domain, Fact, Scene, WorldState

Key = tuple[str, tuple[str, ...]]


def _key(fact: Fact) -> Key:
    return (fact.predicate, fact.args)


class SymbolicWorld:
    """Implements :class:`bt.world.World` over ω and the scene's constraints.

    ``ticks_per_action`` is how many :meth:`step` calls an action needs to succeed (1: it
    succeeds on its first step); ``durations`` overrides it per action name.
    """

    def __init__(
        self,
        domain: Domain,
        scene: Scene,
        state: WorldState | None = None,
        ticks_per_action: int = 1,
        durations: Mapping[str, int] | None = None,
    ) -> None:
        if ticks_per_action < 1:
            raise BTError(f"ticks_per_action must be >= 1, got {ticks_per_action}")
        self.domain = domain
        self.scene = scene
        self.ticks_per_action = ticks_per_action
        self.durations = dict(durations or {})
        self._static = static_predicates(domain)
        self._constraints: frozenset[Key] = frozenset(_key(f) for f in scene.constraints)
        initial = scene.initial_state if state is None else state
        self._facts: set[Key] = {_key(f) for f in initial.facts}
        self._running: dict[Action, int] = {}
        self._ground: dict[Action, GroundAction | str] = {}

    # -- World protocol -------------------------------------------------------------------
    def evaluate(self, fact: Fact) -> bool:
        """True when ``fact`` is in ω, or is a static constraint of the scene."""
        key = (fact.predicate, fact.args)
        if fact.predicate in self._static:
            return key in self._constraints
        return key in self._facts

    def start(self, action: Action) -> None:
        """Begin the action; its preconditions are checked at every step, the first included."""
        self._running[action] = 0

    def step(self, action: Action) -> ActionStatus:
        """One tick of the action: fail on unmet preconditions, succeed after its duration."""
        if action not in self._running:
            return ActionStatus.failure(f"{label(action)} was stepped without being started")
        model = self._grounded(action)
        if isinstance(model, str):
            del self._running[action]
            return ActionStatus.failure(model)
        unmet = [f for f in model.preconditions if not self.evaluate(f)]
        if unmet:
            del self._running[action]
            return ActionStatus.failure(f"{label(action)}: preconditions do not hold: {', '.join(map(str, unmet))}")
        elapsed = self._running[action] + 1
        if elapsed < self.durations.get(action.action, self.ticks_per_action):
            self._running[action] = elapsed
            return ActionStatus.RUNNING
        del self._running[action]
        self._facts.difference_update(_key(f) for f in model.delete)
        self._facts.update(_key(f) for f in model.add)
        return ActionStatus.SUCCESS

    def halt(self, action: Action) -> None:
        """Abandon the action; its effects are not applied."""
        self._running.pop(action, None)

    # -- inspection and disturbances --------------------------------------------------------
    @property
    def state(self) -> WorldState:
        """ω now, as a value (a copy)."""
        return WorldState(facts=tuple(Fact(predicate=p, args=a) for p, a in self._facts))

    @property
    def running(self) -> tuple[Action, ...]:
        """Actions started and neither finished nor halted."""
        return tuple(self._running)

    def unmet(self, action: Action) -> tuple[Fact, ...]:
        """The action's domain preconditions that do not hold now (empty for unknown actions)."""
        model = self.model(action)
        if model is None:
            return ()
        return tuple(f for f in model.preconditions if not self.evaluate(f))

    def add(self, *facts: Fact | str) -> None:
        """Make facts true (a disturbance or a perception update)."""
        self._facts.update(_key(Fact.model_validate(f)) for f in facts)

    def remove(self, *facts: Fact | str) -> None:
        """Make facts false (a disturbance: a pose lost, a part knocked off its shaft …)."""
        self._facts.difference_update(_key(Fact.model_validate(f)) for f in facts)

    def model(self, action: Action) -> GroundAction | None:
        """The ground action model, or None for an unknown action or a wrong number of arguments."""
        model = self._grounded(action)
        return None if isinstance(model, str) else model

    def _grounded(self, action: Action) -> GroundAction | str:
        cached = self._ground.get(action)
        if cached is None:
            try:
                cached = ground(action, self.domain)
            except BTError as exc:
                cached = str(exc)
            self._ground[action] = cached
        return cached
