"""The simulated Panda as a :class:`execution.plant.Plant`: MuJoCo physics, mink IK skills, rendered perception.

- The leaves and ω^t's upkeep are :class:`execution.skill_plant.SkillPlant`'s; the skills are
  :data:`skills.SKILLS`. ``retrieve_pose`` is perception re-estimation: its skill clears the camera's
  view and takes a fresh M2 estimate, which becomes the belief.
- Between ticks :meth:`SimPlant.advance` runs the active skill's control loop (100 Hz, one IK step and
  the physics substeps behind it per period); with no skill active the arm holds its pose.

Ground truth (``sim.relations``) is used only by :meth:`SimPlant.holds`, to score a run.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Generator

from execution.errors import ExecutionError
from execution.perception_backends import OraclePerception, Perception, RuntimePerception
from execution.plant import Profile
from execution.skill_plant import Disturber, SkillPlant
from schemas import Domain, Fact, MatchResult, Scene
from schemas.execution import DEFAULT_M1, M1
from sim.panda import Panda
from sim.world import SimWorld
from skills import SKILLS, SkillState
from skills.retrieve_pose import clear_view, in_view

Recorder = Callable[[SimWorld], None]
"""Called after every control period (e.g. to grab video frames)."""

PERCEPTIONS = {"runtime": RuntimePerception, "oracle": OraclePerception}


class SimPlant(SkillPlant):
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
        m1: M1 = DEFAULT_M1,
    ) -> None:
        """``perception``: the runtime (rendered frames) or the oracle; ``m1``: the runtime's M1 masks from
        depth or from the rendered segmentation (default: ``schemas.execution.DEFAULT_M1``)."""
        if perception not in PERCEPTIONS:
            raise ExecutionError(f"unknown perception {perception!r}; valid: {sorted(PERCEPTIONS)}")
        self.sim = world if world is not None else SimWorld(scene)
        self._backend, self._seed, self._match, self._m1 = perception, seed, match, m1
        self.sim_robot = Panda(self.sim)
        super().__init__(
            domain, scene, self.sim_robot, SKILLS, update_state=update_state, disturber=disturber, profile=profile
        )
        self._timed_physics()
        self.recorder = recorder
        self._t0 = self.sim.time
        self._clearing: Generator[None, None, bool] | None = None
        self._cleared_after = -1

    def view(self) -> SimWorld:
        """The simulated world (the disturber moves its parts)."""
        return self.sim

    def _make_perception(self) -> Perception:
        if self._backend == "oracle":
            return OraclePerception(self.sim, self.sim_robot, self.scene, self._seed, self._phase_of, self._match)
        return RuntimePerception(
            self.sim, self.sim_robot, self.scene, self._seed, self._phase_of, self._match, m1=self._m1
        )

    # -- Plant protocol ---------------------------------------------------------------------
    def now(self) -> float:
        """Simulated seconds since the run started."""
        return self.sim.time - self._t0

    def advance(self, dt: float) -> None:
        """Run the active skill (or hold still) for ``dt`` seconds of control periods."""
        periods = max(1, math.ceil(dt / self.sim_robot.dt - 1e-9))
        t0 = time.perf_counter()
        for _ in range(periods):
            bw = self.bt_world
            if bw.active is not None and (bw.last is None or bw.last.state is SkillState.RUNNING):
                bw.last = bw.active[1].step()
            elif self._clearing is not None:
                if next(self._clearing, True) is True:  # the motion returned (reached or gave up)
                    self._clearing = None
            else:
                self.sim_robot.control_step(None)
            if self.recorder is not None:
                t1 = time.perf_counter()
                self.recorder(self.sim)
                self.profile.add("video", time.perf_counter() - t1)
        self.profile.add("control", time.perf_counter() - t0)

    def clear_view(self) -> bool:
        """Start (once after each action) or continue moving the tool to ``retrieve_pose``'s observation pose."""
        if self.bt_world.active is not None:
            return False
        if self._clearing is None and self._cleared_after != self.bt_world.starts and in_view(self.sim_robot):
            self._clearing = clear_view(self.sim_robot)
        self._cleared_after = self.bt_world.starts  # once per pause between skills: a failed move is not retried
        return self._clearing is not None

    def holds(self, fact: Fact) -> bool:
        """Ground truth from geometry and finger contacts (scoring only)."""
        from sim.relations import relations

        return fact in relations(self.sim.model, self.sim.data, self.scene)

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
