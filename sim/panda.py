"""The simulated Panda as the skills drive it (:class:`skills.robot.SkillRobot`): mink IK motions at the
control rate, fingers that close physically and are checked by touch, welds for grasps and tool mounts.

A rack tool is coupled by clamping its handle with the Panda's own fingers, then a weld holds it; putting it
back is the reverse. Its station is where the pose source sees it (a tool station the robot knows).
"""

from __future__ import annotations

import math
from collections.abc import Generator
from dataclasses import dataclass
from typing import NoReturn

import mink
import numpy as np
from numpy.typing import NDArray

from schemas.scene import Scene
from sim.model import HANDLE_HALF, PALM_HALF, RACK_HEIGHT
from sim.motion import hold_still, move, reachable, set_fingers
from sim.parts import GripSpec
from sim.poses import PoseSource, top_down, wrap_half_turn, yaw_of
from sim.robot import HAND_HOME_YAW, PANDA_MAX_OPENING, Robot


@dataclass(frozen=True)
class MotionProfile:
    """How the Panda moves for one kind of motion."""

    speed: float
    tol: float = 0.0015
    settle_s: float = 1.0


PROFILES: dict[str, MotionProfile] = {
    "transit": MotionProfile(0.4),
    "descend": MotionProfile(0.12),
    "dock": MotionProfile(0.1),
    "lift": MotionProfile(0.25, tol=0.01),  # the lift only has to clear the neighbours: a centimetre short is as good
    "withdraw": MotionProfile(0.15),
    "align": MotionProfile(0.15),
    "lower": MotionProfile(0.05, settle_s=0.4),
    "back": MotionProfile(0.1),
    "retreat": MotionProfile(0.3, settle_s=0.2),
    "observe": MotionProfile(0.4, settle_s=0.2),
}
"""Motion kind (:data:`skills.robot.MotionKind`) → speed (m/s), position tolerance (m), settling time (s)."""


class Panda(Robot):
    """The simulated Panda with the motions, fingers and tool changes the skills need."""

    timeout_scale = 1.0
    pose_noise_m = 0.0
    """simulated perception is calibrated to the world: no snapping, no extra slack"""

    @property
    def scene(self) -> Scene:
        """The world's scene spec."""
        return self.world.scene

    def now(self) -> float:
        """Simulated seconds."""
        return self.world.time

    def begin(self) -> None:
        """The current joint state becomes the command."""
        self.sync()

    def stop(self) -> None:
        """Hold the arm where it is."""
        self.sync()

    def on_error(self, exc: Exception) -> NoReturn:
        """A simulator error is a bug, never a skill's failure."""
        raise exc

    def reachable(self, target: mink.SE3) -> bool:
        """Within the Panda's reach and above the table."""
        return reachable(target)

    def move(self, target: mink.SE3, kind: str) -> Generator[None, None, bool]:
        """A straight-line tcp motion with the profile of ``kind`` (:data:`PROFILES`)."""
        p = PROFILES[kind]
        return (yield from move(self, target, speed=p.speed, tol=p.tol, settle_s=p.settle_s))

    def wait(self, seconds: float) -> Generator[None, None, None]:
        """Keep the commanded pose for ``seconds``."""
        yield from hold_still(self, seconds)

    def open_fingers(self, width: float, *, wait: bool = True) -> Generator[None, None, None]:
        """Command the mounted tool's fingers; with ``wait``, until they stop."""
        if wait:
            yield from set_fingers(self, width)
        else:
            yield from set_fingers(self, width, min_s=0.0, max_s=0.0)

    def grasp(self, part: str, spec: GripSpec) -> Generator[None, None, tuple[bool, float]]:
        """Squeeze; holding when the fingers stopped at the part's width touching it, then weld it."""
        width = yield from set_fingers(self, 0.0, min_s=0.3)
        left, right = self._finger_bodies(self.mounted)
        holding = 0.8 * spec.width < width < spec.max_width + 0.002 and (
            self._touching(part, left) or self._touching(part, right)
        )
        if holding:
            self.attach_part(part)
        return holding, width

    def let_go(self) -> None:
        """Release the held part's weld."""
        self.detach_part()

    def finger_midline(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """From the finger bodies: measured, a grasped gear's centre lies within 0.3 mm of their midpoint along
        the closing axis, while the estimate from before the grasp can be 5 mm off there."""
        (left,), (right,) = self._finger_bodies(self.mounted)
        data = self.world.data
        a, b = np.array(data.body(left).xpos[:2]), np.array(data.body(right).xpos[:2])
        return 0.5 * (a + b), (a - b) / max(float(np.linalg.norm(a - b)), 1e-9)

    def refresh_view(self) -> None:
        """The simulated camera always sees the world as it is now."""

    # -- tool changes ---------------------------------------------------------------------------------
    def change_problem(self, old: str, new: str) -> str | None:
        """Every rack tool of the scene can be coupled."""
        return None

    def tool_station(self, tool: str, poses: PoseSource) -> mink.SE3 | None:
        """The hand clamping the handle of ``tool`` where it is seen; for the mounted tool, its tcp with the
        tool back in its rack (the rack's pose from the scene)."""
        if tool == self.mounted:
            obj = self.scene.object(tool)
            x, y, _ = obj.pose.position
            z = RACK_HEIGHT + 2 * PALM_HALF[2] + HANDLE_HALF[2]
            return self._handle_target((x, y, z + 0.001), obj.pose.yaw) @ (self.hand_tcp().inverse() @ self.tool_tcp())
        seen = poses.pose(tool)
        if seen is None:
            return None
        return self._handle_target((float(seen[0][0]), float(seen[0][1]), float(seen[0][2])), yaw_of(seen[1]))

    def to_station(self, tool: str) -> Generator[None, None, None]:
        """Open the hand before fetching a tool (its fingers clamp the handle)."""
        if tool != self.mounted:
            self.set_hand(PANDA_MAX_OPENING)
        yield from ()

    def couple(self, tool: str) -> Generator[None, None, str | None]:
        """Clamp the handle, check the hand closed on it, weld the tool to the hand."""
        width = yield from set_fingers(self, 0.0, min_s=0.3)
        left, right = self._finger_bodies(self.hand_tool)
        expected = 2 * HANDLE_HALF[1]
        if abs(width - expected) > 0.004 or not (self._touching(tool, left) or self._touching(tool, right)):
            yield from set_fingers(self, PANDA_MAX_OPENING)
            return f"the hand closed to {width:.3f} m, not on the {expected:.3f} m handle"
        self.mount(tool)
        self.set_gripper(self.max_opening())
        yield from hold_still(self, 0.05)
        return None

    def uncouple(self, tool: str) -> Generator[None, None, str | None]:
        """Unweld the tool in its rack and open the hand off its handle."""
        self.unmount()
        yield from set_fingers(self, PANDA_MAX_OPENING)
        yield from hold_still(self, 0.1)
        return None

    def from_station(self) -> Generator[None, None, None]:
        """Nothing: the Panda's IK moves freely from a station."""
        yield from ()

    # -- touch ------------------------------------------------------------------------------------------
    def _handle_target(self, pos: tuple[float, float, float], tool_yaw: float) -> mink.SE3:
        """Hand-tcp pose clamping the handle of a tool whose frame is at ``pos``, yawed ``tool_yaw``."""
        return top_down(pos, wrap_half_turn(tool_yaw + math.pi, HAND_HOME_YAW))

    def _finger_bodies(self, tool: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """The bodies of a tool's two fingers (left, right)."""
        if tool == self.hand_tool:
            return ("left_finger",), ("right_finger",)
        return (f"{tool}_left_finger",), (f"{tool}_right_finger",)

    def _touching(self, body_a: str, bodies_b: tuple[str, ...]) -> bool:
        """Whether any geom of a body in ``bodies_b`` touches ``body_a`` (the fingers' touch sense)."""
        m, d = self.world.model, self.world.data
        a = m.body(body_a).id
        bs = {m.body(b).id for b in bodies_b}
        for c in d.contact[: d.ncon]:
            b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
            if (b1 == a and b2 in bs) or (b2 == a and b1 in bs):
                return True
        return False
