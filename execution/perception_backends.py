"""Perception for the executor: thread B's ω^t update, the skills' pose source, and ``retrieve_pose``.

Two backends with one interface (:class:`Perception`):

- :class:`RuntimePerception` (the default): ``perception.runtime.PerceptionRuntime`` — M1 masks and
  tracker, M2 poses from depth, ``update_state`` with the paper's three rules — on frames rendered
  from the RGB-D camera (320×240, one render per tick at the tick rate). M1's masks come from the depth
  image (``m1="depth"``) or from the rendered segmentation (``schemas.execution.DEFAULT_M1`` says which by default).
- :class:`OraclePerception`: noisy true poses and the simplified rules of :mod:`execution.update_rules`;
  no rendering, for quick checks of the executor itself.

Tools and fixed fixtures are known a priori (the cell's calibration); a part the robot holds is
estimated live, so the skills can check an alignment while carrying it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol

import numpy as np

from execution.estimates import DEFAULT_NOISE, BeliefPoses, Noise, NoisyObserver, RetrieveSource
from execution.hand import HandState
from execution.update_rules import track
from perception.camera import CameraSource
from schemas import Action, Fact, MatchResult, Scene, WorldState
from schemas.execution import DEFAULT_M1, M1
from sim.poses import PoseSource, PoseTuple
from sim.robot import Robot
from sim.view import WorldView
from sim.world import SimWorld

OCCLUDED_PHASES = frozenset({"descend", "grasp"})
"""Phases of a pick-up in which the tool hides the part it is about to grasp from the camera."""

IN_HAND_LOOKS = 5
"""Observations averaged when the oracle re-measures a part in the hand."""


PhaseOf = Callable[[str], str]
"""The phase of the running skill if it acts on the named object, else ``""``."""


class Perception(Protocol):
    """What the plant needs from perception."""

    @property
    def poses(self) -> PoseSource:
        """Pose source for the skills (estimates; ``None`` when unknown)."""
        ...

    @property
    def retrieve(self) -> PoseSource:
        """Pose source for ``retrieve_pose``: a fresh estimate that becomes the belief."""
        ...

    def update(self, state: WorldState, running: Action | None, moving: frozenset[str]) -> WorldState:
        """ω^t from ω^{t−1} and a new observation (``moving``: parts the robot itself carries now)."""
        ...

    def seeding(self) -> str:
        """Where the part tracks started from (the approved match or the scene spec), for the trace."""
        ...

    def forget(self, name: str) -> None:
        """The pose of ``name`` is no longer trusted (a failed grasp touched it)."""
        ...

    def in_hand(self, name: str) -> PoseTuple | None:
        """A fresh estimate of the held part ``name`` (to re-measure the grasp after a misaligned insertion)."""
        ...

    def action_ended(self) -> None:
        """The running skill ended (success, failure or halt)."""
        ...

    def close(self) -> None:
        """Free renderers."""
        ...


def _yaw_quat(yaw: float) -> np.ndarray:
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def held_pose(robot: HandState) -> PoseTuple | None:
    """The held part's pose from the robot's kinematics: tool tcp ∘ the grasp offset measured at grasp time."""
    if robot.held is None or robot.grasp_offset is None:
        return None
    from sim.poses import as_tuple

    return as_tuple(robot.tool_tcp() @ robot.grasp_offset)


class _RuntimePoses:
    """Parts from the runtime's estimates; a held part from kinematics (the palm of a tool hides it from the
    camera); a part just released stays where the robot put it until the releasing skill ends (its check
    is then optimistic; ``update_state``'s relation validity judges the result from the next frames)."""

    def __init__(self, owner: RuntimePerception) -> None:
        self.owner = owner
        self.released: dict[str, PoseTuple] = {}
        self.last: dict[str, PoseTuple] = {}

    def pose(self, name: str) -> PoseTuple | None:
        o = self.owner
        kind = o.kinds.get(name)
        if kind == "tool":
            return o.tool_pose(name)
        if name == o.robot.held:
            pose = held_pose(o.robot)
            if pose is not None:
                self.released[name] = pose
                return pose
        if name in self.released:  # until the releasing skill has retreated: the fingers and palm hide it
            return self.released[name]
        if o.phase(name) in OCCLUDED_PHASES and name in self.last:
            return self.last[name]  # the tool is over the part now: keep the estimate from before the descent
        result: PoseTuple | None = o.runtime.pose(name)
        if result is not None:
            self.last[name] = result
        return result


class _RuntimeRetrieve:
    def __init__(self, owner: RuntimePerception) -> None:
        self.owner = owner

    def pose(self, name: str) -> PoseTuple | None:
        if self.owner.kinds.get(name) == "tool":
            return self.owner.tool_pose(name)
        self.owner.runtime.observe()  # a fresh frame for the re-estimation
        pose = self.owner.runtime.retrieve_pose(name)
        return None if pose is None else (np.asarray(pose.position, float), _yaw_quat(pose.yaw))


class RuntimePerception:
    """The perception runtime on the plant's camera (seeded per trial)."""

    def __init__(
        self,
        world: WorldView | None,
        robot: HandState,
        scene: Scene,
        seed: int = 0,
        phase: PhaseOf = lambda name: "",
        match: MatchResult | None = None,
        *,
        coarse_robot: bool = True,
        camera: CameraSource | None = None,
        m1: M1 = DEFAULT_M1,
    ) -> None:
        """``coarse_robot=False`` renders the world's own model (its geoms may change while it runs);
        ``camera``: another frame source than the world's rendered camera (``world`` None: a real cell);
        ``m1``: M1's masks from depth or from the rendered segmentation (default: ``DEFAULT_M1``)."""
        from perception.runtime import PerceptionConfig, PerceptionRuntime

        self.phase = phase
        self.world = world
        self.robot = robot
        self.kinds = {o.id: o.kind for o in scene.objects}
        config = PerceptionConfig(seed=seed, coarse_robot=coarse_robot, m1=m1)
        self.runtime = PerceptionRuntime(world, scene, match, config=config, camera=camera)
        self._poses = _RuntimePoses(self)
        self._retrieve = _RuntimeRetrieve(self)

    @property
    def poses(self) -> PoseSource:
        """Skills' pose source."""
        return self._poses

    def tool_pose(self, name: str) -> PoseTuple | None:
        """A tool's pose: the tool station is calibrated (the simulated world's body; none without a world)."""
        return self.world.body_pose(name) if self.world is not None else None

    def seeding(self) -> str:
        """Which mask each part's track started from, and where (for the trace)."""
        source = self.runtime.approved
        origin = f"match by {source.matcher}, round {source.round}" if source else "the scene spec's initial poses"
        pairs = ", ".join(
            f"{p.name}←mask {p.mask}" + (f" at ({p.position[0]:.3f}, {p.position[1]:.3f})" if p.position else "")
            for p in self.runtime.match.pairs
        )
        return f"tracker seeded from {origin}: {pairs}"

    @property
    def retrieve(self) -> PoseSource:
        """``retrieve_pose``'s pose source."""
        return self._retrieve

    def update(self, state: WorldState, running: Action | None, moving: frozenset[str]) -> WorldState:
        """One frame through M1, M2 and ``update_state``."""
        result: WorldState = self.runtime.update_state(state, running, moving=moving)
        return result

    def forget(self, name: str) -> None:
        """The runtime re-anchors on the next ``retrieve_pose``; nothing to drop here."""

    def action_ended(self) -> None:
        """Released parts are the camera's again."""
        self._poses.released.clear()

    def in_hand(self, name: str) -> PoseTuple | None:
        """M2 on a fresh frame, when the part is visible enough to trust it."""
        est = self.runtime.estimate(name)
        return None if est is None else (est.position.copy(), est.quat())

    def close(self) -> None:
        """Free the renderer."""
        self.runtime.close()


class OraclePerception:
    """Noisy true poses (:data:`execution.estimates.DEFAULT_NOISE`) and :func:`execution.update_rules.track`."""

    def __init__(
        self,
        world: SimWorld,
        robot: Robot,
        scene: Scene,
        seed: int = 0,
        phase: PhaseOf = lambda name: "",
        match: MatchResult | None = None,
        noise: Noise = DEFAULT_NOISE,
    ) -> None:
        # the oracle reads the simulator's true poses: it needs no match to know which part is which
        self.robot = robot
        self.scene = scene
        self.belief = BeliefPoses(world, NoisyObserver(world, noise, seed), lambda: robot.held)
        self._retrieve = RetrieveSource(self.belief)

    @property
    def poses(self) -> PoseSource:
        """Skills' pose source."""
        return self.belief

    def seeding(self) -> str:
        """The oracle tracks by the simulator's identities."""
        return "oracle perception: parts known by the simulator's identities (no match used)"

    @property
    def retrieve(self) -> PoseSource:
        """``retrieve_pose``'s pose source."""
        return self._retrieve

    def update(self, state: WorldState, running: Action | None, moving: frozenset[str]) -> WorldState:
        """Track the estimated parts and apply the simplified rules."""
        facts: set[Fact] = track(set(state.facts), self.belief, self.robot)
        return WorldState(facts=tuple(facts))

    def forget(self, name: str) -> None:
        """Drop the estimate."""
        self.belief.forget(name)

    def action_ended(self) -> None:
        """Nothing to do: the oracle sees through the fingers."""

    def in_hand(self, name: str) -> PoseTuple | None:
        """The mean of a few observations (the part is still in the hand, a few looks cost nothing)."""
        seen = [p for p in (self.belief.observer.observe(name) for _ in range(IN_HAND_LOOKS)) if p is not None]
        if not seen:
            return None
        return np.mean([p[0] for p in seen], axis=0), seen[-1][1]

    def close(self) -> None:
        """Nothing rendered."""
