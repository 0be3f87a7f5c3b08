"""What a plant that drives skills shares, whatever moves the arm: the BT leaves and ω^t's upkeep.

:class:`SkillBTWorld` implements :class:`bt.world.World`: conditions read ω^t (the belief; static
constraints from the scene), action leaves start, step and halt the skills of the plant's registry with
the action's arguments (the domain's parameter order is the skills' argument order). A succeeded action
adds its domain effects to ω^t; perception (thread B, :meth:`SkillPlant.perceive`) keeps ω^t honest with
the three update rules. :class:`execution.sim_plant.SimPlant` (MuJoCo, mink IK) and
:class:`execution.franka.plant.FrankaPlant` (an FR3 over franky) differ only in how time passes and what
the skills move.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Protocol

from bt.model import ground, label, static_predicates
from bt.world import ActionStatus
from execution.plant import Disturbance, Moment, Profile
from execution.update_rules import proprioception
from schemas import Action, Domain, Fact, Scene, WorldState
from sim.poses import PoseTuple, se3
from skills import SkillRobot, SkillState, SkillStatus

if TYPE_CHECKING:
    from execution.perception_backends import Perception
    from sim.view import WorldView

FREE_PHASES = frozenset({"idle", "approach", "observe"})
"""Skill phases in which the robot neither touches nor hides the part it acts on."""

RELEASING = ("insert", "engage", "place", "put_down")
"""Skills that carry a held part to a goal and let it go."""


class SkillLike(Protocol):
    """What the BT leaves need of a skill: ``start()``, ``step() -> SkillStatus``, ``halt()``, never blocking."""

    phase: str
    result: PoseTuple | None

    def start(self) -> None: ...

    def step(self) -> SkillStatus: ...

    def halt(self) -> None: ...


SkillFactory = Callable[..., SkillLike]
"""``factory(robot, pose_source, *action_arguments)`` → a skill."""

Disturber = Callable[[Moment, "SkillPlant"], tuple[Disturbance, ...]]
"""An external disturber: looks at the moment and the plant, may move parts, reports what it did."""


class SkillBTWorld:
    """Implements :class:`bt.world.World` on a skill plant: conditions read ω^t, actions drive skills."""

    def __init__(self, plant: SkillPlant) -> None:
        self.plant = plant
        self.active: tuple[Action, SkillLike] | None = None
        self.last: SkillStatus | None = None
        """the active skill's status after its latest control period"""
        self.starts = 0
        """skills started so far"""
        self._static = static_predicates(plant.domain)
        self._constraints = frozenset(plant.scene.constraints)

    def evaluate(self, fact: Fact) -> bool:
        """Static constraints from the scene, everything else from ω^t."""
        if fact.predicate in self._static:
            return fact in self._constraints
        return fact in self.plant.facts

    def start(self, action: Action) -> None:
        """Construct and start the action's skill (the previous one, if any, is halted)."""
        if self.active is not None:
            self.halt(self.active[0])
        skills = self.plant.skills
        cls = skills.get(action.action)
        if cls is None:
            self.active = None
            self.plant.failures[action] = f"no skill for action {action.action!r}; skills: {sorted(skills)}"
            return
        perception = self.plant.perception
        source = perception.retrieve if action.action == "retrieve_pose" else perception.poses
        skill = cls(self.plant.robot, source, *action.args)
        skill.start()
        self.starts += 1
        self.active = (action, skill)
        self.last = None
        self.plant.failures.pop(action, None)

    def step(self, action: Action) -> ActionStatus:
        """The skill's status; on SUCCESS the action's domain effects enter ω^t."""
        if action in self.plant.failures:
            return ActionStatus.failure(self.plant.failures.pop(action))
        if self.active is None or self.active[0] != action:
            return ActionStatus.failure(f"{label(action)} is not running")
        status = self.last
        if status is None or status.state is SkillState.RUNNING:
            return ActionStatus.RUNNING
        self.active = None
        self.plant.perception.action_ended()
        if status.state is SkillState.SUCCESS:
            self.plant.apply_effects(action)
            return ActionStatus.SUCCESS
        self.plant.after_failure(action)
        return ActionStatus.failure(f"{status.reason}: {status.detail}" if status.detail else str(status.reason))

    def halt(self, action: Action) -> None:
        """Stop the skill where the robot is (a grasp is kept)."""
        if self.active is not None and self.active[0] == action:
            self.active[1].halt()
            self.active = None
            self.plant.perception.action_ended()


class SkillPlant:
    """ω^t, the leaves' world and the disturber's turn; subclasses say how time passes and what is true."""

    def __init__(
        self,
        domain: Domain,
        scene: Scene,
        robot: SkillRobot,
        skills: Mapping[str, SkillFactory],
        *,
        update_state: bool,
        disturber: Disturber | None,
        profile: Profile | None,
    ) -> None:
        self.domain = domain
        self.scene = scene
        self.robot = robot
        self.skills = skills
        self.profile = profile if profile is not None else Profile()
        self.update_state = update_state
        self.disturber = disturber
        self.facts: set[Fact] = set(scene.initial_state.facts)
        self.failures: dict[Action, str] = {}
        self.perception: Perception = self._make_perception()
        self.bt_world = SkillBTWorld(self)

    def _make_perception(self) -> Perception:
        raise NotImplementedError

    def view(self) -> WorldView | None:
        """The cell as a simulated world a disturber may push (None on real hardware)."""
        return None

    @property
    def world(self) -> SkillBTWorld:
        """The World the BT leaves act on."""
        return self.bt_world

    def belief(self) -> WorldState:
        """ω^t as a value."""
        return WorldState(facts=tuple(self.facts))

    def perceive(self, moment: Moment) -> None:
        """Thread B: one observation through the update rules; between actions the gripper's facts follow
        proprioception. In the ablation the camera still tracks the parts (the skills need their poses),
        but ω^t is not revised: it changes only by the effects of succeeded actions."""
        t0 = time.perf_counter()
        moving = self._moving()
        state = self.perception.update(self.belief(), moment.running, moving)
        if self.update_state:
            self.facts = set(state.facts)
            if moment.running is None:
                proprioception(self.facts, self.robot, self.scene)
        self.profile.add("perception", time.perf_counter() - t0)

    def disturb(self, moment: Moment) -> tuple[Disturbance, ...]:
        """The external disturber's turn."""
        return self.disturber(moment, self) if self.disturber is not None else ()

    # -- belief maintenance -----------------------------------------------------------------
    def apply_effects(self, action: Action) -> None:
        """A succeeded action's add/delete effects enter ω^t (perception revises them later)."""
        model = ground(action, self.domain)
        self.facts.difference_update(model.delete)
        self.facts.update(model.add)
        for fact in model.delete:
            if fact.predicate == "pose_is_known":
                self.perception.forget(fact.args[0])

    def after_failure(self, action: Action) -> None:
        """A failed manipulation leaves the part's pose in doubt: forget it, so a replan re-estimates it; a
        part still in the hand after a misaligned insertion has its grasp re-measured."""
        held = self.robot.held
        if held is not None and action.action in RELEASING and held in action.args:
            seen = self.perception.in_hand(held)
            if seen is not None:
                self.robot.grasp_offset = self.robot.tool_tcp().inverse() @ se3(*seen)
        params = [p.name for p in self.domain.action(action.action).params]
        for name, arg in zip(params, action.args, strict=False):
            if name == "part" and arg != self.robot.held:
                self.perception.forget(arg)
                self.facts.discard(Fact(predicate="pose_is_known", args=(arg,)))

    def _moving(self) -> frozenset[str]:
        """Parts the robot itself moves or hides now: the held part, and the running skill's part once the
        tool is over it (descending, grasping, lifting, releasing, retreating) — not during the approach,
        when a part that moves was moved by someone else."""
        out = {self.robot.held} if self.robot.held else set()
        active = self.bt_world.active
        if active is not None and active[1].phase not in FREE_PHASES:
            action = active[0]
            params = [p.name for p in self.domain.action(action.action).params]
            out |= {a for n, a in zip(params, action.args, strict=False) if n == "part"}
        return frozenset(out)

    def _phase_of(self, name: str) -> str:
        active = self.bt_world.active if hasattr(self, "bt_world") else None
        return active[1].phase if active is not None and name in active[0].args else ""
