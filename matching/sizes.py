"""What the detector may know of the parts without knowing which is which: their sizes on the table.

Detection stays class-agnostic (it never names a mask), but two facts from the scene spec keep it from
dropping a far or half-hidden part and from fusing two parts into one: the smallest part's top area, and
the surfaces (height above the table, widest span) some part presents to the camera.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from schemas.scene import Scene
from schemas.shapes import footprint_radius, tiers


@dataclass(frozen=True)
class Surface:
    """A horizontal face some part shows the camera: its height above the table and the part's widest span."""

    height: float
    span: float


def part_surfaces(scene: Scene) -> tuple[Surface, ...]:
    """Every top face of every part (one per stacked layer: a compound gear has two), with the part's widest
    span (m): the diameter of the upright cylinder that holds its footprint."""
    out: list[Surface] = []
    for obj in scene.objects:
        if obj.kind == "part":
            span = 2.0 * footprint_radius(obj.solid)
            out.extend(Surface(t.top, span) for t in tiers(obj.solid))
    return tuple(out)


def smallest_top_area(scene: Scene) -> float:
    """The top-view area (m²) of the smallest part's footprint (a gear's pitch disc, a plate's rectangle …)."""
    return min((tiers(o.solid)[0].area for o in scene.objects if o.kind == "part"), default=0.0)


def widest_at(surfaces: tuple[Surface, ...], height: float, tolerance: float) -> float:
    """The widest part that has a face within ``tolerance`` of ``height`` (the widest of all if none has)."""
    near = [s.span for s in surfaces if abs(s.height - height) <= tolerance]
    return max(near or [s.span for s in surfaces] or [math.inf])


def pixel_areas(points: NDArray[np.float64], eye: tuple[float, float, float], focal: float) -> NDArray[np.float64]:
    """Per pixel, the table area (m²) it covers, seen from ``eye`` with ``focal`` (px): (range / focal)² over
    the cosine of the view's incidence."""
    ray = points - np.asarray(eye, float)
    rng = np.linalg.norm(ray, axis=-1)
    cos = np.abs(ray[..., 2]) / np.maximum(rng, 1e-9)
    return np.asarray((rng / focal) ** 2 / np.maximum(cos, 0.05), np.float64)


def xy_span(points: NDArray[np.float64]) -> float:
    """The largest distance (m) between two of the points, seen from above."""
    import cv2

    xy = np.ascontiguousarray(points[:, :2], np.float32)
    if len(xy) < 2:
        return 0.0
    hull = cv2.convexHull(xy).reshape(-1, 2).astype(np.float64)
    diff = hull[:, None, :] - hull[None, :, :]
    return float(np.sqrt((diff**2).sum(-1)).max())


def xy_extents(points: NDArray[np.float64]) -> tuple[float, float]:
    """Extents (m) of the points seen from above along their principal axes, longest first (0.5–99.5 %)."""
    xy = points[:, :2] - points[:, :2].mean(axis=0)
    if len(xy) < 3:
        return 0.0, 0.0
    _, vecs = np.linalg.eigh(np.cov(xy.T))
    local = xy @ vecs[:, ::-1]
    lo, hi = np.percentile(local, 0.5, axis=0), np.percentile(local, 99.5, axis=0)
    return float(hi[0] - lo[0]), float(hi[1] - lo[1])
