"""The FR3 cell as the skills see it (:class:`skills.robot.SkillRobot`): the arm, what the hand carries, the
tool changer, the scene.

:class:`FrankaCell` holds the robot's proprioception (the mounted tool and the held part, with the grasp offset
measured at grasp time) and the tcp of the mounted tool, computed from franky's end-effector pose. The
scene's hand tool is the FR3 hand itself; its rack tool is the blade pair of :mod:`sim.franky_tool`, whose
tcp lies :data:`sim.franky_tool.TCP_BELOW_EE` lower and which the hand couples at its rack. Motions are
franky Cartesian motions (slow when they end in contact), grasps are force grasps whose acceptance band is
the part's width, a tool change transits through the home joint configuration. A refused motion or a reflex
is the skill's failure; a lost connection ends the run (:class:`execution.franka.arm.RobotFault`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Generator
from dataclasses import dataclass, field

import mink
import numpy as np
from numpy.typing import NDArray

from execution.franka.arm import HAND_MAX_OPENING, HOME_Q, FrankaArm, RobotFault, check_reachable, closing_axis
from execution.franka.motion import SETTLE_S, dwell, hand_idle, move, move_joints, open_to, squeeze, tcp_yaw
from schemas.scene import Scene
from sim.errors import SimError
from sim.franky_tool import BLADE_OFFSET, MOUNT_WIDTH, TCP_BELOW_EE, blade_tool, mount_ee
from sim.parts import GripSpec
from sim.poses import PoseSource, top_down
from skills.base import SkillStatus, failure

Coupler = Callable[[bool], None]
"""Locks (True) or releases (False) the tool changer; raises when it cannot."""

HAND_TIP_BELOW_TCP, BLADE_TIP_BELOW_TCP = 0.008, 0.009
"""How far the fingertips (FR3 pads, or the blades) reach below the tool's tcp (m)."""
GRASP_FORCE = 70.0
"""Newtons the hand squeezes with: the Franka Hand's continuous force. A friction grasp of a 0.6 kg steel gear by
its narrow top layer pivots and slips in the fingers when held loosely (seen on franky-sim while its hand servo
squeezed only ~20 N whatever was asked: :mod:`sim.franky_hand`)."""
MOTIONS: dict[str, tuple[bool, float]] = {
    "transit": (False, 0.0),
    "descend": (True, SETTLE_S),
    "dock": (True, SETTLE_S),
    "lift": (False, 0.0),
    "withdraw": (False, 0.0),
    "align": (True, SETTLE_S),
    "lower": (True, 2 * SETTLE_S),
    "back": (True, 0.0),
    "retreat": (False, 0.0),
    "observe": (False, 0.0),
}
"""Motion kind (:data:`skills.robot.MotionKind`) → (slow, dwell after it in s): slow where it ends in contact,
a dwell where the arm's tracking must catch up with its trajectory before the next check."""


@dataclass
class FrankaCell:
    """The arm and the robot's knowledge of its own hand."""

    arm: FrankaArm
    scene: Scene
    coupler: Coupler | None = None
    """the tool changer's output (the simulator's control channel); None: no changer in this cell"""
    sync: Callable[[], None] = lambda: None
    """brings the camera's view up to date before a fresh look (the mirrored simulator; no-op on hardware)"""
    mounted: str = ""
    """the tool in use; empty: the scene's hand tool (set at construction)"""
    held: str | None = None
    grasp_offset: mink.SE3 | None = None
    hand_tool: str = field(init=False, default="")
    """the scene's ``mount: hand`` tool: the FR3's own fingers"""
    blade_tool: str | None = field(init=False, default=None)
    """the scene's rack tool this cell models as blades (:func:`sim.franky_tool.blade_tool`)"""
    timeout_scale: float = field(init=False, default=2.25)
    """wall seconds on the FR3 per simulated second of the skills' timeouts: its motions are slower"""
    pose_noise_m: float = field(init=False, default=0.008)
    """the camera's depth noise at the table (m)"""

    def __post_init__(self) -> None:
        hand = self.scene.hand_tool()
        if hand is None:
            raise ValueError(f"scene {self.scene.name!r} has no tool with mount: hand (the FR3's own fingers)")
        self.hand_tool = hand
        self.blade_tool = blade_tool(self.scene)
        if not self.mounted:
            self.mounted = hand

    def tcp_below_ee(self, tool: str | None = None) -> float:
        """How far below franky's end-effector frame the tool's tcp lies (m)."""
        return TCP_BELOW_EE if (tool or self.mounted) == self.blade_tool else 0.0

    def tool_extra(self, tool: str | None = None) -> float:
        """What the tool adds to the hand's opening (m): the blades' offsets."""
        return 2 * BLADE_OFFSET if (tool or self.mounted) == self.blade_tool else 0.0

    def max_opening(self) -> float:
        """The mounted tool's largest opening (m)."""
        return HAND_MAX_OPENING + self.tool_extra()

    def gripper_width(self) -> float:
        """The mounted tool's opening now (m)."""
        return self.arm.width() + self.tool_extra()

    def tool_tcp(self) -> mink.SE3:
        """The mounted tool's tcp in the world frame (the hand points down: the tcp is straight below)."""
        pos, quat = self.arm.ee_pose()
        pos = pos - np.array([0.0, 0.0, self.tcp_below_ee()])
        return mink.SE3.from_rotation_and_translation(mink.SO3(quat), pos)

    # -- the skills' robot -----------------------------------------------------------------------------
    def now(self) -> float:
        """Wall seconds: the robot's time."""
        return time.monotonic()

    def begin(self) -> None:
        """franky commands from the arm's own state: nothing to take over."""

    def stop(self) -> None:
        """Stop the arm where it is; a grasp is kept."""
        self.arm.stop()

    def on_error(self, exc: Exception) -> SkillStatus:
        """A refused motion or a reflex is the skill's failure (franky recovers from a reflex first); a lost
        connection is not, and ends the run."""
        if not isinstance(exc, RobotFault) or exc.kind == "communication":
            raise exc
        self.stop()
        recovered = self.arm.recover() if exc.kind == "reflex" else True
        return failure("unreachable", f"{exc}" + ("" if recovered else " (automatic error recovery failed)"))

    def home_yaw(self) -> float:
        """The wrist's easy yaw: the hand's fingers close along world y."""
        return 0.0

    def finger_tip_below_tcp(self) -> float:
        """How far the mounted tool's fingertips reach below its tcp (m)."""
        return HAND_TIP_BELOW_TCP if self.mounted == self.hand_tool else BLADE_TIP_BELOW_TCP

    def reachable(self, target: mink.SE3) -> bool:
        """Within the FR3's workspace (:func:`execution.franka.arm.check_reachable`)."""
        return check_reachable(target.translation() + np.array([0.0, 0.0, self.tcp_below_ee()])) is None

    def move(self, target: mink.SE3, kind: str) -> Generator[None, None, bool]:
        """A franky Cartesian motion of the tool tcp; a refused one raises (the skill's failure)."""
        slow, settle = MOTIONS[kind]
        x, y, z = (float(v) for v in target.translation())
        ee = (x, y, z + self.tcp_below_ee())
        yield from move(self.arm, ee, tcp_yaw(target), slow=slow, carrying=self.held is not None, settle=settle)
        return True

    def wait(self, seconds: float) -> Generator[None, None, None]:
        """Hold still for ``seconds`` of wall time."""
        yield from dwell(seconds)

    def open_fingers(self, width: float, *, wait: bool = True) -> Generator[None, None, None]:
        """Open the mounted tool to ``width``; without ``wait`` the hand moves while the arm does."""
        if wait:
            yield from open_to(self.arm, width - self.tool_extra())
        else:
            yield from hand_idle(self.arm)
            self.arm.open_hand(width - self.tool_extra())

    def grasp(self, part: str, spec: GripSpec) -> Generator[None, None, tuple[bool, float]]:
        """A force grasp that succeeds when the fingers stop within the part's width band."""
        band = max(0.2 * spec.width, spec.max_width - spec.width + 0.002)
        holding = yield from squeeze(self.arm, spec.width - self.tool_extra(), band, GRASP_FORCE)
        if holding:
            self.held = part
        return holding, self.gripper_width()

    def let_go(self) -> None:
        """Forget the held part."""
        self.held, self.grasp_offset = None, None

    def finger_midline(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The tcp and the closing axis of its yaw: the fingers close symmetrically about the tcp."""
        tcp = self.tool_tcp()
        return np.asarray(tcp.translation()[:2], float), closing_axis(tcp_yaw(tcp))

    def refresh_view(self) -> None:
        """Bring the camera's view up to date."""
        self.sync()

    # -- tool changes ------------------------------------------------------------------------------------
    def change_problem(self, old: str, new: str) -> str | None:
        """This cell couples its one rack tool (the blades) to the hand, and only with a changer."""
        if self.blade_tool is None or {old, new} != {self.hand_tool, self.blade_tool}:
            return f"this cell changes {self.hand_tool!r} <-> {self.blade_tool!r} only, not {old!r} -> {new!r}"
        if self.coupler is None:
            return "this cell has no tool changer configured; plan with the hand's own fingers"
        return None

    def tool_station(self, tool: str, poses: PoseSource) -> mink.SE3 | None:
        """The mounted tool's tcp with the hand at the blades' rack (the rack's yaw exactly: each blade
        belongs to one finger)."""
        (x, y, z), yaw = mount_ee(self.scene)
        return top_down((x, y, z - self.tcp_below_ee()), yaw)

    def to_station(self, tool: str) -> Generator[None, None, None]:
        """A known transit (no wrist flips on the way to the rack), the fingers at the coupling width."""
        yield from move_joints(self.arm, HOME_Q)
        yield from open_to(self.arm, MOUNT_WIDTH)

    def couple(self, tool: str) -> Generator[None, None, str | None]:
        """Lock the changer: the blades go from the rack to the fingers."""
        return (yield from self._lock(True, tool))

    def uncouple(self, tool: str) -> Generator[None, None, str | None]:
        """Release the changer: the blades stay in the rack."""
        return (yield from self._lock(False, self.hand_tool))

    def from_station(self) -> Generator[None, None, None]:
        """Back through the home configuration."""
        yield from move_joints(self.arm, HOME_Q)

    def _lock(self, locked: bool, mounted: str) -> Generator[None, None, str | None]:
        assert self.coupler is not None
        try:
            self.coupler(locked)
        except SimError as exc:
            return str(exc)
        self.mounted = mounted
        yield from dwell(0.2)
        return None
