"""M1 tracking on the real render: seeding, continuity, losses under merges, swaps, re-detection.

These run on the segmentation ablation's masks: its seeded errors (drop-outs, merges) are what the tracker is
tested against, and its truth scores which mask is which part."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from perception.masks import MaskConfig, PerceptionError
from perception.runtime import PerceptionConfig, PerceptionRuntime
from perception.tracker import MaskObservation, Tracker
from schemas.match import MaskMatch, MatchResult
from sim.world import SimWorld

MERGING = MaskConfig(dropout_p=0.0, occluded_dropout_p=0.0, merge_touching_p=1.0, merge_occluded_p=1.0)
HIDDEN = (0.4, 0.0, -0.3)  # under the table: out of the camera's sight


@pytest.fixture(scope="module")
def world() -> Iterator[SimWorld]:
    w = SimWorld()
    yield w
    w.close()


def runtime(world: SimWorld, **kw: object) -> PerceptionRuntime:
    world.reset()
    return PerceptionRuntime(world, config=PerceptionConfig.noiseless(m1="segmentation", **kw))


def seen_as(rt: PerceptionRuntime, m1: MaskObservation, name: str) -> tuple[str, ...] | None:
    """What the mask the tracker calls ``name`` really shows (scoring only)."""
    mask = m1.tracks[name].mask
    assert rt.last_truth is not None
    return None if mask is None else rt.last_truth.names[mask.number]


def test_spec_prior_seed_names_every_part_correctly(world: SimWorld) -> None:
    rt = runtime(world)
    assert rt.match.matcher == "spec_prior"
    assert len(rt.match.pairs) == 5
    for pair in rt.match.pairs:
        assert rt.first_truth.names[pair.mask] == (pair.name,)
    rt.close()


def test_tracks_follow_moving_parts_through_drop_outs(world: SimWorld) -> None:
    world.reset()
    rt = PerceptionRuntime(world, config=PerceptionConfig(seed=4, m1="segmentation", masks=MaskConfig(dropout_p=0.2)))
    start = world.body_pose("gear2")[0]
    lost_frames = 0
    for k in range(1, 16):
        world.set_body_pose("gear2", start + np.array([0.008 * k, 0.004 * k, 0.0]))
        m1, _ = rt.observe(now=0.1 * k)
        for name, track in m1.tracks.items():
            if track.lost:
                lost_frames += 1
                assert track.last_seen < 0.1 * k
            else:
                assert seen_as(rt, m1, name) == (name,)
    assert lost_frames > 0  # drop-outs happened, and every track came back to its own part
    rt.close()


def _glide(world: SimWorld, rt: PerceptionRuntime, moves: dict[str, np.ndarray], frames: int) -> None:
    starts = {n: world.body_pose(n)[0] for n in moves}
    for a in np.linspace(0, 1, frames)[1:]:
        for n, goal in moves.items():
            world.set_body_pose(n, starts[n] + (goal - starts[n]) * a)
        rt.observe()


def test_crossing_parts_merge_lose_a_track_and_recover_it(world: SimWorld) -> None:
    rt = runtime(world, masks=MERGING)
    _glide(world, rt, {"gear2": np.array([0.42, 0.12, 0.0]), "gear3": np.array([0.42, -0.12, 0.03])}, 8)
    lost_during = []
    for k in range(13):
        y = 0.12 - 0.02 * k
        world.set_body_pose("gear2", [0.42, y, 0.0])
        world.set_body_pose("gear3", [0.42, -y, 0.03])  # passes over gear2
        m1, _ = rt.observe()
        lost_during.append(m1.tracks["gear3"].lost or m1.tracks["gear2"].lost)
        if m1.tracks["gear2"].mask is not None and m1.tracks["gear3"].lost:
            assert seen_as(rt, m1, "gear2") == ("gear2", "gear3")  # the fused mask went to one track
    assert any(lost_during[4:9]) and not lost_during[0]
    assert not m1.tracks["gear3"].lost and seen_as(rt, m1, "gear3") == ("gear3",)
    assert seen_as(rt, m1, "gear2") == ("gear2",)
    rt.close()


def test_parts_swapped_while_hidden_swap_identities(world: SimWorld) -> None:
    rt = runtime(world)
    a, b = world.body_pose("gear1")[0], world.body_pose("compound_gear")[0]
    world.set_body_pose("gear1", HIDDEN)
    world.set_body_pose("compound_gear", (0.5, 0.0, -0.3))
    for _ in range(3):
        m1, _ = rt.observe()
    assert m1.tracks["gear1"].lost and m1.tracks["compound_gear"].lost
    world.set_body_pose("gear1", b)
    world.set_body_pose("compound_gear", a)
    m1, _ = rt.observe()
    assert not m1.tracks["gear1"].lost and not m1.tracks["compound_gear"].lost
    # similar sizes, each reappearing where the other was: the tracker swaps them, as a real one would
    assert seen_as(rt, m1, "gear1") == ("compound_gear",)
    assert seen_as(rt, m1, "compound_gear") == ("gear1",)
    rt.close()


def test_lost_part_is_redetected_where_it_reappears(world: SimWorld) -> None:
    rt = runtime(world)
    home = world.body_pose("gear3")[0]
    rt.observe(now=0.0)
    world.set_body_pose("gear3", HIDDEN)
    for k in range(1, 5):
        m1, _ = rt.observe(now=0.1 * k)
        assert m1.tracks["gear3"].lost and m1.tracks["gear3"].last_seen == 0.0
        assert m1.lost("gear3") and m1.mask("gear3") is None
    world.set_body_pose("gear3", home + np.array([0.03, 0.02, 0.0]))
    m1, _ = rt.observe(now=0.5)
    assert not m1.tracks["gear3"].lost and m1.tracks["gear3"].last_seen == 0.5
    assert seen_as(rt, m1, "gear3") == ("gear3",)
    rt.close()


def test_seed_with_an_unknown_mask_is_refused(world: SimWorld) -> None:
    rt = runtime(world)
    bad = MatchResult(pairs=(MaskMatch(mask=42, name="gear1"),), matcher="test")
    with pytest.raises(PerceptionError, match="mask 42"):
        Tracker(bad, rt.first_frame)
    rt.close()
