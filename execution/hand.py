"""What a robot knows of its own hand (proprioception), whichever robot it is."""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    import mink


class HandState(Protocol):
    """The mounted tool, what it holds, and where its tcp is: the simulated Panda and the FR3 both answer."""

    mounted: str
    held: str | None
    grasp_offset: mink.SE3 | None
    """the held part's pose in the tool-tcp frame, measured at grasp time"""

    def tool_tcp(self) -> mink.SE3:
        """The mounted tool's tcp in the world frame."""
        ...
