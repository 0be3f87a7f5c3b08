"""The RealSense camera source without a device: import guard, intrinsics and axes, calibration files,
and the capture loop against a stand-in ``pyrealsense2`` module."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

from perception.masks import PerceptionError
from perception.realsense import CameraCalibration, RealSenseCamera, camera_model, load_calibration

AT_ORIGIN = CameraCalibration(position=(0.0, 0.0, 0.0), quat=(1.0, 0.0, 0.0, 0.0))
"""The optical frame on the world axes: looking along world +z, image right = +x, image down = +y."""
LOOKING_DOWN = CameraCalibration(position=(0.45, 0.1, 0.8), quat=(0.0, 1.0, 0.0, 0.0))
"""0.8 m above the table looking straight down: optical +x = world +x, optical +y (image down) = world −y."""


def d435i(calibration: CameraCalibration) -> Any:
    return camera_model(615.0, 615.0, 320.0, 240.0, 640, 480, calibration)


def test_missing_pyrealsense2_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "pyrealsense2", None)  # an import of it now fails, installed or not
    with pytest.raises(PerceptionError, match=r"pip install 'video2bt\[realsense\]'"):
        RealSenseCamera(AT_ORIGIN)


def test_camera_model_fov_and_axes() -> None:
    cam = d435i(AT_ORIGIN)
    assert cam.fovy == pytest.approx(math.degrees(2 * math.atan(240 / 615)), abs=1e-9)
    assert cam.fovy == pytest.approx(42.6, abs=0.05)
    assert cam.focal == pytest.approx(615.0)
    ahead, right, below = cam.project(np.array([[0.0, 0.0, 1.0], [0.1, 0.0, 1.0], [0.0, 0.1, 1.0]]))
    assert ahead == pytest.approx([320.0, 240.0])
    assert right[0] == pytest.approx(320.0 + 61.5) and right[1] == pytest.approx(240.0)
    assert below[1] == pytest.approx(240.0 + 61.5) and below[0] == pytest.approx(320.0)
    # and back: a pixel's depth along the optical axis is the RealSense z
    pts = cam.back_project(np.array([400]), np.array([300]), np.array([0.7]))
    assert pts[0, 2] == pytest.approx(0.7) and pts[0, 0] > 0 and pts[0, 1] > 0


def test_camera_model_of_a_camera_looking_down_at_the_table() -> None:
    cam = d435i(LOOKING_DOWN)
    # MuJoCo convention: the camera looks along its −z, which must be world −z here
    assert cam.rot[:, 2] == pytest.approx([0.0, 0.0, 1.0])
    table = np.array([[0.45, 0.1, 0.0], [0.55, 0.1, 0.0], [0.45, 0.0, 0.0]])
    centre, plus_x, minus_y = cam.project(table)
    assert centre == pytest.approx([320.0, 240.0])
    assert plus_x[0] > 320.0 and plus_x[1] == pytest.approx(240.0)
    assert minus_y[1] > 240.0 and minus_y[0] == pytest.approx(320.0)


def test_calibration_rotation_matches_mujoco() -> None:
    q = np.array([0.3, -0.5, 0.7, 0.2])
    q /= np.linalg.norm(q)
    expected = np.zeros(9)
    mujoco.mju_quat2Mat(expected, q)
    rot = CameraCalibration(position=(0.0, 0.0, 0.0), quat=(q[0], q[1], q[2], q[3])).rotation()
    np.testing.assert_allclose(rot, expected.reshape(3, 3), atol=1e-12)


@pytest.mark.parametrize(
    "fx, fy, ppx, ppy",
    [(640.0, 615.0, 320.0, 240.0), (615.0, 615.0, 340.0, 240.0), (615.0, 615.0, 320.0, 225.0)],
    ids=["non-square pixels", "principal point off in x", "principal point off in y"],
)
def test_unrepresentable_intrinsics_are_refused(fx: float, fy: float, ppx: float, ppy: float) -> None:
    with pytest.raises(PerceptionError, match="cannot be represented: perception assumes square pixels"):
        camera_model(fx, fy, ppx, ppy, 640, 480, AT_ORIGIN)


def test_real_d435i_intrinsics_within_tolerance_are_accepted() -> None:
    # a factory-calibrated D435i's colour stream at 640×480: fx, fy a little apart, centre a few px off
    cam = camera_model(607.8, 606.9, 324.1, 247.3, 640, 480, AT_ORIGIN)
    assert cam.fovy == pytest.approx(math.degrees(2 * math.atan(240 / 606.9)))


def test_load_calibration_round_trip(tmp_path: Path) -> None:
    yaml_file = tmp_path / "cam.yaml"
    yaml_file.write_text("position: [0.45, 0.1, 0.8]\nquat: [0, 1, 0, 0]  # straight down\n")
    assert load_calibration(yaml_file) == LOOKING_DOWN
    json_file = tmp_path / "cam.json"
    json_file.write_text(json.dumps({"position": [1.0, -2.0, 0.5], "quat": [0.5, 0.5, -0.5, 0.5]}))
    assert load_calibration(json_file) == CameraCalibration((1.0, -2.0, 0.5), (0.5, 0.5, -0.5, 0.5))


@pytest.mark.parametrize(
    "text, problem",
    [
        ('{"position": [0, 0, 1]}', "exactly the keys position, quat"),
        ('{"position": [0, 0, 1], "quat": [1, 0, 0, 0], "frame": "x"}', "exactly the keys position, quat"),
        ('{"position": [0, 1], "quat": [1, 0, 0, 0]}', "position must be a list of 3 numbers"),
        ('{"position": [0, 0, 1], "quat": [1, 0, 0]}', "quat must be a list of 4 numbers"),
        ('{"position": [0, "a", 1], "quat": [1, 0, 0, 0]}', "position must be a list of 3 numbers"),
        ('{"position": [0, 0, 1], "quat": [2, 0, 0, 0]}', "unit quaternion"),
        ("[1, 2, 3]", "exactly the keys position, quat"),
        ("position: [0, 0\n", "cannot read camera calibration"),
    ],
)
def test_bad_calibration_files_name_the_file_and_problem(tmp_path: Path, text: str, problem: str) -> None:
    path = tmp_path / "bad_cam.json"
    path.write_text(text)
    with pytest.raises(PerceptionError) as err:
        load_calibration(path)
    assert str(path) in str(err.value) and problem in str(err.value)


def test_missing_calibration_file_is_named(tmp_path: Path) -> None:
    path = tmp_path / "nope.yaml"
    with pytest.raises(PerceptionError, match="cannot read camera calibration") as err:
        load_calibration(path)
    assert str(path) in str(err.value)
