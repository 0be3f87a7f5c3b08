"""An FR3 over the Franka network protocol as a :class:`execution.plant.Plant`: the same BT, real time.

The leaves and ω^t's upkeep are :class:`execution.skill_plant.SkillPlant`'s, the skills
:data:`skills.SKILLS` on the cell. Time is the wall clock: :meth:`FrankaPlant.advance` polls
the running skill every :data:`POLL_S` until the tick period has passed, while franky moves the arm.

Perception runs the runtime (M1 masks and tracker, M2 poses, the three rules) on frames of the cell's
camera. On franky-sim the camera is rendered from a mirror of the simulator's own world
(:class:`sim.mirror.MirrorWorld`, synced before every look), placed like the D435i of the MuJoCo plant —
with M1's masks from its depth alone (``m1="depth"``, as on hardware, where it is the only choice) or from
its rendered segmentation;
the same mirror lets the study's disturber push parts inside the simulator and scores a run by the
simulator's geometry. On hardware there is no mirror: the camera is a RealSense
(:class:`perception.realsense.RealSenseCamera`), disturbances come from people, and a run is scored by
what perception believes.
"""

from __future__ import annotations

import time
from collections.abc import Generator

from execution.errors import ExecutionError
from execution.franka.arm import RobotFault
from execution.franka.cell import FrankaCell
from execution.perception_backends import Perception, RuntimePerception
from execution.plant import Moment, Profile
from execution.skill_plant import Disturber, SkillPlant
from perception.camera import CameraSource, DepthOnly, RenderedCamera
from schemas import Domain, Fact, MatchResult, Scene
from schemas.execution import DEFAULT_M1, M1
from sim.errors import SimError
from sim.mirror import MirrorWorld
from sim.poses import PoseTuple
from sim.relations import geometric_relations
from skills import SKILLS
from skills.retrieve_pose import clear_view, in_view

POLL_S = 0.01
"""Wall seconds between two polls of the running skill (franky's motion runs on its own 1 kHz loop)."""


class FrankaPlant(SkillPlant):
    """An FR3 cell: franky for the arm, the runtime perception on the cell's camera, an optional disturber."""

    def __init__(
        self,
        domain: Domain,
        scene: Scene,
        cell: FrankaCell,
        mirror: MirrorWorld | None,
        *,
        camera: CameraSource | None = None,
        m1: M1 = DEFAULT_M1,
        seed: int = 0,
        update_state: bool = True,
        disturber: Disturber | None = None,
        profile: Profile | None = None,
        match: MatchResult | None = None,
    ) -> None:
        """``mirror``: franky-sim's world (None on hardware, where ``camera`` must be given); ``m1``: M1's masks
        from depth, or from the mirror's rendered segmentation (the ablation; franky-sim only)."""
        if mirror is None and camera is None:
            raise ExecutionError("an FR3 cell without the simulator's mirror needs a camera source (a RealSense)")
        if m1 == "segmentation" and mirror is None:
            raise ExecutionError("M1 'segmentation' reads a simulator's segmentation: a real cell has only --m1 depth")
        self.mirror = mirror
        self.cell = cell
        self._seed, self._match = seed, match
        self._camera, self._m1 = camera, m1
        if mirror is not None:
            cell.sync = mirror.sync
        super().__init__(domain, scene, cell, SKILLS, update_state=update_state, disturber=disturber,
                         profile=profile)  # fmt: skip
        self._t0 = time.monotonic()
        self._clearing: Generator[None, None, bool] | None = None
        self._cleared_after = -1

    def _make_perception(self) -> Perception:
        camera = self._camera
        if self.mirror is not None and self._m1 == "depth":
            # the mirror's own model: coupling the wide gripper switches geoms in it, which a render copy would miss
            camera = DepthOnly(
                RenderedCamera(self.mirror, self.mirror.model, "realsense", 320, 240, segmentation=False)
            )
        return RuntimePerception(
            self.mirror, self.cell, self.scene, self._seed, self._phase_of, self._match, coarse_robot=False,
            camera=camera, m1=self._m1,
        )  # fmt: skip

    def view(self) -> MirrorWorld | None:
        """The simulator's world, mirrored (the disturber pushes parts through it); None on hardware."""
        if self.mirror is None:
            return None
        self.mirror.sync()
        return self.mirror

    # -- Plant protocol ---------------------------------------------------------------------
    def now(self) -> float:
        """Wall seconds since the run started: the robot's time."""
        return time.monotonic() - self._t0

    def perceive(self, moment: Moment) -> None:
        """A fresh look at the cell, then the update rules."""
        t0 = time.perf_counter()
        self.cell.sync()
        self.profile.add("mirror", time.perf_counter() - t0)
        super().perceive(moment)

    def advance(self, dt: float) -> None:
        """Let ``dt`` wall seconds pass, polling the running skill (or the move out of view)."""
        end = time.monotonic() + dt
        t0 = time.perf_counter()
        while True:
            bw = self.bt_world
            if bw.active is not None and (bw.last is None or not bw.last.done):
                bw.last = bw.active[1].step()
            elif self._clearing is not None and self._step_clearing():
                self._clearing = None
            left = end - time.monotonic()
            if left <= 0:
                break
            time.sleep(min(POLL_S, left))
        self.profile.add("control", time.perf_counter() - t0)

    def _step_clearing(self) -> bool:
        """One step of the move out of the camera's view; True once it is over. A refused move (franky's motion
        planner can refuse one on a loaded host) ends it where the arm is: the look goes ahead, and the next
        action's clearing tries again, as a skill's refused motion is a failure to retry, not the run's end."""
        assert self._clearing is not None
        try:
            return next(self._clearing, True) is True
        except RobotFault as exc:
            if exc.kind != "unreachable":
                raise
            self.cell.arm.stop()
            return True

    def clear_view(self) -> bool:
        """Start (once after each action) or continue moving the hand out of the camera's view."""
        if self.bt_world.active is not None:
            return False
        if self._clearing is None and self._cleared_after != self.bt_world.starts and in_view(self.cell):
            self._clearing = clear_view(self.cell)
        self._cleared_after = self.bt_world.starts
        return self._clearing is not None

    def holds(self, fact: Fact) -> bool:
        """Ground truth for scoring: relations between objects from the simulator's geometry; what the hand
        holds from the hand (the FR3 has no tcp sites for :func:`sim.relations.hold_relations`)."""
        if fact.predicate == "hold":
            robot, tool = self.scene.robot, self.cell.mounted
            return fact.args in ((robot, tool), (tool, self.cell.held))
        if self.mirror is None:
            return fact in self.facts  # hardware has no ground truth: what perception believes
        self.mirror.sync()
        return fact in geometric_relations(self.scene, self._true_pose)

    def _true_pose(self, name: str) -> PoseTuple | None:
        assert self.mirror is not None
        try:
            return self.mirror.body_pose(name)
        except SimError:
            return None

    def close(self) -> None:
        """Stop the arm, free the renderer, close the control connection."""
        self.cell.arm.close()
        self.perception.close()
        if self.mirror is not None:
            self.mirror.close()
