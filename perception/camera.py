"""Where perception's frames come from: a :class:`CameraSource` yields RGB-D :class:`CameraFrame` s.

The perception runtime reads only frames (depth, and the segmentation that stands in for a segmenter
where one is rendered) and the camera's calibration; it does not care whether the frame was drawn from
the MuJoCo plant's own model, from a model mirrored from the Franka simulator
(:class:`sim.mirror.MirrorWorld`), or taken by a RealSense on a real bench (:mod:`perception.realsense`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

from perception.pose import CameraModel

if TYPE_CHECKING:
    import mujoco

    from sim.view import WorldView


@dataclass(frozen=True, eq=False)
class CameraFrame:
    """One RGB-D frame and the camera that took it (intrinsics and pose in the world frame)."""

    t: float
    """seconds on the cell's clock"""
    depth: NDArray[np.float32]
    """(H, W) metres along the optical axis; 0 where the sensor has no reading"""
    camera: CameraModel
    segmentation: NDArray[np.int32] | None = None
    """(H, W, 2) (geom id, object type) of a rendered frame, the stand-in segmenter's input; None on hardware"""
    rgb: NDArray[np.uint8] | None = None


class CameraSource(Protocol):
    """Anything that takes RGB-D frames on request."""

    def capture(self) -> CameraFrame:
        """The newest frame (blocks at most one frame period)."""
        ...

    def close(self) -> None:
        """Release the device or renderer."""
        ...


class RenderedCamera:
    """Frames drawn from a MuJoCo world's fixed camera: segmentation and depth in one pass (depth alone when
    nobody reads the segmentation: the depth M1)."""

    def __init__(
        self,
        world: WorldView,
        model: mujoco.MjModel,
        camera: str,
        width: int,
        height: int,
        *,
        segmentation: bool = True,
    ) -> None:
        """``model``: the world's model or a render copy of it (:func:`perception.runtime.coarse_robot`)."""
        from perception.render import DepthSegRenderer

        self.world = world
        self.segmentation = segmentation
        self.renderer = DepthSegRenderer(model, camera, width, height)

    def capture(self) -> CameraFrame:
        """Render the world's current state."""
        seg, depth = self.renderer.render(self.world.data, segmentation=self.segmentation)
        camera = self.renderer.camera_model(self.world.data)
        return CameraFrame(t=self.world.time, depth=depth, camera=camera, segmentation=seg)

    def close(self) -> None:
        """Free the GL context."""
        self.renderer.close()


class DepthOnly:
    """Another source's frames without their segmentation: what a real RGB-D camera gives, so perception
    takes its masks from depth (:mod:`perception.detected`) while the frames still come from a simulator."""

    def __init__(self, source: CameraSource) -> None:
        self.source = source

    def capture(self) -> CameraFrame:
        """The wrapped source's frame, segmentation dropped."""
        shot = self.source.capture()
        return CameraFrame(t=shot.t, depth=shot.depth, camera=shot.camera, rgb=shot.rgb)

    def close(self) -> None:
        """Close the wrapped source."""
        self.source.close()
