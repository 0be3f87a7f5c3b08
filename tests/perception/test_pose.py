"""M2 poses from depth + mask: camera model, depth noise, error statistics against ground truth.

Ground truth (the simulator's body poses) is read only here, to score the estimates.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest

from perception.masks import InstanceMask
from perception.pose import DepthNoise, PoseConfig, PoseEstimator, fit_circle, wrap_half_turn
from perception.runtime import PerceptionConfig, PerceptionRuntime
from perception.update_state import UpdateRules, trusted
from schemas.execution import M1
from schemas.match import MaskMatch, MatchResult
from schemas.world import WorldState
from sim.world import SimWorld
from tests.perception.scoring import mask_of

PARTS = ("gear1", "compound_gear", "gear2", "gear3", "cover_plate")


@pytest.fixture(scope="module")
def world() -> Iterator[SimWorld]:
    w = SimWorld()
    yield w
    w.close()


@pytest.fixture(scope="module")
def rt(world: SimWorld) -> Iterator[PerceptionRuntime]:
    world.reset()
    r = PerceptionRuntime(world, config=PerceptionConfig(seed=11))
    yield r
    r.close()


def test_camera_model_round_trips_pixels(rt: PerceptionRuntime) -> None:
    cam = rt.camera
    assert cam.focal == pytest.approx(120 / math.tan(math.radians(21)))
    us, vs = np.array([0, 100, 319]), np.array([0, 120, 239])
    pts = cam.back_project(us, vs, np.array([0.7, 0.8, 0.9]))
    uv = cam.project(pts)
    assert np.allclose(uv, np.stack([us + 0.5, vs + 0.5], axis=1), atol=1e-9)


def test_depth_noise_has_the_documented_magnitude() -> None:
    rng = np.random.default_rng(0)
    depth = np.ones((200, 200), np.float32)
    noisy = DepthNoise().apply(depth, rng)
    valid = noisy > 0
    assert 1 - valid.mean() == pytest.approx(0.01, abs=0.005)
    assert float(np.std(noisy[valid] - 1.0)) == pytest.approx(0.0025, rel=0.1)  # 2.5 mm at 1 m
    far = DepthNoise(invalid_p=0.0).apply(np.full((200, 200), 2.0, np.float32), rng)
    assert float(np.std(far - 2.0)) == pytest.approx(0.01, rel=0.1)  # grows with z²


def _errors(world: SimWorld, rt: PerceptionRuntime, part: str, trials: int, rng: np.random.Generator) -> np.ndarray:
    """(trials, 4): x, y, z and yaw error of M2 for random placements of one part (others hidden)."""
    out = []
    for k in range(trials):
        for i, other in enumerate(PARTS):
            if other != part:
                world.set_body_pose(other, (0.3 + 0.1 * i, 0.0, -0.4))
        x, y, yaw = rng.uniform(0.26, 0.4), rng.uniform(-0.2, 0.2), rng.uniform(-math.pi, math.pi)
        world.set_body_pose(part, (x, y, 0.0), (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)))
        frame, truth = rt.frame()
        mask = mask_of(world, rt.camera, frame, truth, part)
        est = rt.estimator.estimate(part, mask, frame.depth, float(k))
        if est is None:  # a drop-out of the segmenter
            continue
        pos, quat = world.body_pose(part)
        true_yaw = 2 * math.atan2(quat[3], quat[0])
        dyaw = wrap_half_turn(est.pose.yaw - true_yaw) if part == "cover_plate" else 0.0
        out.append([*(np.asarray(est.pose.position) - pos), dyaw])
        assert 0.6 <= est.completeness <= 1.6
    return np.asarray(out)


@pytest.mark.parametrize("m1", ["depth", "segmentation"])
def test_m2_error_statistics_against_ground_truth(world: SimWorld, m1: M1) -> None:
    """M2 is as accurate on the depth detector's masks (the camera-only M1) as on the segmentation buffer's."""
    world.reset()
    rt = PerceptionRuntime(world, config=PerceptionConfig(seed=11, m1=m1))
    rng = np.random.default_rng(5)
    stats = {}
    for part in PARTS:
        err = _errors(world, rt, part, 8, rng)
        assert len(err) >= 6
        xy = np.linalg.norm(err[:, :2], axis=1)
        stats[part] = (
            float(xy.mean()),
            float(xy.max()),
            float(np.abs(err[:, 2]).max()),
            float(np.abs(err[:, 3]).max()),
        )
    world.reset()
    for _part, (mean_xy, max_xy, max_z, max_yaw) in stats.items():
        # gears: a circle fit to the rim; the plate: a rectangle fit to its outline
        assert mean_xy < 0.003, stats  # ~1–2 mm, like FoundationPose on a good view
        assert max_xy < 0.005, stats
        assert max_z < 0.003, stats
        assert max_yaw < math.radians(3), stats
    assert max(s[0] for s in stats.values()) > 0.0003, stats  # the error is real, not zero
    rt.close()


def test_missing_or_tiny_masks_give_no_pose(world: SimWorld, rt: PerceptionRuntime) -> None:
    world.reset()
    frame, _ = rt.frame(errors=False)
    est = PoseEstimator(rt.scene, rt.camera)
    assert est.estimate("gear1", None, frame.depth, 0.0) is None
    speck = np.zeros(frame.shape, bool)
    speck[100:104, 100:105] = True
    tiny = InstanceMask(number=1, pixels=speck, area=20, centroid=(102, 101.5), depth=0.8, bbox=(100, 100, 105, 104))
    assert est.estimate("gear1", tiny, frame.depth, 0.0) is None


def test_half_hidden_gear_is_found_from_its_rim(world: SimWorld, rt: PerceptionRuntime) -> None:
    world.reset()
    frame, truth = rt.frame(errors=False)
    mask = mask_of(world, rt.camera, frame, truth, "gear1")
    assert mask is not None
    cut = int(mask.centroid[0])
    half = mask.pixels.copy()
    half[:, :cut] = False  # the left half hidden …
    depth = frame.depth.copy()
    depth[:, :cut][mask.pixels[:, :cut]] -= 0.05  # … by something 5 cm closer (a finger, the arm)
    hidden = InstanceMask(1, half, int(half.sum()), mask.centroid, mask.depth, mask.bbox)
    true_xy = world.body_pose("gear1")[0][:2]
    full = rt.estimator.estimate("gear1", mask, frame.depth, 0.0)
    part = rt.estimator.estimate("gear1", hidden, depth, 0.0)
    centroid_only = PoseEstimator(rt.scene, rt.camera, PoseConfig(min_arc=1.1)).estimate("gear1", hidden, depth, 0.0)
    assert full is not None and part is not None and centroid_only is not None
    assert full.fit == "circle" and full.arc > 0.8 and 0.8 < full.completeness < 1.4
    assert part.completeness < 0.6 and part.fit == "circle" and 0.4 <= part.arc < 0.7
    assert np.linalg.norm(np.asarray(part.pose.position[:2]) - true_xy) < 0.003  # the rim fit is not fooled
    assert np.linalg.norm(np.asarray(centroid_only.pose.position[:2]) - true_xy) > 0.01  # the centroid is
    assert trusted(part, UpdateRules()) and not trusted(centroid_only, UpdateRules())


def test_half_hidden_plate_is_found_from_its_outline(world: SimWorld, rt: PerceptionRuntime) -> None:
    world.reset()
    frame, truth = rt.frame(errors=False)
    mask = mask_of(world, rt.camera, frame, truth, "cover_plate")
    assert mask is not None
    cut = int(mask.centroid[0]) + 5
    part = mask.pixels.copy()
    part[:, :cut] = False  # more than half of the plate hidden …
    depth = frame.depth.copy()
    depth[:, :cut][mask.pixels[:, :cut]] -= 0.08  # … by something 8 cm closer (the arm over it)
    hidden = InstanceMask(1, part, int(part.sum()), mask.centroid, mask.depth, mask.bbox)
    true_pos, true_quat = world.body_pose("cover_plate")
    true_yaw = 2 * math.atan2(float(true_quat[3]), float(true_quat[0]))
    est = rt.estimator.estimate("cover_plate", hidden, depth, 0.0)
    assert est is not None and est.fit == "rect" and est.completeness < 0.6
    assert np.linalg.norm(np.asarray(est.pose.position[:2]) - true_pos[:2]) < 0.004
    assert abs(wrap_half_turn(est.pose.yaw - true_yaw)) < math.radians(2)
    assert trusted(est, UpdateRules())


def test_fit_circle_on_a_partial_noisy_arc() -> None:
    rng = np.random.default_rng(1)
    a = rng.uniform(-0.3, 2.2, 80)  # 143° of rim
    xy = np.stack([0.4 + 0.03 * np.cos(a), -0.1 + 0.03 * np.sin(a)], axis=1) + rng.normal(0, 0.0007, (80, 2))
    bore = np.stack([0.4 + 0.0075 * np.cos(a[:15]), -0.1 + 0.0075 * np.sin(a[:15])], axis=1)
    fit = fit_circle(np.vstack([xy, bore]), 0.03, np.array([0.41, -0.09]))
    assert fit is not None
    center, arc, inliers = fit
    assert inliers == pytest.approx(80 / 95, abs=0.03)  # the bore's points are outliers
    assert np.linalg.norm(center - [0.4, -0.1]) < 0.001
    assert arc == pytest.approx(143 / 360, abs=0.05)
    assert fit_circle(xy[:5], 0.03, np.array([0.4, -0.1])) is None


def test_retrieve_pose_and_pose_source(world: SimWorld) -> None:
    world.reset()
    frame = None
    r = PerceptionRuntime(world, config=PerceptionConfig(seed=2))
    frame = r.first_frame
    assert isinstance(r.match, MatchResult) and all(isinstance(p, MaskMatch) for p in r.match.pairs)
    pose = r.retrieve_pose("gear2")
    assert pose is not None
    assert math.dist(pose.position, world.body_pose("gear2")[0]) < 0.006
    assert r.memory.anchors["gear2"] == pose.position
    shaft = r.pose("shaft1")
    assert shaft is not None and np.allclose(shaft[0], r.scene.object("shaft1").pose.position)
    pos_quat = r.pose("gear2")
    assert pos_quat is not None and np.allclose(pos_quat[0], pose.position)
    r.update_state(WorldState(), None, moving={"gear3"})  # the robot carries gear3 in this frame
    world.set_body_pose("gear3", (0.4, 0.0, -0.4))
    r.update_state(WorldState(), None)
    assert r.pose("gear3") is None  # not seen since it was moved: unknown, not the stale pose
    r.forget("gear2")
    assert r.pose("gear2") is None
    world.set_body_pose("gear2", (0.4, 0.0, -0.4))  # gone from view
    world.step_physics(1)
    r.observe()
    world.step_physics(1)
    assert r.retrieve_pose("gear2") is None
    assert frame.t == 0.0
    r.close()


def test_gear_under_a_stacked_gear_is_found_from_its_lower_layer(world: SimWorld, rt: PerceptionRuntime) -> None:
    world.reset()
    scene = world.scene
    shaft = scene.object("shaft2").pose.position
    base = scene.object("base_plate")
    z0 = base.pose.position[2] + base.geometry.size[2]  # type: ignore[union-attr]
    compound = scene.object("compound_gear").geometry
    world.set_body_pose("compound_gear", (shaft[0], shaft[1], z0))
    world.set_body_pose("gear2", (shaft[0], shaft[1], z0 + compound.thickness + compound.layers[0][1]))  # type: ignore[union-attr]
    frame, truth = rt.frame(errors=False)
    for name in ("compound_gear", "gear2"):
        mask = mask_of(world, rt.camera, frame, truth, name)
        est = rt.estimator.estimate(name, mask, frame.depth, 0.0)
        assert est is not None and est.fit == "circle" and trusted(est, UpdateRules())
        assert np.linalg.norm(est.position - world.body_pose(name)[0]) < 0.003, (name, est)
    world.reset()
