"""Frames from a real Intel RealSense D435i on the robot cell: a :class:`~perception.camera.CameraSource`.

Depth is aligned to the colour stream (``rs.align``), so both images share the colour camera's
intrinsics, and the camera's pose comes from a hand-eye calibration file (:func:`load_calibration`)
that gives the colour camera's *optical frame* in the robot base frame. ``pyrealsense2`` is an
optional extra (``pip install 'video2bt[realsense]'``), imported only when a camera is opened.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from perception.camera import CameraFrame
from perception.masks import PerceptionError
from perception.pose import CameraModel, FloatArray

OPTICAL_TO_MUJOCO = np.diag([1.0, -1.0, -1.0])
"""RealSense/OpenCV optical axes (x right, y down, looking along +z) → MuJoCo camera axes (x right,
y up, looking along −z): a half turn about the camera's x axis."""

INTRINSICS_TOLERANCE = 0.02
"""Relative fx/fy mismatch, and principal-point offset as a fraction of the image size, still accepted."""


@dataclass(frozen=True)
class CameraCalibration:
    """The pose of the colour camera's optical frame (x right, y down, z forward) in the robot base frame.

    ``position`` in metres; ``quat`` (w, x, y, z), MuJoCo's order, rotates optical-frame axes into the
    base frame. Conversion to MuJoCo's camera convention happens once, in :func:`camera_model`.
    """

    position: tuple[float, float, float]
    quat: tuple[float, float, float, float]

    def __post_init__(self) -> None:
        norm = math.sqrt(sum(q * q for q in self.quat))
        # a hand-typed quaternion is rounded, so allow some slack, but not a wrong order or a typo
        if not all(math.isfinite(v) for v in (*self.position, *self.quat)) or abs(norm - 1.0) > 0.01:
            raise PerceptionError(
                f"position {self.position} must be finite and quat {self.quat} a unit quaternion (w, x, y, z)"
            )

    def rotation(self) -> FloatArray:
        """The 3×3 matrix whose columns are the optical frame's axes in the base frame."""
        w, x, y, z = np.asarray(self.quat, float) / np.linalg.norm(self.quat)
        return np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )


def load_calibration(path: Path) -> CameraCalibration:
    """Read a camera calibration from a YAML (or JSON, which YAML reads too) file.

    The file is a mapping with exactly two keys, the pose of the colour camera's optical frame
    (RealSense/OpenCV convention: x right, y down, z forward; ROS's ``*_color_optical_frame``) in the
    robot base frame, as a hand-eye calibration reports it::

        position: [0.45, 0.0, 0.80]   # metres
        quat: [0.0, 1.0, 0.0, 0.0]    # w, x, y, z, optical axes → base axes: here looking straight down

    Raises :class:`PerceptionError` naming the file and what is wrong with it.
    """
    try:
        data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise PerceptionError(f"cannot read camera calibration {path}: {exc}") from exc
    if not isinstance(data, dict) or set(data) != {"position", "quat"}:
        found = sorted(map(str, data)) if isinstance(data, dict) else type(data).__name__
        raise PerceptionError(f"camera calibration {path} must have exactly the keys position, quat; found {found}")
    values: dict[str, tuple[float, ...]] = {}
    for key, size in (("position", 3), ("quat", 4)):
        raw = data[key]
        # bool is an int to Python, but `true` in a pose is a typo
        ok = isinstance(raw, list) and all(isinstance(v, int | float) and not isinstance(v, bool) for v in raw)
        if not ok or len(raw) != size:
            raise PerceptionError(f"camera calibration {path}: {key} must be a list of {size} numbers, got {raw!r}")
        values[key] = tuple(float(v) for v in raw)
    p, q = values["position"], values["quat"]
    try:
        return CameraCalibration(position=(p[0], p[1], p[2]), quat=(q[0], q[1], q[2], q[3]))
    except PerceptionError as exc:
        raise PerceptionError(f"camera calibration {path}: {exc}") from exc


def camera_model(
    fx: float, fy: float, ppx: float, ppy: float, width: int, height: int, calibration: CameraCalibration
) -> CameraModel:
    """Perception's camera model of a RealSense stream's intrinsics and the camera's calibrated pose.

    :class:`CameraModel` has square pixels and a centred principal point, so intrinsics further than
    :data:`INTRINSICS_TOLERANCE` from that are refused rather than silently misprojected. Here, and
    only here, the optical frame is turned into MuJoCo's camera convention (:data:`OPTICAL_TO_MUJOCO`).
    """
    # librealsense puts pixel centres on integers, CameraModel at +0.5: the true centre is (size − 1) / 2
    du, dv = ppx - 0.5 * (width - 1), ppy - 0.5 * (height - 1)
    if (
        abs(fx - fy) / fy > INTRINSICS_TOLERANCE
        or abs(du) > INTRINSICS_TOLERANCE * width
        or abs(dv) > INTRINSICS_TOLERANCE * height
    ):
        raise PerceptionError(
            f"this camera's intrinsics (fx={fx:.1f}, fy={fy:.1f}, ppx={ppx:.1f}, ppy={ppy:.1f} at {width}×{height}) "
            "cannot be represented: perception assumes square pixels and a centred principal point"
        )
    fovy = math.degrees(2 * math.atan(height / (2 * fy)))
    rot = calibration.rotation() @ OPTICAL_TO_MUJOCO
    return CameraModel(width=width, height=height, fovy=fovy, pos=np.asarray(calibration.position, float), rot=rot)


class RealSenseCamera:
    """A RealSense D435i's aligned depth and colour, posed by a hand-eye calibration."""

    def __init__(
        self,
        calibration: CameraCalibration,
        width: int = 640,
        height: int = 480,
        fps: int = 30,
        serial: str | None = None,
    ) -> None:
        """Check that ``pyrealsense2`` is there; the device is opened on the first :meth:`capture`."""
        try:
            import pyrealsense2
        except ImportError as exc:
            raise PerceptionError("pyrealsense2 is not installed: pip install 'video2bt[realsense]'") from exc
        self.rs: Any = pyrealsense2
        self.calibration = calibration
        self.width, self.height, self.fps, self.serial = width, height, fps, serial
        self._pipeline: Any = None
        self._align: Any = None
        self._depth_scale = 0.0
        self._camera: CameraModel | None = None

    @property
    def _name(self) -> str:
        return f"RealSense {self.serial}" if self.serial else "RealSense"

    def _start(self) -> None:
        rs = self.rs
        config = rs.config()
        if self.serial is not None:
            config.enable_device(self.serial)
        config.enable_stream(rs.stream.depth, self.width, self.height, rs.format.z16, self.fps)
        config.enable_stream(rs.stream.color, self.width, self.height, rs.format.rgb8, self.fps)
        pipeline = rs.pipeline()
        try:
            profile = pipeline.start(config)
        except RuntimeError as exc:  # pyrealsense2 reports a missing device or bad mode as RuntimeError
            mode = f"{self.width}×{self.height}@{self.fps}"
            raise PerceptionError(f"cannot start the {self._name} at {mode}: {exc}") from exc
        try:
            self._depth_scale = float(profile.get_device().first_depth_sensor().get_depth_scale())
            # aligned depth takes the colour stream's geometry, so the colour intrinsics describe both
            intr = profile.get_stream(rs.stream.color).as_video_stream_profile().get_intrinsics()
            self._camera = camera_model(intr.fx, intr.fy, intr.ppx, intr.ppy, intr.width, intr.height, self.calibration)
        except BaseException:
            pipeline.stop()
            raise
        self._align = rs.align(rs.stream.color)
        self._pipeline = pipeline

    def capture(self) -> CameraFrame:
        """The next aligned frameset (opens the device on the first call; waits at most 1 s)."""
        if self._pipeline is None:
            self._start()
        try:
            ok, frames = self._pipeline.try_wait_for_frames(1000)
        except RuntimeError as exc:  # e.g. the device was unplugged
            raise PerceptionError(f"the {self._name} failed: {exc}") from exc
        if not ok:
            raise PerceptionError(f"no frames from the {self._name} within 1 s")
        # the host's clock, not the device timestamp: the rest of the cell keeps time on this machine
        t = time.monotonic()
        aligned = self._align.process(frames)
        depth_frame, color_frame = aligned.get_depth_frame(), aligned.get_color_frame()
        if not depth_frame or not color_frame:
            raise PerceptionError(f"a frameset from the {self._name} lacks its depth or colour frame")
        # copy out of librealsense's buffers, which are recycled once the frames are released
        depth = np.asanyarray(depth_frame.get_data()).astype(np.float32) * np.float32(self._depth_scale)
        rgb = np.array(np.asanyarray(color_frame.get_data()), dtype=np.uint8, copy=True)
        assert self._camera is not None
        return CameraFrame(t=t, depth=depth, camera=self._camera, segmentation=None, rgb=rgb)

    def close(self) -> None:
        """Stop the pipeline if it was started (safe to call twice)."""
        if self._pipeline is not None:
            pipeline, self._pipeline = self._pipeline, None
            pipeline.stop()
