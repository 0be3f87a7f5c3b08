"""A plate's pose from the visible part of its outline: a rectangle of known size fitted to edge points.

The centroid of a plate's top surface moves towards whatever part stays visible when the arm or a
finger hides the rest (a plate half under the gripper is off by centimetres). The outline does not:
every true edge point lies on one of the four sides of a rectangle whose size the CAD model gives.
:func:`fit_rectangle` finds the centre and yaw that put the edge points on those sides (robust least
squares on the signed distance to the rectangle), and reports which sides it saw, so the caller can
tell a determined fit (a long side for the yaw and across position, a short side for the position
along it) from one that could slide.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

FloatArray = NDArray[np.float64]

INLIER_M = 0.003
"""An edge point within this of a side supports it (m)."""
SIDE_MIN_POINTS = 6
"""Inliers a side needs to count as seen …"""
SIDE_MIN_SPAN = 0.2
"""… spread over at least this fraction of its length."""
PERIMETER_BINS = 40
REGION_POINTS = 150
"""Top-surface points (at most) that must fall inside the fitted rectangle."""


@dataclass(frozen=True)
class RectangleFit:
    """The fitted rectangle: centre, yaw (modulo π), which sides were seen and how much of the outline."""

    center: FloatArray
    yaw: float
    long_sides: int
    """Long sides (0–2) with enough inliers: they fix the yaw and the position across them."""
    short_sides: int
    """Short sides (0–2) with enough inliers: they fix the position along the long axis."""
    coverage: float
    """Fraction of the perimeter with inliers (0–1)."""

    @property
    def determined(self) -> bool:
        """True when the visible sides pin down all three parameters."""
        return self.long_sides >= 1 and self.short_sides >= 1


def _local(xy: FloatArray, cx: float, cy: float, yaw: float) -> FloatArray:
    c, s = math.cos(yaw), math.sin(yaw)
    d = xy - np.array([cx, cy])
    return np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)


def _signed_distance(q: FloatArray, half: tuple[float, float]) -> FloatArray:
    """Signed distance of local points to the rectangle's boundary (negative inside)."""
    dx = np.abs(q[:, 0]) - half[0]
    dy = np.abs(q[:, 1]) - half[1]
    outside = np.hypot(np.maximum(dx, 0.0), np.maximum(dy, 0.0))
    return np.where((dx > 0) | (dy > 0), outside, np.maximum(dx, dy))


def fit_rectangle(
    xy: FloatArray,
    half: tuple[float, float],
    start: FloatArray,
    start_yaw: float,
    inside: FloatArray | None = None,
) -> RectangleFit | None:
    """Fit a ``2·half`` rectangle (local x, y half sizes) to outline points ``xy`` (N×2, world metres).

    ``start``/``start_yaw``: the initial guess (the top's centroid and main axis). ``inside``: points
    of the visible top surface, which must all fall within the rectangle (this rules out the fit a
    quarter turn off). Returns ``None`` with too few points. The yaw is reported modulo π (a
    rectangle is symmetric under a half turn).
    """
    if len(xy) < 2 * SIDE_MIN_POINTS:
        return None
    region = np.zeros((0, 2)) if inside is None else inside[:: max(1, len(inside) // REGION_POINTS)]

    def residuals(p: FloatArray) -> FloatArray:
        edge = _signed_distance(_local(xy, p[0], p[1], p[2]), half)
        out = np.maximum(_signed_distance(_local(region, p[0], p[1], p[2]), half), 0.0)
        return np.concatenate([edge, out])

    x0 = min(_starts(xy, region, half, start, start_yaw), key=lambda p: _robust_cost(residuals(p)))
    best = least_squares(residuals, x0=x0, loss="soft_l1", f_scale=INLIER_M, max_nfev=60)
    cx, cy, yaw = (float(v) for v in best.x)
    q = _local(xy, cx, cy, yaw)
    on = np.abs(_signed_distance(q, half)) < INLIER_M
    long_axis = 1 if half[1] >= half[0] else 0
    seen = {"long": 0, "short": 0}
    for axis in (0, 1):  # sides x = ±half[0] (run along y) and y = ±half[1] (run along x)
        other = 1 - axis
        for sign in (-1.0, 1.0):
            pts = on & (np.abs(q[:, axis] - sign * half[axis]) < INLIER_M)
            if int(np.count_nonzero(pts)) < SIDE_MIN_POINTS:
                continue
            span = float(np.ptp(q[pts, other])) / (2 * half[other])
            if span >= SIDE_MIN_SPAN:
                seen["long" if other == long_axis else "short"] += 1
    coverage = _coverage(q[on], half)
    return RectangleFit(
        center=np.array([cx, cy]),
        yaw=yaw,
        long_sides=seen["long"],
        short_sides=seen["short"],
        coverage=coverage,
    )


def _starts(
    xy: FloatArray, region: FloatArray, half: tuple[float, float], start: FloatArray, start_yaw: float
) -> list[FloatArray]:
    """Initial guesses: for the main axis and a quarter turn off it, the rectangle centred on the visible
    outline or flush with either end of it along each axis (a partly hidden plate shows one end only,
    and a fit started from the centroid of what is left slides into the wrong minimum)."""
    pts = np.concatenate([xy, region]) if len(region) else xy
    out = []
    for yaw in (start_yaw, start_yaw + math.pi / 2):
        q = _local(pts, float(start[0]), float(start[1]), yaw)
        offsets = []
        for axis in (0, 1):
            lo, hi = float(q[:, axis].min()), float(q[:, axis].max())
            offsets.append(((lo + hi) / 2, lo + half[axis], hi - half[axis]))
        c, s = math.cos(yaw), math.sin(yaw)
        for ox in offsets[0]:
            for oy in offsets[1]:
                out.append(np.array([start[0] + c * ox - s * oy, start[1] + s * ox + c * oy, yaw]))
    return out


def _robust_cost(r: FloatArray) -> float:
    """scipy's soft-L1 loss at the inlier scale, summed."""
    z = (r / INLIER_M) ** 2
    return float(np.sum(2.0 * (np.sqrt(1.0 + z) - 1.0)))


def _coverage(q: FloatArray, half: tuple[float, float]) -> float:
    """Fraction of perimeter bins holding at least one inlier (perimeter walked counter-clockwise)."""
    if len(q) == 0:
        return 0.0
    hx, hy = half
    x, y = np.clip(q[:, 0], -hx, hx), np.clip(q[:, 1], -hy, hy)
    # arc length from the corner (hx, -hy), side by side, to the nearest side of each point
    d = np.stack([np.abs(x - hx), np.abs(y - hy), np.abs(x + hx), np.abs(y + hy)], axis=1)
    side = np.argmin(d, axis=1)
    s = np.select(
        [side == 0, side == 1, side == 2],
        [y + hy, 2 * hy + (hx - x), 2 * hy + 2 * hx + (hy - y)],
        2 * hy + 2 * hx + 2 * hy + (x + hx),
    )
    perimeter = 4 * (hx + hy)
    bins = np.unique(np.clip((s / perimeter * PERIMETER_BINS).astype(int), 0, PERIMETER_BINS - 1))
    return len(bins) / PERIMETER_BINS
