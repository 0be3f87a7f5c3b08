"""Seeding the tracker from the approved match: names carried from the matching view to runtime masks.

The matching stage and runtime perception number their masks independently (another camera image,
another segmenter), so a mask number means nothing across them. What carries over is where each named
part lies: the match's pairs hold the world position of their mask's points (from depth), and each
named part goes to the runtime mask whose own depth places it nearest (Hungarian, within a gate).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import linear_sum_assignment

from perception.masks import InstanceFrame, InstanceMask, PerceptionError
from perception.pose import CameraModel
from schemas.match import MaskMatch, MatchResult

TRANSFER_GATE_M = 0.04
"""A named part and a runtime mask farther apart than this (table plane) are not the same object."""


def mask_position(mask: InstanceMask, depth: np.ndarray, camera: CameraModel) -> tuple[float, float, float] | None:
    """The median world point of a mask's pixels with valid depth; ``None`` when none has depth."""
    vs, us = np.nonzero(mask.pixels)
    d = depth[vs, us].astype(float)
    ok = np.isfinite(d) & (d > 0)
    if not ok.any():
        return None
    pts = camera.back_project(us[ok], vs[ok], d[ok])
    x, y, z = np.median(pts, axis=0)
    return float(x), float(y), float(z)


def transfer_match(
    match: MatchResult, frame: InstanceFrame, camera: CameraModel, gate: float = TRANSFER_GATE_M
) -> MatchResult:
    """The approved ``match`` renumbered onto ``frame``'s masks by 3-D position (mask numbers are not used).

    Raises :class:`PerceptionError` when a pair has no position, or a named part has no runtime mask
    within ``gate``: execution must not start from a guess about which mask is which part.
    """
    unplaced = [p.name for p in match.pairs if p.position is None]
    if unplaced:
        raise PerceptionError(
            f"the match gives no position for {unplaced}; it must come from a depth view (the match stage sets it)"
        )
    if not match.pairs:
        raise PerceptionError("the match names no part; approve a match that names the scene's parts")
    where = [mask_position(m, frame.depth, camera) for m in frame.masks]
    cost = np.full((len(match.pairs), len(frame.masks)), 1e6)
    for i, pair in enumerate(match.pairs):
        assert pair.position is not None
        for j, pos in enumerate(where):
            if pos is not None:
                dist = math.dist(pair.position[:2], pos[:2])
                if dist <= gate:
                    cost[i, j] = dist
    rows, cols = linear_sum_assignment(cost) if frame.masks else ([], [])
    placed = {int(r): int(c) for r, c in zip(rows, cols, strict=True) if cost[r, c] < 1e6}
    missing = [p.name for i, p in enumerate(match.pairs) if i not in placed]
    if missing:
        seen = [tuple(round(v, 3) for v in w[:2]) for w in where if w is not None]
        raise PerceptionError(
            f"no mask of the first runtime frame lies within {gate} m of where the match put {missing}; "
            f"runtime masks at (x, y) {seen}: the scene changed since the match, so match again"
        )
    pairs = tuple(
        MaskMatch(mask=frame.masks[placed[i]].number, name=p.name, score=p.score, position=where[placed[i]])
        for i, p in enumerate(match.pairs)
    )
    return MatchResult(pairs=pairs, matcher=match.matcher, round=match.round)
