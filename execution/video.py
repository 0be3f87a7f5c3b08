"""Optional MP4 of the robot camera during a run (PyAV, H.264), sampled at a fixed frame rate."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sim.world import SimWorld


class CameraVideo:
    """A :data:`execution.sim_plant.Recorder`: grabs an RGB frame every ``1/fps`` simulated seconds."""

    def __init__(self, camera: str = "realsense", fps: int = 10, width: int = 480, height: int = 360) -> None:
        self.camera = camera
        self.fps = fps
        self.width = width
        self.height = height
        self.frames: list[np.ndarray] = []
        self._next = 0.0

    def __call__(self, world: SimWorld) -> None:
        """Grab a frame when one is due."""
        if world.time + 1e-9 >= self._next:
            self.frames.append(world.render(self.camera, width=self.width, height=self.height))
            self._next += 1.0 / self.fps

    def write(self, path: Path) -> Path:
        """Encode the frames as H.264 MP4 at ``path``."""
        import av

        path.parent.mkdir(parents=True, exist_ok=True)
        with av.open(str(path), mode="w") as container:
            stream = container.add_stream("libx264", rate=self.fps)
            stream.width, stream.height = self.width, self.height
            stream.pix_fmt = "yuv420p"
            for rgb in self.frames:
                for packet in stream.encode(av.VideoFrame.from_ndarray(np.ascontiguousarray(rgb), format="rgb24")):
                    container.mux(packet)
            for packet in stream.encode():
                container.mux(packet)
        return path
