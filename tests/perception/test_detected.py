"""M1 without a segmentation (a real camera's frames): masks from depth, and the runtime tracks and poses on them."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace

import numpy as np
import pytest

from perception.camera import DepthOnly, RenderedCamera
from perception.detected import detected_frame
from perception.masks import InstanceFrame, InstanceMask, PerceptionError
from perception.pose import CameraModel, DepthNoise, PoseEstimate, PoseEstimator
from perception.runtime import PerceptionConfig, PerceptionRuntime, coarse_robot
from perception.update_state import UpdateRules, trusted
from schemas.scene import Pose
from schemas.shapes import total_height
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


def _at_rest(world: SimWorld, name: str, t: float = 0.0) -> PoseEstimate:
    """What the robot believes of a part at rest: its last trusted estimate (here: where the world has it)."""
    p = world.body_pose(name)[0]
    return PoseEstimate(name, Pose(position=(float(p[0]), float(p[1]), float(p[2]))), t, 100, 1.0, float(p[2]))


@pytest.fixture
def assembled() -> Iterator[SimWorld]:
    """gearset_5 after its third step: the large gear on its shaft meshing with the compound gear on the middle
    shaft (their faces 2 mm apart in height, their rims touching), the medium gear stacked on the compound."""
    world = SimWorld()
    scene = world.scene
    on = (("gear1", "shaft1", ()), ("compound_gear", "shaft2", ()), ("gear2", "shaft2", ("compound_gear",)))
    for part, shaft, below in on:
        x, y, z = scene.object(shaft).pose.position
        world.set_body_pose(part, (x, y, z + sum(total_height(scene.object(b).solid) for b in below)))
    world.forward()
    yield world
    world.close()


def _frame(world: SimWorld, priors: dict[str, PoseEstimate] | None, seed: int) -> tuple[InstanceFrame, CameraModel]:
    source = RenderedCamera(world, coarse_robot(world.model), "realsense", 320, 240)
    shot = source.capture()
    source.close()
    shot = replace(shot, depth=DepthNoise().apply(shot.depth, np.random.default_rng(seed)))
    return detected_frame(shot, world.scene, priors)[0], shot.camera


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_touching_and_stacked_parts_are_told_apart_by_their_last_poses(assembled: SimWorld, seed: int) -> None:
    """The failure that kept the depth M1 from being the default: meshing gears of one height came out as pieces
    cut anywhere (a piece of one tracked as the other: "moved"), a gear stacked on another fused with it."""
    parts = ("gear1", "compound_gear", "gear2")
    priors = {n: _at_rest(assembled, n) for n in assembled.scene.ids("part")}
    frame, camera = _frame(assembled, priors, seed)
    estimator = PoseEstimator(assembled.scene, camera)
    rules = UpdateRules()
    for part in parts:
        true = assembled.body_pose(part)[0]
        near = [m for m in frame.masks if _over(camera, frame, m, true[:2], 0.05)]
        seen = [e for e in (estimator.estimate(part, m, frame.depth, 0.0) for m in near) if trusted(e, rules)]
        good = [e for e in seen if np.linalg.norm(e.position[:2] - true[:2]) < 0.004]
        assert good, (part, [(e.position, e.completeness) for e in seen])
    # the three parts on the plate are three masks, no more (no piece of one for a tracker to take for another)
    plate = assembled.scene.object("base_plate").pose.position
    on_plate = [m for m in frame.masks if _over(camera, frame, m, plate[:2], 0.15)]
    assert len(on_plate) == 3


def test_a_part_that_moved_away_from_its_last_pose_keeps_its_whole_mask(assembled: SimWorld) -> None:
    """Priors cut only regions several parts (or a part and one stacked on it) share: a part alone that moved
    off its last pose keeps the detector's mask, so rule 1 sees the move."""
    priors = {n: _at_rest(assembled, n) for n in assembled.scene.ids("part")}
    x, y, z = priors["gear3"].position
    priors["gear3"] = replace(priors["gear3"], pose=Pose(position=(float(x) + 0.04, float(y), float(z))))
    with_priors, _ = _frame(assembled, priors, 0)
    without, camera = _frame(assembled, None, 0)
    true = assembled.body_pose("gear3")[0][:2]
    a = [m for m in with_priors.masks if _over(camera, with_priors, m, true, 0.03)]
    b = [m for m in without.masks if _over(camera, without, m, true, 0.03)]
    assert len(a) == len(b) == 1 and np.array_equal(a[0].pixels, b[0].pixels)


def _over(camera: CameraModel, frame: InstanceFrame, m: InstanceMask, xy: object, radius: float) -> bool:
    """The mask's median world point lies within ``radius`` of ``xy`` (top view)."""
    vs, us = np.nonzero(m.pixels)
    pts = camera.back_project(us, vs, frame.depth[vs, us].astype(np.float64))
    return bool(np.linalg.norm(np.median(pts[:, :2], axis=0) - np.asarray(xy, float)[:2]) < radius)
