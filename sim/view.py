"""What code that looks at (and pushes) a simulated cell needs of it, whichever process steps the physics.

:class:`sim.world.SimWorld` (the MuJoCo plant's own world) and :class:`sim.mirror.MirrorWorld` (a client's
copy of the Franka simulator's world) both are one.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

from schemas.scene import Scene

if TYPE_CHECKING:
    import mujoco


class WorldView(Protocol):
    """A MuJoCo world with named poses: ``model``, ``data``, ``time``, ``scene``, read and set body poses."""

    scene: Scene

    @property
    def model(self) -> mujoco.MjModel: ...

    @property
    def data(self) -> mujoco.MjData: ...

    @property
    def time(self) -> float: ...

    def body_pose(self, name: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(position, quaternion w x y z) of a body."""
        ...

    def set_body_pose(self, name: str, pos: Sequence[float], quat: Sequence[float] | None = None) -> None:
        """Move a free body (a disturbance)."""
        ...
