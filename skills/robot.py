"""What a skill needs of a robot: proprioception, Cartesian motions of the tool tcp, the fingers, tool changes.

The skills in :mod:`skills` are written once against :class:`SkillRobot`; the simulated Panda
(:class:`sim.panda.Panda`) and the FR3 (:class:`execution.franka.cell.FrankaCell`) implement it. Every motion
is a generator that yields once per control period (simulation) or executor poll (hardware), so a skill's
``step()`` never blocks. A motion is named by what it is for (:data:`MotionKind`); each robot chooses the
speeds, tolerances and settling that kind needs on its own hardware.
"""

from __future__ import annotations

from collections.abc import Generator
from typing import TYPE_CHECKING, Literal, Protocol

import mink
import numpy as np

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from schemas.scene import Scene
    from sim.parts import GripSpec
    from sim.poses import PoseSource
    from skills.base import SkillStatus

MotionKind = Literal["transit", "descend", "dock", "lift", "withdraw", "align", "lower", "back", "retreat", "observe"]
"""What a motion is for: ``transit`` through free space, ``descend`` onto a part, ``dock`` into a tool station,
``lift`` a grasped part clear of its neighbours, ``withdraw`` a tool out of its station, ``align`` a held part
over its goal, ``lower`` it onto the goal (in contact), ``back`` off a jam, ``retreat`` after letting go,
``observe`` (out of the camera's way)."""

Motion = Generator[None, None, bool]
"""Yields once per period; returns whether the motion reached its goal."""
Step = Generator[None, None, None]
"""Yields once per period."""
APPROACH_HEIGHT = 0.08
"""Clearance above a grasp, release or station pose for the approach and the retreat (m)."""


def lifted(target: mink.SE3, dz: float = APPROACH_HEIGHT) -> mink.SE3:
    """The same pose ``dz`` higher."""
    return mink.SE3.from_rotation_and_translation(target.rotation(), target.translation() + np.array([0, 0, dz]))


class SkillRobot(Protocol):
    """A robot the skills can drive: its hand's state, its motions, its fingers and its tool changer."""

    mounted: str
    """the tool in use (the scene's ``mount: hand`` tool when none is coupled)"""
    held: str | None
    grasp_offset: mink.SE3 | None
    """the held part's pose in the tool-tcp frame, measured at grasp time"""
    hand_tool: str
    """the scene's ``mount: hand`` tool: the robot's own fingers"""
    timeout_scale: float
    """the skills' timeouts (simulated seconds) times this are the robot's: hardware moves slower"""
    pose_noise_m: float
    """how far off its perception's part positions may be (m): a part estimated this close to the table rests
    on it, and a held part must be this much further off its goal before a lowering is refused"""

    @property
    def scene(self) -> Scene:
        """The scene spec the robot works in."""
        ...

    def now(self) -> float:
        """The clock the skills' timeouts run on."""
        ...

    def begin(self) -> None:
        """Before a skill's program starts (e.g. take the current state as the command)."""
        ...

    def stop(self) -> None:
        """Stop where the arm is; a grasp is kept."""
        ...

    def on_error(self, exc: Exception) -> SkillStatus:
        """The skill's failure for a robot error inside it; re-raises what is not a skill failure."""
        ...

    def tool_tcp(self) -> mink.SE3:
        """The mounted tool's tcp in the world frame."""
        ...

    def home_yaw(self) -> float:
        """The tool-tcp yaw of the home wrist: grasp yaws are chosen near it, round parts are carried at it."""
        ...

    def max_opening(self) -> float:
        """The mounted tool's largest opening (m)."""
        ...

    def gripper_width(self) -> float:
        """The mounted tool's opening now (m)."""
        ...

    def finger_tip_below_tcp(self) -> float:
        """How far the mounted tool's fingertips reach below its tcp (m)."""
        ...

    def reachable(self, target: mink.SE3) -> bool:
        """A quick workspace test before moving."""
        ...

    def move(self, target: mink.SE3, kind: MotionKind) -> Motion:
        """Drive the tool tcp to ``target`` (pointing down) the way ``kind`` needs."""
        ...

    def wait(self, seconds: float) -> Step:
        """Hold still for a while (let fingers or parts settle)."""
        ...

    def open_fingers(self, width: float, *, wait: bool = True) -> Step:
        """Open (or close without force) the mounted tool to ``width``; ``wait=False`` only starts it."""
        ...

    def grasp(self, part: str, spec: GripSpec) -> Generator[None, None, tuple[bool, float]]:
        """Close the mounted tool on ``part``; ``(holding, width)``. Holding, the robot holds ``part``."""
        ...

    def let_go(self) -> None:
        """Forget the held part (it is released or gone); the fingers stay where they are."""
        ...

    def finger_midline(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The closed fingers' midpoint (world xy) and closing axis: a round part is centred on that line."""
        ...

    def refresh_view(self) -> None:
        """Bring the camera's view up to date before a fresh look."""
        ...

    # -- tool changes ---------------------------------------------------------------------------------
    def change_problem(self, old: str, new: str) -> str | None:
        """Why this robot cannot change ``old`` for ``new`` (no changer, a tool it cannot couple), or None."""
        ...

    def tool_station(self, tool: str, poses: PoseSource) -> mink.SE3 | None:
        """The mounted tool's tcp pose at which ``tool`` is coupled (or put back), from the scene or where
        ``poses`` sees the tool; None when the station is not known."""
        ...

    def to_station(self, tool: str) -> Step:
        """What comes before approaching a station (a safe transit, the fingers opened for the coupling)."""
        ...

    def couple(self, tool: str) -> Generator[None, None, str | None]:
        """Take ``tool`` from its station, the tcp at :meth:`tool_station`; why it failed, or None."""
        ...

    def uncouple(self, tool: str) -> Generator[None, None, str | None]:
        """Leave the mounted ``tool`` in its station (the hand's own fingers are the tool again); why it failed,
        or None."""
        ...

    def from_station(self) -> Step:
        """What comes after leaving a station (a safe transit)."""
        ...
