"""Scoring helpers for perception tests: which of a frame's anonymous masks shows a part (ground truth, read
only to score: the segmentation's truth where the ablation made the masks, the body pose where depth did)."""

from __future__ import annotations

import numpy as np

from perception.masks import InstanceFrame, InstanceMask, MaskTruth
from perception.pose import CameraModel
from schemas.shapes import footprint_radius, total_height
from sim.world import SimWorld


def mask_of(
    world: SimWorld, camera: CameraModel, frame: InstanceFrame, truth: MaskTruth, part: str
) -> InstanceMask | None:
    """The mask that shows ``part``: by the segmentation's truth, or (depth M1, no truth) the mask with the most
    pixels whose world points lie inside the part's true volume (its footprint radius, bottom to top)."""
    if truth.names:
        return next((m for m in frame.masks if truth.names.get(m.number) == (part,)), None)
    solid = world.scene.object(part).solid
    pos = np.asarray(world.body_pose(part)[0], float)
    radius, height = footprint_radius(solid), total_height(solid)
    best, most = None, 0
    for m in frame.masks:
        vs, us = np.nonzero(m.pixels)
        d = frame.depth[vs, us]
        pts = camera.back_project(us.astype(float), vs.astype(float), d)
        inside = (np.hypot(pts[:, 0] - pos[0], pts[:, 1] - pos[1]) < radius) & (d > 0)
        inside &= (pts[:, 2] > pos[2] - 0.003) & (pts[:, 2] < pos[2] + height + 0.003)
        if int(inside.sum()) > most:
            best, most = m, int(inside.sum())
    return best
