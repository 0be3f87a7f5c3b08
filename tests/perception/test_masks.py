"""M1 masks: anonymous part masks from the real MuJoCo render, with drop-outs and merges."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from perception.masks import GEOM_TYPE, MaskConfig, MaskGenerator, PerceptionError, layout_from_model
from perception.render import DepthSegRenderer
from sim.world import SimWorld

PARTS = ("gear1", "compound_gear", "gear2", "gear3", "cover_plate")


@pytest.fixture(scope="module")
def world() -> Iterator[SimWorld]:
    w = SimWorld()
    yield w
    w.close()


@pytest.fixture(scope="module")
def renderer(world: SimWorld) -> Iterator[DepthSegRenderer]:
    r = DepthSegRenderer(world.model, "realsense", 320, 240)
    yield r
    r.close()


@pytest.fixture(autouse=True)
def _reset(world: SimWorld) -> None:
    world.reset()


def test_one_render_pass_matches_the_world_renders(world: SimWorld, renderer: DepthSegRenderer) -> None:
    seg, depth = renderer.render(world.data)
    ref_seg = world.render("realsense", segmentation=True, width=320, height=240)
    ref_depth = world.render("realsense", depth=True, width=320, height=240)
    assert np.array_equal(seg, ref_seg)
    assert np.allclose(depth, ref_depth, atol=1e-5)


def test_masks_are_anonymous_parts_only(world: SimWorld, renderer: DepthSegRenderer) -> None:
    layout = layout_from_model(world.model, world.scene)
    assert set(layout.objects) == set(PARTS)
    seg, depth = renderer.render(world.data)
    frame, truth = MaskGenerator(layout, MaskConfig.perfect()).generate(seg, depth, 0.0)
    assert [m.number for m in frame.masks] == list(range(1, 6))
    assert sorted(n for names in truth.names.values() for n in names) == sorted(PARTS)
    us = [m.centroid[0] for m in frame.masks]
    assert us == sorted(us)  # numbered left to right: the number carries no identity
    part_bodies = {world.model.body(p).id for p in PARTS}
    for m in frame.masks:
        ids = seg[..., 0][m.pixels]
        assert np.all(seg[..., 1][m.pixels] == GEOM_TYPE)
        assert {int(world.model.geom_bodyid[g]) for g in np.unique(ids)} <= part_bodies  # no table, robot, shafts
        assert m.area == int(m.pixels.sum()) and m.area >= 25


def reach_into_view(world: SimWorld) -> None:
    """Bend the arm so that the hand hangs over the base plate, in the camera's view."""
    for joint, q in (("joint2", 0.4), ("joint4", -2.0), ("joint6", 2.4)):
        world.data.joint(joint).qpos[0] = q
    world.forward()


def _behind_hand(world: SimWorld, renderer: DepthSegRenderer, lateral: float) -> np.ndarray:
    """A point 12 cm behind the Panda hand as the camera sees it, shifted sideways."""
    reach_into_view(world)
    cam = renderer.camera_model(world.data).pos
    hand = world.body_pose("hand")[0]
    ray = (hand - cam) / np.linalg.norm(hand - cam)
    side = np.cross(ray, [0.0, 0.0, 1.0])
    return hand + 0.12 * ray + lateral * side / np.linalg.norm(side) - np.array([0.0, 0.0, 0.01])


def test_drop_outs_follow_arm_occlusion(world: SimWorld, renderer: DepthSegRenderer) -> None:
    world.set_body_pose("gear2", _behind_hand(world, renderer, lateral=0.03))
    layout = layout_from_model(world.model, world.scene)
    seg, depth = renderer.render(world.data)
    clean, truth = MaskGenerator(layout, MaskConfig.perfect()).generate(seg, depth, 0.0)
    occ = {truth.names[m.number][0]: m.occlusion for m in clean.masks}
    assert occ["gear2"] > 0.15, occ  # the arm covers part of its rim
    clear = [k for k, v in occ.items() if v == 0.0]
    assert len(clear) >= 2, occ  # parts away from the arm are not occluded
    gen = MaskGenerator(layout, MaskConfig(dropout_p=0.0, occluded_dropout_p=1.0, merge_occluded_p=0.0), seed=3)
    dropped = dict.fromkeys(occ, 0)
    for _ in range(60):
        _, t = gen.generate(seg, depth, 0.0)
        for name in t.dropped:
            dropped[name] += 1
    for name, v in occ.items():
        assert dropped[name] / 60 == pytest.approx(v, abs=0.15), (name, v, dropped)
    assert all(dropped[p] == 0 for p in clear)


def test_touching_masks_merge(world: SimWorld, renderer: DepthSegRenderer) -> None:
    x, y, _ = world.body_pose("gear3")[0]
    world.set_body_pose("gear2", [x, y + 0.022 + 0.03 + 0.002, 0.0])  # pitch circles almost touching
    layout = layout_from_model(world.model, world.scene)
    seg, depth = renderer.render(world.data)
    apart, _ = MaskGenerator(layout, MaskConfig.perfect()).generate(seg, depth, 0.0)
    assert len(apart.masks) == 5
    merging = MaskConfig(dropout_p=0.0, occluded_dropout_p=0.0, merge_touching_p=1.0, merge_occluded_p=1.0)
    fused, truth = MaskGenerator(layout, merging).generate(seg, depth, 0.0)
    assert len(fused.masks) == 4
    assert ("gear2", "gear3") in truth.names.values()
    both = next(m for m in fused.masks if truth.names[m.number] == ("gear2", "gear3"))
    _, apart_truth = MaskGenerator(layout, MaskConfig.perfect()).generate(seg, depth, 0.0)
    areas = {apart_truth.names[m.number][0]: m.area for m in apart.masks}
    assert both.area == areas["gear2"] + areas["gear3"]


def test_seeded_errors_are_reproducible_and_errors_off_is_clean(world: SimWorld, renderer: DepthSegRenderer) -> None:
    layout = layout_from_model(world.model, world.scene)
    seg, depth = renderer.render(world.data)
    noisy = MaskConfig(dropout_p=0.3)
    runs = [[MaskGenerator(layout, noisy, seed=7).generate(seg, depth, 0.0)[1].dropped for _ in range(1)] for _ in "ab"]
    assert runs[0] == runs[1]
    gen = MaskGenerator(layout, noisy, seed=7)
    counts = [len(gen.generate(seg, depth, 0.0)[0].masks) for _ in range(40)]
    assert min(counts) < 5 and np.mean(counts) == pytest.approx(5 * 0.7, abs=0.6)
    assert len(gen.generate(seg, depth, 0.0, errors=False)[0].masks) == 5


def test_bad_inputs_are_refused(world: SimWorld) -> None:
    layout = layout_from_model(world.model, world.scene)
    with pytest.raises(PerceptionError, match="probability"):
        MaskConfig(dropout_p=1.5)
    with pytest.raises(PerceptionError, match="segmentation must be"):
        MaskGenerator(layout).generate(np.zeros((4, 4), np.int32), np.zeros((4, 4), np.float32), 0.0)
