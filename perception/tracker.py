"""M1, second half: associate anonymous masks over time with object names (the SAM2 tracking stand-in).

The tracker is seeded once from the matching stage (``MatchResult``: mask number of the first
frame → object name). Every later frame it matches the tracks it sees to the new masks by IoU,
centroid and depth continuity (Hungarian assignment, scipy); a track with no acceptable mask is
*lost* (it keeps its last mask and the time it was last seen). A lost track is re-detected from
the masks nobody claimed, by size and nearness to where it was last seen. Nothing here knows
which object a mask really shows, so merged masks, long occlusions and parts moved past each
other really produce losses and identity swaps.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import linear_sum_assignment

from perception.masks import InstanceFrame, InstanceMask, PerceptionError
from schemas.match import MatchResult

INFEASIBLE = 1e6
MERGED_SIZE = 1.5
"""A mask larger than this factor × the object's seed mask size is suspected of covering two objects."""


@dataclass(frozen=True)
class TrackerConfig:
    """Gates and weights of the frame-to-frame association (pixels refer to the render size)."""

    min_iou: float = 0.05
    """A visible track accepts a mask that overlaps it at least this much …"""
    gate_px: float = 30.0
    """… or whose centroid moved at most this many pixels."""
    depth_gate: float = 0.08
    """Largest change of a mask's median depth (m) between frames."""
    area_ratio: float = 0.45
    """Masks whose area differs by more than this factor (either way) from the track's are no match."""
    reacquire_px: float = 160.0
    """A lost track is re-detected only within this distance (pixels) of where it was last seen …"""
    reacquire_size: tuple[float, float] = (0.65, 1.5)
    """… and only by a mask whose size (area × depth²) is within this factor of the seed mask's …"""
    reacquire_extent: tuple[float, float] = (0.75, 1.25)
    """… and whose extent (outline span) is within this factor of the seed's …"""
    reappear_iou: float = 0.3
    reappear_size: float = 0.3
    """… or, for a mask overlapping the track's last mask by ``reappear_iou``, down to this factor."""


@dataclass(frozen=True)
class ObjectTrack:
    """The state of one named object's track after a frame."""

    name: str
    mask: InstanceMask | None
    """This frame's mask; ``None`` when the object was not seen in this frame."""
    last_mask: InstanceMask
    """The last mask the track was associated with."""
    last_seen: float
    """Time of the last frame the object was seen in (s)."""
    lost: bool
    ref_size: float = 0.0
    """Size (area × depth²) of the object's seed mask: what the whole object looks like …"""
    ref_extent: float = 0.0
    """… and its extent (longer bounding-box side × depth)."""

    @property
    def suspect(self) -> bool:
        """True when this frame's mask is much larger than the object: likely fused with a neighbour."""
        return self.mask is not None and self.ref_size > 0 and self.mask.size > MERGED_SIZE * self.ref_size


@dataclass(frozen=True, eq=False)
class MaskObservation:
    """M1 for one frame: the frame's anonymous masks and each tracked object's state."""

    t: float
    frame: InstanceFrame
    tracks: dict[str, ObjectTrack]

    def mask(self, name: str) -> InstanceMask | None:
        """This frame's mask of ``name`` (``None`` when lost or not tracked)."""
        track = self.tracks.get(name)
        return None if track is None else track.mask

    def lost(self, name: str) -> bool:
        """True when ``name`` is tracked and was not seen in this frame (or is not tracked at all)."""
        track = self.tracks.get(name)
        return track is None or track.lost


CostFn = Callable[[ObjectTrack, InstanceMask], float]


class Tracker:
    """Keeps object names on anonymous masks frame after frame."""

    def __init__(self, match: MatchResult, first: InstanceFrame, config: TrackerConfig | None = None) -> None:
        self.config = config or TrackerConfig()
        numbers = [m.number for m in first.masks]
        tracks: dict[str, ObjectTrack] = {}
        for pair in match.pairs:
            if pair.mask not in numbers:
                raise PerceptionError(
                    f"match pairs mask {pair.mask} with {pair.name!r}, but the first frame has masks {numbers}"
                )
            m = first.mask(pair.mask)
            tracks[pair.name] = ObjectTrack(pair.name, m, m, first.t, lost=False, ref_size=m.size, ref_extent=m.extent)
        self._tracks = tracks
        self.first = MaskObservation(t=first.t, frame=first, tracks=dict(tracks))

    @property
    def names(self) -> tuple[str, ...]:
        """The tracked object names."""
        return tuple(self._tracks)

    def update(self, frame: InstanceFrame) -> MaskObservation:
        """Associate a new frame's masks with the tracks; returns the tracks' states after it."""
        masks = list(frame.masks)
        visible = [n for n, tr in self._tracks.items() if not tr.lost]
        lost = [n for n, tr in self._tracks.items() if tr.lost]
        claimed: dict[str, InstanceMask] = {}
        free = set(range(len(masks)))
        for name, k in self._assign(visible, masks, self._continuity_cost):
            claimed[name] = masks[k]
            free.discard(k)
        rest = sorted(free)
        for name, k in self._assign(lost, [masks[i] for i in rest], self._redetection_cost):
            claimed[name] = masks[rest[k]]
        new: dict[str, ObjectTrack] = {}
        for name, tr in self._tracks.items():
            m = claimed.get(name)
            if m is None:
                new[name] = replace(tr, mask=None, lost=True)
            else:
                new[name] = replace(tr, mask=m, last_mask=m, last_seen=frame.t, lost=False)
        self._tracks = new
        return MaskObservation(t=frame.t, frame=frame, tracks=dict(new))

    def _assign(self, names: list[str], masks: list[InstanceMask], cost_fn: CostFn) -> list[tuple[str, int]]:
        if not names or not masks:
            return []
        tracks = [self._tracks[n] for n in names]
        cost = np.array([[cost_fn(t, m) for m in masks] for t in tracks], dtype=float)
        rows, cols = linear_sum_assignment(cost)
        return [(names[r], int(c)) for r, c in zip(rows, cols, strict=True) if cost[r, c] < INFEASIBLE]

    def _area_term(self, last: InstanceMask, m: InstanceMask) -> float | None:
        ratio = m.area / max(1, last.area)
        if ratio < self.config.area_ratio or ratio > 1.0 / self.config.area_ratio:
            return None
        return abs(math.log(ratio))

    def _continuity_cost(self, track: ObjectTrack, m: InstanceMask) -> float:
        cfg = self.config
        last = track.last_mask
        area = self._area_term(last, m)
        iou = last.iou(m)
        dist = math.dist(last.centroid, m.centroid) / cfg.gate_px
        dd = abs(last.depth - m.depth) / cfg.depth_gate
        if area is None or dd > 1.0 or (iou < cfg.min_iou and dist > 1.0):
            return INFEASIBLE
        # identity: how far the outline's span is from the whole object's (after a merge splits, the
        # parts' sizes tell which is which; IoU with the fused mask cannot)
        span = abs(math.log(m.extent / track.ref_extent)) if track.ref_extent > 0 and m.extent > 0 else 0.0
        return (1.0 - iou) + 0.5 * dist + 0.5 * dd + 0.3 * area + 2.0 * span

    def _redetection_cost(self, track: ObjectTrack, m: InstanceMask) -> float:
        cfg = self.config
        last = track.last_mask
        ratio = m.size / track.ref_size if track.ref_size > 0 else 1.0
        span = m.extent / track.ref_extent if track.ref_extent > 0 else 1.0
        dist = math.dist(last.centroid, m.centroid) / cfg.reacquire_px
        overlap = last.iou(m)
        lo, hi = cfg.reacquire_size
        if overlap >= cfg.reappear_iou:
            lo = min(lo, cfg.reappear_size)  # back where it vanished, still partly hidden: accept it smaller
        if not lo <= ratio <= hi or not cfg.reacquire_extent[0] <= span <= cfg.reacquire_extent[1] or dist > 1.0:
            return INFEASIBLE
        return abs(math.log(ratio)) + 2.0 * abs(math.log(span)) + dist - overlap
