"""Demonstrations from other viewpoints: the scene's named cameras render through ``render-demo --camera NAME``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from cli.main import main
from demo.render import camera_names
from demo.sheet import read_frames
from schemas.errors import ExitCode
from schemas.scene import Scene, Viewpoint
from sim.errors import SimError
from sim.model import DEFAULT_CAMERAS, demonstration_cameras
from specs import load_scene


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


def test_the_scene_names_viewpoints_besides_the_worlds_own_cameras(scene: Scene) -> None:
    assert camera_names(scene) == ("realsense", "demo", "side", "opposite")
    side = next(c for c in demonstration_cameras(scene) if c.name == "side")
    assert side.pos[1] > 0.5 and side.target == (0.5, 0.0, 0.0)  # from the robot's left, across the plate
    assert demonstration_cameras(scene)[:2] == DEFAULT_CAMERAS  # the robot's world keeps its two cameras


def test_render_demo_from_each_named_camera(tmp_path: Path, scene: Scene) -> None:
    """The same one-step demonstration from every camera: each video shows it from its own side."""
    first: dict[str, np.ndarray] = {}
    for camera in camera_names(scene):
        out = tmp_path / f"{camera}.mp4"
        args = ["render-demo", "--steps", "insert gear3 shaft3", "--say", "The small gear goes on the right shaft."]
        argv = [*args, "--out", str(out), "--fps", "4", "--size", "160x120", "--camera", camera, "--quiet"]
        assert main(argv) == 0
        truth = json.loads(out.with_suffix(".json").read_text())
        assert truth["camera"] == camera
        frames = read_frames(out, [0.1])
        first[camera] = frames[0].astype(np.int16)
    names = list(first)
    for a in names:
        for b in names:
            if a < b:
                assert np.abs(first[a] - first[b]).mean() > 10.0, (a, b)  # different views of the same scene


def test_an_unknown_camera_is_refused_with_the_valid_names(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["render-demo", "--steps", "insert gear3 shaft3", "--out", str(tmp_path / "x.mp4"), "--camera", "roof"]
    assert main([*args, "--fps", "4", "--size", "64x48", "--quiet"]) == ExitCode.DEMO
    err = capsys.readouterr().err
    assert "unknown camera 'roof'" in err and "'side'" in err and "'opposite'" in err


def test_viewpoints_are_checked(scene: Scene) -> None:
    side = scene.viewpoints[0]
    with pytest.raises(ValidationError, match="duplicate viewpoint names: \\['side'\\]"):
        scene.model_validate({**scene.model_dump(), "viewpoints": [side.model_dump(), side.model_dump()]})
    with pytest.raises(ValidationError, match="looks straight up or down"):
        Viewpoint(name="roof", position=(0.55, 0.0, 1.0), target=(0.55, 0.0, 0.0))
    with pytest.raises(ValidationError, match="is its position"):
        Viewpoint(name="blind", position=(0.5, 0.0, 0.5), target=(0.5, 0.0, 0.5))
    clash = scene.model_copy(update={"viewpoints": (Viewpoint(name="demo", position=(1, 1, 1), target=(0, 0, 0)),)})
    with pytest.raises(SimError, match=r"viewpoint names \['demo'\] are taken by the world's cameras"):
        demonstration_cameras(clash)
