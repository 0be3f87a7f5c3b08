"""Perception and matching for shapes other than the gearset's: a block, a drum (cylinder) and a lever (a
bar with a hole), on the Cranfield fixture. M2 poses them from the shape's footprint (a circle for the
drum, a rectangle for the block and the lever), the vacancy check samples their faces clear of the
lever's hole, and the descriptor names them — none of it knows the shapes by class.

Ground truth (the simulator's body poses and segmentation) is read only here, to score.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest

from matching.descriptor import DescriptorMatcher, expected_shape
from matching.detect import detect
from matching.layouts import TrialWorld, truth
from perception.runtime import PerceptionConfig, PerceptionRuntime
from perception.update_state import UpdateRules, trusted
from perception.vacancy import face_points, looks_through
from schemas.scene import Scene
from schemas.shapes import footprint_period, wrap_period
from sim.world import SimWorld
from specs import load_scene
from tests.perception.scoring import mask_of

PARTS = ("block", "drum", "lever")


def shapes_scene() -> Scene:
    """The Cranfield fixture and tools with three parts of other shapes."""
    base = load_scene("cranfield").model_dump(mode="json")
    keep = [o for o in base["objects"] if o["kind"] != "part"]
    look = {"material": "dark_steel", "rgba": [0.5, 0.51, 0.54, 1.0], "specular": 0.6, "shininess": 0.5}
    parts = [
        {"id": "block", "kind": "part", "geometry": {"shape": "box", "size": [0.05, 0.03, 0.025]},
         "pose": {"position": [0.30, 0.18, 0.0], "yaw": 0.4}, "appearance": look},
        {"id": "drum", "kind": "part", "geometry": {"shape": "cylinder", "radius": 0.02, "height": 0.03},
         "pose": {"position": [0.36, -0.12, 0.0]}, "appearance": look},
        {"id": "lever", "kind": "part",
         "geometry": {"shape": "bar", "size": [0.024, 0.11, 0.008], "holes": [[0.0, 0.0]], "hole_radius": 0.0085},
         "pose": {"position": [0.26, -0.02, 0.0], "yaw": -0.3},
         "appearance": {**look, "material": "brass", "rgba": [0.78, 0.62, 0.28, 1.0]}},
    ]  # fmt: skip
    base.update(
        name="shapes",
        objects=keep + parts,
        constraints=[f"can_manipulate(panda_hand, {p})" for p in PARTS],
    )
    return Scene.model_validate(base)


@pytest.fixture(scope="module")
def scene() -> Scene:
    return shapes_scene()


@pytest.fixture(scope="module")
def world(scene: Scene) -> Iterator[SimWorld]:
    w = SimWorld(scene)
    yield w
    w.close()


@pytest.fixture(scope="module")
def rt(world: SimWorld) -> Iterator[PerceptionRuntime]:
    world.reset()
    # the depth M1: any shape from the camera alone. The yaw bound below sits at the noise's tail for either M1:
    # over noise seeds 5-8, 2 of 24 block poses miss it on depth, 2 of 24 on segmentation (one a centroid fit)
    r = PerceptionRuntime(world, config=PerceptionConfig(seed=7, m1="depth"))
    yield r
    r.close()


def _yaw(world: SimWorld, name: str) -> float:
    quat = world.body_pose(name)[1]
    return 2 * math.atan2(quat[3], quat[0])


@pytest.mark.parametrize("part", PARTS)
def test_m2_poses_every_shape_from_its_footprint(world: SimWorld, rt: PerceptionRuntime, part: str) -> None:
    rng = np.random.default_rng(3)
    geo = world.scene.object(part).solid
    period = footprint_period(geo)
    errors = []
    for k in range(6):
        for i, other in enumerate(PARTS):
            if other != part:
                world.set_body_pose(other, (0.3 + 0.1 * i, 0.0, -0.4))
        x, y, yaw = rng.uniform(0.26, 0.4), rng.uniform(-0.2, 0.2), rng.uniform(-math.pi, math.pi)
        world.set_body_pose(part, (x, y, 0.0), (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)))
        frame, seen = rt.frame(errors=False)
        mask = mask_of(world, rt.camera, frame, seen, part)
        est = rt.estimator.estimate(part, mask, frame.depth, float(k))
        assert est is not None
        assert est.round == (period == 0.0)
        assert est.fit == ("circle" if est.round else "rect")
        assert trusted(est, UpdateRules()), est
        dyaw = wrap_period(est.pose.yaw - _yaw(world, part), period) if period else 0.0
        errors.append([*(np.asarray(est.pose.position) - world.body_pose(part)[0]), dyaw])
    err = np.abs(np.asarray(errors))
    assert err[:, :2].max() < 0.004, err  # centre within 4 mm
    assert err[:, 2].max() < 0.004, err  # bottom face from the CAD height
    assert err[:, 3].max() < math.radians(3), err  # yaw modulo the footprint's symmetry


def test_a_vacated_place_is_seen_through_for_every_shape(world: SimWorld, rt: PerceptionRuntime) -> None:
    layout = {"block": (0.30, 0.18, 0.4), "drum": (0.36, -0.12, 0.0), "lever": (0.26, -0.02, -0.3)}
    for name, (x, y, yaw) in layout.items():
        world.set_body_pose(name, (x, y, 0.0), (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)))
    frame, seen = rt.frame(errors=False)
    estimates = {}
    for name in PARTS:
        mask = mask_of(world, rt.camera, frame, seen, name)
        est = rt.estimator.estimate(name, mask, frame.depth, 0.0)
        assert est is not None
        estimates[name] = est
        obj = world.scene.object(name)
        pts = face_points(obj, est)
        assert len(pts) >= 8
        # every sample lies on material: off the lever's hole
        local = pts[:, :2] - np.asarray(est.pose.position[:2])
        for hole in obj.holes():
            assert (np.hypot(*(local - hole.position[:2]).T) > hole.radius).all()
        assert looks_through(obj, est, frame.depth, rt.camera) is False  # it is there
    for i, name in enumerate(PARTS):
        world.set_body_pose(name, (1.6 + 0.2 * i, 1.6, 0.0))  # carried out of view
    frame, _ = rt.frame(errors=False)
    for name in PARTS:
        assert looks_through(world.scene.object(name), estimates[name], frame.depth, rt.camera) is True


def test_the_descriptor_names_every_shape(scene: Scene) -> None:
    shapes = {n: expected_shape(scene, n) for n in PARTS}
    assert shapes["drum"].major == pytest.approx(0.04) and shapes["drum"].area == pytest.approx(math.pi * 0.02**2)
    assert shapes["block"].high_fraction == 1.0 and shapes["lever"].high_fraction == 0.0  # 25 mm, 8 mm tall
    tw = TrialWorld(scene)
    try:
        for seed in range(3):
            cap = tw.capture(seed)
            det = detect(cap.rgb, cap.depth, cap.camera, scene)
            gt = truth(tuple((m.number, m.pixels) for m in det.masks), cap)
            assert sorted(n for n in gt.values() if n) == sorted(PARTS), (seed, gt)
            got = DescriptorMatcher().match(det, scene, {}).as_dict()
            assert got == {m: n for m, n in gt.items() if n}, (seed, got, gt)
    finally:
        tw.close()
