"""Metric features of a mask from its depth points: footprint size, extents, heights, top-down crops.

Everything is in the world frame (metres), so sizes do not depend on how far the camera is: a
small gear near the camera never looks like a large gear far away.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from matching.detect import Mask

HIGH_LAYER = 0.018
"""Points above this height (m) belong to a stacked upper layer (the compound gear's small gear)."""

CROP_CELLS = 48
CROP_CELL = 0.003
"""Top-down crops are CROP_CELLS × CROP_CELLS cells of CROP_CELL metres (a 14.4 cm window)."""


@dataclass(frozen=True)
class Shape:
    """Size and shape of one mask in metres."""

    area: float
    major: float
    minor: float
    height: float
    high_fraction: float

    def vector(self) -> NDArray[np.float32]:
        """Normalised features for a network: log area, extents in dm, height in cm, high fraction."""
        return np.array(
            [
                np.log(max(self.area, 1e-6)) + 6.0,
                self.major * 10,
                self.minor * 10,
                self.height * 50,
                self.high_fraction,
            ],
            np.float32,
        )


def _frame(points: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Centre (2,) and axes (2, 2: rows major, minor) of the points' top-view spread."""
    xy = points[:, :2]
    centre = xy.mean(axis=0)
    cov = np.cov((xy - centre).T) if len(xy) > 2 else np.eye(2)
    _, vecs = np.linalg.eigh(cov)
    axes = vecs[:, ::-1].T
    local = (xy - centre) @ axes.T
    lo, hi = np.percentile(local, 0.5, axis=0), np.percentile(local, 99.5, axis=0)
    centre = centre + ((lo + hi) / 2) @ axes
    return centre, axes


def shape(mask: Mask, cell: float = 0.002) -> Shape:
    """Footprint area (holes filled), extents along the principal axes, height, share of high points."""
    pts = mask.points
    if len(pts) < 10:
        return Shape(0.0, 0.0, 0.0, 0.0, 0.0)
    centre, axes = _frame(pts)
    local = (pts[:, :2] - centre) @ axes.T
    lo, hi = np.percentile(local, 0.5, axis=0), np.percentile(local, 99.5, axis=0)
    ij = np.floor((local - lo) / cell).astype(int) + 2
    size = ij.max(axis=0) + 3
    grid = np.zeros((int(size[0]), int(size[1])), np.uint8)
    grid[ij[:, 0], ij[:, 1]] = 1
    grid = np.asarray(cv2.morphologyEx(grid, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8)), np.uint8)
    contours, _ = cv2.findContours(grid, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    filled = np.zeros_like(grid)
    cv2.drawContours(filled, contours, -1, 1, thickness=cv2.FILLED)
    z = pts[:, 2]
    return Shape(
        area=float(filled.sum()) * cell * cell,
        major=float(hi[0] - lo[0]),
        minor=float(hi[1] - lo[1]),
        height=float(np.percentile(z, 98)),
        high_fraction=float((z > HIGH_LAYER).mean()),
    )


def topdown_crop(mask: Mask, rotate: float = 0.0) -> NDArray[np.float32]:
    """A (3, 48, 48) top view of the mask aligned with its major axis: height, occupancy, intensity.

    ``rotate`` turns the view further by that angle (radians; training augmentation).
    """
    pts = mask.points
    out = np.zeros((3, CROP_CELLS, CROP_CELLS), np.float32)
    if len(pts) < 10:
        return out
    centre, axes = _frame(pts)
    if rotate:
        c, s = np.cos(rotate), np.sin(rotate)
        axes = np.array([[c, s], [-s, c]]) @ axes
    local = (pts[:, :2] - centre) @ axes.T
    ij = np.floor(local / CROP_CELL).astype(int) + CROP_CELLS // 2
    ok = (ij >= 0).all(axis=1) & (ij < CROP_CELLS).all(axis=1)
    ij, z, g = ij[ok], pts[ok, 2], mask.gray[ok]
    flat = ij[:, 0] * CROP_CELLS + ij[:, 1]
    n = CROP_CELLS * CROP_CELLS
    height = np.zeros(n)
    np.maximum.at(height, flat, z)
    count = np.bincount(flat, minlength=n)
    gray = np.bincount(flat, weights=g, minlength=n) / np.maximum(count, 1)
    occ = (count > 0).astype(np.float32).reshape(CROP_CELLS, CROP_CELLS)
    kernel = np.ones((3, 3), np.uint8)
    out[0] = cv2.dilate((height * 50).astype(np.float32).reshape(CROP_CELLS, CROP_CELLS), kernel)
    out[1] = cv2.dilate(occ, kernel)
    out[2] = cv2.dilate(gray.astype(np.float32).reshape(CROP_CELLS, CROP_CELLS), kernel)
    return out
