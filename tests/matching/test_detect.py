"""Detection on rendered RGB-D views: one numbered mask per part, touching parts split, annotated PNG."""

from __future__ import annotations

import math

import numpy as np
import pytest

from matching.annotate import annotate, png_bytes
from matching.detect import Camera, Detection, detect
from matching.layouts import Capture, TrialWorld, truth
from schemas.scene import Scene
from specs import load_scene


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


@pytest.fixture(scope="module")
def world(scene: Scene) -> TrialWorld:
    tw = TrialWorld(scene)
    yield tw
    tw.close()


@pytest.fixture(scope="module")
def views(world: TrialWorld, scene: Scene) -> list[tuple[Capture, Detection]]:
    out = []
    for seed in (0, 1, 2, 3):
        cap = world.capture(seed)
        out.append((cap, detect(cap.rgb, cap.depth, cap.camera, scene)))
    return out


def test_one_mask_per_part_numbered_in_order(views: list[tuple[Capture, Detection]], scene: Scene) -> None:
    for cap, det in views:
        gt = truth(tuple((m.number, m.pixels) for m in det.masks), cap)
        assert det.numbers == tuple(range(1, len(scene.ids("part")) + 1))
        assert sorted(n for n in gt.values() if n) == sorted(scene.ids("part")), gt
        for m in det.masks:
            assert (m.points[:, 2] > 0.003).all() and (m.points[:, 2] < 0.046).all()


def test_fixed_objects_are_not_parts(views: list[tuple[Capture, Detection]]) -> None:
    # the base plate (known pose, x 0.49..0.61) and its shafts never become masks
    for _, det in views:
        for m in det.masks:
            x = np.median(m.points[:, 0])
            assert x < 0.48, f"mask {m.number} at x={x:.3f} lies on the base plate"


def test_camera_projection_round_trip(views: list[tuple[Capture, Detection]]) -> None:
    cap, _ = views[0]
    cam: Camera = cap.camera
    pts = cam.backproject(cap.depth)
    uv = cam.project(pts[100:110, 200:210])
    grid = np.stack(np.meshgrid(np.arange(200, 210), np.arange(100, 110)), axis=-1)
    assert np.abs(uv - grid).max() < 1e-6


def test_touching_parts_are_split(world: TrialWorld, scene: Scene) -> None:
    world.capture(5)
    world.home_arm()
    w = world.world
    # gear1 and gear2 side by side across the view, teeth touching (tip radii 47.5 + 32.5 mm)
    ident = (1.0, 0.0, 0.0, 0.0)
    w.set_body_pose("gear1", (0.32, 0.10, 0.0), ident)
    w.set_body_pose("gear2", (0.32, 0.10 - 0.0795, 0.0), ident)
    w.set_body_pose("gear3", (0.25, -0.25, 0.0), ident)
    w.set_body_pose("compound_gear", (0.40, 0.27, 0.0), ident)
    w.set_body_pose("cover_plate", (0.24, -0.05, 0.0), (math.cos(0.7), 0.0, 0.0, math.sin(0.7)))
    cap = world.shoot(np.random.default_rng(0))
    det = detect(cap.rgb, cap.depth, cap.camera, scene)
    gt = truth(tuple((m.number, m.pixels) for m in det.masks), cap)
    assert sorted(n for n in gt.values() if n) == sorted(scene.ids("part")), gt
    assert len(det.masks) == 5


def test_annotated_image_marks_every_mask(views: list[tuple[Capture, Detection]]) -> None:
    cap, det = views[0]
    img = annotate(det, {1: "gear1"})
    assert img.shape == cap.rgb.shape and img.dtype == np.uint8
    for m in det.masks:
        assert np.abs(img[m.pixels].astype(int) - cap.rgb[m.pixels].astype(int)).mean() > 10
    outside = ~np.any([m.pixels for m in det.masks], axis=0)
    assert (img[outside] == cap.rgb[outside]).mean() > 0.97
    assert png_bytes(img)[:8] == b"\x89PNG\r\n\x1a\n"


def test_fragments_behind_an_occluder_are_one_mask() -> None:
    from matching.detect import DetectConfig, _merge_occluded
    from matching.sizes import Surface

    labels = np.zeros((60, 100), np.int32)
    labels[20:40, 10:45] = 1
    labels[20:40, 55:90] = 2
    depth = np.full((60, 100), 0.80, np.float32)
    depth[:, 45:55] = 0.70  # a finger in front, between the two fragments
    # 1 mm per pixel on the table: the two fragments span 8 cm together
    ys, xs = np.mgrid[0:60, 0:100]
    points = np.stack([xs * 0.001, ys * 0.001, np.where(labels > 0, 0.012, 0.0)], axis=-1)
    gears = (Surface(0.012, 0.095), Surface(0.006, 0.28))
    merged = _merge_occluded(labels, depth, points, gears, DetectConfig())
    assert merged.max() == 1 and (merged[labels > 0] == 1).all()
    narrow = (Surface(0.012, 0.05), Surface(0.006, 0.28))  # two gears behind one hand: wider than any gear
    assert _merge_occluded(labels, depth, points, narrow, DetectConfig()).max() == 2
    points[..., 2][labels == 2] = 0.006  # a plate and a gear behind the same hand stay two parts
    assert _merge_occluded(labels, depth, points, gears, DetectConfig()).max() == 2
    points[..., 2][labels == 2] = 0.012
    depth[:, 45:55] = 0.81  # only table between them: two parts
    assert _merge_occluded(labels, depth, points, gears, DetectConfig()).max() == 2


def test_touching_gears_on_a_busy_bench_are_two_masks(scene: Scene) -> None:
    # cluttered views 0 and 9 each place two gears side by side: together convex enough to pass for one
    # blob, but wider than any gear; the detector must split them (distractor masks may remain)
    from matching.clutter import ClutterConfig
    from matching.study import detection_right

    tw = TrialWorld(scene, clutter=ClutterConfig())
    try:
        for seed in (0, 9):
            cap = tw.capture(seed)
            det = detect(cap.rgb, cap.depth, cap.camera, scene)
            gt = truth(tuple((m.number, m.pixels) for m in det.masks), cap)
            assert detection_right(gt, set(scene.ids("part"))), (seed, gt)
    finally:
        tw.close()


def test_a_bar_cut_in_two_by_its_own_hole_is_one_mask() -> None:
    """The pendulum's hole leaves 3.5 mm strips either side, which the depth filter and opening drop: the two
    halves are joined because together they have the bar's extents and the gap is no wider than its hole."""
    from matching.holes import holed_faces

    cranfield = load_scene("cranfield")
    bar = next(f for f in holed_faces(cranfield) if f.major == pytest.approx(0.11))
    assert (bar.minor, bar.hole) == (pytest.approx(0.024), pytest.approx(0.017))
    tw = TrialWorld(cranfield)
    try:
        cap = tw.capture(22)  # the pendulum lies free, seen whole
    finally:
        tw.close()
    det = detect(cap.rgb, cap.depth, cap.camera, cranfield)
    gt = truth(tuple((m.number, m.pixels) for m in det.masks), cap)
    assert sorted(n for n in gt.values() if n) == sorted(cranfield.ids("part"))
