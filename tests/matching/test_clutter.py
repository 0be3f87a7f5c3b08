"""Cluttered views: distractors render and occlude but are never parts, parts may touch but never
overlap, a view is deterministic per seed, and the plain views are untouched by the clutter mode."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest

from matching.base import part_names
from matching.clutter import HIDDEN_GROUP, PREFIX, SHOWN_GROUP, ClutterConfig, sample_distractors, sample_parts
from matching.detect import detect
from matching.errors import MatchError
from matching.layouts import DISTRACTOR_LABEL, Capture, TrialWorld, mask_truth, truth
from matching.placement import TrialConfig, in_free_area, part_discs
from schemas.scene import Scene
from specs import load_scene

SEEDS = (0, 1, 2, 3)
Poses = dict[str, tuple[float, float, float]]
View = tuple[Capture, Poses]


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


@pytest.fixture(scope="module")
def plain_before(scene: Scene) -> Capture:
    """A plain view rendered before any clutter world exists."""
    tw = TrialWorld(scene)
    try:
        return tw.capture(3)
    finally:
        tw.close()


@pytest.fixture(scope="module")
def world(scene: Scene, plain_before: Capture) -> Iterator[TrialWorld]:
    tw = TrialWorld(scene, clutter=ClutterConfig())
    yield tw
    tw.close()


@pytest.fixture(scope="module")
def views(world: TrialWorld) -> list[View]:
    """Cluttered captures with the part and distractor poses the world held when each was taken."""
    out = []
    for seed in SEEDS:
        cap = world.capture(seed)
        out.append((cap, _poses(world)))
    return out


def _geom_groups(world: TrialWorld, body: str) -> set[int]:
    """Render groups of a pool body's three geoms."""
    m = world.world.model
    adr = int(m.body(body).geomadr[0])
    return {int(g) for g in m.geom_group[adr : adr + 3]}


def _poses(world: TrialWorld) -> Poses:
    """(x, y, yaw) of every part and of every shown distractor body."""
    out = {}
    for name in world.world.names("body"):
        if name.startswith(PREFIX):
            if SHOWN_GROUP not in _geom_groups(world, name):
                continue
        elif name not in part_names(world.scene):
            continue
        pos, q = world.world.body_pose(name)
        out[name] = (float(pos[0]), float(pos[1]), 2.0 * math.atan2(float(q[3]), float(q[0])))
    return out


def test_distractors_render_above_the_table(views: list[View], world: TrialWorld) -> None:
    cfg = ClutterConfig()
    for cap, poses in views:
        shown = [n for n in poses if n.startswith(PREFIX)]
        assert cfg.count[0] <= len(shown) <= cfg.count[1], shown
        assert cap.distractor.sum() > 300, "distractors must be seen"
        # they are solid in depth: most of their pixels stand above the table, like a part's
        z = cap.camera.backproject(cap.depth)[..., 2][cap.distractor]
        assert np.mean(z > 0.003) > 0.5
        for name in shown:
            x, y, _ = poses[name]
            assert in_free_area((x, y, 0.0), TrialConfig()), f"{name} at ({x:.3f}, {y:.3f}) is off the free area"


def test_distractors_have_their_staged_height(world: TrialWorld, scene: Scene) -> None:
    cap = world.capture(SEEDS[2])
    m = world.world.model
    tops = []
    for name in _poses(world):
        if not name.startswith(PREFIX):
            continue
        adr = int(m.body(name).geomadr[0])
        for g in range(adr, adr + 3):
            if m.geom_group[g] == SHOWN_GROUP:
                half = m.geom_size[g][1] if m.geom(g).name.endswith("_cyl") else m.geom_size[g][2]
                tops.append(float(m.geom_pos[g][2] + half))
    z = cap.camera.backproject(cap.depth)[..., 2][cap.distractor]
    # the tallest distractor's top face is seen from above: its height shows in depth
    assert abs(float(np.percentile(z, 99)) - max(tops)) < 0.004, (np.percentile(z, 99), tops)


def test_distractors_are_never_parts(views: list[View], world: TrialWorld, scene: Scene) -> None:
    assert world.world.names("body").count(f"{PREFIX}0") == 1
    assert not any(n.startswith(PREFIX) for n in part_names(scene))
    for cap, _ in views:
        assert cap.names == part_names(scene)
        assert set(np.unique(cap.labels)) <= {DISTRACTOR_LABEL, -1, *range(len(cap.names))}
        assert mask_truth(cap.labels, cap.names, cap.distractor) is None
        for k, name in enumerate(cap.names):
            part = cap.labels == k
            # a part mask that bleeds into a little distractor is still that part
            bleed = np.zeros_like(part)
            bleed.flat[np.flatnonzero(cap.distractor)[: int(part.sum()) // 3]] = True
            assert mask_truth(cap.labels, cap.names, part | bleed) == name
    cap, _ = views[0]
    det = detect(cap.rgb, cap.depth, cap.camera, scene)
    gt = truth(tuple((m.number, m.pixels) for m in det.masks), cap)
    mostly = [m.number for m in det.masks if cap.distractor[m.pixels].mean() >= 0.5]
    assert mostly, "the class-agnostic detector should see some distractor (that is the point of the clutter)"
    assert all(gt[n] is None for n in mostly), gt


def test_cluttered_capture_is_deterministic(world: TrialWorld, views: list[View]) -> None:
    first, poses = views[1]
    world.capture(7)  # another view in between must not leak into the next
    again = world.capture(SEEDS[1])
    assert np.array_equal(first.rgb, again.rgb)
    assert np.array_equal(first.depth, again.depth)
    assert np.array_equal(first.labels, again.labels)
    assert first.occluded == again.occluded
    assert _poses(world) == poses
    assert not np.array_equal(views[0][0].labels, views[1][0].labels)


def test_staged_parts_never_interpenetrate(views: list[View], scene: Scene) -> None:
    for _, poses in views:
        discs = {n: part_discs(scene, n, p) for n, p in poses.items() if not n.startswith(PREFIX)}
        assert len(discs) == len(part_names(scene))
        _assert_apart(discs)


def test_layouts_touch_sometimes_never_overlap(scene: Scene) -> None:
    cfg, clutter = TrialConfig(), ClutterConfig()
    touching = 0
    for seed in range(120):
        rng = np.random.default_rng(seed)
        layout = sample_parts(scene, rng, cfg, clutter)
        discs = {n: part_discs(scene, n, p) for n, p in layout.items()}
        assert all(in_free_area(d, cfg) for ds in discs.values() for d in ds)
        touching += _assert_apart(discs) < 0.001
        # distractors: on the free area, off the base plate, 1 cm clear of every part
        for d in sample_distractors(scene, rng, cfg, clutter, layout):
            assert in_free_area((d.x, d.y, d.radius), cfg)
            assert d.x + d.radius < 0.49  # the base plate spans x 0.49…0.61
            gap = min(math.hypot(d.x - x, d.y - y) - d.radius - r for ds in discs.values() for x, y, r in ds)
            assert gap > clutter.part_clearance
    assert 0.15 * 120 < touching < 0.6 * 120, touching


def _assert_apart(discs: dict[str, list[tuple[float, float, float]]]) -> float:
    """Assert no two parts' footprint discs overlap; the smallest gap between parts."""
    names = sorted(discs)
    smallest = math.inf
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            for ax, ay, ar in discs[a]:
                for bx, by, br in discs[b]:
                    gap = math.hypot(ax - bx, ay - by) - ar - br
                    assert gap > 0.0, f"{a} and {b} overlap by {-gap:.4f} m"
                    smallest = min(smallest, gap)
    return smallest


def test_lights_are_tinted(world: TrialWorld, views: list[View]) -> None:
    diffuse = world.world.model.light_diffuse
    assert np.ptp(diffuse, axis=1).max() > 0.01, "the lights should not stay grey"


def test_plain_capture_is_unaffected(scene: Scene, world: TrialWorld, plain_before: Capture) -> None:
    plain = TrialWorld(scene)
    try:
        bodies = plain.world.names("body")
        assert not any(b.startswith(PREFIX) for b in bodies)
        assert int(plain.world.model.nbody) == int(world.world.model.nbody) - ClutterConfig().pool
        cap = plain.capture(3)
    finally:
        plain.close()
    assert not cap.distractor.any()
    assert np.array_equal(cap.rgb, plain_before.rgb)
    assert np.array_equal(cap.depth, plain_before.depth)
    assert np.array_equal(cap.labels, plain_before.labels)
    assert cap.occluded == plain_before.occluded
    assert cap.camera == plain_before.camera


def test_unused_pool_bodies_are_hidden(world: TrialWorld, views: list[View]) -> None:
    world.capture(SEEDS[0])
    groups = [_geom_groups(world, f"{PREFIX}{k}") for k in range(ClutterConfig().pool)]
    shown = [g for g in groups if SHOWN_GROUP in g]
    assert len(shown) == sum(n.startswith(PREFIX) for n in views[0][1])
    assert all(g == {HIDDEN_GROUP} for g in groups if SHOWN_GROUP not in g)
    # a hidden body is parked under the table as well
    for k, g in enumerate(groups):
        if g == {HIDDEN_GROUP}:
            assert world.world.body_pose(f"{PREFIX}{k}")[0][2] < -0.1


def test_bad_config_is_refused() -> None:
    with pytest.raises(MatchError, match="count"):
        ClutterConfig(count=(2, 6), pool=4)
    with pytest.raises(MatchError, match="light_scale"):
        ClutterConfig(light_scale=(1.5, 0.5))
