"""The study's disturbances: :class:`sim.disturb.Disturber` (types I, II, III from ``specs/disturbances``)
driven from the executor's moments.

The executor offers the disturber a turn at every tick (with the running skill's phase: type I strikes
while the robot *approaches* the part it is about to pick), at every stage start (II moves an unused
part, III pulls an inserted part off its shaft), and once more after the last stage, as the start of a
stage N that holds only the final check — so a one-subtask assembly can be disturbed by III as well.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from execution.plant import Disturbance, Moment
from schemas import DisturbanceSpec

if TYPE_CHECKING:
    from execution.skill_plant import SkillPlant


class StudyDisturber:
    """Adapts :class:`sim.disturb.Disturber` to the executor's :data:`execution.skill_plant.Disturber` calls."""

    def __init__(self, spec: DisturbanceSpec, seed: int, n_stages: int) -> None:
        from sim.disturb import Disturber

        self.inner = Disturber(spec, seed, n_stages=n_stages)
        self._verified = False

    def __call__(self, moment: Moment, plant: SkillPlant) -> tuple[Disturbance, ...]:
        """Offer the disturber this moment; report what it did."""
        stage, phase = moment.stage, ""
        action = moment.running
        if moment.trigger == "stage_start":
            phase, action = "stage_start", None
        elif moment.trigger == "verify":
            if self._verified:
                return ()
            self._verified = True
            stage, phase, action = len(moment.subtasks), "stage_start", None
        elif moment.trigger == "tick" and plant.bt_world.active is not None:
            phase = plant.bt_world.active[1].phase
        else:
            return ()
        current = (action.action, *action.args) if action is not None else None
        world = plant.view()
        if world is None:
            return ()  # real hardware: a person disturbs it, not this code
        event = self.inner.maybe_apply(world, stage, current, phase)
        if event is None:
            return ()
        owner = next((i for i, s in enumerate(moment.subtasks) if s.part == event.part), None)
        detail = event.detail.removeprefix(f"disturbance {event.type} ({event.name}): ")
        return (Disturbance(type=event.type, part=event.part, stage=owner, detail=detail),)
