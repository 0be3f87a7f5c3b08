"""The simulated Panda as a :class:`execution.plant.Plant`: ``SimBTWorld`` for the leaves, perception for ω^t.

- Conditions read ω^t (the belief); static constraints come from the scene.
- Action leaves drive the skills of :data:`sim.skills.SKILLS` with the action's arguments (the domain's
  parameter order is the skills' argument order). ``retrieve_pose`` is perception re-estimation: its
  skill clears the camera's view and takes a fresh M2 estimate, which becomes the belief.
- A succeeded action adds its domain effects to ω^t; perception (thread B, :meth:`SimPlant.perceive`)
  then keeps ω^t honest with three update rules (see :mod:`execution.update_rules`).
- Between ticks :meth:`SimPlant.advance` runs the active skill's control loop (100 Hz, one IK step and
  the physics substeps behind it per period); with no skill active the arm holds its pose.

Ground truth (``sim.relations``) is used only by :meth:`SimPlant.holds`, to score a run.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Generator

from bt.model import ground, label, static_predicates
from bt.world import ActionStatus
from execution.perception_backends import OraclePerception, Perception, RuntimePerception
from execution.plant import Disturbance, Moment, Profile
from execution.update_rules import proprioception
from schemas import Action, Domain, Fact, MatchResult, Scene, WorldState
from sim.poses import se3
from sim.robot import Robot
from sim.skills import SKILLS, Skill, SkillState, SkillStatus
from sim.skills.retrieve_pose import clear_view, in_view
from sim.world import SimWorld

FREE_PHASES = frozenset({"idle", "approach", "observe"})
"""Skill phases in which the robot neither touches nor hides the part it acts on."""

RELEASING = ("insert", "engage", "place", "put_down")
"""Skills that carry a held part to a goal and let it go."""

Disturber = Callable[[Moment, "SimPlant"], tuple[Disturbance, ...]]
"""An external disturber: looks at the moment and the plant, may move parts, reports what it did."""

Recorder = Callable[[SimWorld], None]
"""Called after every control period (e.g. to grab video frames)."""


class SimBTWorld:
    """Implements :class:`bt.world.World` on the simulator: conditions read ω^t, actions drive skills."""

    def __init__(self, plant: SimPlant) -> None:
        self.plant = plant
        self.active: tuple[Action, Skill] | None = None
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
        cls = SKILLS.get(action.action)
        if cls is None:
            self.active = None
            self.plant.failures[action] = f"no skill for action {action.action!r}; skills: {sorted(SKILLS)}"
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


class SimPlant:
    """Simulator + robot + skills + perception + an optional disturber, for one run."""

    def __init__(
        self,
        domain: Domain,
        scene: Scene,
        *,
        seed: int = 0,
        perception: str = "runtime",
        update_state: bool = True,
        disturber: Disturber | None = None,
        world: SimWorld | None = None,
        profile: Profile | None = None,
        recorder: Recorder | None = None,
        match: MatchResult | None = None,
    ) -> None:
        self.domain = domain
        self.scene = scene
        self.sim = world if world is not None else SimWorld(scene)
        self.robot = Robot(self.sim)
        self.profile = profile if profile is not None else Profile()
        self._timed_physics()
        backends = {"runtime": RuntimePerception, "oracle": OraclePerception}
        if perception not in backends:
            from execution.errors import ExecutionError

            raise ExecutionError(f"unknown perception {perception!r}; valid: {sorted(backends)}")
        self.perception: Perception = backends[perception](self.sim, self.robot, scene, seed, self._phase_of, match)
        self.update_state = update_state
        self.disturber = disturber
        self.recorder = recorder
        self.facts: set[Fact] = set(scene.initial_state.facts)
        self.failures: dict[Action, str] = {}
        self.bt_world = SimBTWorld(self)
        self._t0 = self.sim.time
        self._clearing: Generator[None, None, bool] | None = None
        self._cleared_after = -1

    # -- Plant protocol ---------------------------------------------------------------------
    @property
    def world(self) -> SimBTWorld:
        """The World the BT leaves act on."""
        return self.bt_world

    def now(self) -> float:
        """Simulated seconds since the run started."""
        return self.sim.time - self._t0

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

    def advance(self, dt: float) -> None:
        """Run the active skill (or hold still) for ``dt`` seconds of control periods."""
        periods = max(1, math.ceil(dt / self.robot.dt - 1e-9))
        t0 = time.perf_counter()
        for _ in range(periods):
            bw = self.bt_world
            if bw.active is not None and (bw.last is None or bw.last.state is SkillState.RUNNING):
                bw.last = bw.active[1].step()
            elif self._clearing is not None:
                if next(self._clearing, True) is True:  # the motion returned (reached or gave up)
                    self._clearing = None
            else:
                self.robot.control_step(None)
            if self.recorder is not None:
                t1 = time.perf_counter()
                self.recorder(self.sim)
                self.profile.add("video", time.perf_counter() - t1)
        self.profile.add("control", time.perf_counter() - t0)

    def clear_view(self) -> bool:
        """Start (once after each action) or continue moving the tool to ``retrieve_pose``'s observation pose."""
        if self.bt_world.active is not None:
            return False
        if self._clearing is None and self._cleared_after != self.bt_world.starts and in_view(self.robot):
            self._clearing = clear_view(self.robot)
        self._cleared_after = self.bt_world.starts  # once per pause between skills: a failed move is not retried
        return self._clearing is not None

    def disturb(self, moment: Moment) -> tuple[Disturbance, ...]:
        """The external disturber's turn."""
        return self.disturber(moment, self) if self.disturber is not None else ()

    def holds(self, fact: Fact) -> bool:
        """Ground truth from geometry and finger contacts (scoring only)."""
        from sim.relations import relations

        return fact in relations(self.sim.model, self.sim.data, self.scene)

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

    def close(self) -> None:
        """Free the renderers."""
        self.perception.close()
        self.sim.close()

    def _timed_physics(self) -> None:
        step = self.sim.step_physics
        profile = self.profile

        def timed(n: int = 1) -> None:
            t0 = time.perf_counter()
            step(n)
            profile.add("physics", time.perf_counter() - t0)

        self.sim.step_physics = timed  # type: ignore[method-assign]
