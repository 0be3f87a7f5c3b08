"""M1 without a segmentation (a real camera's frames): masks from depth, and the runtime tracks and poses on them."""

from __future__ import annotations

import numpy as np
import pytest

from perception.camera import DepthOnly, RenderedCamera
from perception.masks import PerceptionError
from perception.runtime import PerceptionConfig, PerceptionRuntime, coarse_robot
from sim.world import SimWorld


@pytest.fixture(scope="module")
def world() -> SimWorld:
    return SimWorld()


def _camera_only(world: SimWorld) -> DepthOnly:
    return DepthOnly(RenderedCamera(world, coarse_robot(world.model), "realsense", 320, 240))


def test_depth_only_frames_carry_no_segmentation(world: SimWorld) -> None:
    source = _camera_only(world)
    shot = source.capture()
    assert shot.segmentation is None and shot.depth.shape == (240, 320)
    source.close()


@pytest.mark.parametrize("with_world", [True, False], ids=["simulated-world", "no-world (a real cell)"])
def test_parts_are_found_tracked_and_posed_from_depth_alone(world: SimWorld, with_world: bool) -> None:
    config = PerceptionConfig(m1="depth")
    runtime = PerceptionRuntime(world if with_world else None, world.scene, config=config, camera=_camera_only(world))
    try:
        # the spec prior seeds every part from the detector's masks of the first frame
        assert {p.name for p in runtime.match.pairs} == set(world.scene.ids("part"))
        runtime.observe()
        for part in world.scene.ids("part"):
            est = runtime.estimate(part)
            assert est is not None, part
            true = world.body_pose(part)[0]
            assert np.linalg.norm(est.position[:2] - true[:2]) < 0.01, (part, est.position, true)
    finally:
        runtime.close()


def test_without_a_world_perception_needs_a_camera(world: SimWorld) -> None:
    with pytest.raises(PerceptionError, match="needs the scene spec and a camera source"):
        PerceptionRuntime(None, world.scene)
